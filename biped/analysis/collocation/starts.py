"""The bound as the best of a fixed set of starts (:func:`solve_starts`): the collocation's program has
many local optima, and which one IPOPT reaches from one start depends on its path there, so the bound is
the best of several, each solved on its own (in parallel across processes), the same answer on any
machine and in any completion order.

**The starts** (:func:`biped.analysis.collocation.bound.start_guesses`, :func:`start_set`, in this
order; the first ``count`` are used):

0. the safe 0.50 m jump of docs/safe-jump.md (:func:`biped.analysis.collocation.bound.safe_guess`);
1.-7. the same jump perturbed with the seeds 1 to 7 (:func:`perturbed`): each phase's duration stretched
   by exp(0.15 N(0, 1)) (rates and accelerations rescaled to match), each joint angle moved by
   0.1 N(0, 1) rad times sin(pi t / T) over the whole jump (zero at its ends), each joint's torque scaled
   by 1 + 0.15 N(0, 1).

Each start's travel, iterations and status are in :attr:`MultiStart.starts`; :attr:`MultiStart.agree`
counts the converged starts whose travel is within :data:`SAME_TRAVEL` of the best's (the same local
optimum, reached twice, is the evidence that it is not one path's accident).
"""

from __future__ import annotations

import multiprocessing
import os
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, replace

import numpy as np

from ...engine.trajectory import FLIGHT, LANDING, STANCE
from ...model.parameters import Parameters
from .guess import Guess
from .problem import Problem
from .solution import Solution

#: the number of starts :func:`start_set` defines
MAX_STARTS = 8

#: m, two converged starts whose travels differ by less than this reached the same optimum
SAME_TRAVEL = 1e-6

#: two objectives closer than this are a tie (the same optimum reached on two paths), won by the earlier start
SAME_OBJECTIVE = 1e-7

#: the perturbations' sizes: the phases' time stretch (log), the joint angles' bump (rad), the torques' scale
STRETCH, BUMP, TORQUE = 0.15, 0.1, 0.15


def perturbed(guess: Guess, seed: int) -> Guess:
    """``guess`` perturbed reproducibly by ``seed`` (NumPy's default generator): each phase's samples
    stretched in time by exp(STRETCH N(0, 1)) with its rates divided by the stretch and its
    accelerations by its square; each joint angle (phi1..phi3) moved by BUMP N(0, 1) rad sin(pi t / T)
    (T the jump's duration); each joint's torque scaled by 1 + TORQUE N(0, 1)."""
    rng = np.random.default_rng(seed)
    stretch = np.exp(STRETCH * rng.standard_normal(3))
    bump = BUMP * rng.standard_normal(3)
    scale = 1.0 + TORQUE * rng.standard_normal(3)
    factor = np.select([guess.phase == STANCE, guess.phase == FLIGHT, guess.phase == LANDING], list(stretch))
    dt = np.diff(guess.t, prepend=guess.t[0]) * factor  # each sample's step, stretched by its phase's factor
    t = guess.t[0] + np.cumsum(dt)
    s = guess.s.copy()
    s[:, 3:] += np.sin(np.pi * (t - t[0]) / (t[-1] - t[0]))[:, None] * bump
    return Guess(t=t, s=s, s_d=guess.s_d / factor[:, None], s_dd=guess.s_dd / factor[:, None] ** 2,
                 torque=guess.torque * scale, force=guess.force.copy(), phase=guess.phase.copy(),
                 label=f"{guess.label} perturbed (seed {seed})")


def start_set(guess: Guess, count: int = MAX_STARTS) -> list[Guess]:
    """The first ``count`` (1 to :data:`MAX_STARTS`) of: ``guess``, then ``guess`` :func:`perturbed` with
    the seeds 1, 2, ... (:func:`biped.analysis.collocation.bound.start_guesses` gives it the safe jump)."""
    if isinstance(count, bool) or not isinstance(count, (int, np.integer)) or not 1 <= count <= MAX_STARTS:
        raise ValueError(f"count: {count!r} must be a whole number of starts from 1 to {MAX_STARTS}")
    return [guess] + [perturbed(guess, seed) for seed in range(1, int(count))]


