import numpy as np
import pytest

from biped.analysis.limits import PRESETS, CheckLimits
from biped.engine.jump import simulate
from biped.engine.landing import LandingPlan
from biped.model.parameters import Parameters
from biped.mujoco import campaign as cp
from biped.mujoco.gains import LANDING_TRACKING
from biped.mujoco.replay import replay


def test_perturbations_are_seeded_and_within_their_ranges():
    draws = [cp.perturbation(s) for s in range(50)]
    assert cp.perturbation(7) == draws[7]  # the seed alone fixes a trial
    for name in ("torso_mass_factor", "delay", "mu", "floor_shift"):
        lo, hi = cp.RANGES[name]
        values = [d[name] for d in draws]
        assert lo <= min(values) and max(values) <= hi and max(values) - min(values) > 0.5 * (hi - lo)
    assert all(abs(x) <= 0.02 for d in draws for x in d["initial_angle_error"])
    with pytest.raises(ValueError, match="seed"):
        cp.perturbation(-1)
    with pytest.raises(ValueError, match="trials"):
        cp.campaign(None, trials=0)


@pytest.fixture(scope="module")
def landing_jump():
    p = Parameters.configuration(2, kappa_y=0.5, dt=2e-3)
    return simulate(p, landing=LandingPlan(touchdown_height=0.5, drop=0.25, rest_tolerance=1e-4), error_control=False)


def test_torques_saturate_and_the_floor_moves_at_takeoff(landing_jump):
    limit = np.array([PRESETS["paper_scale"].ankle_torque, 200.0, 150.0])
    run = replay(landing_jump, feedback=None, torque_limit=limit, floor_shift=0.02)
    assert np.all(np.abs(run.torque) <= limit * (1 + 1e-9))
    free = replay(landing_jump, feedback=None)
    assert np.max(np.abs(free.torque[:, 1])) > 200.0  # the plan asks for more than the limit given above
    with pytest.raises(ValueError, match="floor_shift"):
        replay(landing_jump, floor_shift=np.nan)
    with pytest.raises(ValueError, match="torque_limit"):
        replay(landing_jump, torque_limit=(1.0, -1.0, 1.0))


def test_a_trial_records_what_the_issue_asks(landing_jump):
    record = cp.trial(landing_jump, 3)
    assert set(record) >= {"seed", "perturbation", "stands", "peak_vertical_grf_mg", "peak_torque", "safe", "margins",
                           "marginal", "perturbed_plan"}
    assert record["perturbation"] == cp.perturbation(3) and isinstance(record["stands"], bool)
    assert np.isfinite(record["peak_vertical_grf_mg"]) and record["peak_vertical_grf_mg"] > 0
    limits = PRESETS["paper_scale"]
    assert record["peak_torque"]["knee"] <= limits.knee_torque * (1 + 1e-9)
    # the one verdict: safe is stands, the force within max_grf and the saturation within its time
    margins = record["margins"]
    assert margins["force"] == pytest.approx(CheckLimits().max_grf - record["peak_vertical_grf_mg"], rel=1e-12)
    assert record["safe"] == (record["stands"] and margins["force"] >= 0 and margins["saturation"] >= 0)
    assert record["marginal"] == ((record["stands"], record["safe"])
                                  != (record["perturbed_plan"]["stands"], record["perturbed_plan"]["safe"]))
    assert "marginal" not in cp.trial(landing_jump, 3, stability=None)
    with pytest.raises(ValueError, match="unmodelled"):  # the tracking replay has no joint damping
        cp.trial(landing_jump, 3, unmodelled=cp.UNMODELLED)


def test_closed_loop_replans_and_stands_nominally(landing_jump):
    from biped.mujoco.closed_loop import closed_loop_landing

    plan = LandingPlan(touchdown_height=0.5, drop=0.25, rest_tolerance=1e-4)
    landed, info = closed_loop_landing(landing_jump, plan, torque_limit=[80.0, 600.0, 400.0])
    assert info["takeoff_replan"]
    if info["touchdown_replan"]:  # the re-planned landing puts the foot where the plan did, to the tracking error
        assert info["replan_error"] is None
        assert abs(info["foot_x"] - landing_jump.q[landing_jump.touchdown_index, 0]) < 0.01
    else:
        # the capture landing's re-solve is a knife edge: the planned foot arrives at rest on the floor, so
        # a foot that hovers a fraction of a mm over it touches down ms late, and no drop captures the CoM
        # from there (measured here: 8 ms late after a 0.16 mm hover); the plan's landing is kept
        assert "no CoM drop" in info["replan_error"]
    assert landed.stands and landed.run.diverged_at is None
    record = cp.trial(landing_jump, 0, plan=plan)
    assert "replan" in record and isinstance(record["stands"], bool)


