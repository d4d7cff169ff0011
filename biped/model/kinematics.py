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
#: mass (rows: links 1, 2, 3) in the paper's body, every CoM at mid-link: :func:`chain_fractions` with
#: the defaults of :class:`Parameters`.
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


def chain_fractions(params: Parameters) -> np.ndarray:
    """(3, 3): link i's CoM (rows: shank, thigh, torso) from the ankle along each link j (columns), in
    links' lengths: 1 for the links below it, ``com_i`` for its own, 0 above (CHAIN in the paper's body)."""
    return np.array([[params.com1, 0.0, 0.0], [1.0, params.com2, 0.0], [1.0, 1.0, params.com3]])


def chain(params: Parameters) -> np.ndarray:
    """(3, 3), m: link i's CoM seen from the ankle is sum_j chain[i, j] u_j + perp_i n_i, with u_j the unit
    vector along link j and n_i = (-sin phi_i, cos phi_i) across link i (:func:`across`)."""
    return chain_fractions(params) * np.asarray(params.lengths[1:])


def across(params: Parameters) -> np.ndarray:
    """(3,), m: the shank's, thigh's and torso's CoM offsets across their links (perp1..perp3)."""
    return np.array([params.perp1, params.perp2, params.perp3])


def foot_offset(params: Parameters) -> tuple[float, float]:
    """The foot's CoM from the ankle in the foot's frame (along the sole, up), m: com0 of the sole from the
    heel, ``com0 (heel + toe) - heel``, and ``perp0`` above the ankle ((0, 0) in the paper's body)."""
    return params.com0 * (params.heel + params.toe) - params.heel, params.perp0


def stance_ankle(params: Parameters) -> tuple[float, float]:
    """The ankle in stance, m: ``((heel - toe) / 2, ankle_height)``, the origin at the sole's centre on the
    ground (the point of eqs. 13-14; (0, 0) in the paper's body)."""
    return samples.stance_ankle(geometry(params))


def foot_centre_offset(params: Parameters) -> tuple[float, float]:
    """The foot's CoM seen from the sole's centre with the foot flat on the ground, m: :func:`stance_ankle`
    + :func:`foot_offset` ((0, 0) in the paper's body, whose foot's CoM is the sole's centre)."""
    (ax, ay), (fx, fy) = stance_ankle(params), foot_offset(params)
    return ax + fx, ay + fy


def support_polygon(params: Parameters) -> tuple[float, float]:
    """The sole's ends on the ground in stance, m: ``(-(heel + toe) / 2, (heel + toe) / 2)`` about the
    origin (``(-l0 / 2, l0 / 2)`` in the paper's body)."""
    half = (params.heel + params.toe) / 2
    return -half, half


def sole_length(params: Parameters) -> float:
    """heel + toe, m: the support polygon's length (l0 in the paper's body)."""
    return params.heel + params.toe


def geometry(params: Parameters) -> np.ndarray:
    """(5, 3) float, m: the body as the compiled functions of :mod:`biped.model.samples` take it. Row i of
    link i: (l_i, along_i, across_i), its CoM ``along_i`` from its lower joint along the link and
    ``across_i`` across it (foot: :func:`foot_offset` from the ankle); row 4: (heel, toe, ankle_height)."""
    out = np.empty((5, 3))
    out[0] = (params.l0, *foot_offset(params))
    out[1:4, 0] = params.lengths[1:]
    out[1:4, 1] = np.diag(chain(params))
    out[1:4, 2] = across(params)
    out[4] = (params.heel, params.toe, params.ankle_height)
    return out


