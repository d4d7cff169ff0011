"""The collocation solved: IPOPT's options (:func:`ipopt_options`), one solve from a guess (:func:`solve`:
build the program, set its start, call IPOPT, read the answer) and the staged solve with restarts
(:func:`solve_staged`).

The solver is CasADi's IPOPT (its choice against opty: docs/optimal.md). A solve that does not converge
is returned with ``converged`` False and :func:`biped.analysis.collocation.solution.require_converged`
raises on it. The solver's record (``Solution.solver``) holds its name, version, convergence, status,
iterations, objective and seconds.
"""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np

from ...model.parameters import Parameters
from .guess import Guess, guess_from_solution
from .problem import PHASE_CODES, WIDE, Problem
from .solution import ARRAYS, Solution
from .transcription import Transcription, mesh


def ipopt_options(problem: Problem, verbose: bool = False) -> dict:
    """CasADi's options for IPOPT on ``problem``: its tolerance and iteration limit, the monotone
    (Fiacco-McCormick) barrier, constraints held to 1e-8 (the contact equalities, scaled by 1e3, to
    1e-11 m), the acceptable stop at 1e-5, exact second derivatives (CasADi's), and the problem expanded
    to scalar operations. The adaptive barrier drove mu to its floor while the iterate was far from an
    optimum, and IPOPT then crept along the bounds (docs/optimal.md)."""
    return {"ipopt.tol": problem.tol, "ipopt.max_iter": problem.max_iter, "ipopt.print_level": 5 if verbose else 0,
            "print_time": False, "ipopt.sb": "yes", "ipopt.mu_strategy": "monotone", "ipopt.constr_viol_tol": 1e-8,
            "ipopt.acceptable_tol": 1e-5, "ipopt.acceptable_constr_viol_tol": 1e-8,
            "ipopt.hessian_approximation": "exact", "expand": True}


def call_ipopt(opti, options: dict):
    """IPOPT on ``opti`` from its initial point: (``value``, the function that reads a variable at the
    last iterate; ``converged``; seconds; CasADi's stats). A stop without an optimum is not an error."""
    opti.solver("ipopt", options)
    start = time.perf_counter()
    try:
        sol = opti.solve()
        value, converged = sol.value, True
    except RuntimeError:
        value, converged = opti.debug.value, False
    seconds = time.perf_counter() - start
    stats = opti.stats()
    return value, converged and bool(stats.get("success")), seconds, stats


def read_solution(nlp: Transcription, value, converged: bool, seconds: float, stats: dict) -> Solution:
    """The :class:`Solution` at the iterate ``value`` reads (nodes in time order, torques in N m, forces
    in N and N m) with the solver's record."""
    import casadi as ca

    problem, tau_max, weight = nlp.problem, nlp.bounds.tau_max, nlp.bounds.weight
    status = str(stats.get("return_status"))
    parts = {k: [] for k in ("t", "phase", "s", "s_d", "s_dd", "s_dd_mid", "torque", "torque_mid", "force", "force_mid")}
    offset = 0.0
    for p, x in enumerate(nlp.phases):
        n = problem.nodes[p]
        Tp = float(value(nlp.T[p]))
        val = lambda var, rows, cols: (np.zeros((cols, rows)) if isinstance(var, ca.DM)  # noqa: E731
                                       else np.asarray(value(var), dtype=float).reshape(rows, cols).T)
        pad = lambda a: np.vstack([a, np.zeros((1, a.shape[1]))])  # noqa: E731  (no interval after a phase's last node)
        _, edges = mesh(problem, p)
        parts["t"].append(offset + Tp * edges)
        parts["phase"].append(np.full(n + 1, PHASE_CODES[p], dtype=np.int8))
        parts["s"].append(val(x.S, 6, n + 1))
        parts["s_d"].append(val(x.V, 6, n + 1))
        parts["s_dd"].append(val(x.A, 6, n + 1))
        parts["s_dd_mid"].append(pad(val(x.Am, 6, n)))
        parts["torque"].append(val(x.U, 3, n + 1) * tau_max)
        parts["torque_mid"].append(pad(val(x.Um, 3, n) * tau_max))
        parts["force"].append(val(x.F, 3, n + 1) * weight)
        parts["force_mid"].append(pad(val(x.Fm, 3, n) * weight))
        offset += Tp
    arrays = {k: np.concatenate(v) for k, v in parts.items()}
    solver = {"name": "casadi+ipopt", "version": ca.__version__, "converged": bool(converged), "status": status,
              "iterations": int(stats.get("iter_count", -1)), "objective": float(value(nlp.opti.f)),
              "seconds": float(seconds)}
    return Solution(durations=tuple(float(value(x)) for x in nlp.T), travel=float(value(nlp.travel)),
                    effort=float(value(nlp.effort)), solver=solver, **arrays)