def test_the_levelled_foot_lands_flat_when_the_leg_is_off_the_plan(landing_jump):
    from biped.mujoco.gains import TRACKING, Gains

    error = (0.02, -0.02, 0.02)  # rad on phi1, phi2, phi3 at the start: the whole body turns in flight
    pitch = {}
    for level in (False, True):
        run = replay(landing_jump, feedback=Gains(level_foot=level), initial_angle_error=error)
        pitch[level] = abs(run.q[run.touchdown_index, 2])
    assert pitch[False] > 0.02 and pitch[True] < 1e-4  # measured: 0.044 and 6e-8 rad
    # without level_foot, the PD torques are the joint errors times the gains, as before
    qpos, qvel = np.linspace(0.1, 0.6, 6), np.linspace(-1, 1, 6)
    plan_q, plan_v = qpos + 0.01, qvel - 0.2
    for flight in (False, True):
        kp, kd = TRACKING.of(flight)
        assert np.allclose(TRACKING.torques(plan_q, plan_v, qpos, qvel, flight), kp * 0.01 - kd * 0.2)
    levelled = Gains(level_foot=True).torques(plan_q, plan_v, qpos, qvel, flight=True)
    assert levelled[0] == pytest.approx(20.0 * (qpos[2] - plan_q[2]) + 0.2 * (qvel[2] - plan_v[2]))


def test_an_early_touchdown_starts_the_landing_and_a_late_one_keeps_the_clock(landing_jump):
    plan_td, plan_end = landing_jump.t[landing_jump.touchdown_index], landing_jump.t[-1]
    dt = landing_jump.params.dt
    early = replay(landing_jump, feedback=LANDING_TRACKING, floor_shift=0.02, retime=True)
    ahead = plan_td - early.t[early.touchdown_index]
    assert ahead > 5 * dt  # measured: 34 ms early on a floor 2 cm higher
    # the plan's landing ran from MuJoCo's touchdown: it ends that much earlier, to a step
    assert abs((plan_end - early.t[early.plan_end]) - ahead) <= dt * (1 + 1e-9)
    clocked = replay(landing_jump, feedback=LANDING_TRACKING, floor_shift=0.02)
    assert clocked.t[clocked.plan_end] == plan_end
    late = replay(landing_jump, feedback=LANDING_TRACKING, floor_shift=-0.02, retime=True)
    assert late.t[late.touchdown_index] > plan_td and late.t[late.plan_end] == plan_end
    assert np.array_equal(late.t, replay(landing_jump, feedback=LANDING_TRACKING, floor_shift=-0.02).t)


def test_a_torso_turned_by_the_plan_is_not_a_fall():
    from biped.mujoco.sim import Replay
    from biped.mujoco.verdict import FALL_PITCH, fallen

    n = 50
    q = np.zeros((n, 12))
    q[:, 11] = np.linspace(0.8, 0.0, n)  # the landing turns the torso 0.8 rad back to the held posture
    run = Replay(t=np.arange(n) * 1e-3, q=q, qd=np.zeros((n, 12)), torque=np.zeros((n, 3)), grf=np.zeros((n, 2)),
                 cop=np.zeros(n), foot_contact=np.ones(n, bool), other_contact=np.zeros(n, bool), plan_end=n - 1,
                 params=Parameters(), planned_torso=q[:, 11].copy())
    assert not fallen(run).any()
    off = run.planned_torso.copy()
    off[30:] += FALL_PITCH * 1.01  # the torso 0.5 rad off the plan's from sample 30 on
    assert np.flatnonzero(fallen(Replay(**{**run.__dict__, "planned_torso": off})))[0] == 30
    # without the plan's angles, the fall is measured from the torso when the hold began (the old rule)
    assert fallen(Replay(**{**run.__dict__, "planned_torso": None}))[0]


