"""The collocation on a general planar body (biped.analysis.collocation with the lumped Unitree H1, issue 27
item 5): its points, CoM and ground moment are the model's, and the paper's body keeps its expressions."""

import numpy as np
import pytest

from biped.analysis.collocation import dynamics
from biped.analysis.collocation.problem import Problem
from biped.analysis.collocation.transcription import bounds, dynamics_functions
from biped.analysis.limits import PRESETS
from biped.model import samples
from biped.model.kinematics import (PHI, X, Y, body_coordinates, centre_of_mass, foot_centre_offset, foot_offset, geometry,
                                    stance_ankle)
from biped.model.parameters import Parameters

casadi = pytest.importorskip("casadi")


@pytest.fixture(scope="module")
def h1_params():
    from biped.robots import h1
    from biped.robots.lump import lump
    return lump(h1.MJCF, h1.MAPPING).parameters()


def posed(theta, ankle, phi0, params):
    """q (12,) with the foot turned by phi0 about the ankle (body_coordinates holds it flat)."""
    q = body_coordinates(theta[None], ankle[None], params)[0]
    fx, fy = foot_offset(params)
    c, s = np.cos(phi0), np.sin(phi0)
    q[X[0]], q[Y[0]], q[PHI[0]] = ankle[0] + fx * c - fy * s, ankle[1] + fx * s + fy * c, phi0
    return q


def test_points_and_com_are_the_models_on_the_h1(h1_params):
    rng = np.random.default_rng(3)
    body = geometry(h1_params)
    for _ in range(20):
        theta, ankle, phi0 = rng.uniform(0.2, 2.8, 3), rng.uniform(-1, 1, 2), rng.uniform(-0.6, 0.6)
        q = posed(theta, ankle, phi0, h1_params)
        s = q[list(dynamics.S_INDEX)]
        heights, _, _ = samples.point_heights(q[None], np.zeros((1, 12)), np.zeros((1, 12)), body)
        assert np.max(np.abs(np.array(dynamics.point_heights(s, h1_params, np.sin, np.cos)) - heights[0])) < 1e-12
        assert abs(dynamics.com_x(s, h1_params, np.sin, np.cos) - centre_of_mass(q, h1_params)[0, 0]) < 1e-12
        assert np.max(np.abs(np.array(dynamics.ankle_position(s, h1_params, np.sin, np.cos)) - ankle)) < 1e-12


def test_the_foot_centre_offset_puts_the_sole_on_the_ground(h1_params):
    fx, fy = foot_centre_offset(h1_params)
    s = np.array([fx, fy, 0.0, 1.0, 2.2, 1.3])  # the foot flat with its sole centred on the origin
    toe, heel = dynamics.point_heights(s, h1_params, np.sin, np.cos)[:2]
    assert abs(toe) < 1e-15 and abs(heel) < 1e-15
    ax, ay = dynamics.ankle_position(s, h1_params, np.sin, np.cos)
    assert np.allclose((ax, ay), stance_ankle(h1_params), atol=1e-15, rtol=0)
    assert ax - h1_params.heel == pytest.approx(-(h1_params.heel + h1_params.toe) / 2, abs=1e-15)
    assert foot_centre_offset(Parameters()) == (0.0, 0.0)


def test_the_ground_moment_about_the_sole_centre_is_the_com_moment_at_rest(h1_params):
    """Standing still, R = (0, m g) and the moment about the sole's centre is x_com m g: the program's
    ZMP rows (the moment about the foot's CoM moved to the sole's centre) read it so."""
    b = bounds(h1_params, Problem(limits=PRESETS["h1"]))
    _, inverse = dynamics_functions(h1_params, b)
    fx, fy = b.foot
    for theta in ([1.0, 2.2, 1.3], [0.9, 2.3, 1.2], [1.3, 1.6, 1.57]):
        s = np.array([fx, fy, 0.0, *theta])
        u, f = (np.ravel(np.asarray(v)) for v in inverse(s, np.zeros(6), np.zeros(6)))
        centre = f[2] + fx * f[1] - fy * f[0]  # m g m
        assert f[0] == pytest.approx(0.0, abs=1e-12) and f[1] == pytest.approx(1.0, abs=1e-12)
        assert centre == pytest.approx(dynamics.com_x(s, h1_params, np.sin, np.cos), abs=1e-12)


