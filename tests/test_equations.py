"""Properties of the SymPy derivation (biped.model.equations)."""

import math

import pytest
import sympy as sp

from biped.model import equations as eq


def _chain_closes(constraints):
    """Substitute the chain geometry (biped.model.equations.body_from_angles) into eqs. (4)-(9)."""
    subs = dict(zip(eq.q, eq.body_from_angles((eq.ankle_x, eq.ankle_y))))
    return [sp.simplify(constraints[k].xreplace(subs)) for k in range(4, 10)]


def test_joint_constraints_close_the_chain():
    assert _chain_closes(eq.joint_constraints()) == [0] * 6


def test_printed_eq8_does_not_close_the_chain():
    residual = sp.simplify(_chain_closes(eq.joint_constraints_as_printed())[4].xreplace(eq.PAPER_BODY))
    assert residual != 0
    # it is l2/2 (cos phi2 - cos phi3): zero only when thigh and torso are parallel
    assert sp.simplify(residual - eq.l[2] / 2 * (sp.cos(eq.q[8]) - sp.cos(eq.q[11]))) == 0


def test_printed_eq16_is_not_a_projectile():
    # d^2 y/dtau^2 = -g either way, but the printed one starts with velocity 0 and height y0 + vy0
    printed = eq.ballistic_com_as_printed()
    assert sp.diff(printed, eq.tau).subs(eq.tau, 0) == 0
    assert sp.simplify(printed.subs(eq.tau, 0) - eq.y_cm0 - eq.vy_cm0) == 0
    assert sp.diff(eq.ballistic_com()[1], eq.tau).subs(eq.tau, 0) == eq.vy_cm0


def test_grf_sign_and_printed_eq11():
    # at rest (no acceleration) the ground carries the weight: R_y = m g > 0
    at_rest = {a: 0 for a in eq.qdd}
    assert sp.simplify(eq.ground_reaction_force()[1].xreplace(at_rest) - eq.M_TOTAL * eq.g) == 0
    assert sp.simplify(eq.ground_reaction_force_as_printed().xreplace(at_rest) + eq.M_TOTAL * eq.g) == 0


def test_eq13_and_eq14_mean_zero_rate_of_centroidal_momentum():
    difference = eq.eq14_zmp() - eq.eq13_angular_momentum() - eq.centroidal_momentum_rate()
    assert sp.expand(difference) == 0


def test_eq14_is_the_moment_balance_about_the_zmp():
    p = sp.Symbol("p", real=True)
    # moment about (p, 0) of inertia and gravity; zero moment there defines the ZMP
    total = sum(eq.I[i] * eq.qdd[3 * i + 2]
                + eq.m[i] * ((eq.q[3 * i] - p) * (eq.qdd[3 * i + 1] + eq.g) - eq.q[3 * i + 1] * eq.qdd[3 * i])
                for i in range(4))
    zmp = sp.solve(total, p)[0]
    assert sp.simplify(zmp - eq.zmp_x()) == 0


def test_systems_are_square_with_labelled_rows():
    for system, size in ((eq.stance_system, 12), (eq.flight_system, 12), (eq.flight_acceleration_system, 12),
                         (eq.reduced_stance_system, 3), (eq.reduced_flight_system, 3),
                         (eq.reduced_flight_acceleration_system, 3)):
        A, b, labels = system()
        assert A.shape == (size, size) and b.shape == (size, 1) and len(labels) == size


def test_stance_system_is_nonsingular_at_configuration_1():
    A, _, _ = eq.stance_system()
    values = dict(zip(eq.CONSTANTS, (0.2, 0.5, 0.5, 0.6, 1, 3, 5, 20, 1 / 300, 0.0625, 0.5 / 4.8, 0.6, 9.81,
                                     0.5, 0.5, 0.5, 0.5, 0, 0, 0, 0, 0, 0.1, 0.1)))
    subs = dict(zip(eq.q, eq.body_from_angles()))
    subs = {k: v.subs({eq.q[5]: math.pi / 3 - 0.1, eq.q[8]: math.pi, eq.q[11]: 0}) for k, v in subs.items()}
    numeric = A.xreplace(subs).xreplace(values).evalf()
    assert abs(numeric.det()) > 1e-6


