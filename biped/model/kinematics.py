"""Positions, velocities and accelerations of the links, hand-written in NumPy.

The same geometry as eqs. (1)-(9) of :mod:`biped.model.equations` (a test compares them), vectorised over
samples: arrays of shape (N, 12) in MODEL.md's order, (N, 3) for the joint angles (phi1, phi2, phi3).
"""

from __future__ import annotations

from functools import cached_property

import numpy as np

from . import samples
from .parameters import Parameters

#: Fraction of each link length (columns: shank, thigh, torso) from the ankle to each link's centre of
#: mass (rows: links 1, 2, 3): link i's centre is l1 u1 + ... + l_{i-1} u_{i-1} + (l_i / 2) u_i.
CHAIN = np.array([[0.5, 0.0, 0.0], [1.0, 0.5, 0.0], [1.0, 1.0, 0.5]])

#: Indices of x_i, y_i, phi_i in q (MODEL.md's order of the 12 body coordinates), the one home of these
#: lists: link i's centre is (q[X[i]], q[Y[i]]) and its angle q[PHI[i]]; ANGLES = (phi1, phi2, phi3), the
#: shank's, thigh's and torso's.
X = np.array([0, 3, 6, 9])
Y = X + 1
PHI = X + 2
ANGLES = PHI[1:]
#: The rates' offset in a state vector (q, qd) of 24: qd's x_i are at X + RATES, say.
RATES = 12


def _chain(params: Parameters) -> np.ndarray:
    return CHAIN * np.asarray(params.lengths[1:])


def body_coordinates(theta, ankle, params: Parameters) -> np.ndarray:
    """q (N, 12) from joint angles ``theta`` (N, 3), rad, and ankle position (N, 2), m; phi0 = 0."""
    theta = np.atleast_2d(theta)
    ankle = np.broadcast_to(ankle, (theta.shape[0], 2))
    L = _chain(params)
    q = np.zeros((theta.shape[0], 12))
    q[:, 0], q[:, 1] = ankle[:, 0], ankle[:, 1]
    q[:, X[1:]] = ankle[:, :1] + np.cos(theta) @ L.T
    q[:, Y[1:]] = ankle[:, 1:] + np.sin(theta) @ L.T
    q[:, ANGLES] = theta
    return q


def body_velocities(theta, theta_d, ankle_d, params: Parameters) -> np.ndarray:
    """qd (N, 12) from angles (N, 3), angle rates (N, 3), rad/s, and ankle velocity (N, 2), m/s."""
    theta, theta_d = np.atleast_2d(theta), np.atleast_2d(theta_d)
    ankle_d = np.broadcast_to(ankle_d, (theta.shape[0], 2))
    L = _chain(params)
    qd = np.zeros((theta.shape[0], 12))
    qd[:, 0], qd[:, 1] = ankle_d[:, 0], ankle_d[:, 1]
    qd[:, X[1:]] = ankle_d[:, :1] - (np.sin(theta) * theta_d) @ L.T
    qd[:, Y[1:]] = ankle_d[:, 1:] + (np.cos(theta) * theta_d) @ L.T
    qd[:, ANGLES] = theta_d
    return qd


def body_accelerations(theta, theta_d, theta_dd, ankle_dd, params: Parameters) -> np.ndarray:
    """qdd (N, 12) from angles, rates, angular accelerations (rad/s^2) and ankle acceleration (m/s^2)."""
    theta, theta_d, theta_dd = (np.atleast_2d(a) for a in (theta, theta_d, theta_dd))
    ankle_dd = np.broadcast_to(ankle_dd, (theta.shape[0], 2))
    L = _chain(params)
    s, c, w2 = np.sin(theta), np.cos(theta), theta_d**2
    qdd = np.zeros((theta.shape[0], 12))
    qdd[:, 0], qdd[:, 1] = ankle_dd[:, 0], ankle_dd[:, 1]
    qdd[:, X[1:]] = ankle_dd[:, :1] - (s * theta_dd + c * w2) @ L.T
    qdd[:, Y[1:]] = ankle_dd[:, 1:] + (c * theta_dd - s * w2) @ L.T
    qdd[:, ANGLES] = theta_dd
    return qdd


def com_weights(params: Parameters) -> np.ndarray:
    """Each link's share of the whole-body CoM, m_i / M (4,): x_cm = q[X] @ com_weights (and y, rates)."""
    return np.asarray(params.masses, dtype=float) / params.total_mass