@dataclass(frozen=True)
class MultiStart:
    """The best of several solves of one problem.

    best : the converged solution of the lowest objective (the farthest travel for "travel", the least
        effort for "effort"), the earliest start's of those within :data:`SAME_OBJECTIVE` of it; the first
        start's solution if none converged (``converged`` False).
    starts : one record per start, in the starts' order: label, travel (m), effort (s), iterations,
        status, converged, seconds.
    agree : how many converged starts reached the best's travel within :data:`SAME_TRAVEL`.
    """

    best: Solution
    starts: tuple
    agree: int

    @property
    def converged(self) -> bool:
        return bool(self.best.converged)


def _solve_one(params: Parameters, problem: Problem, guess: Guess) -> Solution:
    from .solve import solve_staged

    return solve_staged(params, problem, guess, start_travel=None)


def _score(problem: Problem, solution: Solution) -> float:
    """Lower is better: the objective IPOPT minimised."""
    return float(solution.solver["objective"])


def solve_starts(params: Parameters, problem: Problem, guesses: list[Guess], processes: int | None = None) -> MultiStart:
    """``problem`` solved from each of ``guesses`` (:func:`start_set`), each on its own with
    :func:`~biped.analysis.collocation.solve.solve_staged` (no restart: a start that does not converge
    within ``problem.max_iter`` is reported as it is), in ``processes`` spawned processes (None: one per
    usable core, at most one per start; 1: in this process). The result is the same for any number of
    processes and any completion order: the records are in the starts' order, and a tie between optima
    (objectives within :data:`SAME_OBJECTIVE`: one optimum reached on two paths, whose last digits differ)
    goes to the earlier start."""
    from ..sweep import usable_cpus

    if not guesses or not all(isinstance(g, Guess) for g in guesses):
        raise ValueError("guesses: a non-empty list of Guess is needed")
    if processes is None:
        processes = min(len(guesses), usable_cpus())
    if isinstance(processes, bool) or not isinstance(processes, (int, np.integer)) or processes < 1:
        raise ValueError(f"processes: {processes!r} must be a positive whole number")
    if processes == 1:
        solutions = [_solve_one(params, problem, g) for g in guesses]
    else:
        # spawned, not forked (a fork would copy this process's thread pools); one BLAS/OpenMP thread each
        with single_threaded(), ProcessPoolExecutor(max_workers=int(processes),
                                                    mp_context=multiprocessing.get_context("spawn")) as pool:
            solutions = list(pool.map(_solve_one, [params] * len(guesses), [problem] * len(guesses), guesses))
    return gather(problem, guesses, solutions)


def gather(problem: Problem, guesses: list[Guess], solutions: list[Solution]) -> MultiStart:
    """The :class:`MultiStart` of ``solutions`` (one per guess, in order)."""
    records = tuple({"label": g.label, "travel": float(s.travel), "effort": float(s.effort),
                     "iterations": int(s.solver["iterations"]), "status": str(s.solver["status"]),
                     "converged": bool(s.converged), "seconds": float(s.solver["seconds"])}
                    for g, s in zip(guesses, solutions))
    converged = [k for k, s in enumerate(solutions) if s.converged]
    best, agree = 0, 0
    if converged:
        lowest = min(_score(problem, solutions[k]) for k in converged)
        best = min(k for k in converged if _score(problem, solutions[k]) <= lowest + SAME_OBJECTIVE)
        agree = sum(1 for k in converged if abs(solutions[k].travel - solutions[best].travel) < SAME_TRAVEL)
    solver = {**solutions[best].solver, "start": records[best]["label"], "starts": list(records), "agree": agree}
    return MultiStart(best=replace(solutions[best], solver=solver), starts=records, agree=agree)


class single_threaded:
    """Within it, processes started get one OpenMP and BLAS thread (the variables are restored after)."""

    NAMES = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")

    def __enter__(self):
        self.saved = {k: os.environ.get(k) for k in self.NAMES}
        os.environ.update({k: "1" for k in self.NAMES})
        return self

    def __exit__(self, *exc):
        for k, v in self.saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
        return False
