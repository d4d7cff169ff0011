"""The landing phase (biped.engine.landing): math of the profile and the capture, and the landing runs."""

import dataclasses
import math
from functools import lru_cache

import numpy as np
import pytest

from biped.errors import UnreachableMotionError
from biped.model.gap import GapPolynomials, aimed_landing_gap, landing_aware
from biped.engine.jump import simulate
from biped.engine.landing import LandingPlan, simulate_landing
from biped.engine.landing_profile import VerticalProfile, capture_gap, com_rates, divergent_component, landing_times
from biped.model.parameters import Parameters
from biped.analysis.records import jump_record
from biped.engine.rk4 import integrate

#: The landing runs (notebooks/runs/03_flight_and_jump/config*_landing.yaml).
RUNS = {
    "config1_landing": (dict(kappa_x=1.5, kappa_y=0.5),
                        LandingPlan(touchdown_height=0.55, drop=0.25, rise=0.4, rise_time=0.8)),
    "config2_landing": (dict(kappa_x=1.0, kappa_y=0.5),
                        LandingPlan(touchdown_height=0.5, drop=0.25, rise=0.4, rise_time=0.8)),
}


@lru_cache(maxsize=None)
def landing_run(name, dt=1e-3):
    changes, plan = RUNS[name]
    config = name.split("_")[0]
    return simulate(Parameters.configuration(config, dt=dt, **changes), landing=plan)


def test_profile_meets_its_conditions():
    y0, v0, g, drop = 0.55, -4.4, 9.81, 0.25
    p = VerticalProfile.solve(y0, v0, g, drop)
    assert p.T1 == pytest.approx(2 * (math.sqrt(4 * 4.4**2 + 5 * g * drop) - 2 * 4.4) / g, rel=1e-14)
    values = [p.derivative(0.0, k) for k in range(3)] + [p.derivative(p.T1, k) for k in range(4)]
    assert values == pytest.approx([y0, v0, -g, y0 - drop, 0, 0, 0], abs=1e-9)
    s = np.linspace(0, p.T1, 201)
    assert np.all(np.diff(p.derivative(s)) <= 1e-12)  # monotone: no undershoot below the rest height
    assert p.derivative(p.T1 + 1.0) == pytest.approx(y0 - drop) and p.acceleration(p.T1 + 1.0) == 0.0
    h = 1e-6  # the derivatives are those of the height
    assert p.derivative(0.05, 1) == pytest.approx((p.derivative(0.05 + h) - p.derivative(0.05 - h)) / (2 * h), rel=1e-7)
    # with a rise: rest to rest, up by `rise` over T2, continuous in y, ydot and yddot at the corners
    q = VerticalProfile.solve(y0, v0, g, drop, rise=0.3, T2=0.8)
    assert q.end == pytest.approx(q.T1 + 0.8)
    assert [q.derivative(q.end, k) for k in range(3)] == pytest.approx([y0 - drop + 0.3, 0.0, 0.0], abs=1e-12)
    for corner in (q.T1, q.end):
        for k in range(3):
            assert q.derivative(corner - 1e-9, k) == pytest.approx(q.derivative(corner + 1e-9, k), abs=1e-5)
    for t in np.linspace(0.0, q.end + 0.5, 37):  # the fast scalar path is the polynomial's
        assert q.acceleration(float(t)) == pytest.approx(float(q.derivative(np.array([t]), 2)[0]), abs=1e-9)
    mid = q.T1 + 0.4
    assert q.acceleration(mid + h) - q.acceleration(mid - h) == pytest.approx(2 * h * q.derivative(mid, 3), rel=1e-5)
    times = landing_times(q, q.end + 1.0, 1e-3)
    assert q.T1 in times and q.end in times and np.all(np.diff(times) <= 1e-3 + 1e-15)


