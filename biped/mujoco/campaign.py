"""The robustness campaign: seeded trials of a jump's landing in MuJoCo, each with its own perturbations.

Each trial (:func:`perturbation`, from its seed alone: ``numpy.random.default_rng(seed)``) draws

- the torso's mass and inertia times a factor in [0.9, 1.1] (the plan does not know it);
- an actuation delay in [0, 2] ms;
- the floor's friction coefficient in [0.6, 1.0];
- the landing floor's height in [-0.02, 0.02] m against the takeoff floor's (the foot touches down
  early or late, :func:`biped.mujoco.replay.replay`'s ``floor_shift``);
- initial errors of phi1, phi2, phi3 in [-0.02, 0.02] rad each;

and runs :func:`biped.mujoco.replay.landing`: the jump with feed-forward plus PD tracking of the plan to
its end, then the final posture held, every joint torque saturated at the preset's limits
(:mod:`biped.analysis.limits`). The controller is :data:`biped.mujoco.gains.LANDING_TRACKING`: in
flight the ankle keeps the foot level (its own pitch, not the ankle angle, against the plan's), and a
touchdown earlier than the plan's starts the planned landing then (``retime``). Both only use what a
robot measures (the foot's pitch, its contact) and neither knows the perturbation. Whether the robot stands is read from MuJoCo's state, as for the
nominal landing (:func:`biped.mujoco.verdict.judge`). Each trial's record (:func:`trial`): ``seed``,
``perturbation``, ``stands``, ``peak_vertical_grf_mg`` (the largest 5 ms mean of MuJoCo's vertical floor
force after touchdown, in weights m g, :meth:`biped.mujoco.verdict.Landing.peak_vertical_grf_mg`) and
``peak_torque`` (N m by joint).

With ``plan`` (the jump's :class:`biped.engine.landing.LandingPlan`) the trial runs the closed loop of
:mod:`biped.mujoco.closed_loop` instead (its gains :data:`biped.mujoco.gains.CLOSED_LOOP_TRACKING`: the
flight's foot levelled five times more stiffly): the flight re-planned from the measured takeoff state and the
landing re-solved from the measured touchdown; its record adds ``replan`` (what was re-planned, and
why a re-plan could not be made). ``closed_loop=True`` without a plan (a jump with no landing plan to
re-plan by, such as the collocation's optimum) runs the same closed loop with the jump's own flight and
landing: the weighing, the foot placed against the measured CoM, the flight's clock scaled to the
measured takeoff, the landing on that clock and the balance term. Without
either the controller tracks the plan it was given.

**The verdict** of each trial is :func:`biped.mujoco.verdict.safety`: it *stands* (:func:`biped.mujoco.verdict.judge`)
and it is *safe* when besides it lands within the preset's ``max_grf`` (the ``grf_window`` mean) and holds
no joint at its torque limit longer than :data:`biped.mujoco.verdict.SATURATION_TIME`; the record carries
``safe``, ``landing_force_mg``, ``longest_saturation`` and the ``margins`` to each part (``support``,
``tilt``, ``force``, ``saturation``).

**Verdicts that do not flip.** Each trial runs a second time on the plan perturbed by ``stability`` (1e-6
relative, every sample of q, qd and qdd, :func:`perturbed_plan`); a trial whose stands or safe differs
between the two is *marginal* (``marginal`` True, the second run's in ``perturbed_plan``) and
:func:`count_standing` and :func:`count_safe` do not count it. ``stability`` None: one run a trial, no
``marginal`` key.

``unmodelled`` adds perturbations outside the drawn ones to every trial of the closed loop (joint damping and
rotor inertia, :class:`biped.mujoco.sim.Perturbation`'s ``joint_damping`` and ``armature``; :data:`UNMODELLED`
the ones docs/mujoco.md measures), recorded in the trial's ``perturbation``.

The trials of a campaign run in parallel, one process per core (``workers``): each trial depends on its
seed alone, so the records are the serial order's, whatever the number of workers.
"""

from __future__ import annotations

import multiprocessing
import os
from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace
from functools import partial

import numpy as np

from ..analysis.inverse_dynamics import JOINTS
from ..analysis.limits import CheckLimits
from ..engine.trajectory import Trajectory
from .closed_loop import ClosedLoopOptions, closed_loop_landing
from .gains import CLOSED_LOOP_TRACKING, LANDING_TRACKING
from .replay import landing
from .verdict import safety

#: The ranges of the drawn perturbations (module docstring).
RANGES = {"torso_mass_factor": (0.9, 1.1), "delay": (0.0, 0.002), "mu": (0.6, 1.0), "floor_shift": (-0.02, 0.02),
          "initial_angle_error": (-0.02, 0.02)}


#: The relative size of the plan's perturbation that a verdict must survive (module docstring).
STABILITY = 1e-6
#: Joint damping (N m s/rad) and rotor inertia (kg m^2) at the ankle, knee and hip that no controller
#: knows: the unseen perturbation set of docs/mujoco.md (``unmodelled``).
UNMODELLED = {"joint_damping": (1.0, 1.0, 1.0), "armature": (0.01, 0.01, 0.01)}


def perturbation(seed: int) -> dict:
    """The perturbations of trial ``seed`` (plain floats): arguments of :func:`biped.mujoco.replay.replay`."""
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed: {seed!r} must be a non-negative integer")
    rng = np.random.default_rng(int(seed))
    out = {name: float(rng.uniform(*RANGES[name])) for name in ("torso_mass_factor", "delay", "mu", "floor_shift")}
    out["initial_angle_error"] = [float(x) for x in rng.uniform(*RANGES["initial_angle_error"], 3)]
    return out