def test_the_ankle_range_is_a_constraint_only_where_the_limits_narrow_it(h1_params):
    assert bounds(Parameters(), Problem()).ankle_range is None
    lo, hi = bounds(h1_params, Problem(limits=PRESETS["h1"])).ankle_range
    assert lo == pytest.approx(PRESETS["h1"].ankle_min + 0.01) and hi == pytest.approx(PRESETS["h1"].ankle_max - 0.01)


def test_the_paper_body_keeps_its_expressions():
    """The paper's body: the points and the CoM are the expressions its program was built with (no term
    for a zero offset), so that its IPOPT iterates are unchanged."""
    p = Parameters()
    s = casadi.SX.sym("s", 6)
    l0, l1, l2, l3 = p.lengths
    old_heights = [s[1] + l0 / 2 * casadi.sin(s[2]), s[1] - l0 / 2 * casadi.sin(s[2]), s[1]]
    new = dynamics.point_heights([s[i] for i in range(6)], p, casadi.sin, casadi.cos)
    for a, b in zip(old_heights, new):
        assert str(a) == str(b)
    x1 = s[0] + l1 / 2 * casadi.cos(s[3])
    x2 = x1 + l1 / 2 * casadi.cos(s[3]) + l2 / 2 * casadi.cos(s[4])
    x3 = x2 + l2 / 2 * casadi.cos(s[4]) + l3 / 2 * casadi.cos(s[5])
    m0, m1, m2, m3 = p.masses
    old = (m0 * s[0] + m1 * x1 + m2 * x2 + m3 * x3) / p.total_mass
    assert str(old) == str(dynamics.com_x([s[i] for i in range(6)], p, casadi.sin, casadi.cos))


def test_the_posture_guess_stands_on_its_sole_and_carries_the_foot(h1_params):
    from biped.analysis.collocation.guess import posture_guess
    from biped.engine.trajectory import FLIGHT, LANDING, STANCE
    from biped.robots.registry import H1_CROUCH

    g = posture_guess(h1_params, H1_CROUCH, travel=0.1, durations=(0.4, 0.3, 0.6), samples=10)
    assert g.durations() == pytest.approx((0.4, 0.3, 0.6))
    fx, fy = foot_centre_offset(h1_params)
    for code, x in ((STANCE, 0.0), (LANDING, 0.1)):
        rows = g.s[g.phase == code]
        heights = np.array([dynamics.point_heights(r, h1_params, np.sin, np.cos)[:2] for r in rows])
        assert np.max(np.abs(heights)) < 1e-15 and np.allclose(rows[:, 0] - fx, x, atol=1e-15)
        f = g.force[g.phase == code]
        assert np.allclose(f[:, 2] + fx * f[:, 1] - fy * f[:, 0], 0.0, atol=1e-12)  # at the sole's centre
    flight = g.s[g.phase == FLIGHT]
    assert np.all(flight[:-1, 1] > fy) and flight[-1, 1] == pytest.approx(fy, abs=1e-15)


@pytest.mark.slow
def test_the_h1s_bound_converges_from_its_crouch_within_its_own_limits(h1_params):
    """The lumped H1's farthest jump under its h1 limits (checks' margins), on the coarse mesh: from the
    crouch in stages, converged, every constraint held, the ankle angle inside the H1's range, and far
    short of the paper's body (which jumps over 1.6 m with the same motors at 29 kg); it starts and ends
    upright over the sole's centre, and resampled at dt it passes every h1 check (above the ground too)."""
    from biped.analysis.checks import check_jump
    from biped.analysis.collocation.reading import active_constraints, trajectory
    from biped.analysis.collocation.transcription import constraint_violation
    from biped.model.samples import ankle_angle
    from biped.robots import optimal

    (problem,) = optimal.problems("h1", robust=False, nodes=optimal.H1_COARSE)
    (solution,) = optimal.solve("h1", [problem])
    assert solution.converged and solution.solver["coarse"]["converged"]
    assert constraint_violation(h1_params, problem, solution) < 1e-7
    assert 0.0 < solution.travel < 0.5
    r = trajectory(solution, optimal.parameters("h1"))
    angle = ankle_angle(r.q)
    lim = PRESETS["h1"]
    assert lim.ankle_min - 1e-6 <= angle.min() and angle.max() <= lim.ankle_max + 1e-6
    assert "ankle torque" in active_constraints(solution, h1_params, problem)
    assert problem.sole_hull and check_jump(r, lim)["ok"]
    fx = foot_centre_offset(h1_params)[0]
    for i, centre in ((0, 0.0), (-1, solution.travel)):
        s = solution.s[i]
        assert abs(s[5] - np.pi / 2) <= optimal.REST_TORSO + 1e-6
        assert np.max(np.abs(solution.s[:, 5] - np.pi / 2)) <= optimal.TORSO_RANGE + 1e-6
        assert abs(dynamics.com_x(s, h1_params, np.sin, np.cos) - centre) <= problem.rest_offset + 1e-6


