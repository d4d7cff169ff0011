r"""The symbols of the paper's derivation (SymPy only): coordinates, constants, prescribed quantities.

Coordinates in MODEL.md's order (:mod:`biped.model.equations`), link i's (x_i, y_i, phi_i) by
:func:`link`; the reduced coordinates ``theta`` = (phi1, phi2, phi3). Symbols carry short code names
(``x0_dd``, ``Tf``: what :mod:`biped.model.codegen` prints); :func:`latex` typesets an expression with the
reader's names of :data:`LATEX_NAMES` (``\ddot{x}_0``, ``T_f``).
"""

from __future__ import annotations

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

# The general body (MODEL.md, "The general body"; Parameters' fields of the same names): link i's CoM at the
# fraction com_i of its length from its lower joint and perp_i across it (the foot's: com0 of the sole from
# the heel, perp0 above the ankle), the ankle ankle_height above the sole, which reaches heel behind and toe
# ahead of the ankle.
com = sp.symbols("com0:4", real=True)  # 1
perp = sp.symbols("perp0:4", real=True)  # m
ankle_height = sp.Symbol("ankle_height", nonnegative=True)  # m
heel, toe = sp.symbols("heel toe", nonnegative=True)  # m

CONSTANTS = tuple(l) + tuple(m) + tuple(I) + (g,) + tuple(com) + tuple(perp) + (ankle_height, heel, toe)
# ^ the order of Parameters.model_constants

#: The paper's body: every CoM at mid-link, on the link; the ankle at the foot's centre, on the sole.
PAPER_BODY = {**{c: sp.Rational(1, 2) for c in com}, **{e: 0 for e in perp}, ankle_height: 0,
              heel: l[0] / 2, toe: l[0] / 2}

#: The foot's CoM from the ankle in the foot's frame (along the sole, up), m; (0, 0) in the paper's body.
FOOT_OFFSET = (com[0] * (heel + toe) - heel, perp[0])
#: The ankle in stance, m, from the origin at the sole's centre on the ground (eqs. 1-2, 13-14).
STANCE_ANKLE = ((heel - toe) / 2, ankle_height)

a_cm = sp.Symbol("a_cm", real=True)
vx_cm, vy_cm = sp.symbols("vx_cm vy_cm", real=True)
gx_d, gy_d = sp.symbols("gx_d gy_d", real=True)
gx_dd, gy_dd = sp.symbols("gx_dd gy_dd", real=True)

x_cm, y_cm = sp.symbols("x_cm y_cm", real=True)  # m, the CoM as a symbol (for display, see centre=)
x_cm0, y_cm0, vx_cm0, vy_cm0 = sp.symbols("x_cm0 y_cm0 vx_cm0 vy_cm0", real=True)  # m, m/s, at takeoff
d_x0, d_y0, T_f, kappa_x, kappa_y = sp.symbols("d0x d0y Tf kappa_x kappa_y", real=True)  # m, m, s, 1, 1
Ts = sp.Symbol("Ts", positive=True)  # s, stance time
ankle_x, ankle_y = sp.symbols("ankle_x ankle_y", real=True)  # m, the ankle in the reduced formulation

M_TOTAL = sum(m)


def link(i: int):
    """(x_i, y_i, phi_i) of link i as symbols."""
    return q[3 * i], q[3 * i + 1], q[3 * i + 2]


def link_point(i: int, along, across):
    """(x, y) of the point ``along`` link i and ``across`` it (m, counter-clockwise of its direction) from
    its CoM: (x_i, y_i) + along (cos phi_i, sin phi_i) + across (-sin phi_i, cos phi_i)."""
    x, y, phi = link(i)
    return x + along * sp.cos(phi) - across * sp.sin(phi), y + along * sp.sin(phi) + across * sp.cos(phi)


def lower_joint(i: int):
    """Link i's lower joint (i = 1: the ankle, 2: the knee, 3: the hip) as a point of link i, (x, y), m."""
    return link_point(i, -com[i] * l[i], -perp[i])


def upper_joint(i: int):
    """Link i's upper joint as a point of link i (i = 0: the ankle, on the foot; 1: the knee; 2: the hip)."""
    if i == 0:
        return link_point(0, -FOOT_OFFSET[0], -FOOT_OFFSET[1])
    return link_point(i, (1 - com[i]) * l[i], -perp[i])


def link_velocity(i: int):
    return qd[3 * i], qd[3 * i + 1], qd[3 * i + 2]


def link_acceleration(i: int):
    return qdd[3 * i], qdd[3 * i + 1], qdd[3 * i + 2]


#: Reduced coordinates: the three joint angles (phi1, phi2, phi3) and their rates.
theta = sp.Matrix([link(i)[2] for i in (1, 2, 3)])
theta_d = sp.Matrix([link_velocity(i)[2] for i in (1, 2, 3)])
theta_dd = sp.Matrix([link_acceleration(i)[2] for i in (1, 2, 3)])


def time_derivative(expr):
    """d/dt of an expression in (q, qd, t): chain rule through q -> qd -> qdd.

    Works on scalars and matrices; ``qdd`` must not occur in ``expr``.
    """
    if isinstance(expr, sp.MatrixBase):
        return expr.applyfunc(time_derivative)
    return sum((sp.diff(expr, a) * b for a, b in zip(list(q) + list(qd), list(qd) + list(qdd))),
               sp.S.Zero) + sp.diff(expr, t)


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
        ankle_y: r"y_{\mathrm{ankle}}", ankle_height: r"h_{\mathrm{ankle}}", heel: r"b_{\mathrm{heel}}",
        toe: r"f_{\mathrm{toe}}",
        **{com[i]: rf"c_{i}" for i in range(4)}, **{perp[i]: rf"e_{i}" for i in range(4)},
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


#: Reader's LaTeX names of the symbols (``x0_dd`` -> ``\ddot{x}_0``), used by :func:`latex`.
LATEX_NAMES = _reader_names()