def body_coordinates(theta, ankle, params: Parameters) -> np.ndarray:
    """q (N, 12) from joint angles ``theta`` (N, 3), rad, and the ankle's position (N, 2), m; phi0 = 0.

    The foot's CoM is the ankle plus :func:`foot_offset`, link i's the ankle plus sum_j chain[i, j] u_j
    + perp_i n_i (:func:`chain`, :func:`across`)."""
    theta = np.atleast_2d(theta)
    ankle = np.broadcast_to(ankle, (theta.shape[0], 2))
    L, e, (fx, fy) = chain(params), across(params), foot_offset(params)
    q = np.zeros((theta.shape[0], 12))
    q[:, 0], q[:, 1] = ankle[:, 0] + fx, ankle[:, 1] + fy
    q[:, X[1:]] = ankle[:, :1] + np.cos(theta) @ L.T - np.sin(theta) * e
    q[:, Y[1:]] = ankle[:, 1:] + np.sin(theta) @ L.T + np.cos(theta) * e
    q[:, ANGLES] = theta
    return q


def body_velocities(theta, theta_d, ankle_d, params: Parameters) -> np.ndarray:
    """qd (N, 12) from angles (N, 3), angle rates (N, 3), rad/s, and ankle velocity (N, 2), m/s."""
    theta, theta_d = np.atleast_2d(theta), np.atleast_2d(theta_d)
    ankle_d = np.broadcast_to(ankle_d, (theta.shape[0], 2))
    L, e = chain(params), across(params)
    qd = np.zeros((theta.shape[0], 12))
    qd[:, 0], qd[:, 1] = ankle_d[:, 0], ankle_d[:, 1]
    qd[:, X[1:]] = ankle_d[:, :1] - (np.sin(theta) * theta_d) @ L.T - np.cos(theta) * theta_d * e
    qd[:, Y[1:]] = ankle_d[:, 1:] + (np.cos(theta) * theta_d) @ L.T - np.sin(theta) * theta_d * e
    qd[:, ANGLES] = theta_d
    return qd


def body_accelerations(theta, theta_d, theta_dd, ankle_dd, params: Parameters) -> np.ndarray:
    """qdd (N, 12) from angles, rates, angular accelerations (rad/s^2) and ankle acceleration (m/s^2)."""
    theta, theta_d, theta_dd = (np.atleast_2d(a) for a in (theta, theta_d, theta_dd))
    ankle_dd = np.broadcast_to(ankle_dd, (theta.shape[0], 2))
    L, e = chain(params), across(params)
    s, c, w2 = np.sin(theta), np.cos(theta), theta_d**2
    qdd = np.zeros((theta.shape[0], 12))
    qdd[:, 0], qdd[:, 1] = ankle_dd[:, 0], ankle_dd[:, 1]
    qdd[:, X[1:]] = ankle_dd[:, :1] - (s * theta_dd + c * w2) @ L.T + (s * w2 - c * theta_dd) * e
    qdd[:, Y[1:]] = ankle_dd[:, 1:] + (c * theta_dd - s * w2) @ L.T - (c * w2 + s * theta_dd) * e
    qdd[:, ANGLES] = theta_dd
    return qdd


def com_weights(params: Parameters) -> np.ndarray:
    """Each link's share of the whole-body CoM, m_i / M (4,): x_cm = q[X] @ com_weights (and y, rates)."""
    return np.asarray(params.masses, dtype=float) / params.total_mass


def com_chain(params: Parameters) -> np.ndarray:
    """The CoM seen from the ankle as a chain, A_j (3,), m: in the paper's body x_cm - x_ankle =
    sum_j A_j cos(phi_j) and y_cm - y_ankle = sum_j A_j sin(phi_j) over the shank, thigh and torso
    (j = 1, 2, 3), with A_j = sum_i m_i chain[i, j] / M over the links above the ankle (MODEL.md, eqs.
    (3)-(9)). A general body adds sum_j B_j (-sin phi_j, cos phi_j) (:func:`com_across`) and the foot's
    m0 :func:`foot_offset` / M."""
    return np.asarray(params.masses[1:], dtype=float) @ chain(params) / params.total_mass


