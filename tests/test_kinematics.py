"""The hand-written NumPy quantities against the SymPy expressions they restate."""

import numpy as np
import sympy as sp

from biped.model import equations as eq
from biped.model.kinematics import (body_accelerations, body_coordinates, body_velocities, centre_of_mass,
                              com_offset, joint_constraint_residuals, joint_points, lowest_point_height)
from biped.model.momentum import centroidal_angular_momentum
from biped.model.parameters import Parameters
from biped.model.zmp import ground_reaction_force, point_mass_zmp, zmp_moment, zmp_x

P = Parameters(I3=0.9)  # a given inertia, so that I_i is not tied to m_i l_i^2/12
RNG = np.random.default_rng(7)
N = 6
THETA, THETA_D, THETA_DD = RNG.normal(size=(3, N, 3))
ANKLE, ANKLE_D, ANKLE_DD = RNG.normal(size=(3, N, 2))
CONSTANTS = dict(zip(eq.CONSTANTS, P.model_constants))


def numeric(expr, args):
    return sp.lambdify(args, expr.xreplace(CONSTANTS), "numpy")


def test_body_coordinates_satisfy_eqs_1_to_9():
    q = body_coordinates(THETA, ANKLE, P)
    residual = joint_constraint_residuals(q, P, np.ones(N))
    assert np.max(np.abs(residual)) < 1e-15
    f = numeric(eq.body_from_angles((eq.ankle_x, eq.ankle_y)), [list(eq.theta), eq.ankle_x, eq.ankle_y])
    for k in range(N):
        assert np.allclose(q[k], np.ravel(f(THETA[k], *ANKLE[k])), atol=1e-14)


def test_velocities_and_accelerations_are_time_derivatives():
    h = 1e-4
    q = lambda s: body_coordinates(THETA + s * THETA_D + 0.5 * s**2 * THETA_DD,  # noqa: E731
                                   ANKLE + s * ANKLE_D + 0.5 * s**2 * ANKLE_DD, P)
    qd = body_velocities(THETA, THETA_D, ANKLE_D, P)
    qdd = body_accelerations(THETA, THETA_D, THETA_DD, ANKLE_DD, P)
    assert np.allclose(qd, (q(h) - q(-h)) / (2 * h), atol=1e-8)
    assert np.allclose(qdd, (q(h) - 2 * q(0) + q(-h)) / h**2, atol=1e-6)


def _random_state():
    q = body_coordinates(THETA, ANKLE, P)
    qd = body_velocities(THETA, THETA_D, ANKLE_D, P)
    qdd = body_accelerations(THETA, THETA_D, THETA_DD, ANKLE_DD, P)
    return q, qd, qdd


def test_momentum_zmp_and_grf_equal_the_sympy_expressions():
    q, qd, qdd = _random_state()
    args = [list(eq.q), list(eq.qd), list(eq.qdd)]
    H = numeric(eq.centroidal_angular_momentum(), args)
    M14 = numeric(eq.eq14_zmp(), args)
    Z = numeric(eq.zmp_x(), args)
    Rx, Ry = (numeric(e, args) for e in eq.ground_reaction_force())
    for k in range(N):
        a = (q[k], qd[k], qdd[k])
        assert np.isclose(centroidal_angular_momentum(q[k], qd[k], P)[0], H(*a), rtol=1e-12, atol=1e-12)
        assert np.isclose(zmp_moment(q[k], qdd[k], P)[0], M14(*a), rtol=1e-12, atol=1e-12)
        assert np.isclose(zmp_x(q[k], qdd[k], P)[0], Z(*a), rtol=1e-10, atol=1e-12)
        assert np.allclose(ground_reaction_force(qdd[k], P)[0], [Rx(*a), Ry(*a)], rtol=1e-12, atol=1e-12)


def test_the_point_mass_zmp_is_eq14_for_a_body_that_only_translates():
    """Every link accelerating as the CoM does and none turning (dH_cm/dt = 0): eq. (14)'s ZMP is the
    point-mass ZMP of the CoM; where the load ydd + g is not positive there is none (NaN)."""
    q, _, _ = _random_state()
    rng = np.random.default_rng(3)
    a = rng.uniform(-8.0, 8.0, (N, 2))
    qdd = np.zeros_like(q)
    qdd[:, 0::3], qdd[:, 1::3] = a[:, :1], a[:, 1:]  # each link's (xdd, ydd) the same, phidd 0
    com = centre_of_mass(q, P)
    expected = zmp_x(q, qdd, P)
    assert np.allclose(point_mass_zmp(com[:, 0], a[:, 0], com[:, 1], a[:, 1], P.g), expected, rtol=1e-12, atol=1e-12)
    falling = point_mass_zmp(0.1, 1.0, 0.9, [-P.g, -2 * P.g], P.g)
    assert np.all(np.isnan(falling))


def test_com_offset_and_points():
    q = body_coordinates(THETA, ANKLE, P)
    assert np.allclose(com_offset(THETA, P), centre_of_mass(q, P) - ANKLE, atol=1e-14)
    points = joint_points(q, P)
    assert np.allclose(points["ankle"], ANKLE, atol=1e-14)
    for name, link in (("knee", 1), ("hip", 2)):
        below = points["ankle"] if name == "knee" else points["knee"]
        assert np.allclose(np.linalg.norm(points[name] - below, axis=1), P.lengths[link])
    assert np.allclose(np.linalg.norm(points["head"] - points["hip"], axis=1), P.l3)
    assert np.all(lowest_point_height(q, P) <= q[:, 1] + 1e-15)


def test_momentum_is_translation_invariant():
    q, qd, _ = _random_state()
    shifted, moving = q.copy(), qd.copy()
    shifted[:, [0, 3, 6, 9]] += 3.0
    moving[:, [1, 4, 7, 10]] += 2.0  # every link moving up together
    assert np.allclose(centroidal_angular_momentum(q, qd, P), centroidal_angular_momentum(shifted, moving, P))