def test_reduced_stance_equals_body_stance_on_the_chain():
    # the reduced rows are the body rows (12), (13), (14) with q, qd, qdd of the chain substituted
    A, b, _ = eq.reduced_stance_system()
    R = sp.Rational
    th_values = {eq.theta[0]: R(9, 10), eq.theta[1]: 3, eq.theta[2]: R(1, 5), eq.theta_d[0]: R(3, 10),
                 eq.theta_d[1]: R(-7, 10), eq.theta_d[2]: R(11, 10), eq.theta_dd[0]: 2, eq.theta_dd[1]: -1,
                 eq.theta_dd[2]: R(1, 2)}
    reduced = (A * eq.theta_dd - b).xreplace(th_values)
    body = [eq.substitute_angles(e).xreplace(th_values)
            for e in (eq.eq12_com_height(), eq.eq13_angular_momentum(), eq.eq14_zmp())]
    for r, s in zip(reduced, body):
        assert sp.simplify(r - s) == 0


def test_gap_solution_meets_its_conditions():
    solution = eq.gap_coefficients()
    x_conditions, y_conditions = eq.gap_conditions()
    Tf = sp.Symbol("Tf", real=True)
    for condition in x_conditions + y_conditions:
        assert sp.simplify(condition.xreplace(solution)) == 0
    # with Tf = 2 vy0 / g the quintic term vanishes
    assert sp.simplify(solution[eq.a_coef[5]].subs(Tf, eq.flight_time())) == 0


def test_eq12_profile_is_what_biped_profiles_evaluates():
    import numpy as np
    from biped.model.profiles import com_acceleration

    for profile in ("paper", "zero-force"):
        f = sp.lambdify((eq.t, eq.Ts, eq.g), eq.eq12_profile(profile))
        for s in np.linspace(0.0, 1.0, 41):
            assert f(s * 0.203, 0.203, 9.81) == pytest.approx(com_acceleration(s * 0.203, 0.203, 9.81, profile),
                                                               abs=1e-12)


def test_reader_names_only_change_the_typesetting():
    """latex() uses the reader's names; the symbols (what codegen prints) keep their code names."""
    assert eq.latex(eq.qdd[0]) == r"\ddot{x}_0" and eq.latex(eq.qd[5]) == r"\dot{\phi}_1"
    assert eq.latex(eq.T_f) == "T_f" and eq.latex(eq.d_x0) == "d_{x0}"
    assert str(eq.qdd[0]) == "x0_dd" and str(eq.T_f) == "Tf"
    assert all(" d" not in eq.latex(s) for s in list(eq.qd) + list(eq.qdd))  # SymPy alone: x_{0 dd}
    assert " d" in sp.latex(eq.qdd[0])


def test_short_forms_in_x_cm_y_cm_are_the_full_expressions():
    com = dict(zip((eq.x_cm, eq.y_cm), eq.centre_of_mass()))
    short_h = eq.centroidal_angular_momentum((eq.x_cm, eq.y_cm))
    assert sp.expand(short_h.xreplace(com) - eq.centroidal_angular_momentum()) == 0
    short_13 = eq.eq13_angular_momentum((eq.x_cm, eq.y_cm))
    assert sp.expand(short_13.xreplace(com) - eq.eq13_angular_momentum()) == 0
    assert eq.x_cm not in eq.eq13_angular_momentum().free_symbols


def test_latex_line_typesets_symbol_labels_as_math_and_others_as_words():
    assert eq.latex_line("H_cm", eq.g) == r"H_{cm} =\quad g"
    assert eq.latex_line("ydot_cm0", eq.qdd[0]) == r"\dot{y}_{cm0} =\quad \ddot{x}_0"
    assert eq.latex_line("(8) read", 0) == r"\text{(8) read}\quad 0"
