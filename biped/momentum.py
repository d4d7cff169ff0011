"""Centroidal angular momentum, eqs. (13) and (21), in NumPy (vectorised over samples)."""

from __future__ import annotations

import numpy as np

from .kinematics import PHI, X, Y, centre_of_mass
from .parameters import Parameters


def centroidal_angular_momentum(q, qd, params: Parameters) -> np.ndarray:
    """H_cm = sum I_i phid_i + m_i ((x_i - x_cm) yd_i - (y_i - y_cm) xd_i), kg m^2/s, shape (N,).

    Eq. (21) sets it to zero in flight; in stance, eqs. (13)-(14) keep its rate zero from rest.
    """
    q, qd = np.atleast_2d(q), np.atleast_2d(qd)
    com = centre_of_mass(q, params)
    m, inertia = np.asarray(params.masses), np.asarray(params.inertias)
    rx, ry = q[:, X] - com[:, :1], q[:, Y] - com[:, 1:]
    return (qd[:, PHI] @ inertia) + ((rx * qd[:, Y] - ry * qd[:, X]) @ m)