def test_the_robot_weighs_itself_and_the_controller_puts_the_difference_on_the_torso(landing_jump):
    from biped.mujoco.weighing import estimated_parameters, weigh
    from biped.mujoco.mjcf import build, generalized
    from biped.mujoco.sim import static_torques

    p = landing_jump.params
    posture = generalized(landing_jump.q[-1])[0]  # the landing's rest: the CoM over the foot
    guess = static_torques(build(p), posture)  # the controller's model's torques, not the world's
    for factor in (0.9, 1.0, 1.1):
        world = p.replace(m3=p.m3 * factor, I3=p.I3 * factor)
        mass = weigh(build(world), posture, guess)
        assert mass == pytest.approx(world.total_mass, abs=0.05)  # measured: within 0.03 kg
        model = estimated_parameters(p, mass)
        assert model.m3 == pytest.approx(world.m3, abs=0.05)
        assert model.I3 / model.m3 == pytest.approx(p.I3 / p.m3)  # a uniform bar: I3 = m3 l3^2 / 12
        assert (model.m0, model.m1, model.m2) == (p.m0, p.m1, p.m2)
    with pytest.raises(ValueError, match="legs alone weigh"):
        estimated_parameters(p, p.total_mass - p.m3)


def test_the_capture_offset_is_the_pendulums_resting_point():
    from biped.model.kinematics import body_coordinates, body_velocities, centre_of_mass
    from biped.mujoco.balance import capture_offset

    p = Parameters()
    theta, rates = np.array([1.2, 2.0, 1.4]), np.array([0.3, -0.5, 0.2])
    foot = np.array([0.4, 0.0])
    q = body_coordinates(theta, foot, p)[0]
    still = capture_offset(q, np.zeros(12), p)
    com = centre_of_mass(q, p)[0]
    assert still == pytest.approx(com[0] - foot[0], abs=1e-12)  # at rest: the CoM's offset itself
    qd = body_velocities(theta, rates, np.zeros(2), p)[0]
    v = centre_of_mass(qd, p)[0]
    omega = np.sqrt(p.g / (com[1] - foot[1]))
    assert capture_offset(q, qd, p) == pytest.approx(still + v[0] / omega, abs=1e-12)
    # translation invariant: the foot moved, the same offset
    moved = body_coordinates(theta, foot + [1.0, 0.0], p)[0]
    assert capture_offset(moved, qd, p) == pytest.approx(capture_offset(q, qd, p), abs=1e-12)
    # a plan's samples at once (the closed loop's reference), as one by one
    both = capture_offset(np.stack([q, moved]), np.stack([np.zeros(12), qd]), p)
    assert both.shape == (2,) and both[0] == pytest.approx(still) and both[1] == pytest.approx(capture_offset(q, qd, p))


def test_the_closed_loop_weighs_a_heavy_torso_and_flies_with_the_angular_momentum_it_measured(landing_jump):
    from biped.model.momentum import centroidal_angular_momentum
    from biped.mujoco.closed_loop import closed_loop_landing

    plan = LandingPlan(touchdown_height=0.5, drop=0.25, rest_tolerance=1e-4)
    # a torso 10 % lighter than the plan's: without the weighing, the measured angular momentum and the
    # balance term this jump falls (the closed loop of the re-plans alone, measured)
    landed, info = closed_loop_landing(landing_jump, plan, torque_limit=[80.0, 600.0, 400.0], torso_mass_factor=0.9)
    assert info["weighed_mass"] == pytest.approx(landing_jump.params.total_mass - 0.1 * landing_jump.params.m3, abs=0.05)
    assert info["takeoff_replan"] and np.isfinite(info["takeoff_angular_momentum"])
    run = landed.run  # MuJoCo's flight conserves H_cm (of the world's masses): what the re-plan kept
    flying = np.flatnonzero(~run.foot_contact)
    flying = flying[(flying > flying[0] + 5) & (flying < landed.touchdown - 5)]
    H = centroidal_angular_momentum(run.q[flying], run.qd[flying], run.params)
    assert np.ptp(H) < 0.05 * max(1.0, np.max(np.abs(H)))
    assert abs(info["takeoff_angular_momentum"] - np.mean(H)) < 0.1  # kg m^2/s; the weighed model's estimate
    assert landed.stands