def test_the_rest_torso_is_two_rows_and_the_papers_key_is_unchanged():
    from biped.analysis.collocation.transcription import Transcription

    with pytest.raises(ValueError, match="rest_torso"):
        Problem(rest_torso=2.0)
    assert "rest_torso" not in Problem().as_dict() and Problem(rest_torso=0.3).as_dict()["rest_torso"] == 0.3
    small = {"nodes": (2, 2, 2)}
    rows = [Transcription(Parameters(), Problem(**small, **extra)).opti.ng for extra in ({}, {"rest_torso": 0.3})]
    assert rows[1] == rows[0] + 2


def test_the_sole_bernstein_coefficients_are_the_interval_quartic_and_bound_it():
    """The Bernstein form of the transcription's height over one interval is its quartic (to rounding), its
    end coefficients the ends' heights, and the quartic lies within its coefficients' range throughout."""
    from math import comb

    from biped.analysis.collocation.interpolation import position_weights
    from biped.analysis.collocation.transcription import sole_bernstein

    rng = np.random.default_rng(5)
    x = np.linspace(0.0, 1.0, 401)
    for _ in range(50):
        y0, v0, a0, am, a1 = rng.normal(0.0, [0.02, 0.5, 30.0, 30.0, 30.0])
        h = rng.uniform(0.005, 0.05)
        b = np.array(sole_bernstein(y0, v0, a0, am, a1, h))
        y = y0 + x * h * v0 + h ** 2 * position_weights(x, a0, am, a1)
        form = sum(b[j] * comb(4, j) * x ** j * (1 - x) ** (4 - j) for j in range(5))
        assert np.max(np.abs(form - y)) < 1e-14
        assert b[0] == y[0] and abs(b[4] - y[-1]) < 1e-15
        assert b.min() - 1e-15 <= y.min() and y.max() <= b.max() + 1e-15


def test_the_sole_hull_is_rows_of_the_flight_only_and_the_papers_key_is_unchanged():
    """sole_hull: b3 in the flight's first interval, b1 in its last, b1..b3 between (the others hold by the
    takeoff and touchdown); off by default, the program and the problem's key as without it."""
    from biped.analysis.collocation.transcription import Transcription

    with pytest.raises(TypeError, match="sole_hull"):
        Problem(sole_hull=1)
    assert "sole_hull" not in Problem().as_dict() and Problem(sole_hull=True).as_dict()["sole_hull"] is True
    for flight in (2, 5):
        small = {"nodes": (2, flight, 2)}
        rows = [Transcription(Parameters(), Problem(**small, sole_hull=on)).opti.ng for on in (False, True)]
        assert rows[1] == rows[0] + 2 + 3 * (flight - 2)


def test_the_torso_range_is_a_row_at_every_node_and_midpoint_and_the_papers_key_is_unchanged():
    from biped.analysis.collocation.transcription import Transcription

    with pytest.raises(ValueError, match="torso_range"):
        Problem(torso_range=0.0)
    assert "torso_range" not in Problem().as_dict() and Problem(torso_range=1.0).as_dict()["torso_range"] == 1.0
    nodes = (2, 3, 4)
    rows = [Transcription(Parameters(), Problem(nodes=nodes, torso_range=r)).opti.ng for r in (None, 1.0)]
    assert rows[1] == rows[0] + sum(2 * n + 1 for n in nodes)


def test_the_robots_problems_rest_upright_and_the_papers_are_the_bounds(h1_params):
    from biped.analysis.collocation import bound
    from biped.robots import optimal

    assert optimal.problems("paper", 0.5) == bound.problems(0.5)
    for robust in (True, False):
        for p in optimal.problems("h1", 0.2, robust=robust):
            assert p.rest_torso == optimal.REST_TORSO and p.sole_hull and p.limits == PRESETS["h1"]
            assert p.torso_range == optimal.TORSO_RANGE
            assert p.rest_offset == pytest.approx(0.25 * (h1_params.heel + h1_params.toe), abs=1e-15)
