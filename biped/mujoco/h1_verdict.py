"""The verdict on a 3D run of the Unitree H1 (:class:`biped.mujoco.h1_world.Replay3D`): did it stand, how far
did it go, how hard did it land, how long was each motor at its limit, and why it fell if it fell.

The robot *stands* when, from the plan's start to :data:`STAND_TIME` s after touchdown, at every sample

- no body but the feet touches the floor (read from MuJoCo's contacts by body name,
  :meth:`~biped.mujoco.h1_world.H1World.contacts`);
- the pelvis is at least :data:`MIN_PELVIS_HEIGHT` m high;
- the torso's planar angle phi3 is within :data:`MAX_PITCH` rad of the one the controller steers to
  (the commands' ``torso``), and the pelvis's roll and yaw (Z-Y-X Euler angles) within :data:`MAX_ROLL` and
  :data:`MAX_YAW` rad of zero;
- the simulation has not blown up, and it lasts :data:`STAND_TIME` s past touchdown.

Touchdown is the first sample with a foot on the floor after a flight (both feet
:data:`biped.mujoco.sim.LIFT_HEIGHT` over the floor, as in the planar replays); a run without a flight
touches down at the plan's start. The landing force is the largest mean of the floor's
vertical force over :data:`LANDING_WINDOW` s after touchdown (:func:`biped.analysis.checks.averaged_peak`), in
m g of the H1's own mass (:attr:`~biped.mujoco.h1_world.H1World.weight`). Times in s, lengths in m.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from ..analysis.checks import averaged_peak
from ..model.kinematics import PHI
from .sim import LIFT_HEIGHT

#: m, the pelvis's lowest height of a robot standing (the keyframe ``home`` has it at 0.98 m).
MIN_PELVIS_HEIGHT = 0.6
#: rad, the torso's largest planar angle from the controller's (the planar verdict's FALL_PITCH).
MAX_PITCH = 0.5
#: rad, the pelvis's largest roll.
MAX_ROLL = 0.3
#: rad, the pelvis's largest yaw.
MAX_YAW = 0.3
#: s, how long after touchdown the robot must stand.
STAND_TIME = 2.0
#: s, the window of the landing force's mean.
LANDING_WINDOW = 0.005


@dataclass(frozen=True)
class H1Landing:
    """The verdict (module docstring).

    stood : bool.  why : None if it stood, else why it fell (the first broken condition).
    fall_time : s, when it fell (None if it stood).  touchdown : s, or None (no touchdown: it never landed).
    pelvis_travel : m, the pelvis's x at the run's end less at the plan's start.
    feet_travel : (left, right) m, the feet's (bodies' origins) x likewise.
    landing_force_mg : the peak of the vertical floor force after touchdown (m g), None without touchdown.
    saturation : actuator name -> s, the time its request lay beyond its ``ctrlrange`` (clipped).
    other_bodies : the bodies other than the feet that touched the floor from the plan's start on.
    pelvis_end : (x, y, z, roll, pitch, yaw) at the run's end.
    """

    stood: bool
    why: str | None
    fall_time: float | None
    touchdown: float | None
    pelvis_travel: float
    feet_travel: tuple
    landing_force_mg: float | None
    saturation: dict
    other_bodies: tuple
    pelvis_end: tuple

    def record(self) -> dict:
        """The verdict as plain JSON types."""
        return {name: (list(value) if isinstance(value, tuple) else value)
                for name, value in self.__dict__.items()}


def feet_clearance(world, qpos) -> np.ndarray:
    """The feet's lowest point over the floor, m, (N,), at each of the run's ``qpos`` (N, nq)
    (:meth:`~biped.mujoco.h1_world.H1World.lowest_foot_point`)."""
    d = world.data()
    out = np.empty(len(qpos))
    for k, row in enumerate(qpos):
        d.qpos[:] = row
        mujoco.mj_kinematics(world.model, d)
        out[k] = world.lowest_foot_point(d)
    return out


def touchdown_index(run, start: int, clearance) -> int | None:
    """The first sample from ``start`` on with a foot on the floor after the flight: after the first sample
    with both feet :data:`biped.mujoco.sim.LIFT_HEIGHT` over the floor (``clearance``, (N,) m: the planar
    replays' rule; a foot lifted for a few ms while the legs push is not a flight); ``start`` if there is
    no flight; None if no foot touches again after it."""
    up = np.flatnonzero(np.asarray(clearance)[start:] > LIFT_HEIGHT)
    if not len(up):
        return start
    lift = start + int(up[0])
    down = np.flatnonzero(np.any(run.feet[lift:], axis=1))
    return lift + int(down[0]) if len(down) else None


def _broken(world, run, k: int, torso_error: float) -> str | None:
    """Why sample ``k`` is not standing, or None."""
    pose = world.pelvis(run.qpos[k])
    if run.others[k]:
        return f"{', '.join(run.others[k])} touched the floor"
    if pose[2] < MIN_PELVIS_HEIGHT:
        return f"the pelvis fell to {pose[2]:.3f} m, below MIN_PELVIS_HEIGHT {MIN_PELVIS_HEIGHT} m"
    if abs(torso_error) > MAX_PITCH:
        return f"the torso pitched {torso_error:+.3f} rad from the plan's, beyond MAX_PITCH {MAX_PITCH} rad"
    if abs(pose[3]) > MAX_ROLL:
        return f"the pelvis rolled {pose[3]:+.3f} rad, beyond MAX_ROLL {MAX_ROLL} rad"
    if abs(pose[5]) > MAX_YAW:
        return f"the pelvis yawed {pose[5]:+.3f} rad, beyond MAX_YAW {MAX_YAW} rad"
    return None


def judge(world, run, plan_start: float = 0.0) -> H1Landing:
    """The :class:`H1Landing` of ``run`` (a :class:`~biped.mujoco.h1_world.Replay3D` of ``world``), judged
    from the first sample at or after ``plan_start`` (s)."""
    if len(run.t) == 0:
        raise ValueError("run: no samples to judge (it blew up at once)")
    start = int(np.searchsorted(run.t, plan_start - 1e-12))
    if start >= len(run.t):
        raise ValueError(f"run: ends at {run.t[-1]:.3f} s, before the plan's start {plan_start} s")
    touchdown = touchdown_index(run, start, feet_clearance(world, run.qpos))
    end = len(run.t) if touchdown is None else int(np.searchsorted(run.t, run.t[touchdown] + STAND_TIME - 1e-9)) + 1
    torso_error = np.remainder(run.q[:, PHI[3]] - run.planned_torso + np.pi, 2 * np.pi) - np.pi  # in [-pi, pi)
    why, fall = None, None
    for k in range(start, min(end, len(run.t))):
        why = _broken(world, run, k, torso_error[k])
        if why is not None:
            fall = float(run.t[k])
            break
    if why is None:
        if run.diverged_at is not None:
            why, fall = f"the simulation blew up at {run.diverged_at:.4f} s", run.diverged_at
        elif touchdown is None:
            why, fall = "it never landed", float(run.t[-1])
        elif end > len(run.t):
            why, fall = (f"the run ended {run.t[-1] - run.t[touchdown]:.3f} s after touchdown, before STAND_TIME "
                         f"{STAND_TIME} s"), float(run.t[-1])
    force = None if touchdown is None else averaged_peak(run.t[touchdown:], run.grf[touchdown:, 2], LANDING_WINDOW)
    feet = _feet_x(world, run.qpos[[start, -1]])
    return H1Landing(
        stood=why is None, why=why, fall_time=fall,
        touchdown=None if touchdown is None else float(run.t[touchdown]),
        pelvis_travel=float(run.qpos[-1, world.free] - run.qpos[start, world.free]),
        feet_travel=tuple(float(v) for v in feet[1] - feet[0]),
        landing_force_mg=None if force is None else float(force / world.weight),
        saturation=saturation_time(world, run, start),
        other_bodies=tuple(sorted(set().union(*run.others[start:]))),
        pelvis_end=tuple(float(v) for v in world.pelvis(run.qpos[-1])))


def saturation_time(world, run, start: int = 0) -> dict:
    """Actuator name -> s from sample ``start`` on with its request beyond its ``ctrlrange`` (each sample
    counts the step after it)."""
    low, high = world.ctrlrange[:, 0], world.ctrlrange[:, 1]
    cut = (run.request[start:] < low) | (run.request[start:] > high)
    steps = np.diff(run.t[start:], append=run.t[-1])
    return {world.model.actuator(a).name: float(np.sum(steps[cut[:, a]])) for a in range(world.model.nu)}


def _feet_x(world, qpos) -> np.ndarray:
    """The feet bodies' x, m, (samples, legs), at each of ``qpos``."""
    d = world.data()
    out = []
    for row in qpos:
        d.qpos[:] = row
        mujoco.mj_kinematics(world.model, d)
        out.append(d.xpos[world.feet, 0].copy())
    return np.array(out)