def perturbed_plan(trajectory: Trajectory, relative: float = STABILITY, seed: int = 0) -> Trajectory:
    """``trajectory`` with every sample of q, qd and qdd times 1 + ``relative`` u, u uniform in [-1, 1]
    (``numpy.random.default_rng(seed)``): the plan another machine might have solved."""
    if not (np.isfinite(relative) and relative >= 0):
        raise ValueError(f"relative: {relative!r} must be a non-negative number")
    rng = np.random.default_rng(int(seed))
    scaled = {k: getattr(trajectory, k) * (1 + relative * rng.uniform(-1.0, 1.0, getattr(trajectory, k).shape))
              for k in ("q", "qd", "qdd")}
    return replace(trajectory, **scaled)


def _landed(trajectory: Trajectory, drawn: dict, limits: CheckLimits, plan, closed_loop: bool, options=None):
    """One run of a trial: its Landing and what the closed loop re-planned (None without it)."""
    saturation = [getattr(limits, f"{j}_torque") for j in JOINTS]
    if plan is None and not closed_loop:
        if options is not None:
            raise ValueError("options: the closed loop's options act in its trials only (plan or closed_loop)")
        extra = set(drawn) - {"torso_mass_factor", "initial_angle_error", "delay", "mu", "floor_shift"}
        if extra:
            raise ValueError(f"unmodelled: {sorted(extra)} act in the closed loop's trials only (plan or closed_loop)")
        return landing(trajectory, torque_limit=saturation, feedback=LANDING_TRACKING, retime=True, **drawn), None
    options = ClosedLoopOptions(feedback=CLOSED_LOOP_TRACKING) if options is None else options
    return closed_loop_landing(trajectory, plan, torque_limit=saturation, options=options, **drawn)


def trial(trajectory: Trajectory, seed: int, limits: CheckLimits = CheckLimits(), plan=None,
          closed_loop: bool = False, stability: float | None = STABILITY, unmodelled: dict | None = None,
          options=None) -> dict:
    """One trial's record (module docstring); ``plan`` or ``closed_loop``: the closed loop (``options``: its
    :class:`biped.mujoco.closed_loop.ClosedLoopOptions`, None: the defaults with
    :data:`biped.mujoco.gains.CLOSED_LOOP_TRACKING`); ``stability``: the relative size of the plan's
    perturbation its verdict is checked against (None: not checked); ``unmodelled``: perturbations added to
    the drawn ones (joint damping, armature)."""
    drawn = {**perturbation(seed), **(unmodelled or {})}
    landed, replan = _landed(trajectory, drawn, limits, plan, closed_loop, options)
    run = landed.run
    verdict = safety(landed, limits)
    record = {"seed": int(seed), "perturbation": drawn, "stands": bool(landed.stands),
              "peak_vertical_grf_mg": landed.peak_vertical_grf_mg(limits.grf_window),
              "peak_torque": {j: float(np.max(np.abs(run.torque[:, i]))) for i, j in enumerate(JOINTS)},
              "fall_time": landed.fall_time, **({"replan": replan} if replan is not None else {}), **verdict.record()}
    if stability is not None:
        again = safety(_landed(perturbed_plan(trajectory, stability, seed), drawn, limits, plan, closed_loop,
                               options)[0], limits)
        record["perturbed_plan"] = {"stands": again.stands, **again.record()}
        record["marginal"] = (again.stands, again.safe) != (verdict.stands, verdict.safe)
    return record


def campaign(trajectory: Trajectory, trials: int = 20, first_seed: int = 0,
             limits: CheckLimits = CheckLimits(), plan=None, closed_loop: bool = False,
             workers: int | None = None, stability: float | None = STABILITY,
             unmodelled: dict | None = None, options=None) -> list[dict]:
    """``trials`` seeded trials (seeds first_seed, first_seed + 1, ...): the list for
    ``runs.<run>.dynamics.campaign``; ``plan`` or ``closed_loop``: each with the closed loop; ``stability``,
    ``unmodelled`` and ``options``: :func:`trial`'s.

    ``workers``: processes to run them in (default: one per core, at most one per trial; 1: in this
    process). The records are in seed order and the same for any number of workers."""
    if isinstance(trials, bool) or not isinstance(trials, (int, np.integer)) or trials < 1:
        raise ValueError(f"trials: {trials!r} must be a positive integer")
    if workers is None:
        workers = min(int(trials), os.cpu_count() or 1)
    if isinstance(workers, bool) or not isinstance(workers, (int, np.integer)) or workers < 1:
        raise ValueError(f"workers: {workers!r} must be a positive integer")
    seeds = [int(first_seed) + k for k in range(int(trials))]
    one = partial(trial, trajectory, limits=limits, plan=plan, closed_loop=closed_loop, stability=stability,
                  unmodelled=unmodelled, options=options)
    if workers == 1:
        return [one(seed) for seed in seeds]
    # spawned, not forked: a fresh interpreter per worker (a fork would copy the parent's thread pools)
    with ProcessPoolExecutor(max_workers=int(workers), mp_context=multiprocessing.get_context("spawn")) as pool:
        return list(pool.map(one, seeds))


def count_standing(records: list[dict]) -> int:
    """How many trials of a campaign stand, not counting the marginal ones (module docstring)."""
    return sum(1 for r in records if r["stands"] and not r.get("marginal", False))


def count_safe(records: list[dict]) -> int:
    """How many trials of a campaign are safe (:func:`biped.mujoco.verdict.safety`), not counting the
    marginal ones."""
    return sum(1 for r in records if r.get("safe", False) and not r.get("marginal", False))


def count_marginal(records: list[dict]) -> int:
    """How many trials of a campaign have a verdict that flips on the plan perturbed by ``stability``."""
    return sum(1 for r in records if r.get("marginal", False))
