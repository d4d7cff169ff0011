"""The optimal jump as notebook 9 computes it: the farthest jump from the safe 0.50 m jump of
docs/safe-jump.md, and the least effort for a given foot travel from the farthest jump
(``python -m biped optimal``, :mod:`biped.cli.optimal`); with ``starts`` > 1 the farthest jump is the
best of that many fixed starts (:mod:`biped.analysis.collocation.starts`).

Notebook 9's parameters cell holds the same start (``safe_params``, ``safe_plan``) and design
(``robust``, ``rest_offset``) as literals, so that a run file can change them; these are its defaults.
"""

from __future__ import annotations

from dataclasses import replace

from ...engine.jump import simulate
from ...engine.landing import LandingPlan
from ...model.parameters import Parameters
from ..limits import CheckLimits
from .guess import Guess, guess_from_solution, guess_from_trajectory
from .problem import PAPER_SCALE, ROBUST, Margins, Problem
from .solution import Solution
from .solve import solve_staged

#: The safe 0.50 m jump of the paper's method (docs/safe-jump.md): it passes every paper_scale check, so it is a
#: feasible start for the farthest jump. Its parameters (with configuration 1) and its landing plan.
SAFE_JUMP = {"phi1": 0.7711876399902858, "phi2": 2.301121373193855, "phi3": 1.2453043861993367,
             "Ts": 0.11068972119742909, "profile": "zero-force", "kappa_y": 0.7732427468987686,
             "kappa_x": 1.293482691794272}
SAFE_PLAN = {"touchdown_height": 0.85, "drop": 0.2417601026943946, "rise": 0.1254536630381924, "rise_time": 0.8}

#: m, with the robust margins the jump starts and ends at rest with its CoM this near the foot centre
ROBUST_REST = 0.05

#: The configuration whose robot jumps (its lengths, masses and inertias).
CONFIG = "config1"


def design(robust: bool = True, landing_grf: float | None = None) -> dict:
    """The :class:`Problem` fields of the design: :data:`ROBUST` margins and a rest within
    :data:`ROBUST_REST` of the foot centre, or (``robust`` False) the checks' margins only; with
    ``landing_grf`` (m g) the landing's force planned under that ceiling (:class:`Margins`)."""
    fields = {"margins": ROBUST, "rest_offset": ROBUST_REST} if robust else {}
    if landing_grf is not None:
        fields["margins"] = replace(fields.get("margins", Margins()), landing_grf=landing_grf)
    return fields


def problems(distance: float | None = None, limits: CheckLimits = PAPER_SCALE, robust: bool = True,
             nodes: tuple | None = None, landing_grf: float | None = None) -> list[Problem]:
    """The farthest-jump problem, and with ``distance`` (m) the least effort for that foot travel after it;
    ``nodes``: intervals per phase (None: :class:`Problem`'s); ``landing_grf``: :func:`design`'s."""
    common = {"limits": limits, **design(robust, landing_grf), **({} if nodes is None else {"nodes": tuple(nodes)})}
    farthest = Problem(objective="travel", **common)
    if distance is None:
        return [farthest]
    return [farthest, Problem(objective="effort", travel=distance, **common)]


def safe_guess() -> Guess:
    """The warm start: the safe 0.50 m jump (:data:`SAFE_JUMP`, landing by :data:`SAFE_PLAN`), simulated."""
    safe = simulate(Parameters.configuration(CONFIG, **SAFE_JUMP), landing=LandingPlan(**SAFE_PLAN))
    return guess_from_trajectory(safe, label="safe_jump_0.50")


def start_guesses(count: int) -> list[Guess]:
    """The multi-start's first ``count`` fixed starts: the safe jump (:func:`safe_guess`), then seeded
    perturbations of it (:func:`biped.analysis.collocation.starts.start_set`)."""
    from .starts import start_set

    return start_set(safe_guess(), count)


def solve_bound(params: Parameters, stages: list[Problem], guess: Guess, starts: int = 1,
                processes: int | None = None, start_travel: float | None = None) -> list[Solution]:
    """Each problem of ``stages`` (from :func:`problems`) solved as notebook 9 solves it: the first from
    ``guess``, the next from the one before (:func:`~biped.analysis.collocation.solve.solve_staged`
    directly, one restart from the last iterate). With ``starts`` > 1 the first is the best of the first
    ``starts`` fixed starts instead (:func:`~biped.analysis.collocation.starts.solve_starts` in
    ``processes`` processes; ``guess`` is not used), its solver record listing every start. A
    least-effort distance beyond a converged farthest jump's travel is not solved (it cannot be met):
    the list then ends early. ``start_travel`` (m): the first problem is solved in stages from ``guess``,
    the least effort for that travel within wide limits, then within the problem's, then the problem
    (:func:`~biped.analysis.collocation.solve.stage_plan`), for a guess that is no motion of the robot
    (:func:`~biped.analysis.collocation.guess.posture_guess`); None: directly, as from the safe jump."""
    solutions = []
    if starts != 1:
        from .starts import solve_starts

        guesses = start_guesses(starts)
        solutions.append(solve_starts(params, stages[0], guesses, processes).best)
    for problem in stages[len(solutions):]:
        if solutions:
            before = solutions[-1]
            if problem.objective == "effort" and before.converged and before.travel < problem.travel:
                break
            guess = guess_from_solution(before)
        solutions.append(solve_staged(params, problem, guess, start_travel=None if solutions else start_travel,
                                      restarts=1))
    return solutions
