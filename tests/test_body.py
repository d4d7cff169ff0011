"""The general planar body (MODEL.md, "The general body"): CoMs off mid-link and across their links, an
ankle above the sole, a sole longer ahead than behind. The paper's body is its default; these test a body
that is not."""

import math

import numpy as np
import pytest
import sympy as sp

from biped.model import equations as eq
from biped.model.kinematics import (
    CHAIN,
    ankle_position,
    body_accelerations,
    body_coordinates,
    body_velocities,
    centre_of_mass,
    chain,
    com_across,
    com_chain,
    com_offset,
    foot_offset,
    joint_constraint_residuals,
    joint_points,
    lowest_point_height,
    sole_length,
    sole_points,
    stance_ankle,
    support_polygon,
)
from biped.model.parameters import Parameters

#: A body unlike the paper's in every new value (the H1's shank and thigh fractions, its sole and ankle).
BODY = dict(com0=0.4, com1=0.65, com2=0.8, com3=0.6, perp0=-0.01, perp1=0.012, perp2=-0.015, perp3=0.03,
            ankle_height=0.07, heel=0.035, toe=0.14)
P = Parameters(**BODY)
RNG = np.random.default_rng(27)
THETA = RNG.uniform(-np.pi, np.pi, (20, 3))
ANKLE = RNG.normal(size=(20, 2))


def test_the_defaults_are_the_papers_body():
    p = Parameters()
    assert p.body == (0.5, 0.5, 0.5, 0.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.1, 0.1)
    assert foot_offset(p) == (0.0, 0.0) and stance_ankle(p) == (0.0, 0.0) and support_polygon(p) == (-0.1, 0.1)
    np.testing.assert_array_equal(chain(p), CHAIN * np.asarray(p.lengths[1:]))
    assert p.model_constants[:13] == p.lengths + p.masses + p.inertias + (p.g,)


@pytest.mark.parametrize("name, value, message", [
    ("com1", math.nan, "is not finite"), ("com2", 11.0, "too large"), ("perp3", "x", "is not a number"),
    ("ankle_height", -0.01, "must not be negative"), ("heel", -0.1, "must not be negative"),
    ("perp0", 1e3, "too large"),
])
def test_bad_body_values_name_the_field(name, value, message):
    with pytest.raises(ValueError, match=rf"^{name}: .*{message}"):
        Parameters(**{name: value})


def test_a_sole_without_length_is_refused():
    with pytest.raises(ValueError, match="^toe: the sole"):
        Parameters(heel=0.0, toe=0.0)


def test_the_sole_follows_l0_unless_given_and_round_trips():
    assert Parameters(l0=0.3).heel == 0.15 and Parameters().replace(l0=0.3).toe == 0.15
    assert P.replace(l0=0.3).heel == BODY["heel"]  # a given sole stays
    assert Parameters.from_dict(P.as_dict()) == P and list(P.as_dict()) == list(Parameters.names())


def _constants(params):
    return dict(zip(eq.CONSTANTS, params.model_constants))


def test_the_derivations_com_is_the_kinematics_and_a_direct_sum():
    """The whole-body CoM of the SymPy derivation (eqs. 17-18 on the chain of body_from_angles), the kinematics
    helper's, and a sum of each link's CoM walked joint by joint agree for a general body."""
    xs, ys = eq.centre_of_mass()
    body = eq.body_from_angles((eq.ankle_x, eq.ankle_y))
    subs = _constants(P)
    f = sp.lambdify([*eq.theta, eq.ankle_x, eq.ankle_y],
                    [sp.sympify(e).xreplace(dict(zip(eq.q, body))).xreplace(subs) for e in (xs, ys)], "numpy")
    symbolic = np.stack(f(*THETA.T, *ANKLE.T), axis=1)
    kinematic = centre_of_mass(body_coordinates(THETA, ANKLE, P), P)
    direct = np.zeros((len(THETA), 2))
    for k, (theta, ankle) in enumerate(zip(THETA, ANKLE)):
        fx, fy = BODY["com0"] * (BODY["heel"] + BODY["toe"]) - BODY["heel"], BODY["perp0"]
        direct[k] += P.m0 * (ankle + [fx, fy])
        joint = ankle.copy()
        for i, phi in enumerate(theta, start=1):
            u, n = np.array([math.cos(phi), math.sin(phi)]), np.array([-math.sin(phi), math.cos(phi)])
            direct[k] += P.masses[i] * (joint + BODY[f"com{i}"] * P.lengths[i] * u + BODY[f"perp{i}"] * n)
            joint = joint + P.lengths[i] * u
    direct /= P.total_mass
    np.testing.assert_allclose(kinematic, symbolic, atol=1e-13)
    np.testing.assert_allclose(kinematic, direct, atol=1e-13)
    offset = com_offset(THETA, P)
    chained = np.stack([np.cos(THETA) @ com_chain(P) - np.sin(THETA) @ com_across(P),
                        np.sin(THETA) @ com_chain(P) + np.cos(THETA) @ com_across(P)], axis=1)
    np.testing.assert_allclose(offset, chained + np.asarray(foot_offset(P)) * P.m0 / P.total_mass, atol=1e-14)


