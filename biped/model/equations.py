r"""The paper's equations in SymPy: derivation only, no numerics.

Body coordinate formulation of the paper (Sec. III), coordinates in MODEL.md's order::

    q = (x0, y0, phi0, x1, y1, phi1, x2, y2, phi2, x3, y3, phi3)

(x_i, y_i) is the centre of mass of link i (0 foot, 1 shank, 2 thigh, 3 torso) in m, phi_i its angle
from +x, counter-clockwise, in rad; y is up and the ground is y = 0. Every function returns SymPy
expressions in the symbols defined here; :mod:`biped.model.codegen` turns the assembled systems into
numeric source. Where the paper misprints an equation, the function states the reading of MODEL.md and
``*_as_printed`` functions give the paper's text, so that the notebooks can show both.

Symbols carry short code names (``x0_dd``, ``Tf``: what :mod:`biped.model.codegen` prints); :func:`latex`
typesets an expression with the reader's names of :data:`LATEX_NAMES` (``\ddot{x}_0``, ``T_f``).

Prescribed quantities enter the systems as symbols, evaluated by the numeric modules:

- stance: ``a_cm``, the prescribed vertical CoM acceleration of eq. (12), m/s^2;
- flight: ``vx_cm``, ``vy_cm``, the ballistic CoM velocity of eqs. (15)-(16), m/s; ``gx_d``, ``gy_d``,
  the gap rates d_x'(tau), d_y'(tau) of eqs. (19)-(20), m/s; and at acceleration level ``gx_dd``,
  ``gy_dd``, m/s^2 (the CoM acceleration in flight is (0, -g)).
"""

from __future__ import annotations

from functools import lru_cache

import sympy as sp

COORDINATES = ("x0", "y0", "phi0", "x1", "y1", "phi1", "x2", "y2", "phi2", "x3", "y3", "phi3")

q = sp.Matrix(sp.symbols(COORDINATES, real=True))
qd = sp.Matrix(sp.symbols([f"{n}_d" for n in COORDINATES], real=True))
qdd = sp.Matrix(sp.symbols([f"{n}_dd" for n in COORDINATES], real=True))

l = sp.symbols("l0:4", positive=True)  # m, link lengths
m = sp.symbols("m0:4", positive=True)  # kg, link masses
I = sp.symbols("I0:4", positive=True)  # kg m^2, link inertias about their centres of mass
g = sp.Symbol("g", positive=True)  # m/s^2
t = sp.Symbol("t", real=True)  # s
tau = sp.Symbol("tau", real=True)  # s, time since takeoff

CONSTANTS = tuple(l) + tuple(m) + tuple(I) + (g,)  # the order of Parameters.model_constants

a_cm = sp.Symbol("a_cm", real=True)
vx_cm, vy_cm = sp.symbols("vx_cm vy_cm", real=True)
gx_d, gy_d = sp.symbols("gx_d gy_d", real=True)
gx_dd, gy_dd = sp.symbols("gx_dd gy_dd", real=True)

x_cm, y_cm = sp.symbols("x_cm y_cm", real=True)  # m, the CoM as a symbol (for display, see centre=)
x_cm0, y_cm0, vx_cm0, vy_cm0 = sp.symbols("x_cm0 y_cm0 vx_cm0 vy_cm0", real=True)  # m, m/s, at takeoff
d_x0, d_y0, T_f, kappa_x, kappa_y = sp.symbols("d0x d0y Tf kappa_x kappa_y", real=True)  # m, m, s, 1, 1
Ts = sp.Symbol("Ts", positive=True)  # s, stance time

#: Reduced coordinates: the three joint angles (phi1, phi2, phi3) and their rates.
theta = sp.Matrix([q[5], q[8], q[11]])
theta_d = sp.Matrix([qd[5], qd[8], qd[11]])
theta_dd = sp.Matrix([qdd[5], qdd[8], qdd[11]])

M_TOTAL = sum(m)


