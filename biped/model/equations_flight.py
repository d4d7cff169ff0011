"""The flight phase's equations, eqs. (15)-(21) of the paper (SymPy only), and its 12 x 12 systems.

Eqs. (15)-(16) the ballistic CoM and the flight time, (17)-(18) the CoM from the links, (19)-(20) the
foot's velocity from the CoM-to-ankle gap polynomials (their conditions, the paper's and the
landing-aware ones, solved in closed form), (21) zero centroidal angular momentum. :func:`flight_system`
assembles them as A(q) qd = b, :func:`flight_acceleration_system` at acceleration level. Index of every
equation: :mod:`biped.model.equations`.
"""

from __future__ import annotations

from functools import lru_cache

import sympy as sp

from .equations_support import centroidal_angular_momentum, holonomic_constraints
from .equations_symbols import (
    M_TOTAL,
    T_f,
    d_x0,
    d_y0,
    g,
    gx_d,
    gx_dd,
    gy_d,
    gy_dd,
    kappa_x,
    kappa_y,
    link_velocity,
    m,
    qd,
    qdd,
    tau,
    time_derivative,
    vx_cm,
    vx_cm0,
    vy_cm,
    vy_cm0,
    x_cm0,
    y_cm0,
)


def ballistic_com():
    """Eqs. (15)-(16) as corrected: x_cm = x_cm0 + vx0 tau, y_cm = y_cm0 + vy0 tau - g tau^2/2, m.

    The paper prints ``y_cm = y_cm0 + (ydot_cm0 - g t^2/2)``: a velocity added to a position.
    """
    return x_cm0 + vx_cm0 * tau, y_cm0 + vy_cm0 * tau - g * tau**2 / 2


def ballistic_com_as_printed():
    """Eq. (16) as printed."""
    return y_cm0 + (vy_cm0 - g * tau**2 / 2)


def flight_time() -> sp.Expr:
    """Tf = 2 vy_cm0 / g, s: the CoM is back at its takeoff height (MODEL.md)."""
    return 2 * vy_cm0 / g


def eq17_18_com_position():
    """Eqs. (17)-(18): sum m_i x_i - m x_cm(t), sum m_i y_i - m y_cm(t), at velocity level (kg m/s).

    Differentiated once: sum m_i xd_i - m vx_cm, sum m_i yd_i - m vy_cm.
    """
    return (sum(m[i] * link_velocity(i)[0] for i in range(4)) - M_TOTAL * vx_cm,
            sum(m[i] * link_velocity(i)[1] for i in range(4)) - M_TOTAL * vy_cm)


b_coef = sp.symbols("b0:5", real=True)  # quartic gap in x, m/s^k
a_coef = sp.symbols("a0:6", real=True)  # quintic gap in y


def gap_polynomials():
    """(d_x(tau), d_y(tau)): the CoM-to-ankle gap, whose derivatives appear in eqs. (19)-(20), m."""
    return (sum(b_coef[k] * tau**k for k in range(5)), sum(a_coef[k] * tau**k for k in range(6)))


def eq19_20_foot_velocity():
    """Eqs. (19)-(20): xd0 - (vx_cm - d_x'(tau)), yd0 - (vy_cm - d_y'(tau)), m/s."""
    xd0, yd0, _ = link_velocity(0)
    return xd0 - (vx_cm - gx_d), yd0 - (vy_cm - gy_d)


def eq21_angular_momentum(centre=None) -> sp.Expr:
    """Eq. (21): zero centroidal angular momentum in flight (J_i = I_i, MODEL.md), kg m^2/s."""
    return centroidal_angular_momentum(centre)


def gap_conditions():
    """The conditions of MODEL.md's flight-phase table on the gap polynomials.

    Symbols: ``d_x0``, ``d_y0`` the gap at takeoff, ``T_f`` the flight time, ``kappa_x``/``kappa_y``
    the apex ratios; ``vx_cm0``/``vy_cm0`` the takeoff CoM velocity. Returns (x_conditions,
    y_conditions) as lists of expressions equal to 0.
    """
    d0x, d0y, Tf, kx, ky = d_x0, d_y0, T_f, kappa_x, kappa_y
    dx, dy = gap_polynomials()
    at = lambda e, v: e.subs(tau, v)  # noqa: E731
    dxd, dyd = sp.diff(dx, tau), sp.diff(dy, tau)
    x_conditions = [at(dx, 0) - d0x, at(dxd, 0) - vx_cm0, at(dx, Tf / 2) - kx * d0x,
                    at(dx, Tf) - d0x, at(dxd, Tf) - vx_cm0]
    y_conditions = [at(dy, 0) - d0y, at(dyd, 0) - vy_cm0, at(dy, Tf / 2) - ky * d0y,
                    at(dyd, Tf / 2), at(dy, Tf) - d0y, at(dyd, Tf) - (vy_cm0 - g * Tf)]
    return x_conditions, y_conditions


