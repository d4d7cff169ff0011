"""The support phase's equations, eqs. (1)-(14) of the paper (SymPy only), and its 12 x 12 system.

Eqs. (1)-(3) the foot on the ground, (4)-(9) the joints, (10)-(11) the ground reaction, (12) the
prescribed CoM height, (13) the ground reaction through the CoM, (14) the ZMP at the foot centre; the
centroidal angular momentum of eq. (21) and its rate, which eqs. (13)-(14) hold at zero.
:func:`stance_system` assembles them as A(q) qdd = b. Index of every equation: :mod:`biped.model.equations`.
"""

from __future__ import annotations

import sympy as sp

from .equations_symbols import (
    FOOT_OFFSET,
    PAPER_BODY,
    STANCE_ANKLE,
    I,
    M_TOTAL,
    Ts,
    a_cm,
    g,
    l,
    link,
    link_acceleration,
    link_velocity,
    lower_joint,
    m,
    qdd,
    t,
    time_derivative,
    upper_joint,
)


def foot_constraints() -> dict[int, sp.Expr]:
    """Eqs. (1)-(3): the foot lies flat on the ground, its sole centred on the origin.

    The foot's CoM is then at the stance ankle plus the foot's offset (:data:`STANCE_ANKLE`,
    :data:`FOOT_OFFSET`): the origin in the paper's body, where the ankle is the foot's centre.
    """
    x0, y0, phi0 = link(0)
    return {1: x0 - STANCE_ANKLE[0] - FOOT_OFFSET[0], 2: y0 - STANCE_ANKLE[1] - FOOT_OFFSET[1], 3: phi0}


def joint_constraints() -> dict[int, sp.Expr]:
    """Eqs. (4)-(9): ankle, knee and hip, each joining two links (expressions equal to 0, m).

    Each joint is the upper joint of the link below and the lower joint of the link above
    (:func:`~biped.model.equations_symbols.upper_joint`, :func:`~biped.model.equations_symbols.lower_joint`):
    link i >= 1 is a bar of length l_i with its CoM com_i l_i from its lower joint and perp_i across it;
    the ankle is the foot's CoM minus :data:`FOOT_OFFSET`. In the paper's body (:data:`PAPER_BODY`) these
    are the paper's eqs. (4)-(9) with MODEL.md's readings: eqs. (4)-(5) keep ``x0``/``y0`` (the ankle
    moves with the foot in flight; in stance x0 = y0 = 0 and they are the paper's text), and eq. (8) has
    ``cos(phi2)`` where the paper prints ``cos(phi3)``.
    """
    rows = {}
    for number, i in ((4, 1), (6, 2), (8, 3)):
        below, above = upper_joint(i - 1), lower_joint(i)
        rows[number], rows[number + 1] = above[0] - below[0], above[1] - below[1]
    return rows


def joint_constraints_as_printed() -> dict[int, sp.Expr]:
    """Eqs. (4)-(9) exactly as the paper prints them (eq. 8 with cos(phi3), no x0, y0), in its body."""
    x1, y1, p1 = link(1)
    x2, y2, p2 = link(2)
    x3, y3, p3 = link(3)
    printed = {k: sp.expand(v.xreplace(PAPER_BODY)) for k, v in joint_constraints().items()}
    printed[4] = x1 - l[1] / 2 * sp.cos(p1)
    printed[5] = y1 - l[1] / 2 * sp.sin(p1)
    printed[8] = x3 - l[3] / 2 * sp.cos(p3) - x2 - l[2] / 2 * sp.cos(p3)
    return printed


def holonomic_constraints(phase: str) -> dict[int, sp.Expr]:
    """Position-level constraints: eqs. (1)-(9) in stance, (3)-(9) in flight."""
    foot = foot_constraints()
    if phase == "flight":
        foot = {3: foot[3]}
    return {**foot, **joint_constraints()}


def centre_of_mass():
    """(x_cm, y_cm), m: sum m_i (x_i, y_i) / m (eqs. 12, 17, 18)."""
    xs = sum(m[i] * link(i)[0] for i in range(4)) / M_TOTAL
    ys = sum(m[i] * link(i)[1] for i in range(4)) / M_TOTAL
    return xs, ys


def com_acceleration():
    """(xdd_cm, ydd_cm), m/s^2."""
    return (sum(m[i] * link_acceleration(i)[0] for i in range(4)) / M_TOTAL,
            sum(m[i] * link_acceleration(i)[1] for i in range(4)) / M_TOTAL)


def ground_reaction_force():
    """Eqs. (10)-(11) as read by MODEL.md: R = m (xdd_cm, ydd_cm + g), N, y up.

    The paper prints ``-m g + m ydd_cm = R``; Newton's law for the whole robot, with weight -m g and
    the reaction R the only external forces, gives m ydd_cm = R_y - m g.
    """
    ax, ay = com_acceleration()
    return M_TOTAL * ax, M_TOTAL * (ay + g)