def com_across(params: Parameters) -> np.ndarray:
    """B_j = m_j perp_j / M (3,), m: the CoM offsets' share of the CoM seen from the ankle (:func:`com_chain`)."""
    return np.asarray(params.masses[1:], dtype=float) * across(params) / params.total_mass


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


def _point(q, link: int, along: float, up: float) -> np.ndarray:
    """(N, 2), m: the point ``along`` the link and ``up`` across it (m, counter-clockwise of the link's
    direction) from link ``link``'s CoM, from q (N, 12)."""
    phi = q[:, PHI[link]]
    c, s = np.cos(phi), np.sin(phi)
    return np.stack([q[:, X[link]] + along * c - up * s, q[:, Y[link]] + along * s + up * c], axis=1)


def joint_points(q, params: Parameters) -> dict[str, np.ndarray]:
    """Ankle, knee, hip and head end of the torso, each (N, 2), m, from q (N, 12) (link i's ends are its
    CoM minus (along_i, across_i) and plus (l_i - along_i, -across_i), :func:`geometry`)."""
    q = np.atleast_2d(q)
    body = geometry(params)
    points = {"ankle": _point(q, 1, -body[1, 1], -body[1, 2])}
    for name, link in (("knee", 1), ("hip", 2), ("head", 3)):
        points[name] = _point(q, link, body[link, 0] - body[link, 1], -body[link, 2])
    return points


def ankle_position(q, params: Parameters) -> np.ndarray:
    """The ankle, (N, 2), m, from the foot's CoM and angle in q (N, 12): the foot's CoM minus
    :func:`foot_offset` turned by phi0 (the foot's CoM itself in the paper's body)."""
    fx, fy = foot_offset(params)
    return _point(np.atleast_2d(q), 0, -fx, -fy)


def sole_points(q, params: Parameters) -> dict[str, np.ndarray]:
    """The sole's ends, ``heel`` and ``toe``, each (N, 2), m, from q (N, 12): ankle_height below the ankle,
    heel behind and toe ahead of it along the foot."""
    q = np.atleast_2d(q)
    body = geometry(params)
    fx, fy = body[0, 1], body[0, 2]
    heel, toe, height = body[4]
    return {"heel": _point(q, 0, -heel - fx, -height - fy), "toe": _point(q, 0, toe - fx, -height - fy)}


def foot_outline(q, params: Parameters) -> np.ndarray:
    """The foot as drawn, from q (N, 12), m: the sole from heel to toe (:func:`sole_points`), (N, 2, 2),
    when the ankle is on it (``ankle_height`` 0, as in the paper's body); else the triangle ankle, heel,
    toe, ankle, (N, 4, 2)."""
    q = np.atleast_2d(q)
    sole = sole_points(q, params)
    if params.ankle_height == 0:
        return np.stack([sole["heel"], sole["toe"]], axis=1)
    ankle = ankle_position(q, params)
    return np.stack([ankle, sole["heel"], sole["toe"], ankle], axis=1)


def joint_constraint_residuals(q, params: Parameters, phase) -> np.ndarray:
    """Residuals of the holonomic constraints, (N, 9), m or rad (:func:`biped.model.samples.constraint_residuals`).

    Columns are eqs. (1)-(9); eqs. (1)-(2) only bind in stance (``phase == 0``) and are 0 in flight.
    """
    q = np.ascontiguousarray(np.atleast_2d(q), dtype=float)
    stance = np.broadcast_to(np.asarray(phase) == 0, (q.shape[0],)).copy()
    return samples.constraint_residuals(q, geometry(params), stance)


def lowest_point_height(q, params: Parameters) -> np.ndarray:
    """The lowest y of the robot's drawn points (the sole's ends, joints, head), m, (N,)."""
    q = np.ascontiguousarray(np.atleast_2d(q), dtype=float)
    heights, _, _ = samples.point_heights(q, np.zeros_like(q), np.zeros_like(q), geometry(params))
    return np.min(heights, axis=1)