def test_the_foot_placement_keeps_the_ankle_where_the_plan_has_it_seen_from_the_com():
    """placement_reference: with the torso where the plan has it, the plan's own reference; with the torso
    turned, shank and thigh angles that put the ankle at the plan's place against the CoM, the knee bent
    the same way."""
    from biped.model.kinematics import com_offset
    from biped.mujoco.placement import placement_reference

    p = Parameters.configuration(1)
    plan = np.array([0.3, 0.4, 0.05, 1.1, 1.2, -0.7])  # MuJoCo's qpos: foot x, y, pitch, ankle, knee, hip
    assert np.allclose(placement_reference(plan, plan, p), plan, atol=1e-12)
    for turn in (-0.15, 0.1):
        now = plan.copy()
        now[5] += turn  # the torso turned by `turn`, the other joints as planned
        out = placement_reference(plan, now, p)
        phi_plan, phi_out = np.cumsum(plan[2:6]), np.cumsum(out[2:6])
        phi_out[3] = np.cumsum(now[2:6])[3]  # the torso stays where it is
        assert np.allclose(com_offset(phi_out[1:], p), com_offset(phi_plan[1:], p), atol=1e-12)
        assert abs(phi_out[3] - phi_plan[3] - turn) < 1e-12 and np.sign(out[4]) == np.sign(plan[4])
        assert np.allclose(out[:3], plan[:3])  # the foot's references unchanged
    unreachable = plan.copy()
    unreachable[4] = 0.0  # the leg straight: the arm cannot reach farther when the torso turns away
    now = unreachable.copy()
    now[5] += np.pi
    assert np.allclose(placement_reference(unreachable, now, p), unreachable)


def test_the_ground_reference_puts_the_ankle_at_the_plans_height_above_the_floor():
    """placement_reference with ``rise``: the CoM over the ankle ``rise`` m higher than the plan's, its
    horizontal offset and the foot's references the plan's; ground_rise is the CoM's height error, bounded
    by GROUND_RISE; rise 0 is the reference without it, bit for bit."""
    from biped.mujoco.placement import GROUND_RISE, com_over_ankle, ground_rise, placement_reference

    p = Parameters.configuration(1)
    plan = np.array([0.3, 0.4, 0.05, 1.1, 1.2, -0.7])  # MuJoCo's qpos: foot x, y, pitch, ankle, knee, hip
    now = plan.copy()
    now[5] += 0.1  # the torso turned
    assert np.array_equal(placement_reference(plan, now, p, 0.0), placement_reference(plan, now, p))
    for rise in (-0.03, 0.02):
        out = placement_reference(plan, now, p, rise)
        target = com_over_ankle(plan, np.zeros(6), p)[0] + np.array([0.0, rise])
        assert np.allclose(com_over_ankle(out, np.zeros(6), p)[0], target, atol=1e-12)
        assert np.allclose(out[:3], plan[:3]) and np.sum(out[2:6]) == pytest.approx(np.sum(now[2:6]), abs=1e-12)
    assert ground_rise(0.70, 0.72) == pytest.approx(-0.02, abs=1e-15)
    assert ground_rise(0.60, 0.72) == -GROUND_RISE and ground_rise(0.80, 0.72) == GROUND_RISE


def test_the_ground_reference_brings_the_foot_down_on_the_plans_touchdown(landing_jump):
    """A torso 10 % heavier or lighter flies lower or higher than the plan: with the foot placed under the
    CoM alone it meets the floor off the (scaled) plan's touchdown, moving at more than 1 m/s; with
    ``ground_reference`` it comes down slower (0.9), and for the heavier torso within 2 ms of the scaled
    plan's touchdown at under 0.2 m/s."""
    from biped.mujoco.closed_loop import ClosedLoopOptions, closed_loop_landing

    j = landing_jump
    speed = {}
    for factor in (0.9, 1.1):
        for ground in (False, True):
            landed, info = closed_loop_landing(j, None, torque_limit=[80.0, 600.0, 400.0], hold_time=0.3,
                                               options=ClosedLoopOptions(ground_reference=ground),
                                               torso_mass_factor=factor)
            run, k = landed.run, landed.window.start
            off, td = j.t[j.takeoff_index], j.t[j.touchdown_index]
            planned = off + info["flight_time_scale"] * (td - off)
            speed[factor, ground] = (abs(run.qd[k - 1, 1]), abs(run.t[k] - planned))
    assert speed[0.9, False][0] > 1.0 and speed[1.1, False][0] > 1.0
    assert speed[0.9, True][0] < 0.8 * speed[0.9, False][0]
    assert speed[1.1, True][0] < 0.2 and speed[1.1, True][1] <= 0.002 < speed[1.1, False][1]


