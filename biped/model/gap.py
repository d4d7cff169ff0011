"""The flight-phase gap between CoM and ankle: the polynomials behind eqs. (19)-(20).

d(tau) = (x_cm - x0, y_cm - y0), tau = t - Ts. A quartic in x and a quintic in y, fixed by the conditions
of MODEL.md's flight-phase table (takeoff, apex tau = Tf/2, landing tau = Tf). The closed form below is
the solution that :func:`biped.model.equations.gap_coefficients` derives; a test checks they are the same.

Where the foot lands is an option (:meth:`GapPolynomials.solve`'s ``landing``). The paper's conditions,
the default, put it back at its takeoff offset when the CoM is back at its takeoff height. The
landing-aware flight of :mod:`biped.engine.landing` chooses the touchdown gap (X, Y) instead: the flight then
lasts until the CoM has come down to y_cm = Y over the foot (Tf from eq. 16), the apex conditions are
held at the CoM's apex tau = vy0 / g, and every other condition is unchanged.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba.extending import register_jitable


@dataclass(frozen=True)
class GapPolynomials:
    """Coefficients in ascending powers of tau: ``bx`` (5, quartic, x) and ``ay`` (6, quintic, y).

    Each may carry a trailing batch axis: shape (5,) or (5, N).
    """

    bx: np.ndarray
    ay: np.ndarray
    Tf: float | np.ndarray

    @classmethod
    def solve(cls, d0x, d0y, vx0, vy0, g, kappa_x, kappa_y, landing=None) -> "GapPolynomials":
        """Coefficients from the takeoff gap (m), CoM velocity (m/s), g (m/s^2) and apex ratios.

        The flight time is Tf = 2 vy0 / g (MODEL.md); vy0 must be positive. ``landing`` = (X, Y), m,
        if given: the gap at touchdown, for one configuration (:func:`landing_aware`).
        """
        if landing is not None:
            return landing_aware(d0x, d0y, vx0, vy0, g, kappa_x, kappa_y, *landing)
        values = coefficients(d0x, d0y, np.asarray(vx0, dtype=float), np.asarray(vy0, dtype=float), g,
                              kappa_x, kappa_y)
        Tf = values[0]
        bx = np.array(np.broadcast_arrays(*values[1:6]), dtype=float)
        ay = np.array(np.broadcast_arrays(*values[6:]), dtype=float)
        return cls(bx=bx, ay=ay, Tf=Tf if np.ndim(Tf) else float(Tf))

    def x(self, tau, derivative: int = 0):
        """d_x or its ``derivative``-th rate at tau (s): m, m/s, m/s^2."""
        return _evaluate(self.bx, tau, derivative)

    def y(self, tau, derivative: int = 0):
        """d_y or its ``derivative``-th rate at tau (s)."""
        return _evaluate(self.ay, tau, derivative)


@register_jitable  # plain Python as it is, and callable from coefficients compiled by biped.engine.kernel
def flight_time(vy0, g):
    """Tf = 2 vy0 / g, s (MODEL.md): the ballistic CoM (eq. 16) back at its takeoff height; floats or arrays."""
    return 2.0 * vy0 / g


def coefficients(d0x, d0y, vx0, vy0, g, kappa_x, kappa_y):
    """The closed form: ``(Tf, bx0..bx4, ay0..ay5)``, floats or arrays (plain arithmetic, compiled by
    :mod:`biped.engine.kernel` too). Tf = 2 vy0 / g, s; coefficients in ascending powers of tau."""
    Tf = flight_time(vy0, g)
    return (
        Tf,
        d0x,
        vx0,
        (-3 * Tf * vx0 + 16 * d0x * (kappa_x - 1)) / Tf**2,
        2 * (Tf * vx0 - 16 * d0x * (kappa_x - 1)) / Tf**3,
        16 * d0x * (kappa_x - 1) / Tf**4,
        d0y,
        vy0,
        (Tf**2 * g - 7 * Tf * vy0 + 16 * d0y * (kappa_y - 1)) / Tf**2,
        (-5 * Tf**2 * g + 18 * Tf * vy0 - 32 * d0y * (kappa_y - 1)) / Tf**3,
        4 * (2 * Tf**2 * g - 5 * Tf * vy0 + 4 * d0y * (kappa_y - 1)) / Tf**4,
        4 * (2 * vy0 - Tf * g) / Tf**4,  # zero when Tf = 2 vy0 / g: the quintic is a quartic
    )


def horner(coefficients, x):
    """sum_k coefficients[k] x**k by Horner's scheme (ascending powers; rows may be arrays).

    The one polynomial evaluation of the package (the gap here, the kernel's flight, the trajectory).
    """
    result = coefficients[len(coefficients) - 1] * (x * 0.0 + 1.0)
    for k in range(len(coefficients) - 2, -1, -1):
        result = result * x + coefficients[k]
    return result


def touchdown_time(d0y, vy0, g, landing_y) -> float:
    """Tf, s: when the ballistic CoM (eq. 16, from height d0y over the ground) is down to ``landing_y``.

    The larger root of d0y + vy0 Tf - g Tf^2 / 2 = landing_y; 2 vy0 / g when landing_y = d0y.
    """
    return (vy0 + math.sqrt(vy0 * vy0 + 2.0 * g * (d0y - landing_y))) / g


def landing_aware(d0x, d0y, vx0, vy0, g, kappa_x, kappa_y, landing_x, landing_y) -> "GapPolynomials":
    """The gap polynomials that land the foot at rest with the gap (landing_x, landing_y), m.

    Conditions (the paper's, with the touchdown's moved): d(0) = (d0x, d0y), d'(0) = (vx0, vy0) (foot
    at rest at takeoff); at the CoM's apex tau_a = vy0 / g, d_x = kappa_x d0x, d_y = kappa_y d0y,
    d_y' = 0; at Tf (:func:`touchdown_time`) d = (landing_x, landing_y), d' = (vx0, vy0 - g Tf) (foot
    at rest on the ground, the CoM at height landing_y over it): :func:`biped.model.equations.landing_gap_conditions`,
    which a test substitutes the solution into. Solved as two small linear systems;
    with landing = (d0x, d0y) it is MODEL.md's quartic and quintic (tests/test_gap.py).
    """
    for name, value in (("d0x", d0x), ("d0y", d0y), ("vx0", vx0), ("vy0", vy0), ("landing_x", landing_x),
                        ("landing_y", landing_y)):
        if np.ndim(value) or not math.isfinite(value):
            raise ValueError(f"{name}: the landing-aware gap takes one finite configuration, got {value!r}")
    if not vy0 > 0 or not 0 < landing_y:
        raise ValueError(f"landing-aware gap: needs vy0 > 0 and a touchdown height landing_y > 0 "
                         f"(got {vy0!r} m/s, {landing_y!r} m)")
    Tf, apex = touchdown_time(d0y, vy0, g, landing_y), vy0 / g

    def rows(tau, degree, derivative):
        return [0.0 if k < derivative else math.prod(range(k - derivative + 1, k + 1)) * tau ** (k - derivative)
                for k in range(degree + 1)]

    ax = [rows(0, 4, 0), rows(0, 4, 1), rows(apex, 4, 0), rows(Tf, 4, 0), rows(Tf, 4, 1)]
    bx = np.linalg.solve(np.array(ax), [d0x, vx0, kappa_x * d0x, landing_x, vx0])
    ay = [rows(0, 5, 0), rows(0, 5, 1), rows(apex, 5, 0), rows(apex, 5, 1), rows(Tf, 5, 0), rows(Tf, 5, 1)]
    cy = np.linalg.solve(np.array(ay), [d0y, vy0, kappa_y * d0y, 0.0, landing_y, vy0 - g * Tf])
    return GapPolynomials(bx=bx, ay=cy, Tf=float(Tf))


def aimed_landing_gap(landing_y, vx, vy):
    """The touchdown gap d_x (m) parallel to the CoM velocity (vx, vy < 0) there: the velocity points at
    the ankle. d_x vy - landing_y vx = 0: zero angular momentum about the ankle at touchdown."""
    return landing_y * vx / vy


def _evaluate(coefficients, tau, derivative):
    c = np.asarray(coefficients)
    for _ in range(derivative):
        c = c[1:] * np.arange(1, len(c)).reshape((-1,) + (1,) * (c.ndim - 1))
    return horner(c, np.asarray(tau, dtype=float)) + np.zeros(np.broadcast_shapes(np.shape(tau), c.shape[1:]))
