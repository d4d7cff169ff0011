"""Zero moment point, eq. (14), and ground reaction force, eqs. (10)-(11), in NumPy."""

from __future__ import annotations

import numpy as np

from .kinematics import PHI, X, Y
from .parameters import Parameters


def ground_reaction_force(qdd, params: Parameters) -> np.ndarray:
    """R = m (xdd_cm, ydd_cm + g), N, shape (N, 2): eq. (11) as read by MODEL.md (y up).

    Only meaningful in stance; the trajectory sets it to zero in flight.
    """
    qdd = np.atleast_2d(qdd)
    m = np.asarray(params.masses)
    return np.stack([qdd[:, X] @ m, qdd[:, Y] @ m + params.total_mass * params.g], axis=1)


def zmp_moment(q, qdd, params: Parameters) -> np.ndarray:
    """Left side of eq. (14), N m, (N,): sum I_i phidd_i + m_i (x_i (ydd_i + g) - y_i xdd_i).

    The moment about the foot centre that the ground would have to supply; zero when the ZMP is there.
    """
    q, qdd = np.atleast_2d(q), np.atleast_2d(qdd)
    m, inertia = np.asarray(params.masses), np.asarray(params.inertias)
    return qdd[:, PHI] @ inertia + (q[:, X] * (qdd[:, Y] + params.g) - q[:, Y] * qdd[:, X]) @ m


def zmp_x(q, qdd, params: Parameters) -> np.ndarray:
    """Abscissa of the zero moment point on the ground, m, (N,): eq. (14)'s moment over R_y.

    Eq. (14) in stance makes it 0: the ZMP at the centre of the foot, the middle of the support
    polygon [-l0/2, l0/2].
    """
    return zmp_moment(q, qdd, params) / ground_reaction_force(qdd, params)[:, 1]