def test_the_chain_closes_and_its_joints_are_a_link_apart():
    q = body_coordinates(THETA, ANKLE, P)
    assert np.max(np.abs(joint_constraint_residuals(q, P, np.zeros(len(q)))[:, 2:])) < 1e-14
    points = joint_points(q, P)
    np.testing.assert_allclose(points["ankle"], ANKLE, atol=1e-14)
    np.testing.assert_allclose(ankle_position(q, P), ANKLE, atol=1e-14)
    for name, below, link in (("knee", "ankle", 1), ("hip", "knee", 2), ("head", "hip", 3)):
        np.testing.assert_allclose(np.linalg.norm(points[name] - points[below], axis=1), P.lengths[link])
    # in stance the sole lies on the ground from -(heel + toe)/2 to (heel + toe)/2, the ankle above it
    stance = body_coordinates(THETA, stance_ankle(P), P)
    assert np.max(np.abs(joint_constraint_residuals(stance, P, np.ones(len(q))))) < 1e-14
    sole = sole_points(stance, P)
    np.testing.assert_allclose(sole["heel"], np.tile(support_polygon(P)[0], (len(q), 1)) * [1, 0], atol=1e-15)
    np.testing.assert_allclose(sole["toe"], np.tile(support_polygon(P)[1], (len(q), 1)) * [1, 0], atol=1e-15)
    assert np.all(lowest_point_height(stance, P) <= 1e-15)


def test_the_foot_is_drawn_as_its_sole_and_the_ankle_above_it():
    """foot_outline: the paper's body's foot is its sole through its centre, l0 long; a body with its ankle
    above the sole is drawn as the triangle ankle, heel, toe, the sole on the ground in stance."""
    from biped.model.kinematics import foot_outline

    paper = Parameters()
    flat = body_coordinates(THETA, (0.3, 0.0), paper)
    outline = foot_outline(flat, paper)
    assert outline.shape == (len(flat), 2, 2)
    np.testing.assert_allclose(outline.mean(axis=1), flat[:, :2], atol=1e-15)  # centred on the foot's CoM
    np.testing.assert_allclose(np.linalg.norm(outline[:, 1] - outline[:, 0], axis=1), paper.l0, atol=1e-15)
    stance = body_coordinates(THETA, stance_ankle(P), P)
    triangle = foot_outline(stance, P)
    assert triangle.shape == (len(stance), 4, 2)
    np.testing.assert_allclose(triangle[:, 0], triangle[:, 3])
    np.testing.assert_allclose(triangle[:, 0], np.tile(stance_ankle(P), (len(stance), 1)), atol=1e-14)
    np.testing.assert_allclose(triangle[:, 1:3, 1], 0.0, atol=1e-15)
    np.testing.assert_allclose(triangle[:, 2, 0] - triangle[:, 1, 0], sole_length(P), atol=1e-15)


def test_the_rates_are_the_derivatives_of_the_positions():
    w, a = RNG.normal(size=(20, 3)), RNG.normal(size=(20, 3))
    v, acc = RNG.normal(size=(20, 2)), RNG.normal(size=(20, 2))
    h = 1e-5

    def at(s):
        return body_coordinates(THETA + s * w + s * s / 2 * a, ANKLE + s * v + s * s / 2 * acc, P)

    np.testing.assert_allclose(body_velocities(THETA, w, v, P), (at(h) - at(-h)) / (2 * h), atol=1e-8)
    np.testing.assert_allclose(body_accelerations(THETA, w, a, acc, P), (at(h) - 2 * at(0) + at(-h)) / h**2,
                               atol=1e-4)


@pytest.fixture(scope="module")
def jump():
    from biped.engine.jump import simulate

    return simulate(Parameters.configuration("config1", **BODY))


def test_a_general_bodys_jump_keeps_the_models_invariants(jump):
    """Along a jump of the general body: eqs. (1)-(9) hold (to 1e-9 m), the ZMP stays at the sole's centre
    in stance and the centroidal angular momentum at zero (eqs. 13-14, 21), the CoM flies ballistic and the
    ankle follows the gap polynomials (eqs. 15-20), and the sole lands flat on the ground."""
    r = jump
    s = r.summary
    assert s["max_constraint_residual"] <= 1e-9 and np.max(np.abs(r.constraint_residuals)) <= 1e-9
    assert s["max_abs_zmp"] <= 1e-9 and s["max_abs_angular_momentum"] <= 1e-9
    assert np.max(np.abs(r.ballistic_residual)) <= 1e-9 and np.max(np.abs(r.gap_residual)) <= 1e-9
    heights = {k: v[:, 1] for k, v in sole_points(r.q, r.params).items()}
    assert abs(heights["heel"][-1]) <= 1e-9 and abs(heights["toe"][-1]) <= 1e-9
    assert np.all(heights["heel"][: r.takeoff_index + 1] == pytest.approx(0.0, abs=1e-12))