def ground_reaction_force_as_printed():
    """Eq. (11) as printed: R = -m g + m ydd_cm (the sign of g is wrong for y up)."""
    return -M_TOTAL * g + M_TOTAL * com_acceleration()[1]


def eq12_profile(profile: str = "paper") -> sp.Piecewise:
    """Eq. (12)'s prescribed ydd_cm(t), m/s^2, 0 <= t <= Ts: 2g up to 0.9 Ts, then linear to its end value.

    ``paper``: as printed, g (t - 0.9 Ts) / (0.1 Ts) + 2g (1 - (t - 0.9 Ts) / (0.1 Ts)), ending at g.
    ``zero-force``: the same ramp ending at -g, so that R_y = m (ydd_cm + g) reaches 0 at takeoff
    (MODEL.md, both profiles). :func:`biped.model.profiles.com_acceleration` evaluates it.
    """
    end = {"paper": g, "zero-force": -g}[profile]
    s = (t - sp.Rational(9, 10) * Ts) / (Ts / 10)
    return sp.Piecewise((2 * g, t <= sp.Rational(9, 10) * Ts), (end * s + 2 * g * (1 - s), True))


def eq12_com_height() -> sp.Expr:
    """Eq. (12) at acceleration level: sum m_i ydd_i - m a_cm(t) = 0 (N).

    ``a_cm`` is the prescribed profile of :mod:`biped.model.profiles`.
    """
    return sum(m[i] * link_acceleration(i)[1] for i in range(4)) - M_TOTAL * a_cm


def eq13_angular_momentum(centre=None) -> sp.Expr:
    """Eq. (13): sum m_i (-y_cm xdd_i + x_cm ydd_i) + m x_cm g = 0 (N m).

    The moment about the foot centre (the origin) of the total external force acting at the CoM is
    zero: the ground reaction passes through the origin and the CoM. With eq. (14) it means zero rate
    of centroidal angular momentum (see :func:`centroidal_momentum_rate`). ``centre``: the (x_cm, y_cm)
    to use, by default :func:`centre_of_mass`; ``(x_cm, y_cm)`` (the symbols) gives the short form.
    """
    xc, yc = centre_of_mass() if centre is None else centre
    return sum(m[i] * (-yc * link_acceleration(i)[0] + xc * link_acceleration(i)[1])
               for i in range(4)) + M_TOTAL * xc * g


def eq14_zmp() -> sp.Expr:
    """Eq. (14): ZMP at the foot centre, the sole's centre (N m).

    sum I_i phidd_i + sum m_i (-y_i xdd_i + x_i ydd_i) + m_i x_i g = 0, the moment balance about the
    origin (the sole's centre, :func:`foot_constraints`) with no ground moment there. The ZMP abscissa is this expression divided by R_y
    (:func:`zmp_x`).
    """
    total = sp.S.Zero
    for i in range(4):
        x, y, _ = link(i)
        xdd, ydd, phidd = link_acceleration(i)
        total += I[i] * phidd + m[i] * (-y * xdd + x * ydd) + m[i] * x * g
    return total


def zmp_x() -> sp.Expr:
    """x of the zero moment point on the ground y = 0, m: eq. (14)'s left side over R_y."""
    return eq14_zmp() / ground_reaction_force()[1]


def centroidal_angular_momentum(centre=None) -> sp.Expr:
    """H_cm = sum I_i phid_i + m_i ((x_i - x_cm) yd_i - (y_i - y_cm) xd_i), kg m^2/s (eq. 21).

    ``centre`` as in :func:`eq13_angular_momentum`.
    """
    xc, yc = centre_of_mass() if centre is None else centre
    total = sp.S.Zero
    for i in range(4):
        x, y, _ = link(i)
        xd, yd, phid = link_velocity(i)
        total += I[i] * phid + m[i] * ((x - xc) * yd - (y - yc) * xd)
    return total


def centroidal_momentum_rate() -> sp.Expr:
    """dH_cm/dt as an expression in (q, qd, qdd)."""
    return time_derivative(centroidal_angular_momentum())


def stance_system():
    """The support phase as A(q) qdd = b(q, qd, a_cm): 12 equations, 12 unknowns.

    Rows: eqs. (1)-(9) differentiated twice, then (12), (13), (14). Returns ``(A, b, labels)``.
    """
    rows, labels = [], []
    for number, expr in holonomic_constraints("stance").items():
        rows.append(time_derivative(time_derivative(expr)))
        labels.append(f"({number})''")
    for label, expr in (("(12)", eq12_com_height()), ("(13)", eq13_angular_momentum()),
                        ("(14)", eq14_zmp())):
        rows.append(expr)
        labels.append(label)
    A, b = sp.linear_eq_to_matrix([sp.expand(r) for r in rows], list(qdd))
    return A, b, labels