def solve(params: Parameters, problem: Problem, guess: Guess, *, verbose: bool = False) -> Solution:
    """Solve ``problem`` for the robot ``params`` from ``guess`` (CasADi, IPOPT): the program of
    :class:`~biped.analysis.collocation.transcription.Transcription` started at the guess, IPOPT with
    :func:`ipopt_options`, the answer read by :func:`read_solution`.

    Returns the :class:`Solution` whether or not IPOPT converged (``solution.converged``).
    """
    if not isinstance(params, Parameters):
        raise TypeError(f"params: {params!r} is not a Parameters")
    if not isinstance(problem, Problem):
        raise TypeError(f"problem: {problem!r} is not a Problem")
    if not isinstance(guess, Guess):
        raise TypeError(f"guess: {guess!r} is not a Guess")
    nlp = Transcription(params, problem)
    nlp.start(guess)
    value, converged, seconds, stats = call_ipopt(nlp.opti, ipopt_options(problem, verbose))
    return read_solution(nlp, value, converged, seconds, stats)


def stage_plan(problem: Problem, start_travel: float | None = 0.5, wide: bool = True) -> list[Problem]:
    """The problems :func:`solve_staged` solves in turn, ``problem`` last: the least effort for
    ``start_travel`` m within :data:`~biped.analysis.collocation.problem.WIDE` limits (unless ``wide`` is
    False), then within the problem's own limits; ``start_travel`` None: ``problem`` alone."""
    warm = [] if start_travel is None else [
        replace(problem, objective="effort", travel=start_travel, limits=limits)
        for limits in ((WIDE, problem.limits) if wide else (problem.limits,))]
    return warm + [problem]


def solve_stage(params: Parameters, problem: Problem, guess: Guess, restarts: int, stages: list) -> Solution:
    """``problem`` from ``guess``, and again from its last iterate while it has not converged, at most
    ``restarts`` times; each solve's record is appended to ``stages`` (a restart's flagged ``restart``)."""
    solution = solve(params, problem, guess)
    stages.append(dict(solution.solver))
    for _ in range(restarts):  # IPOPT again from where it stopped (its iterate as the guess)
        if solution.converged:
            break
        solution = solve(params, problem, guess_from_solution(solution))
        stages.append({**solution.solver, "restart": True})
    return solution


def solve_staged(params: Parameters, problem: Problem, guess: Guess, start_travel: float | None = 0.5,
                 wide: bool = True, restarts: int = 0) -> Solution:
    """``problem`` solved in stages, each from the one before (:func:`stage_plan`): the least effort for
    ``start_travel`` m within wide limits from ``guess`` (a dynamically consistent motion near the warm
    start), the same within the problem's limits (a feasible motion), then ``problem`` itself: from a warm
    start that breaks the limits, the farthest-jump problem solved directly can end in a far worse local
    optimum (docs/optimal.md). ``wide`` False leaves out the first stage, ``start_travel`` None both (a
    guess that keeps the limits already, as the safe jump of docs/safe-jump.md does, goes to ``problem``
    directly). ``restarts``: a stage that stops without converging is solved again from its last iterate,
    at most this many times (:func:`solve_stage`). The solver record sums the stages' iterations and
    seconds (``stages`` lists each); the first stage that does not converge is returned as it is
    (flagged, never a result)."""
    stages = []
    current = guess
    plan = stage_plan(problem, start_travel, wide)
    for step in plan:
        solution = solve_stage(params, step, current, restarts, stages)
        if not solution.converged:
            break
        current = guess_from_solution(solution)
    solver = {**solution.solver, "iterations": sum(s["iterations"] for s in stages),
              "seconds": sum(s["seconds"] for s in stages), "stages": stages,
              "converged": bool(solution.converged and sum(1 for s in stages if not s.get("restart")) == len(plan))}
    return Solution(**{**{k: getattr(solution, k) for k in ARRAYS + ("durations", "travel", "effort")}, "solver": solver})
