"""The reduced formulation (SymPy only): the support and flight systems in the three joint angles.

Eqs. (1)-(9) hold by construction (:func:`body_from_angles`); eqs. (12)-(14) become M(theta) theta_dd = c
(:func:`reduced_stance_system`), eqs. (17)-(21) M(theta) theta_d = c (:func:`reduced_flight_system`) and,
differentiated, M(theta) theta_dd = c (:func:`reduced_flight_acceleration_system`). Index of every
equation: :mod:`biped.model.equations`.
"""

from __future__ import annotations

import sympy as sp

from .equations_flight import eq21_angular_momentum
from .equations_support import centre_of_mass, eq12_com_height, eq13_angular_momentum, eq14_zmp
from .equations_symbols import (
    FOOT_OFFSET,
    STANCE_ANKLE,
    ankle_x,
    ankle_y,
    gx_d,
    gx_dd,
    gy_d,
    gy_dd,
    com,
    l,
    perp,
    q,
    qd,
    qdd,
    theta,
    theta_d,
    theta_dd,
)


def body_from_angles(ankle=None):
    """q as a function of (phi1, phi2, phi3) and the ankle position: eqs. (3)-(9) hold exactly.

    Returns a 12x1 matrix in the symbols ``theta`` (and ``ankle``), with phi0 = 0: the foot's CoM the
    ankle plus :data:`FOOT_OFFSET`, link i's CoM the ankle plus l_j u_j over the links below it plus
    com_i l_i u_i + perp_i n_i (u_i = (cos phi_i, sin phi_i), n_i = (-sin phi_i, cos phi_i)). ``ankle``
    defaults to the stance's (:data:`STANCE_ANKLE`, eqs. 1-2 hold too).
    """
    ax, ay = STANCE_ANKLE if ankle is None else ankle
    q_out = [ax + FOOT_OFFSET[0], ay + FOOT_OFFSET[1], 0]
    jx, jy = ax, ay  # the lower joint of link i
    for i, p in zip((1, 2, 3), theta):
        c, s = sp.cos(p), sp.sin(p)
        q_out += [jx + com[i] * l[i] * c - perp[i] * s, jy + com[i] * l[i] * s + perp[i] * c, p]
        jx, jy = jx + l[i] * c, jy + l[i] * s
    return sp.Matrix(q_out)


def substitute_angles(expr, ankle=None, ankle_rates=(0, 0, 0, 0)):
    """Substitute q, qd, qdd by their expressions in theta (and the ankle motion; ``ankle`` as in
    :func:`body_from_angles`)."""
    qa = body_from_angles(ankle)
    jac = qa.jacobian(theta)
    qda = jac * theta_d + sp.Matrix([ankle_rates[0], ankle_rates[1]] + [0] * 10)
    qdda = jac * theta_dd + jac.applyfunc(
        lambda e: sum(sp.diff(e, a) * b for a, b in zip(theta, theta_d))) * theta_d
    qdda += sp.Matrix([ankle_rates[2], ankle_rates[3]] + [0] * 10)
    subs = {**dict(zip(qdd, qdda)), **dict(zip(qd, qda)), **dict(zip(q, qa))}
    return expr.xreplace(subs) if isinstance(expr, sp.Basic) else sp.sympify(expr).xreplace(subs)


def reduced_stance_system():
    """Eqs. (12), (13), (14) in the joint angles, foot fixed (the ankle at :data:`STANCE_ANKLE`):
    M(theta) theta_dd = c(theta, theta_d, a_cm)."""
    rows = [substitute_angles(e) for e in (eq12_com_height(), eq13_angular_momentum(), eq14_zmp())]
    A, b = sp.linear_eq_to_matrix([sp.expand(r) for r in rows], list(theta_dd))
    return A, b, ["(12)", "(13)", "(14)"]


def com_offset_from_ankle():
    """(x_cm - x0, y_cm - y0) as a function of the joint angles, m: the gap of eqs. (19)-(20)."""
    xc, yc = centre_of_mass()
    return (substitute_angles(xc, (ankle_x, ankle_y)) - ankle_x,
            substitute_angles(yc, (ankle_x, ankle_y)) - ankle_y)


def reduced_flight_system():
    """Flight in the joint angles: M(theta) theta_d = c.

    Rows: d/dt of the CoM-to-ankle offset equals the gap rate (eqs. 17-20 combined: the ankle follows
    x0 = x_cm(t) - d_x), and eq. (21). The centroidal angular momentum does not depend on where the
    robot is, only on its angles and their rates.
    """
    ox, oy = (sp.expand(e) for e in com_offset_from_ankle())
    rows = [sum(sp.diff(ox, a) * b for a, b in zip(theta, theta_d)) - gx_d,
            sum(sp.diff(oy, a) * b for a, b in zip(theta, theta_d)) - gy_d,
            substitute_angles(eq21_angular_momentum())]
    A, b = sp.linear_eq_to_matrix([sp.expand(r) for r in rows], list(theta_d))
    return A, b, ["(17)-(19)'", "(18)-(20)'", "(21)"]


def reduced_flight_acceleration_system():
    """The reduced flight system differentiated once: M(theta) theta_dd = c(theta, theta_d, gap'')."""
    A, b, labels = reduced_flight_system()
    residual = A * theta_d - b
    rows = []
    for r in residual:
        rate = sum(sp.diff(r, a) * v for a, v in zip(list(theta) + list(theta_d), list(theta_d) + list(theta_dd)))
        rate += sp.diff(r, gx_d) * gx_dd + sp.diff(r, gy_d) * gy_dd
        rows.append(sp.expand(rate))
    A2, b2 = sp.linear_eq_to_matrix(rows, list(theta_dd))
    return A2, b2, [f"{label}'" for label in labels]
