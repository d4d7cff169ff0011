"""The optimal jump of a robot of :mod:`biped.robots.registry` (``python -m biped optimal --robot NAME``):
its problems, with the design margins fitted to its sole, and its start.

``paper``: notebook 9's bound unchanged (:mod:`biped.analysis.collocation.bound`: from the safe 0.50 m jump,
the :data:`~biped.analysis.collocation.problem.ROBUST` margins, the rest within 0.05 m of the sole's centre).

``h1``: the lumped Unitree H1 has no jump of its own to start from (none of the designer's passes its
checks, docs/robots.md), so its bound starts from :data:`~biped.robots.registry.H1_CROUCH` held still
(:func:`~biped.analysis.collocation.guess.posture_guess`) and is solved first on the coarse mesh
:data:`H1_COARSE`, in stages (the least effort for :data:`H1_START_TRAVEL` within wide limits, then within
the robot's, then the farthest jump), and then on the problem's own mesh from that answer: from the
posture, the stages on the full mesh take IPOPT thousands of iterations or end infeasible. Its robust
design keeps the ZMP a quarter of the sole inside its ends, as the paper's body's 0.05 m of its 0.2 m sole.

A robot other than the paper's, robust or not, stands where the jump starts and ends: upright
(:data:`REST_TORSO`) with its CoM within a quarter of the sole of the sole's centre; and its torso stays
within :data:`TORSO_RANGE` of upright throughout. The H1's hip extends to -pi/2, and with the torso free its
farthest jump ends the landing with the torso thrown back to horizontal; with the torso bounded at rest
only, it swings the torso back past horizontal in the landing and comes up again, and with the CoM anywhere
over the sole too it starts and ends with the CoM near the heel. None of it is a motion a robot stands
through (the 3D H1 of :mod:`biped.mujoco.h1_replay` falls back off its heels from such a start, and follows
a landing leaning back 0.85 rad, docs/h1-replay.md). Its flight's sole is held above the ground throughout each interval
(:attr:`~biped.analysis.collocation.problem.Problem.sole_hull`): a farther jump grazes the ground before
touchdown and dips below it between the points the checks' samples fall between.
"""

from __future__ import annotations

from dataclasses import replace

from ..analysis.collocation import bound
from ..analysis.collocation.guess import Guess, guess_from_solution, posture_guess
from ..analysis.collocation.problem import Problem
from ..analysis.limits import CheckLimits, preset
from ..model.kinematics import sole_length
from ..model.parameters import Parameters
from .registry import H1_CROUCH, robot, robot_parameters

#: m, the H1's first stages solve the least effort for this travel (module docstring).
H1_START_TRAVEL = 0.1

#: rad, a robot other than the paper's starts and ends its jump with the torso within this of upright
#: (:attr:`~biped.analysis.collocation.problem.Problem.rest_torso`; module docstring).
REST_TORSO = 0.3

#: rad, a robot other than the paper's keeps its torso within this of upright throughout its jump
#: (:attr:`~biped.analysis.collocation.problem.Problem.torso_range`; module docstring).
TORSO_RANGE = 1.0

#: intervals per phase (stance, flight, landing) of the H1's first, coarse solve (module docstring).
H1_COARSE = (6, 5, 6)


def parameters(name: str) -> Parameters:
    """The robot whose bound is solved: configuration 1's Parameters with robot ``name``'s body."""
    return robot_parameters(name, Parameters.configuration(bound.CONFIG))


def problems(name: str, distance: float | None = None, limits: CheckLimits | None = None, robust: bool = True,
             nodes: tuple | None = None, landing_grf: float | None = None) -> list[Problem]:
    """:func:`biped.analysis.collocation.bound.problems` for robot ``name`` (``limits`` None: its own
    preset); for a robot other than the paper's, every problem rests upright (:data:`REST_TORSO`) with its
    CoM within a quarter of the sole of the sole's centre, keeps its torso within :data:`TORSO_RANGE` of
    upright and its flight's sole above the ground throughout (``sole_hull``), and the robust ZMP margin is a
    quarter of the sole (module docstring)."""
    limits = preset(robot(name).limits) if limits is None else limits
    stages = bound.problems(distance, limits=limits, robust=robust, nodes=nodes, landing_grf=landing_grf)
    if name == "paper":
        return stages
    quarter = sole_length(parameters(name)) / 4
    stages = [replace(p, rest_offset=quarter, rest_torso=REST_TORSO, torso_range=TORSO_RANGE, sole_hull=True)
              for p in stages]
    if not robust:
        return stages
    return [replace(p, margins=replace(p.margins, zmp=quarter)) for p in stages]


def start(name: str) -> tuple[Guess, float | None, str]:
    """Robot ``name``'s start: (the guess, the travel of its first stages or None, a label)."""
    robot(name)
    if name == "paper":
        return bound.safe_guess(), None, "the safe 0.50 m jump"
    guess = posture_guess(parameters(name), H1_CROUCH, H1_START_TRAVEL, label="h1_crouch")
    return guess, H1_START_TRAVEL, f"the H1's crouch, in stages from {H1_START_TRAVEL:g} m"


def solve(name: str, stages: list[Problem], starts: int = 1, processes: int | None = None):
    """The bound of robot ``name``: :func:`biped.analysis.collocation.bound.solve_bound` from
    :func:`start`; for a robot other than the paper's, first on :data:`H1_COARSE` in stages, then
    ``stages`` from that answer, whose solver record the first solution keeps as ``coarse`` (a coarse
    solve that does not converge: the stages on the full mesh from the posture). The multi-start's fixed
    starts are the paper's (perturbations of its safe jump): for another robot ``starts`` must be 1
    (ValueError)."""
    guess, start_travel, _ = start(name)
    params = parameters(name)
    if name == "paper":
        return bound.solve_bound(params, stages, guess, starts=starts, processes=processes)
    if starts != 1:
        raise ValueError(f"starts: {starts!r}: the fixed starts are the paper's body's; robot {name!r} has one start")
    coarse = bound.solve_bound(params, [replace(stages[0], nodes=H1_COARSE)], guess, start_travel=start_travel)[0]
    if not coarse.converged:  # the stages on the full mesh, from the posture
        return bound.solve_bound(params, stages, guess, start_travel=start_travel)
    solutions = bound.solve_bound(params, stages, guess_from_solution(coarse))
    first = solutions[0]
    solutions[0] = replace(first, solver={**first.solver, "coarse": coarse.solver})
    return solutions