def _reader_names() -> dict:
    """The reader's LaTeX for every symbol whose code name would typeset badly."""
    names = {}
    for i in range(4):
        for k, coordinate in enumerate(("x", "y", r"\phi")):
            names[q[3 * i + k]] = f"{coordinate}_{i}"
            names[qd[3 * i + k]] = rf"\dot{{{coordinate}}}_{i}"
            names[qdd[3 * i + k]] = rf"\ddot{{{coordinate}}}_{i}"
    names.update({
        a_cm: r"\ddot{y}_{cm}(t)", vx_cm: r"\dot{x}_{cm}", vy_cm: r"\dot{y}_{cm}",
        gx_d: r"\dot{d}_x", gy_d: r"\dot{d}_y", gx_dd: r"\ddot{d}_x", gy_dd: r"\ddot{d}_y",
        x_cm: "x_{cm}", y_cm: "y_{cm}", x_cm0: "x_{cm0}", y_cm0: "y_{cm0}",
        vx_cm0: r"\dot{x}_{cm0}", vy_cm0: r"\dot{y}_{cm0}", d_x0: "d_{x0}", d_y0: "d_{y0}", T_f: "T_f",
        Ts: "T_s", kappa_x: r"\kappa_x", kappa_y: r"\kappa_y", ankle_x: r"x_{\mathrm{ankle}}",
        ankle_y: r"y_{\mathrm{ankle}}",
    })
    return names


def latex(expr, **options) -> str:
    """LaTeX of ``expr`` with the reader's names (:data:`LATEX_NAMES`); options go to ``sympy.latex``.

    The symbols keep their code names, so printing code (:mod:`biped.model.codegen`) is not affected.
    """
    return sp.latex(expr, symbol_names={**LATEX_NAMES, **options.pop("symbol_names", {})}, **options)


def latex_line(label: str, expr) -> str:
    """LaTeX of one displayed line, ``label`` then ``expr`` (with :func:`latex`).

    A label that is a symbol name (``"H_cm"``, ``"ydot_cm0"``, ``"T_f"``) is typeset as that symbol
    followed by "="; any other label (``"(8) printed"``) as words.
    """
    head = sp.latex(sp.Symbol(label)) + " =" if label.isidentifier() else r"\text{%s}" % label
    return head + r"\quad " + latex(expr)


def link(i: int):
    """(x_i, y_i, phi_i) of link i as symbols."""
    return q[3 * i], q[3 * i + 1], q[3 * i + 2]


def link_velocity(i: int):
    return qd[3 * i], qd[3 * i + 1], qd[3 * i + 2]


def link_acceleration(i: int):
    return qdd[3 * i], qdd[3 * i + 1], qdd[3 * i + 2]


def time_derivative(expr):
    """d/dt of an expression in (q, qd, t): chain rule through q -> qd -> qdd.

    Works on scalars and matrices; ``qdd`` must not occur in ``expr``.
    """
    if isinstance(expr, sp.MatrixBase):
        return expr.applyfunc(time_derivative)
    return sum((sp.diff(expr, a) * b for a, b in zip(list(q) + list(qd), list(qd) + list(qdd))),
               sp.S.Zero) + sp.diff(expr, t)


# -- Support phase: eqs. (1)-(14) -----------------------------------------------------------------

def foot_constraints() -> dict[int, sp.Expr]:
    """Eqs. (1)-(3): the foot lies on the ground, centred on the origin, flat."""
    x0, y0, phi0 = link(0)
    return {1: x0, 2: y0, 3: phi0}


def joint_constraints() -> dict[int, sp.Expr]:
    """Eqs. (4)-(9): ankle, knee and hip, each joining two links (expressions equal to 0, m).

    Each link i >= 1 is a bar of length l_i with its centre of mass at mid-length; the ankle is at the
    foot's centre of mass. Readings of MODEL.md: eqs. (4)-(5) keep ``x0``/``y0`` (the ankle moves with
    the foot in flight; in stance x0 = y0 = 0 and they are the paper's text), and eq. (8) has
    ``cos(phi2)`` where the paper prints ``cos(phi3)``.
    """
    x0, y0, _ = link(0)
    x1, y1, p1 = link(1)
    x2, y2, p2 = link(2)
    x3, y3, p3 = link(3)
    return {
        4: x1 - l[1] / 2 * sp.cos(p1) - x0,
        5: y1 - l[1] / 2 * sp.sin(p1) - y0,
        6: x2 - l[2] / 2 * sp.cos(p2) - x1 - l[1] / 2 * sp.cos(p1),
        7: y2 - l[2] / 2 * sp.sin(p2) - y1 - l[1] / 2 * sp.sin(p1),
        8: x3 - l[3] / 2 * sp.cos(p3) - x2 - l[2] / 2 * sp.cos(p2),
        9: y3 - l[3] / 2 * sp.sin(p3) - y2 - l[2] / 2 * sp.sin(p2),
    }