def test_landing_aware_gap_equals_the_papers_when_it_lands_where_the_paper_does():
    args = dict(d0x=0.236, d0y=0.774, vx0=1.53, vy0=3.88, g=9.81, kappa_x=1.0, kappa_y=0.8)
    paper = GapPolynomials.solve(**args)
    same = landing_aware(*args.values(), args["d0x"], args["d0y"])
    assert same.Tf == pytest.approx(paper.Tf, rel=1e-14)
    assert np.allclose(same.bx, paper.bx, atol=1e-9) and np.allclose(same.ay, paper.ay, atol=1e-8)
    moved = GapPolynomials.solve(**args, landing=(-0.15, 0.55))
    Tf = moved.Tf
    assert 0.774 + 3.88 * Tf - 9.81 * Tf**2 / 2 == pytest.approx(0.55)  # the CoM is down to 0.55 m
    assert [moved.x(Tf), moved.y(Tf), moved.x(Tf, 1), moved.y(Tf, 1)] == pytest.approx(
        [-0.15, 0.55, 1.53, 3.88 - 9.81 * Tf], abs=1e-9)  # foot on the ground, at rest
    apex = 3.88 / 9.81
    assert [moved.x(apex), moved.y(apex), moved.y(apex, 1)] == pytest.approx([0.236, 0.8 * 0.774, 0.0], abs=1e-9)


def test_landing_aware_gap_solves_the_derived_conditions():
    import sympy as sp
    from biped.model import equations as eq
    x_conditions, y_conditions, tf = eq.landing_gap_conditions()
    values = dict(d0x=0.236, d0y=0.774, vx0=1.53, vy0=3.88, g=9.81, kappa_x=1.5, kappa_y=0.5)
    gap = landing_aware(*values.values(), -0.15, 0.55)
    names = {sp.Symbol(n, real=True): v for n, v in (("d0x", 0.236), ("d0y", 0.774), ("kappa_x", 1.5),
                                                     ("kappa_y", 0.5), ("landing_x", -0.15), ("landing_y", 0.55),
                                                     ("Tf", gap.Tf))}
    names.update({eq.vx_cm0: 1.53, eq.vy_cm0: 3.88, eq.g: 9.81})
    names.update({eq.b_coef[k]: gap.bx[k] for k in range(5)})
    names.update({eq.a_coef[k]: gap.ay[k] for k in range(6)})
    for expression in x_conditions + y_conditions + [tf]:
        assert abs(float(expression.xreplace(names))) < 1e-9


def test_eq13_gives_the_landings_com_equation():
    # eq. (13) for a rigid translation of the robot (every link accelerating at (ax, ay)):
    # m (x_cm ay - y_cm ax) + m g x_cm = 0, so ax = x_cm (ay + g) / y_cm (biped.engine.landing_profile.com_rates)
    import sympy as sp
    from biped.model import equations as eq
    ax, ay = sp.symbols("ax ay", real=True)
    uniform = {a: ax for a in eq.qdd[0::3]} | {a: ay for a in eq.qdd[1::3]}
    expression = eq.eq13_angular_momentum().xreplace(uniform)
    xc, yc = eq.centre_of_mass()
    assert sp.simplify(sp.solve(expression, ax)[0] - xc * (ay + eq.g) / yc) == 0


def test_aimed_gap_is_parallel_to_the_velocity():
    x = aimed_landing_gap(0.55, 1.53, -4.4)
    assert x * -4.4 - 0.55 * 1.53 == pytest.approx(0.0, abs=1e-15)  # d x v = 0
    assert x < 0  # the ankle ahead of the CoM


def test_capture_gap_makes_the_divergent_component_vanish_and_decay():
    plan, dt = LandingPlan(), 1e-3
    y0, vx, vy = 0.55, 1.53, -4.4
    X = capture_gap(y0, vx, vy, 9.81, plan, dt)
    profile = VerticalProfile.solve(y0, vy, 9.81, plan.drop)
    assert abs(divergent_component(profile, X, vx, y0, vy, dt)) < 1e-12
    # the CoM equations from the capture gap: x decays to the rest tolerance over a second of holding
    times = landing_times(profile, profile.T1 + 2.0, dt)
    z = integrate(com_rates(profile), times, np.array([X, vx, y0, vy]))
    assert abs(z[-1, 0]) < 1e-5 * abs(X) and abs(z[-1, 1]) < 1e-4
    assert np.all(z[:, 0] < 0)  # behind the foot centre all the way: x never crosses (the docstring's argument)
    # the aimed gap (zero angular momentum about the ankle) is not captured: it falls back
    aimed = aimed_landing_gap(y0, vx, vy)
    assert divergent_component(profile, aimed, vx, y0, vy, dt) < -1e-3


