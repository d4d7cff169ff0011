"""Zero moment point, eq. (14), and ground reaction force, eqs. (10)-(11): the one definition of each.

The compiled functions take arrays of samples (MODEL.md's order, contiguous float64) and the model's
constants, so that the same code serves one trajectory (the ``Parameters`` functions below) and every jump
of the engine (:mod:`biped.engine.outcomes`); :func:`zmp_abscissa` is plain arithmetic, callable from both.
``params`` is a :class:`biped.model.parameters.Parameters` (not imported: what Numba compiles imports only what
it calls, so that editing the parameters keeps the compiled cache, :mod:`biped.jit`).
"""

from __future__ import annotations

import numpy as np
from numba.extending import register_jitable

from ..jit import jit


@jit
def grf_samples(qdd, masses, g):
    """R = m (xdd_cm, ydd_cm + g), N, (N, 2): eq. (11) as read by MODEL.md (y up); meaningful in stance."""
    out = np.empty((qdd.shape[0], 2))
    m = masses[0] + masses[1] + masses[2] + masses[3]
    for k in range(qdd.shape[0]):
        out[k, 0] = masses[0] * qdd[k, 0] + masses[1] * qdd[k, 3] + masses[2] * qdd[k, 6] + masses[3] * qdd[k, 9]
        out[k, 1] = (masses[0] * qdd[k, 1] + masses[1] * qdd[k, 4] + masses[2] * qdd[k, 7] + masses[3] * qdd[k, 10]
                     + m * g)
    return out


@jit
def zmp_moment_samples(q, qdd, masses, inertias, g):
    """Left side of eq. (14), N m, (N,): sum I_i phidd_i + m_i (x_i (ydd_i + g) - y_i xdd_i)."""
    out = np.empty(q.shape[0])
    for k in range(q.shape[0]):
        s = 0.0
        for i in range(4):
            s += inertias[i] * qdd[k, 3 * i + 2] + masses[i] * (
                q[k, 3 * i] * (qdd[k, 3 * i + 1] + g) - q[k, 3 * i + 1] * qdd[k, 3 * i])
        out[k] = s
    return out


@register_jitable  # plain arithmetic on floats or arrays, and callable from biped.engine.outcomes's compiled loop
def zmp_abscissa(moment, vertical_force):
    """The ZMP's abscissa from the foot centre, m: eq. (14)'s moment (N m) over R_y (N)."""
    return moment / vertical_force


def _rows(a):
    return np.ascontiguousarray(np.atleast_2d(a), dtype=float)


def ground_reaction_force(qdd, params) -> np.ndarray:
    """R = m (xdd_cm, ydd_cm + g), N, shape (N, 2): eq. (11) as read by MODEL.md (y up).

    Only meaningful in stance; the trajectory sets it to zero in flight.
    """
    return grf_samples(_rows(qdd), np.asarray(params.masses, dtype=float), params.g)


def zmp_moment(q, qdd, params) -> np.ndarray:
    """Left side of eq. (14), N m, (N,): sum I_i phidd_i + m_i (x_i (ydd_i + g) - y_i xdd_i).

    The moment about the foot centre that the ground would have to supply; zero when the ZMP is there.
    """
    return zmp_moment_samples(_rows(q), _rows(qdd), np.asarray(params.masses, dtype=float),
                              np.asarray(params.inertias, dtype=float), params.g)


def zmp_x(q, qdd, params) -> np.ndarray:
    """Abscissa of the zero moment point on the ground, m, (N,): eq. (14)'s moment over R_y.

    Eq. (14) in stance makes it 0: the ZMP at the centre of the sole, the middle of the support
    polygon [-(heel + toe)/2, (heel + toe)/2] (:func:`biped.model.kinematics.support_polygon`; [-l0/2, l0/2]
    in the paper's body).
    """
    return zmp_abscissa(zmp_moment(q, qdd, params), ground_reaction_force(qdd, params)[:, 1])


def point_mass_zmp(x, xdd, y, ydd, g: float) -> np.ndarray:
    """The ZMP of the CoM's motion alone, x - xdd y / (ydd + g), m: eq. (14) with the links' rotation
    left out (dH_cm/dt = 0), the CoM at (x, y) m from the foot centre with acceleration (xdd, ydd) m/s^2.
    Where the load ydd + g is not positive (R_y <= 0: no ZMP) it is NaN. A closed-form screen: a motion's
    own ZMP adds -dH_cm/dt / R_y (:func:`zmp_x`)."""
    x, xdd, y, ydd = (np.asarray(a, dtype=float) for a in (x, xdd, y, ydd))
    load = ydd + g
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(load > 1e-6 * g, x - xdd * y / load, np.nan)
