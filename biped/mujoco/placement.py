"""The closed loop's flight without a landing plan: the foot placed against the measured CoM, the flight's
clock scaled to the measured takeoff.

Lengths in m, angles in rad, times in s.
"""

from __future__ import annotations

import numpy as np

from ..engine.trajectory import FLIGHT, LANDING, Trajectory
from ..model.kinematics import centre_of_mass, com_chain

#: The flight's clock is scaled by at most this fraction either way (:func:`flight_time_scale`).
MAX_FLIGHT_RESCALE = 0.15
#: m, the largest correction of the ankle's height against the measured CoM (:func:`ground_rise`).
GROUND_RISE = 0.05


def flight_time_scale(q, qd, trajectory: Trajectory, params) -> float:
    """The measured flight's duration over the plan's: the time the ballistic CoM of the measured takeoff
    state (q, qd (12,), the controller's masses ``params``) takes to come down to the plan's touchdown CoM
    height, over the plan's flight time; within 1 +- :data:`MAX_FLIGHT_RESCALE`, and 1 where the CoM would not come down
    to it. A stance that takes off a little slower upwards comes down that much sooner, and the landing
    follows the measured CoM, not the plan's clock."""
    y, vy = centre_of_mass(q, params)[0, 1], centre_of_mass(qd, params)[0, 1]
    landing_height = centre_of_mass(trajectory.q[trajectory.touchdown_index], trajectory.params)[0, 1]
    reach = vy * vy + 2 * params.g * (y - landing_height)
    if not reach >= 0:
        return 1.0
    planned = float(trajectory.t[trajectory.touchdown_index] - trajectory.t[trajectory.takeoff_index])
    ratio = (vy + np.sqrt(reach)) / params.g / planned
    return float(np.clip(ratio, 1 - MAX_FLIGHT_RESCALE, 1 + MAX_FLIGHT_RESCALE))


def rescaled_flight(arrays, takeoff: float, scale: float):
    """The plan's arrays (:func:`biped.mujoco.plan.plan_arrays`) with its flight's clock scaled by ``scale`` from ``takeoff``
    (s) and its landing shifted to follow: the flight's rates over ``scale``."""
    t, qpos, qvel, tau, phase, xi = arrays
    t, qvel = t.copy(), qvel.copy()
    flight = phase == FLIGHT
    after = t > takeoff
    end = float(np.max(t[flight]))
    t[flight & after] = takeoff + scale * (t[flight & after] - takeoff)
    t[phase == LANDING] += (scale - 1) * (end - takeoff)
    qvel[flight & after] /= scale
    return t, qpos, qvel, tau, phase, xi


def placement_reference(reference, qpos, params, rise: float = 0.0) -> np.ndarray:
    """The flight's joint reference (MuJoCo's qpos, (6,)) that puts the ankle where the plan's sample
    ``reference`` has it **seen from the CoM**, with the torso where it is now (``qpos``, measured), and
    ``rise`` m higher under it (the CoM over the ankle ``rise`` m more: :func:`ground_rise` puts the ankle at
    the plan's height above the floor instead of the plan's height under the CoM).

    A stance that takes off with a centroidal angular momentum a little off the plan's turns the whole
    body in flight: tracking the planned joint angles then brings the foot down early or late. The CoM seen from the
    ankle is A1 u(phi1) + A2 u(phi2) + A3 u(phi3) (u(a) = (cos a, sin a); A_j of
    :func:`biped.model.kinematics.com_chain`): with the torso's
    measured phi3 this is a two-link arm of lengths A1, A2 in (phi1, phi2), solved in closed form on the
    plan's branch of the knee. The joints' references become those of (the plan's phi0, that phi1 and
    phi2, the measured phi3), so the shank and thigh take the plan's place against the CoM, the foot its
    planned pitch, and the torso takes up the rotation (in flight :data:`biped.mujoco.gains.CLOSED_LOOP_TRACKING`
    levels the foot by its own pitch). Where the arm cannot reach, the plan's reference is returned
    unchanged."""
    now_phi = np.cumsum(qpos[2:6])
    target = _com_from_ankle(reference, params)
    if rise:
        target = target + np.array([0.0, rise])
    return _leg_to(reference, target, now_phi[3], params)