def test_the_papers_touchdown_admits_no_landing():
    r = simulate(Parameters.configuration(1))
    from biped.engine.stance import PhaseMotion
    flight = PhaseMotion(r.t[r.flight], r.q[r.flight], r.qd[r.flight], r.qdd[r.flight])
    with pytest.raises(UnreachableMotionError, match="no CoM drop"):
        simulate_landing(r.params, flight, LandingPlan())
    record = jump_record(r)["landing"]
    assert record["phase"] is False and record["stoppable_at_touchdown"] is False
    assert record["force_line_point"] == pytest.approx(0.54, abs=0.005)  # issue 11's 0.54 m


def test_landing_where_the_velocity_points_at_the_ankle_cannot_stop():
    # aim "velocity": zero angular momentum about the ankle at touchdown, so dL/dt = -m g x would have to
    # integrate to zero with x on one side of the foot: no drop brings it to rest (module docstring)
    changes, plan = RUNS["config2_landing"]
    aimed = LandingPlan(touchdown_height=plan.touchdown_height, drop=plan.drop, aim="velocity")
    with pytest.raises(UnreachableMotionError, match="no CoM drop"):
        simulate(Parameters.configuration("config2", **changes), landing=aimed)


def test_plan_is_checked():
    with pytest.raises(ValueError, match="drop"):
        LandingPlan(drop=-0.1)
    with pytest.raises(ValueError, match="aim"):
        LandingPlan(aim="somewhere")
    with pytest.raises(ValueError, match="touchdown_height"):
        LandingPlan(touchdown_height=math.nan)


@pytest.mark.parametrize("name", sorted(RUNS))
def test_landing_runs_keep_zmp_and_momentum_and_end_at_rest(name):
    r = landing_run(name)
    land = r.landing
    assert np.count_nonzero(land) > 100 and set(np.unique(r.phase)) == {0, 1, 2}
    assert np.max(np.abs(r.zmp_moment)) <= 1e-9 * r.params.total_mass * r.params.g  # eq. (14), N m
    assert np.max(np.abs(r.zmp)) <= 1e-9  # ZMP at the foot centre, m (stance and landing)
    assert np.max(np.abs(r.angular_momentum[land])) <= 1e-9  # eq. (13): H_cm = 0
    assert r.max_constraint_residual <= 1e-9
    assert np.all(r.foot[land, 1] == 0.0) and np.ptp(r.foot[land, 0]) == 0.0  # the foot stays put
    record = jump_record(r)["landing"]
    assert record["at_rest"] and record["only_foot_touches"] and record["ends_standing"]
    assert abs(record["final_com_offset"]) <= 1e-4 and np.max(np.abs(r.qd[-1])) <= 1e-3
    assert 1.0 < record["peak_vertical_grf_weights"] < 10.0  # a few m g, not tens
    assert record["stoppable_at_touchdown"] and record["required_friction"] < 1.0
    # the touchdown is impact-free: the landing starts with the flight's CoM acceleration (0, -g), R = 0
    from biped.model.kinematics import centre_of_mass
    start = centre_of_mass(r.landing_info.motion.qdd[0], r.params)[0]
    assert start == pytest.approx([0.0, -r.params.g], abs=1e-9)