def test_without_a_plan_the_closed_loop_keeps_the_plans_clock(landing_jump):
    """A jump with no landing plan to re-plan by (the collocation optimum's case): nothing is re-planned,
    the robot weighs itself, and an early touchdown (the landing floor 1 cm higher) keeps the plan's
    clock: every sample up to the plan's end is one of the plan's times. It stands, as measured."""
    from biped.mujoco.closed_loop import closed_loop_landing

    for shift in (0.0, 0.01):
        landed, info = closed_loop_landing(landing_jump, None, torque_limit=[80.0, 600.0, 400.0],
                                           floor_shift=shift, rescale_flight=False)
        assert not info["takeoff_replan"] and not info["touchdown_replan"] and info["replan_error"] is None
        assert info["flight_time_scale"] is None
        assert abs(info["weighed_mass"] - landing_jump.params.total_mass) < 0.05
        run = landed.run
        assert np.allclose(run.t[:run.plan_end + 1], landing_jump.t[:run.plan_end + 1], rtol=0, atol=1e-9)
        assert landed.stands
    assert run.t[landed.touchdown] < landing_jump.t[landing_jump.touchdown_index] - 0.01  # early, by the floor
    campaign = cp.campaign(landing_jump, 1, closed_loop=True)
    assert "replan" in campaign[0] and not campaign[0]["replan"]["takeoff_replan"]


def test_the_flight_time_scale_is_the_ballistic_coms_descent_over_the_plans():
    """flight_time_scale: 1 for the plan's own takeoff state (its CoM is ballistic in flight); with every
    link's vertical rate lowered by dv, the ballistic time to the plan's touchdown CoM height over the
    plan's flight time, (vy + sqrt(vy^2 + 2 g (y - y_td))) / g / T; bounded by 1 +- MAX_FLIGHT_RESCALE;
    1 where the CoM would never be at that height."""
    from biped.model.kinematics import Y, centre_of_mass
    from biped.mujoco.placement import MAX_FLIGHT_RESCALE, flight_time_scale

    r = simulate(Parameters.configuration(1))
    p, k = r.params, r.takeoff_index
    q, qd = r.q[k], r.qd[k]
    T = r.t[r.touchdown_index] - r.t[k]
    assert abs(flight_time_scale(q, qd, r, p) - 1) < 1e-3
    y, y_td = centre_of_mass(q, p)[0, 1], centre_of_mass(r.q[r.touchdown_index], p)[0, 1]
    vy = centre_of_mass(qd, p)[0, 1]
    for dv in (-0.05, 0.1):
        slower = qd.copy()
        slower[Y] -= dv
        expected = (vy - dv + np.sqrt((vy - dv) ** 2 + 2 * p.g * (y - y_td))) / p.g / T
        assert abs(expected - 1) < MAX_FLIGHT_RESCALE and np.sign(1 - expected) == np.sign(dv)
        assert flight_time_scale(q, slower, r, p) == pytest.approx(expected, rel=1e-12)
    much = qd.copy()
    much[Y] -= 10.0
    assert flight_time_scale(q, much, r, p) == pytest.approx(1 - MAX_FLIGHT_RESCALE)
    low = q.copy()
    low[Y] -= 2.0  # the CoM far below the touchdown height, at the same upward speed: never up there
    assert flight_time_scale(low, qd * 0, r, p) == 1.0