def ground_rise(measured_com_height: float, planned_com_height: float, limit: float = GROUND_RISE) -> float:
    """m, the CoM's measured height over the floor less the plan's at the same sample, within +-``limit``:
    added to the CoM's height over the ankle (:func:`placement_reference`'s ``rise``), it keeps the ankle at
    the plan's height above the takeoff floor when the CoM flies lower or higher than planned (a stance
    that takes off slower comes down lower at the scaled clock, and the foot placed under the CoM alone then
    meets the floor early, moving at the body's speed)."""
    return float(np.clip(measured_com_height - planned_com_height, -limit, limit))


def lowered_reference(reference, drop: float, params) -> np.ndarray:
    """The joint reference (MuJoCo's qpos, (6,)) of the plan's sample ``reference`` with the CoM ``drop`` m
    lower over the ankle (negative: higher), the foot and the torso's angle the plan's: shank and thigh
    solved in closed form as in :func:`placement_reference`. The admittance of
    :mod:`biped.mujoco.soft_landing` yields the landing's CoM by it. Out of reach: the plan's reference."""
    target = _com_from_ankle(reference, params) - np.array([0.0, drop])
    return _leg_to(reference, target, float(np.sum(reference[2:6])), params)


def _com_from_ankle(reference, params) -> np.ndarray:
    """The CoM seen from the ankle, m (2,), of a joint reference: A1 u(phi1) + A2 u(phi2) + A3 u(phi3)."""
    phi = np.cumsum(reference[2:6])
    A = com_chain(params)
    return A[0] * _u(phi[1]) + A[1] * _u(phi[2]) + A[2] * _u(phi[3])


def com_over_ankle(qpos, qvel, params) -> tuple[np.ndarray, np.ndarray]:
    """The CoM seen from the ankle (m, (2,)) and its rate (m/s, (2,)) of MuJoCo's qpos and qvel (6,):
    sum_j A_j u(phi_j) and sum_j A_j phi_j' u'(phi_j) (:func:`biped.model.kinematics.com_chain`)."""
    phi, rates = np.cumsum(qpos[2:6])[1:], np.cumsum(qvel[2:6])[1:]
    A = com_chain(params)
    offset = sum(A[j] * _u(phi[j]) for j in range(3))
    rate = sum(A[j] * rates[j] * np.array([-np.sin(phi[j]), np.cos(phi[j])]) for j in range(3))
    return offset, rate


def _u(a):
    return np.array([np.cos(a), np.sin(a)])


def _leg_to(reference, target, torso: float, params) -> np.ndarray:
    """The joint reference with the plan's foot pitch, the torso at ``torso`` (rad) and shank and thigh
    that put the CoM at ``target`` (m, seen from the ankle) on the plan's branch of the knee; the plan's
    reference where the two-link arm cannot reach."""
    plan_phi = np.cumsum(reference[2:6])
    A = com_chain(params)
    w = target - A[2] * _u(torso)
    c = (w @ w - A[0] ** 2 - A[1] ** 2) / (2 * A[0] * A[1])
    if not abs(c) <= 1:
        return np.asarray(reference, dtype=float)
    bend = np.arctan2(np.sign(np.sin(plan_phi[2] - plan_phi[1])) * np.sqrt(1 - c * c), c)
    shank = np.arctan2(w[1], w[0]) - np.arctan2(A[1] * np.sin(bend), A[0] + A[1] * np.cos(bend))
    shank += 2 * np.pi * np.round((plan_phi[1] - shank) / (2 * np.pi))  # the plan's turn
    thigh = shank + bend
    thigh += 2 * np.pi * np.round((plan_phi[2] - thigh) / (2 * np.pi))
    out = np.array(reference, dtype=float)
    out[3], out[4], out[5] = shank - plan_phi[0], thigh - shank, torso - thigh
    return out
