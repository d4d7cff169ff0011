"""A plan as the MuJoCo controllers read it: sample by sample in MuJoCo's coordinates, with its
feed-forward torques, and interpolated between samples without blending two phases.

Times in s, angles in rad, torques in N m, lengths in m.
"""

from __future__ import annotations

import numpy as np

from ..analysis.inverse_dynamics import joint_loads
from ..engine.trajectory import Trajectory
from .balance import capture_offset
from .mjcf import generalized


def interpolate(t, values, phase, query):
    """Values (N, m) sampled at times t (N,) with a phase per sample, at times ``query`` (n,).

    Inside a phase, linear between its samples; between the last sample of one phase and the first of
    the next (where accelerations and torques jump, e.g. at takeoff), the next phase's first two samples
    extrapolated back: the value just after the change, not a blend of the two phases. Beyond the last
    sample, the last value.
    """
    query = np.atleast_1d(query)
    out = np.empty((len(query), values.shape[1]))
    k = np.clip(np.searchsorted(t, query, side="right") - 1, 0, len(t) - 1)  # t[k] <= query < t[k+1]
    for i, (tq, j) in enumerate(zip(query, k)):
        if j >= len(t) - 1:
            out[i] = values[-1]
            continue
        a, b = j, j + 1
        if phase[a] != phase[b] and b + 1 < len(t) and phase[b + 1] == phase[b]:
            a, b = b, b + 1  # extrapolate the new phase back to its start
        w = (tq - t[a]) / (t[b] - t[a])
        out[i] = (1 - w) * values[a] + w * values[b]
    return out


def plan_arrays(trajectory: Trajectory):
    """(t, qpos, qvel, feed-forward torque, phase, capture offset) of a plan, sample by sample: times (N,),
    MuJoCo's qpos and qvel (N, 6), the Newton-Euler joint torques (N, 3,
    :func:`biped.analysis.inverse_dynamics.joint_loads`), the phase codes (N,) and
    :func:`biped.mujoco.balance.capture_offset` (N,)."""
    loads = joint_loads(trajectory)
    return (np.asarray(trajectory.t), generalized(trajectory.q), generalized(trajectory.qd), loads.torque,
            np.asarray(trajectory.phase), capture_offset(trajectory.q, trajectory.qd, trajectory.params))