def com_chain(params: Parameters) -> np.ndarray:
    """The CoM seen from the ankle as a chain, A_j (3,), m: x_cm - x0 = sum_j A_j cos(phi_j) and
    y_cm - y0 = sum_j A_j sin(phi_j) over the shank, thigh and torso (j = 1, 2, 3), with
    A_j = sum_i m_i CHAIN[i, j] l_j / M over the links above the ankle (MODEL.md, eqs. (3)-(9))."""
    lengths = np.asarray(params.lengths[1:], dtype=float)
    return np.asarray(params.masses[1:], dtype=float) @ (CHAIN * lengths) / params.total_mass


def com_sum(values, params: Parameters):
    """(m0 v0 + m1 v1 + m2 v2 + m3 v3) / M for one value per link (foot, shank, thigh, torso): the
    whole-body CoM's coordinate from the links' (floats, arrays or CasADi symbols, summed in this order)."""
    m0, m1, m2, m3 = params.masses
    v0, v1, v2, v3 = values
    return (m0 * v0 + m1 * v1 + m2 * v2 + m3 * v3) / params.total_mass


def com_offset(theta, params: Parameters) -> np.ndarray:
    """(x_cm - x0, y_cm - y0), m, (N, 2): the CoM seen from the ankle, from joint angles ``theta`` (N, 3)."""
    return centre_of_mass(body_coordinates(theta, (0.0, 0.0), params), params)


def centre_of_mass(q, params: Parameters) -> np.ndarray:
    """(x_cm, y_cm), m, (N, 2), from q (N, 12) or (12,); also CoM velocity from qd, acceleration from qdd.

    The mass-weighted sum over M (exact to rounding; :func:`com_weights`' form q @ (m / M) may differ in
    the last bit, and each caller keeps the form its results were computed with)."""
    q = np.atleast_2d(q)
    return np.stack([q[:, X] @ params.masses, q[:, Y] @ params.masses], axis=1) / params.total_mass


class CentreOfMassSamples:
    """The CoM per sample of a result type with body coordinates ``q``, ``qd`` (N, 12) and ``params``
    (:class:`biped.engine.trajectory.Trajectory`, the MuJoCo replay's states)."""

    @cached_property
    def com(self) -> np.ndarray:
        """CoM position (x_cm, y_cm), m, (N, 2)."""
        return centre_of_mass(self.q, self.params)

    @cached_property
    def com_velocity(self) -> np.ndarray:
        """CoM velocity, m/s, (N, 2)."""
        return centre_of_mass(self.qd, self.params)


def joint_points(q, params: Parameters) -> dict[str, np.ndarray]:
    """Ankle, knee, hip and head end of the torso, each (N, 2), m, from q (N, 12)."""
    q = np.atleast_2d(q)
    points = {}
    for name, link in (("ankle", 1), ("knee", 1), ("hip", 2), ("head", 3)):
        sign = -1.0 if name == "ankle" else 1.0
        half = sign * params.lengths[link] / 2
        phi = q[:, PHI[link]]
        points[name] = np.stack([q[:, X[link]] + half * np.cos(phi), q[:, Y[link]] + half * np.sin(phi)], axis=1)
    return points


def joint_constraint_residuals(q, params: Parameters, phase) -> np.ndarray:
    """Residuals of the holonomic constraints, (N, 9), m or rad (:func:`biped.model.samples.constraint_residuals`).

    Columns are eqs. (1)-(9); eqs. (1)-(2) only bind in stance (``phase == 0``) and are 0 in flight.
    """
    q = np.ascontiguousarray(np.atleast_2d(q), dtype=float)
    stance = np.broadcast_to(np.asarray(phase) == 0, (q.shape[0],)).copy()
    return samples.constraint_residuals(q, np.asarray(params.lengths, dtype=float), stance)


def lowest_point_height(q, params: Parameters) -> np.ndarray:
    """The lowest y of the robot's drawn points (foot ends, joints, head), m, (N,)."""
    q = np.ascontiguousarray(np.atleast_2d(q), dtype=float)
    heights, _, _ = samples.point_heights(q, np.zeros_like(q), np.zeros_like(q), np.asarray(params.lengths, dtype=float))
    return np.min(heights, axis=1)