def test_the_rescaled_flight_keeps_the_stance_and_shifts_the_landing_whole(landing_jump):
    """rescaled_flight: the stance's samples unchanged; the flight's times scaled from takeoff, its rates
    over the scale; the landing's samples shifted by the flight's change, their spacing and values kept;
    scale 1 changes nothing."""
    from biped.engine.trajectory import FLIGHT, LANDING
    from biped.mujoco.placement import rescaled_flight
    from biped.mujoco.plan import plan_arrays

    arrays = plan_arrays(landing_jump)
    t, qpos, qvel, tau, phase, xi = arrays
    takeoff = float(landing_jump.t[landing_jump.takeoff_index])
    for a, b in zip(rescaled_flight(arrays, takeoff, 1.0), arrays):
        assert np.array_equal(a, b)
    scale = 0.9
    t2, qpos2, qvel2, tau2, phase2, xi2 = rescaled_flight(arrays, takeoff, scale)
    before, flight, landing = t <= takeoff, (phase == FLIGHT) & (t > takeoff), phase == LANDING
    assert np.array_equal(t2[before], t[before]) and np.array_equal(qvel2[before], qvel[before])
    assert np.allclose(t2[flight] - takeoff, scale * (t[flight] - takeoff), rtol=0, atol=1e-12)
    assert np.allclose(qvel2[flight], qvel[flight] / scale)
    end = float(np.max(t[phase == FLIGHT]))
    assert np.allclose(t2[landing] - t[landing], (scale - 1) * (end - takeoff), rtol=0, atol=1e-12)
    assert np.all(np.diff(t2) > 0)
    for a, b in ((qpos2, qpos), (tau2, tau), (phase2, phase), (xi2, xi)):
        assert np.array_equal(a, b)
    assert np.array_equal(qvel2[landing], qvel[landing])


def test_without_a_plan_the_closed_loop_scales_the_flights_clock_and_stands(landing_jump):
    """With the flight's clock scaled (the default without a plan): the samples to takeoff are the plan's,
    the flight's are on the clock scaled by the measured takeoff's flight_time_scale, and the robot stands."""
    from biped.engine.trajectory import FLIGHT
    from biped.mujoco.closed_loop import closed_loop_landing
    from biped.mujoco.placement import MAX_FLIGHT_RESCALE

    landed, info = closed_loop_landing(landing_jump, None, torque_limit=[80.0, 600.0, 400.0])
    scale = info["flight_time_scale"]
    assert scale is not None and abs(scale - 1) <= MAX_FLIGHT_RESCALE
    run, r = landed.run, landing_jump
    k = r.takeoff_index
    assert np.allclose(run.t[:k + 1], r.t[:k + 1], rtol=0, atol=1e-9)
    flight = np.flatnonzero(r.phase == FLIGHT)
    flight = flight[r.t[flight] < r.t[k] + 0.5 * (r.t[r.touchdown_index] - r.t[k])]  # before any touchdown
    assert np.allclose(run.t[flight], r.t[k] + scale * (r.t[flight] - r.t[k]), rtol=0, atol=1e-9)
    assert landed.stands


def test_the_capture_offset_is_measured_from_the_soles_centre_on_a_general_body():
    """On the lumped H1 (its ankle 0.07 m above the sole, 0.0525 m behind its centre), at rest in its crouch
    with the sole's centre at x = 1: the CoM's offset from the sole's centre (0 for H1_CROUCH, to 1e-12 m)."""
    from biped.model.kinematics import body_coordinates, centre_of_mass, stance_ankle
    from biped.mujoco.balance import capture_offset
    from biped.robots.registry import crouch_com_offset, robot_parameters

    p = robot_parameters("h1")
    ankle = np.add(stance_ankle(p), (1.0, 0.0))
    q = body_coordinates(np.array(p.initial_angles), ankle, p)[0]
    still = capture_offset(q, np.zeros(12), p)
    assert still == pytest.approx(centre_of_mass(q, p)[0, 0] - 1.0, abs=1e-12)
    assert still == pytest.approx(crouch_com_offset(p), abs=1e-12) and abs(still) < 1e-12


