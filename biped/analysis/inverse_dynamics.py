"""Inverse dynamics: the joint torques and forces that make the prescribed jump (NumPy).

The paper plans the jump kinematically and names "the inverse dynamic analysis to acquire joint torques"
as future work. Newton-Euler over the chain, from the torso down:

- link i's centre of mass accelerates at a_i, its angle at alpha_i (from ``Trajectory.qdd``);
- F_j (N) is the force that the link below joint j exerts on the link above, tau_j (N m, counter-clockwise
  positive) its torque; joints 1 ankle (foot -> shank), 2 knee (shank -> thigh), 3 hip (thigh -> torso);
- for the torso, thigh, shank: m_i (a_i + g y) = F_i - F_{i+1},
  I_i alpha_i = tau_i - tau_{i+1} + (p_i - r_i) x F_i - (p_{i+1} - r_i) x F_{i+1}, p_j the joint position;
- the foot then closes the chain: in stance the ground supplies R at the ZMP (eq. 11 gives R), in flight
  nothing. Its equations are the check: they hold only if the kinematics are dynamically consistent.

A consequence worth knowing: with the ZMP at the ankle (eq. 14) in stance, and with zero centroidal
angular momentum and a flat, non-rotating foot in flight, the ankle torque is zero throughout. Only knee
and hip work.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..engine.trajectory import Trajectory
from ..model.kinematics import PHI, X, Y, joint_points

JOINTS = ("ankle", "knee", "hip")


def _cross(r, f):
    """z-component of r x f for arrays (..., 2)."""
    return r[..., 0] * f[..., 1] - r[..., 1] * f[..., 0]


@dataclass(frozen=True, eq=False)
class JointLoads:
    """Joint torques and forces of a jump.

    torque : ndarray, shape (N, 3)
        tau at ankle, knee, hip: the torque the link below exerts on the link above, N m, CCW positive.
    force : ndarray, shape (N, 3, 2)
        F at ankle, knee, hip: the force the link below exerts on the link above, N.
    grf : ndarray, shape (N, 2)
        Ground reaction force, N, zero in flight.
    power : ndarray, shape (N, 3)
        Joint power tau_j (omega_above - omega_below), W.
    foot_residual : ndarray, shape (N, 3)
        The foot's equations of motion (x force, y force in N; moment in N m) left over: zero for a
        dynamically consistent jump.
    """

    torque: np.ndarray
    force: np.ndarray
    grf: np.ndarray
    power: np.ndarray
    foot_residual: np.ndarray

    def peaks(self) -> dict:
        """``peak_torque`` (N m) and ``peak_power`` (W) per joint: the largest magnitudes over the jump."""
        return {"peak_torque": {j: float(np.max(np.abs(self.torque[:, k]))) for k, j in enumerate(JOINTS)},
                "peak_power": {j: float(np.max(np.abs(self.power[:, k]))) for k, j in enumerate(JOINTS)}}


def joint_loads(trajectory: Trajectory) -> JointLoads:
    """Newton-Euler over the chain for every sample of ``trajectory``."""
    r, p = trajectory, trajectory.params
    q, qd, qdd = r.q, r.qd, r.qdd
    up = np.array([0.0, p.g])
    m, inertia = p.masses, p.inertias
    centre = np.stack([q[:, X], q[:, Y]], axis=-1)  # (N, 4, 2)
    acc = np.stack([qdd[:, X], qdd[:, Y]], axis=-1)
    alpha, omega = qdd[:, PHI], qd[:, PHI]
    points = joint_points(q, p)
    joint = np.stack([points["ankle"], points["knee"], points["hip"]], axis=1)  # (N, 3, 2): joints 1..3

    force = np.zeros((len(r.t), 4, 2))  # force[:, j] for joint j = 1..3; index 0 and 4 unused/zero
    torque = np.zeros((len(r.t), 4))
    above_force, above_torque = np.zeros((len(r.t), 2)), np.zeros(len(r.t))
    for i in (3, 2, 1):
        F = m[i] * (acc[:, i] + up) + above_force
        lever_below = joint[:, i - 1] - centre[:, i]
        lever_above = (joint[:, i] - centre[:, i]) if i < 3 else np.zeros_like(lever_below)
        tau = inertia[i] * alpha[:, i] + above_torque - _cross(lever_below, F) + _cross(lever_above, above_force)
        force[:, i], torque[:, i] = F, tau
        above_force, above_torque = F, tau

    support = r.support[:, None]  # stance and landing (biped.engine.landing): the ground acts at the ZMP
    grf = np.where(support, r.grf, 0.0)
    zmp = np.zeros((len(r.t), 2))
    zmp[r.zmp_mask, 0] = r.zmp + (r.q[:, 0] - r.support_frame_q[:, 0])[r.zmp_mask]  # from the foot centre
    # foot: m0 (a0 + g) = R - F1 ; I0 alpha0 = -tau1 + (ankle - r0) x (-F1) + (zmp - r0) x R
    residual_force = m[0] * (acc[:, 0] + up) - (grf - force[:, 1])
    residual_moment = (inertia[0] * alpha[:, 0] + torque[:, 1] + _cross(joint[:, 0] - centre[:, 0], force[:, 1])
                       - _cross(zmp - centre[:, 0], grf))
    relative = np.stack([omega[:, 1] - omega[:, 0], omega[:, 2] - omega[:, 1], omega[:, 3] - omega[:, 2]], axis=1)
    return JointLoads(torque=torque[:, 1:], force=force[:, 1:], grf=grf, power=torque[:, 1:] * relative,
                      foot_residual=np.column_stack([residual_force, residual_moment]))
