"""Quantities of the robot at each sample, from the body coordinates: the one definition of each.

Every function takes arrays of samples in MODEL.md's order (q, qd, qdd of shape (N, 12), contiguous
float64) and the model's constants, loops over the samples and is compiled (:mod:`biped.jit`), so the
same code serves one trajectory (:mod:`biped.model.kinematics` and :mod:`biped.analysis.checks` call these) and every
jump of the engine (:mod:`biped.engine.outcomes`). The ZMP and the ground reaction are in :mod:`biped.model.zmp`, the
centroidal angular momentum in :mod:`biped.model.momentum`, written the same way.
"""

from __future__ import annotations

import math

import numpy as np

from ..jit import jit


@jit
def row_centre_of_mass(q, k, masses):
    """(x_cm, y_cm), m, of sample k of q (N, 12): sum m_i (x_i, y_i) / m (a rate or acceleration from qd, qdd)."""
    m = masses[0] + masses[1] + masses[2] + masses[3]
    return ((masses[0] * q[k, 0] + masses[1] * q[k, 3] + masses[2] * q[k, 6] + masses[3] * q[k, 9]) / m,
            (masses[0] * q[k, 1] + masses[1] * q[k, 4] + masses[2] * q[k, 7] + masses[3] * q[k, 10]) / m)


@jit
def centre_of_mass(q, masses):
    """(x_cm, y_cm), m, (N, 2): sum m_i (x_i, y_i) / m; also the CoM velocity of qd, acceleration of qdd."""
    n = q.shape[0]
    out = np.empty((n, 2))
    for k in range(n):
        out[k, 0], out[k, 1] = row_centre_of_mass(q, k, masses)
    return out


@jit
def stance_ankle(body):
    """The ankle in stance, m, from the origin at the sole's centre: ((heel - toe) / 2, ankle_height), from
    ``body`` (:func:`biped.model.kinematics.geometry`)."""
    return (body[4, 0] - body[4, 1]) / 2, body[4, 2]


@jit
def constraint_residuals(q, body, stance):
    """Residuals of eqs. (1)-(9), (N, 9), m or rad; (1)-(2) bind only where ``stance`` (bool, (N,)).

    ``body`` is :func:`biped.model.kinematics.geometry` (5, 3): link i's CoM lies along_i = body[i, 1] from
    its lower joint along the link and across_i = body[i, 2] across it; the foot's CoM (body[0, 1],
    body[0, 2]) from the ankle, which in stance is at ((heel - toe) / 2, ankle_height) (body[4]).
    """
    l1, l2 = body[1, 0], body[2, 0]
    a0, a1, a2, a3 = body[0, 1], body[1, 1], body[2, 1], body[3, 1]
    e0, e1, e2, e3 = body[0, 2], body[1, 2], body[2, 2], body[3, 2]
    ankle_x, ankle_y = stance_ankle(body)
    foot_x, foot_y = ankle_x + a0, ankle_y + e0
    out = np.empty((q.shape[0], 9))
    for k in range(q.shape[0]):
        x0, y0, p0, x1, y1, p1, x2, y2, p2, x3, y3, p3 = (q[k, 0], q[k, 1], q[k, 2], q[k, 3], q[k, 4], q[k, 5],
                                                          q[k, 6], q[k, 7], q[k, 8], q[k, 9], q[k, 10], q[k, 11])
        c0, s0 = math.cos(p0), math.sin(p0)
        out[k, 0] = x0 - foot_x if stance[k] else 0.0
        out[k, 1] = y0 - foot_y if stance[k] else 0.0
        out[k, 2] = p0
        out[k, 3] = x1 - a1 * math.cos(p1) + e1 * math.sin(p1) - x0 + a0 * c0 - e0 * s0
        out[k, 4] = y1 - a1 * math.sin(p1) - e1 * math.cos(p1) - y0 + a0 * s0 + e0 * c0
        out[k, 5] = x2 - a2 * math.cos(p2) + e2 * math.sin(p2) - x1 - (l1 - a1) * math.cos(p1) - e1 * math.sin(p1)
        out[k, 6] = y2 - a2 * math.sin(p2) - e2 * math.cos(p2) - y1 - (l1 - a1) * math.sin(p1) + e1 * math.cos(p1)
        out[k, 7] = x3 - a3 * math.cos(p3) + e3 * math.sin(p3) - x2 - (l2 - a2) * math.cos(p2) - e2 * math.sin(p2)
        out[k, 8] = y3 - a3 * math.sin(p3) - e3 * math.cos(p3) - y2 - (l2 - a2) * math.sin(p2) + e2 * math.cos(p2)
    return out