@lru_cache(maxsize=None)
def gap_coefficients():
    """Closed-form solution of :func:`gap_conditions`: {b_k: ..., a_k: ...}."""
    x_conditions, y_conditions = gap_conditions()
    solution = sp.solve(x_conditions, b_coef, dict=True)[0]
    solution.update(sp.solve(y_conditions, a_coef, dict=True)[0])
    return {k: sp.simplify(v) for k, v in solution.items()}


def landing_gap_conditions():
    """The landing-aware flight's gap conditions (:func:`biped.model.gap.landing_aware`), as expressions = 0.

    The paper's conditions (:func:`gap_conditions`) with the touchdown moved: the gap at touchdown is
    (``landing_x``, ``landing_y``), the CoM there landing_y over the foot, so Tf solves eq. (16)
    d0y + vy_cm0 Tf - g Tf^2 / 2 = landing_y (returned as the last expression); the apex conditions are
    held at the CoM's apex tau = vy_cm0 / g; the same quartic and quintic, as many conditions.
    Returns (x_conditions, y_conditions, tf).
    """
    d0x, d0y, Tf, kx, ky, X, Y = sp.symbols("d0x d0y Tf kappa_x kappa_y landing_x landing_y", real=True)
    dx, dy = gap_polynomials()
    at = lambda e, v: e.subs(tau, v)  # noqa: E731
    dxd, dyd = sp.diff(dx, tau), sp.diff(dy, tau)
    apex = vy_cm0 / g
    x_conditions = [at(dx, 0) - d0x, at(dxd, 0) - vx_cm0, at(dx, apex) - kx * d0x, at(dx, Tf) - X,
                    at(dxd, Tf) - vx_cm0]
    y_conditions = [at(dy, 0) - d0y, at(dyd, 0) - vy_cm0, at(dy, apex) - ky * d0y, at(dyd, apex),
                    at(dy, Tf) - Y, at(dyd, Tf) - (vy_cm0 - g * Tf)]
    return x_conditions, y_conditions, d0y + vy_cm0 * Tf - g * Tf**2 / 2 - Y


def flight_system(centre=None):
    """The flight phase as A(q) qd = b(q, t): 12 equations, 12 unknowns.

    Rows: eqs. (3)-(9) differentiated once, (17)-(18) differentiated once, (19), (20), (21).
    Returns ``(A, b, labels)``. ``centre`` as in :func:`eq13_angular_momentum` (eq. 21's row).
    """
    rows, labels = [], []
    for number, expr in holonomic_constraints("flight").items():
        rows.append(time_derivative(expr))
        labels.append(f"({number})'")
    rows.extend(eq17_18_com_position())
    labels.extend(["(17)'", "(18)'"])
    rows.extend(eq19_20_foot_velocity())
    labels.extend(["(19)", "(20)"])
    rows.append(eq21_angular_momentum(centre))
    labels.append("(21)")
    A, b = sp.linear_eq_to_matrix([sp.expand(r) for r in rows], list(qd))
    return A, b, labels


def flight_acceleration_system():
    """The flight system differentiated once more: A(q) qdd = b(q, qd, t).

    Used for accelerations in flight (inverse dynamics). The CoM acceleration is (0, -g), the gap
    accelerations are ``gx_dd``, ``gy_dd``.
    """
    A, b, labels = flight_system()
    residual = A * qd - b  # = 0 along the motion
    rates = {vx_cm: 0, vy_cm: -g, gx_d: gx_dd, gy_d: gy_dd}
    rows = [time_derivative(r) + sum(sp.diff(r, s) * v for s, v in rates.items()) for r in residual]
    A2, b2 = sp.linear_eq_to_matrix([sp.expand(r) for r in rows], list(qdd))
    return A2, b2, [f"{label}'" for label in labels]