def test_the_ankle_torque_bound_is_the_moment_of_a_centre_of_pressure_inside_the_foot():
    """ankle_torque_bound: R_y (l0 / 2 - margin), zero for a floor that does not push, and a margin
    outside [0, l0 / 2) refused by name."""
    from biped.mujoco.balance import COP_MARGIN, ankle_torque_bound

    p = Parameters.configuration(1)
    weight = p.total_mass * p.g
    assert ankle_torque_bound(weight, p) == pytest.approx(weight * (p.l0 / 2 - COP_MARGIN), rel=1e-15)
    assert ankle_torque_bound(2 * weight, p, 0.0) == pytest.approx(weight * p.l0, rel=1e-15)
    assert ankle_torque_bound(-5.0, p) == 0.0
    sole = p.replace(heel=0.035, toe=0.14)  # an ankle behind the sole's centre (the H1's): the heel's side binds
    assert ankle_torque_bound(weight, sole) == pytest.approx(weight * (0.035 - COP_MARGIN), rel=1e-15)
    with pytest.raises(ValueError, match="nearer end"):
        ankle_torque_bound(weight, sole, 0.04)
    for bad in (-0.01, p.l0 / 2, float("nan")):
        with pytest.raises(ValueError, match="margin"):
            ankle_torque_bound(weight, p, bad)


def test_with_the_foot_flat_the_closed_loop_holds_the_ankle_to_its_bound(landing_jump, monkeypatch):
    """Every landing and hold step with the foot flat on the floor asks ankle_torque_bound, and the ankle
    torque MuJoCo applies at that step is within what it returned (here a bound of 3 N m, well below
    what the landing asks for: each step it was asked, the ankle's torque is clipped to it)."""
    from biped.mujoco import closed_loop as cl

    free, _ = cl.closed_loop_landing(landing_jump, None, torque_limit=[80.0, 600.0, 400.0], hold_time=0.3,
                                     cop_margin=None)
    assert np.count_nonzero(np.abs(free.run.torque[free.touchdown:, 0]) > 3.0) > 100  # unbounded: it asks for more
    calls = []

    def small(vertical_force, params, margin=cl.COP_MARGIN):
        calls.append(vertical_force)
        return 3.0

    monkeypatch.setattr(cl, "ankle_torque_bound", small)
    landed, _ = cl.closed_loop_landing(landing_jump, None, torque_limit=[80.0, 600.0, 400.0], hold_time=0.3)
    after = np.abs(landed.run.torque[landed.touchdown:, 0])
    assert len(calls) > 100 and np.count_nonzero(after <= 3.0 + 1e-9) >= len(calls)


def test_the_closed_loops_stiffer_flight_ankle_keeps_the_foot_flatter(landing_jump):
    """CLOSED_LOOP_TRACKING is LANDING_TRACKING with the flight ankle (levelling the foot by its own pitch)
    five times stiffer: in the closed loop's flight the foot's largest pitch is under half what
    LANDING_TRACKING's gains leave (measured: a fifth), and the robot stands with either."""
    from biped.mujoco.closed_loop import closed_loop_landing
    from biped.mujoco.gains import CLOSED_LOOP_TRACKING

    assert CLOSED_LOOP_TRACKING.level_foot and CLOSED_LOOP_TRACKING.kp_support == LANDING_TRACKING.kp_support
    assert CLOSED_LOOP_TRACKING.kp_flight[1:] == LANDING_TRACKING.kp_flight[1:]
    pitch = []
    for gains in (LANDING_TRACKING, CLOSED_LOOP_TRACKING):
        landed, _ = closed_loop_landing(landing_jump, None, torque_limit=[80.0, 600.0, 400.0], hold_time=0.3,
                                        feedback=gains)
        run = landed.run
        flight = slice(int(np.searchsorted(run.t, landing_jump.t[landing_jump.takeoff_index])) + 1, landed.touchdown)
        pitch.append(float(np.max(np.abs(run.q[flight, 2]))))
        assert landed.stands
    assert 0 < pitch[1] < 0.5 * pitch[0]


def test_a_landings_peak_force_is_the_largest_window_mean_after_touchdown_in_weights(landing_jump):
    """Landing.peak_vertical_grf_mg: over the samples from touchdown on, the largest mean over the window
    (averaged_peak) in the replayed robot's weights; at most the raw peak, at least the plain mean, and
    a window of zero gives the raw peak."""
    from biped.analysis.checks import averaged_peak
    from biped.mujoco.closed_loop import closed_loop_landing

    landed, _ = closed_loop_landing(landing_jump, None, torque_limit=[80.0, 600.0, 400.0], hold_time=0.3)
    run, w = landed.run, landed.window
    weight = run.params.total_mass * run.params.g
    peak = landed.peak_vertical_grf_mg(0.005)
    assert peak == pytest.approx(averaged_peak(run.t[w], run.grf[w, 1], 0.005) / weight, rel=1e-12)
    assert np.mean(run.grf[w, 1]) / weight <= peak <= np.max(run.grf[w, 1]) / weight
    assert landed.peak_vertical_grf_mg(0.0) == pytest.approx(np.max(run.grf[w, 1]) / weight, rel=1e-12)