def test_landing_is_fourth_order():
    # the landing alone from one touchdown at three steps: halving dt divides the error by about 16. The
    # state compared is at T1, the end of the deceleration (the same time for every dt, to rounding).
    # (The drop is re-solved for each dt; it moves by O(dt^4) too.)
    r = landing_run("config1_landing")
    from biped.engine.stance import PhaseMotion
    flight = PhaseMotion(r.t[r.flight], r.q[r.flight], r.qd[r.flight], r.qdd[r.flight])
    plan = dataclasses.replace(RUNS["config1_landing"][1], rest_tolerance=0.05)  # a short hold: T1 is what counts
    states = []
    for dt in (4e-3, 2e-3, 1e-3):
        landing = simulate_landing(r.params.replace(dt=dt), flight, plan)
        k = int(np.argmin(np.abs(landing.motion.t - landing.motion.t[0] - landing.profile.T1)))
        states.append(np.concatenate([landing.motion.q[k], landing.motion.qd[k]]))
    # errors e(dt) ~ C dt^4: (x(4h) - x(h)) / (x(2h) - x(h)) = (256 - 1) / (16 - 1) = 17
    ratio = np.max(np.abs(states[0] - states[2])) / np.max(np.abs(states[1] - states[2]))
    assert 12 < ratio < 22, ratio


def test_mujoco_replay_of_the_landing_runs_stands_and_the_papers_does_not():
    # what MuJoCo shows (biped.mujoco.replay, the mujoco helper's module; skipped until it is merged)
    replay = pytest.importorskip("biped.mujoco.replay")
    assert replay.landing(simulate(Parameters.configuration("config1"))).stands is False
    for name in sorted(RUNS):
        result = replay.landing(landing_run(name))
        assert result.stands, (name, result.record())
        assert result.record()["peak_vertical_grf"] < 10 * 9.81 * landing_run(name).params.total_mass


def test_body_and_reduced_formulations_agree_through_the_landing():
    # to touchdown as everywhere (1e-9); over the landing their touchdown difference (~4e-10 m) is
    # re-captured from each one's own state and grows at most like the pendulum's exp(w t) before it decays
    changes, plan = RUNS["config2_landing"]
    params = Parameters.configuration("config2", **changes)
    reduced, body = landing_run("config2_landing"), simulate(params, "body", landing=plan)
    k = reduced.touchdown_index
    assert body.touchdown_index == k and len(body.t) == len(reduced.t)
    assert np.max(np.abs(body.q[:k + 1] - reduced.q[:k + 1])) <= 1e-9
    assert np.max(np.abs(body.q - reduced.q)) <= 1e-7


def test_a_flight_keeps_the_angular_momentum_it_is_given():
    """simulate_flight's ``angular_momentum``: eq. (21) with H_cm = H0 on the right. Every sample keeps
    H0 (angular momentum is conserved in flight), the CoM stays ballistic and the foot still follows the
    gap polynomials to their touchdown; H0 = 0 is the paper's flight to the bit."""
    from biped.engine.flight import simulate_flight
    from biped.engine.landing import landing_gap
    from biped.engine.stance import PhaseMotion
    from biped.model.kinematics import centre_of_mass
    from biped.model.momentum import centroidal_angular_momentum

    plan = LandingPlan(touchdown_height=0.5, drop=0.25, rise=0.4, rise_time=0.8)
    params = Parameters.configuration("config2", kappa_y=0.5).replace(dt=2e-3)
    r = simulate(params, landing=plan)
    k = int(np.count_nonzero(r.phase == 0)) - 1  # the takeoff sample
    takeoff = PhaseMotion(r.t[:k + 1], r.q[:k + 1], r.qd[:k + 1], r.qdd[:k + 1])
    gap = landing_gap(r.q[k], r.qd[k], params, plan)
    paper, _ = simulate_flight(params, takeoff, "reduced", gap=gap)
    again, _ = simulate_flight(params, takeoff, "reduced", gap=gap, angular_momentum=0.0)
    assert np.array_equal(paper.q, again.q)
    H0 = 0.4  # kg m^2/s, about what a perturbed stance leaves (a 9 % heavier torso, docs/safe-jump.md)
    turned, _ = simulate_flight(params, takeoff, "reduced", gap=gap, angular_momentum=H0)
    H = centroidal_angular_momentum(turned.q, turned.qd, params)
    assert np.max(np.abs(H - H0)) < 1e-9
    assert np.max(np.abs(centroidal_angular_momentum(paper.q, paper.qd, params))) < 1e-9
    com = centre_of_mass(turned.q, params)
    assert np.max(np.abs(com - centre_of_mass(paper.q, params))) < 1e-9  # the same ballistic CoM
    offset = com - turned.q[:, :2]
    assert np.max(np.abs(offset[:, 0] - gap.x(turned.t - turned.t[0]))) < 1e-9  # the same planned foot
    assert abs(turned.q[-1, 11] - paper.q[-1, 11]) > 0.01  # and the body turned by it
    with pytest.raises(ValueError, match="reduced formulation"):
        simulate_flight(params, takeoff, "body", gap=gap, angular_momentum=H0)
    with pytest.raises(ValueError, match="finite"):
        simulate_flight(params, takeoff, "reduced", gap=gap, angular_momentum=float("nan"))