def test_a_general_bodys_jump_is_the_same_in_both_formulations(jump):
    from biped.engine.jump import simulate

    body = simulate(jump.params, formulation="body")
    assert np.max(np.abs(body.q - jump.q)) <= 1e-9


def test_lagranges_free_flight_conserves_momentum_with_offsets():
    """Lagrange's equations (generated) of the free general body, no ground and no joint torques: over
    0.2 s of RK4 the CoM falls at -g and the angular momentum about the CoM stays what it was."""
    from biped.model.generated import scalar

    c = P.model_constants

    def rates(x):
        out = scalar.lagrange(list(x[:6]), list(x[6:]), c)
        return np.concatenate([x[6:], np.linalg.solve(np.reshape(out[:36], (6, 6)), out[36:])])

    def body(s):  # q (12,) of s = (x0, y0, phi0, phi1, phi2, phi3): the links hang from the ankle
        q = np.r_[s[:3], np.zeros(9)]
        q = body_coordinates(s[3:], ankle_position(q, P)[0], P)[0]
        q[:3] = s[:3]
        return q

    def momentum(x):
        e = 1e-6
        q, qd = body(x[:6]), (body(x[:6] + e * x[6:]) - body(x[:6] - e * x[6:])) / (2 * e)
        com, v = centre_of_mass(q, P)[0], centre_of_mass(qd, P)[0]
        H = sum(P.inertias[i] * qd[3 * i + 2] + P.masses[i] * ((q[3 * i] - com[0]) * (qd[3 * i + 1] - v[1])
                                                            - (q[3 * i + 1] - com[1]) * (qd[3 * i] - v[0]))
                for i in range(4))
        return H, v

    x = np.r_[0.0, 1.0, 0.2, 1.0, 2.5, 0.3, 0.4, -0.2, 1.0, 1.5, -2.0, 0.7]
    h, n = 1e-3, 200
    H0, v0 = momentum(x)
    for _ in range(n):
        k1 = rates(x)
        k2 = rates(x + h / 2 * k1)
        k3 = rates(x + h / 2 * k2)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + rates(x + h * k3))
    H1, v1 = momentum(x)
    assert abs(H0) > 0.1 and abs(H1 - H0) <= 1e-7
    np.testing.assert_allclose(v1 - v0, [0.0, -P.g * h * n], atol=1e-7)


def test_the_mjcf_bodys_coms_are_the_kinematics():
    """MuJoCo's model written for a general body (biped.mujoco.mjcf): each link's CoM (xipos) and the whole
    body's (subtree_com of the foot, the root) are the kinematics' at random poses, and its mass is the
    Parameters'; in stance the foot's box spans the sole, heel to toe, on the floor."""
    import mujoco

    from biped.mujoco.mjcf import FOOT_THICKNESS, build, generalized

    robot = build(P)
    m, d = robot.model, robot.data()
    ids = robot.body_ids
    assert m.body_subtreemass[ids[0]] == pytest.approx(P.total_mass, rel=1e-12)
    foot = np.column_stack([ANKLE, RNG.uniform(-0.5, 0.5, len(ANKLE))])  # the foot's CoM and angle
    q = np.column_stack([foot, np.zeros((len(foot), 9))])
    q = body_coordinates(THETA, ankle_position(q, P), P)  # the links hang from the foot's ankle
    q[:, :3] = foot
    for k in range(len(q)):
        d.qpos[:] = generalized(q[k])[0]
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        np.testing.assert_allclose(d.xipos[ids][:, [0, 2]], q[k].reshape(4, 3)[:, :2], atol=1e-12)
        np.testing.assert_allclose(d.subtree_com[ids[0]][[0, 2]], centre_of_mass(q[k], P)[0], atol=1e-12)
    d.qpos[:] = generalized(body_coordinates(THETA[:1], stance_ankle(P), P))[0]
    mujoco.mj_kinematics(m, d)
    box = d.geom_xpos[robot.foot_geom]
    half = m.geom_size[robot.foot_geom]
    np.testing.assert_allclose([box[0] - half[0], box[0] + half[0]], support_polygon(P), atol=1e-15)
    assert box[2] == pytest.approx(0.0, abs=1e-15) and half[2] == FOOT_THICKNESS / 2
