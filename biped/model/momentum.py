"""Centroidal angular momentum, eqs. (13) and (21): the one definition, compiled over samples and called
with ``params``, a :class:`biped.model.parameters.Parameters` (not imported, as in :mod:`biped.model.zmp`)."""

from __future__ import annotations

import numpy as np

from ..jit import jit
from .samples import centre_of_mass


@jit
def angular_momentum_samples(q, qd, masses, inertias):
    """Centroidal angular momentum H_cm, kg m^2/s, (N,): sum I_i phid_i + m_i ((x_i - x_cm) yd_i - (y_i - y_cm) xd_i).

    Eq. (21) sets it to zero in flight; in stance, eqs. (13)-(14) keep its rate zero from rest.
    """
    com = centre_of_mass(q, masses)
    out = np.empty(q.shape[0])
    for k in range(q.shape[0]):
        h = 0.0
        for i in range(4):
            h += inertias[i] * qd[k, 3 * i + 2] + masses[i] * (
                (q[k, 3 * i] - com[k, 0]) * qd[k, 3 * i + 1] - (q[k, 3 * i + 1] - com[k, 1]) * qd[k, 3 * i])
        out[k] = h
    return out


def centroidal_angular_momentum(q, qd, params) -> np.ndarray:
    """H_cm = sum I_i phid_i + m_i ((x_i - x_cm) yd_i - (y_i - y_cm) xd_i), kg m^2/s, shape (N,).

    Eq. (21) sets it to zero in flight; in stance, eqs. (13)-(14) keep its rate zero from rest.
    """
    q, qd = (np.ascontiguousarray(np.atleast_2d(a), dtype=float) for a in (q, qd))
    return angular_momentum_samples(q, qd, np.asarray(params.masses, dtype=float),
                                    np.asarray(params.inertias, dtype=float))