@pytest.mark.parametrize("rise", [(), (0.1, 0.8)])
def test_the_vertical_profile_at_a_float_is_the_array_value_to_the_bit(rise):
    """derivative(s) on floats and on an array agree exactly, each order, before, on and after the corners."""
    profile = VerticalProfile.solve(0.9, -1.2, 9.81, 0.2, *rise)
    s = np.concatenate([np.linspace(-0.1, profile.end + 0.5, 501), [0.0, profile.T1, profile.end]])
    for order in range(4):
        along = profile.derivative(s, order)
        one_by_one = np.array([profile.derivative(float(x), order) for x in s])
        assert along.tobytes() == one_by_one.tobytes(), order
        assert all(type(profile.derivative(x, order)) is float for x in (float(s[3]), np.float64(s[3])))


#: A general planar body (MODEL.md, "The general body"): the ankle 0.05 m behind the sole's centre and 0.06 m
#: above it, every CoM off mid-link and off the link's axis.
GENERAL_BODY = dict(l0=0.22, heel=0.06, toe=0.16, ankle_height=0.06, com0=0.6, perp0=-0.02, com1=0.55, perp1=0.01,
                    com2=0.6, perp2=-0.01, com3=0.45, perp3=0.02)


def sole_frame_zmp(r):
    """The ZMP over the landing (m from the sole's centre, measured from the sole's ends of
    biped.model.kinematics.sole_points, not from the engine's frames) and the sole's centre (N, 2), m."""
    from biped.model import kinematics
    from biped.model.zmp import zmp_x
    ends = kinematics.sole_points(r.q, r.params)
    centre = (ends["heel"] + ends["toe"]) / 2
    q = np.array(r.q)
    q[:, kinematics.X] -= centre[:, :1]
    q[:, kinematics.Y] -= centre[:, 1:]
    return zmp_x(q[r.landing], r.qdd[r.landing], r.params), centre


def test_a_general_body_lands_with_the_zmp_at_its_soles_centre():
    """The landing of a general body: the sole flat on the ground and still, the ZMP at the sole's centre
    (eq. 14 about it, not about the ankle) and so inside the support polygon, H_cm = 0, at rest over the sole."""
    from biped.model.kinematics import support_polygon
    changes, plan = RUNS["config1_landing"]
    r = simulate(Parameters.configuration("config1", **changes, **GENERAL_BODY), landing=plan)
    zmp, centre = sole_frame_zmp(r)
    land = r.landing
    heel, toe = support_polygon(r.params)
    assert np.max(np.abs(zmp)) <= 1e-9 and heel < zmp.min() <= zmp.max() < toe
    assert np.max(np.abs(centre[land, 1])) <= 1e-12 and np.ptp(centre[land, 0]) <= 1e-12  # on the ground, still
    assert np.max(np.abs(r.angular_momentum[land])) <= 1e-9 and r.max_constraint_residual <= 1e-9
    record = jump_record(r)["landing"]
    assert record["max_abs_zmp"] == pytest.approx(np.max(np.abs(zmp)), abs=1e-12)
    assert record["ends_standing"] and abs(r.com[-1, 0] - centre[-1, 0]) <= 1e-4
    assert record["foot_half_length"] == pytest.approx(0.11, abs=1e-15)