def joint_constraints_as_printed() -> dict[int, sp.Expr]:
    """Eqs. (4)-(9) exactly as the paper prints them (eq. 8 with cos(phi3), no x0, y0)."""
    x1, y1, p1 = link(1)
    x2, y2, p2 = link(2)
    x3, y3, p3 = link(3)
    printed = dict(joint_constraints())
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
    """Eq. (14): ZMP at the foot centre (N m).

    sum I_i phidd_i + sum m_i (-y_i xdd_i + x_i ydd_i) + m_i x_i g = 0, the moment balance about the
    origin with no ground moment there. The ZMP abscissa is this expression divided by R_y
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


# -- Flight phase: eqs. (15)-(21) -----------------------------------------------------------------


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


# -- Reduced formulation in the three joint angles -----------------------------------------------

ankle_x, ankle_y = sp.symbols("ankle_x ankle_y", real=True)


def body_from_angles(ankle=(0, 0)):
    """q as a function of (phi1, phi2, phi3) and the ankle position: eqs. (1)-(9) hold exactly.

    Returns a 12x1 matrix in the symbols ``theta`` (and ``ankle``), with phi0 = 0.
    """
    ax, ay = ankle
    p1, p2, p3 = theta
    x1 = ax + l[1] / 2 * sp.cos(p1)
    y1 = ay + l[1] / 2 * sp.sin(p1)
    x2 = x1 + l[1] / 2 * sp.cos(p1) + l[2] / 2 * sp.cos(p2)
    y2 = y1 + l[1] / 2 * sp.sin(p1) + l[2] / 2 * sp.sin(p2)
    x3 = x2 + l[2] / 2 * sp.cos(p2) + l[3] / 2 * sp.cos(p3)
    y3 = y2 + l[2] / 2 * sp.sin(p2) + l[3] / 2 * sp.sin(p3)
    return sp.Matrix([ax, ay, 0, x1, y1, p1, x2, y2, p2, x3, y3, p3])


def _substitute_angles(expr, ankle=(0, 0), ankle_rates=(0, 0, 0, 0)):
    """Substitute q, qd, qdd by their expressions in theta (and the ankle motion)."""
    qa = body_from_angles(ankle)
    jac = qa.jacobian(theta)
    qda = jac * theta_d + sp.Matrix([ankle_rates[0], ankle_rates[1]] + [0] * 10)
    qdda = jac * theta_dd + jac.applyfunc(
        lambda e: sum(sp.diff(e, a) * b for a, b in zip(theta, theta_d))) * theta_d
    qdda += sp.Matrix([ankle_rates[2], ankle_rates[3]] + [0] * 10)
    subs = {**dict(zip(qdd, qdda)), **dict(zip(qd, qda)), **dict(zip(q, qa))}
    return expr.xreplace(subs) if isinstance(expr, sp.Basic) else sp.sympify(expr).xreplace(subs)


def reduced_stance_system():
    """Eqs. (12), (13), (14) in the joint angles, foot fixed: M(theta) theta_dd = c(theta, theta_d, a_cm)."""
    rows = [_substitute_angles(e) for e in (eq12_com_height(), eq13_angular_momentum(), eq14_zmp())]
    A, b = sp.linear_eq_to_matrix([sp.expand(r) for r in rows], list(theta_dd))
    return A, b, ["(12)", "(13)", "(14)"]


def com_offset_from_ankle():
    """(x_cm - x0, y_cm - y0) as a function of the joint angles, m: the gap of eqs. (19)-(20)."""
    xc, yc = centre_of_mass()
    return (_substitute_angles(xc, (ankle_x, ankle_y)) - ankle_x,
            _substitute_angles(yc, (ankle_x, ankle_y)) - ankle_y)


def reduced_flight_system():
    """Flight in the joint angles: M(theta) theta_d = c.

    Rows: d/dt of the CoM-to-ankle offset equals the gap rate (eqs. 17-20 combined: the ankle follows
    x0 = x_cm(t) - d_x), and eq. (21). The centroidal angular momentum does not depend on where the
    robot is, only on its angles and their rates.
    """
    ox, oy = (sp.expand(e) for e in com_offset_from_ankle())
    rows = [sum(sp.diff(ox, a) * b for a, b in zip(theta, theta_d)) - gx_d,
            sum(sp.diff(oy, a) * b for a, b in zip(theta, theta_d)) - gy_d,
            _substitute_angles(eq21_angular_momentum())]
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


# -- Inverse dynamics by Lagrange's equations (an independent check of biped.analysis.inverse_dynamics) -------

def lagrange_equations():
    """Lagrange's equations of the free chain, d/dt dT/ds' - dT/ds + dV/ds = Q_s.

    Generalised coordinates s = (x0, y0, phi0, phi1, phi2, phi3): the foot's centre (= the ankle), the
    foot's angle and the three link angles; eqs. (4)-(9) hold by construction. With joint torques
    tau1..tau3 (ankle, knee, hip; link below on link above, CCW), the ground's force R at the foot
    centre and its moment M there, the generalised forces are
    Q = (R_x, R_y, M - tau1, tau1 - tau2, tau2 - tau3, tau3). Returns ``(s, s_d, s_dd, E)`` with E the
    6 left sides, in the symbols of ``q``, ``qd``, ``qdd``.
    """
    s = sp.Matrix([q[0], q[1], q[2], q[5], q[8], q[11]])
    s_d = sp.Matrix([qd[0], qd[1], qd[2], qd[5], qd[8], qd[11]])
    s_dd = sp.Matrix([qdd[0], qdd[1], qdd[2], qdd[5], qdd[8], qdd[11]])
    body = body_from_angles((q[0], q[1]))
    body[2] = q[2]
    velocity = body.jacobian(s) * s_d
    T = sum(m[i] * (velocity[3 * i] ** 2 + velocity[3 * i + 1] ** 2) / 2 + I[i] * velocity[3 * i + 2] ** 2 / 2
            for i in range(4))
    V = sum(m[i] * g * body[3 * i + 1] for i in range(4))
    E = []
    for k in range(6):
        momentum = sp.diff(T, s_d[k])
        rate = sum(sp.diff(momentum, a) * b for a, b in zip(list(s) + list(s_d), list(s_d) + list(s_dd)))
        E.append(sp.expand(rate - sp.diff(T, s[k]) + sp.diff(V, s[k])))
    return s, s_d, s_dd, sp.Matrix(E)



def lagrange_system():
    """Lagrange's equations (:func:`lagrange_equations`) as a linear system in the accelerations:
    M(s) s_dd = Q - h(s, s_d), returned as ``(M, -h, labels)``, so that A x = b with x = s_dd and
    b = -h; the caller adds the generalised forces Q (N, N m; see :func:`lagrange_equations`).

    M is the 6x6 mass matrix (kg, kg m, kg m^2) and h the Coriolis, centrifugal and gravity terms of the
    free chain in s = (x0, y0, phi0, phi1, phi2, phi3). The optimal jump's collocation
    (:mod:`biped.analysis.optimal`) uses these equations of motion, generated by :mod:`biped.model.codegen`.
    """
    s, s_d, s_dd, E = lagrange_equations()
    M = E.jacobian(s_dd)
    h = E.xreplace({a: 0 for a in s_dd})
    if sp.expand(M * s_dd + h - E) != sp.zeros(6, 1):
        raise AssertionError("Lagrange's equations are not linear in the accelerations")
    return M, -h, ["x0", "y0", "phi0", "phi1", "phi2", "phi3"]


#: Reader's LaTeX names of the symbols (``x0_dd`` -> ``\ddot{x}_0``), used by :func:`latex`.
LATEX_NAMES = _reader_names()