def test_the_soft_landings_parts_are_what_their_docstrings_say(landing_jump):
    """soft_landing: the contact gains' schedule (kp x s, kd x sqrt s, s from the factor to 1), the
    admittance's drop driven by the force above its limit only, the drop of a foot that touched early, the
    approach's lift, and lowered_reference putting the CoM that much lower over the ankle."""
    from biped.mujoco.closed_loop import ClosedLoopOptions
    from biped.mujoco.gains import CLOSED_LOOP_TRACKING as G
    from biped.mujoco.placement import com_over_ankle, lowered_reference
    from biped.mujoco.plan import plan_arrays
    from biped.mujoco.soft_landing import Admittance, approach_lift, contact_gains, touched_drop

    soft = contact_gains(G, 0.25, 0.0, 0.1)
    assert np.allclose(soft.kp_support, np.array(G.kp_support) * 0.25) and np.allclose(soft.kd_support, np.array(G.kd_support) * 0.5)
    assert soft.kp_flight[0] == G.kp_flight[0] and soft.kp_flight[1] == G.kp_flight[1] * 0.25  # the foot's levelling kept
    assert np.allclose(contact_gains(G, 0.25, 0.05, 0.1).kp_support, np.array(G.kp_support) * 0.625)
    assert contact_gains(G, 0.25, 0.2, 0.1) is G and contact_gains(G, 1.0, 0.0, 0.1) is G
    a = Admittance(1000.0, 30.0, 10.0)
    assert a(900.0, 1e-3) == (0.0, 0.0)  # below the limit: nothing
    drop, rate = a(1300.0, 1e-3)
    assert rate == pytest.approx(300.0 / 30.0 * 1e-3) and drop == pytest.approx(rate * 1e-3)
    for bad in ({"force_limit": 0.5}, {"contact_stiffness": 0.0}, {"contact_time": -1.0}, {"admittance_frequency": 0.0},
                {"approach_speed": -0.3}, {"contact_return": np.nan}):
        with pytest.raises(ValueError, match=next(iter(bad))):
            ClosedLoopOptions(**bad)
    from biped.mujoco.closed_loop import closed_loop_landing

    with pytest.raises(TypeError, match="floor_shfit"):  # a misspelled perturbation or option is refused by name
        closed_loop_landing(landing_jump, None, floor_shfit=0.01)
    arrays = plan_arrays(landing_jump)
    end = float(landing_jump.t[landing_jump.touchdown_index])
    before = end - 0.02
    h = float(np.interp(before, arrays[0], arrays[1][:, 1]))
    assert touched_drop(arrays, h, before, 8.0)[0] == pytest.approx(0.0, abs=1e-12)  # it touched just now
    assert touched_drop(arrays, h, end, 8.0)[0] == pytest.approx(h - arrays[1][landing_jump.touchdown_index, 1])
    reached = h - arrays[1][landing_jump.touchdown_index, 1]  # returned to the plan, critically damped
    assert touched_drop(arrays, h, end + 1.0, 8.0)[0] == pytest.approx(reached * 9.0 * np.exp(-8.0), rel=1e-9)
    lift, _ = approach_lift(arrays, end - 1e-3, 0.3)
    assert lift == pytest.approx(max(0.0, 0.3e-3 - float(np.interp(end - 1e-3, arrays[0], arrays[1][:, 1]))), abs=1e-12)
    assert approach_lift(arrays, end + 0.01, 0.3) == (0.0, 0.0)
    p = landing_jump.params
    reference = arrays[1][landing_jump.touchdown_index + 5]
    for drop in (0.0, 0.01, -0.005):
        low = lowered_reference(reference, drop, p)
        shift = com_over_ankle(low, np.zeros(6), p)[0] - com_over_ankle(reference, np.zeros(6), p)[0]
        assert np.allclose(shift, [0.0, -drop], atol=1e-12)
        assert np.sum(low[2:6]) == pytest.approx(np.sum(reference[2:6]), abs=1e-12) and low[2] == reference[2]