#: The drawn points whose heights :func:`point_heights` gives, in its column order.
POINTS = ("toe", "heel", "ankle", "knee", "hip", "head")


@jit
def point_heights(q, qd, qdd, body):
    """Heights (m), their rates (m/s) and second rates (m/s^2) of :data:`POINTS`, each (N, 6): the sole's
    two ends, the ankle (link 1's lower end), the knee, the hip and the head. Each is a point (r, p) of a
    link's frame from its CoM (r along the link, p across it; ``body`` as in :func:`constraint_residuals`),
    at height y_i + r sin(phi_i) + p cos(phi_i)."""
    n = q.shape[0]
    y, yd, ydd = np.empty((n, 6)), np.empty((n, 6)), np.empty((n, 6))
    sole = -body[4, 2] - body[0, 2]  # the sole across the foot from its CoM
    ends = ((0, body[4, 1] - body[0, 1], sole), (0, -body[4, 0] - body[0, 1], sole), (1, -body[1, 1], -body[1, 2]),
            (1, body[1, 0] - body[1, 1], -body[1, 2]), (2, body[2, 0] - body[2, 1], -body[2, 2]),
            (3, body[3, 0] - body[3, 1], -body[3, 2]))
    for k in range(n):
        s = (math.sin(q[k, 2]), math.sin(q[k, 5]), math.sin(q[k, 8]), math.sin(q[k, 11]))  # once per link
        c = (math.cos(q[k, 2]), math.cos(q[k, 5]), math.cos(q[k, 8]), math.cos(q[k, 11]))
        for j in range(6):
            link, r, p = ends[j]
            w, a = qd[k, 3 * link + 2], qdd[k, 3 * link + 2]
            y[k, j] = q[k, 3 * link + 1] + r * s[link] + p * c[link]
            yd[k, j] = qd[k, 3 * link + 1] + r * c[link] * w - p * s[link] * w
            ydd[k, j] = qdd[k, 3 * link + 1] + r * (c[link] * a - s[link] * w * w) - p * (s[link] * a + c[link] * w * w)
    return y, yd, ydd


@jit
def flexion(q):
    """Knee flexion phi2 - phi1 and hip flexion phi2 - phi3, rad, (N, 2), unwrapped along the samples
    (as ``numpy.unwrap``) and each started on the branch nearest the middle of its range (pi/2)."""
    n = q.shape[0]
    out = np.empty((n, 2))
    for j, other in enumerate((5, 11)):
        turns = 0.0
        last = q[0, 8] - q[0, other]
        shift = 2 * math.pi * np.round((last - math.pi / 2) / (2 * math.pi))
        for k in range(n):
            raw = q[k, 8] - q[k, other]
            if k > 0:
                step = raw - last
                if abs(step) >= math.pi:
                    wrapped = (step + math.pi) % (2 * math.pi) - math.pi
                    if wrapped == -math.pi and step > 0:
                        wrapped = math.pi
                    turns += wrapped - step
            last = raw
            out[k, j] = raw + turns - shift
    return out


def ankle_angle(q) -> np.ndarray:
    """The ankle angle phi1 - phi0, rad, (N,), unwrapped along the samples (as ``numpy.unwrap``) and started
    on the branch nearest pi/2 (:mod:`biped.analysis.checks` judges its range)."""
    q = np.atleast_2d(np.asarray(q, dtype=float))
    raw = np.unwrap(q[:, 5] - q[:, 2])
    return raw - 2 * np.pi * np.round((raw[0] - np.pi / 2) / (2 * np.pi))


@jit
def joint_rates(qd):
    """Joint speeds, rad/s, (N, 3): ankle phi1' - phi0', knee phi2' - phi1', hip phi3' - phi2'."""
    out = np.empty((qd.shape[0], 3))
    for k in range(qd.shape[0]):
        out[k, 0] = qd[k, 5] - qd[k, 2]
        out[k, 1] = qd[k, 8] - qd[k, 5]
        out[k, 2] = qd[k, 11] - qd[k, 8]
    return out
