"""The 3D replay of planar plans on the untouched Menagerie H1 (biped.mujoco.h1_world, h1_replay, h1_verdict):
the world reads the planar state and the floor's contacts by body name, a small plan stands on the feet
alone with every torque inside ctrlrange, a limp robot is judged fallen with a named reason, and the model
files are the vendored ones before and after (docs/h1-replay.md)."""

import hashlib

import mujoco
import numpy as np
import pytest

from biped.model.kinematics import PHI
from biped.mujoco import h1_replay as hr
from biped.mujoco import h1_verdict as hv
from biped.mujoco.h1_world import H1World, run
from biped.robots import h1
from biped.robots.lump import lump

#: sha256 of the vendored files as committed (robots/README.md: unchanged from Menagerie).
MODEL_SHA256 = {"scene.xml": "7d8b24f1148af2f3c5cf32975dbd84d6ca3b726f2d308047f8c4e67ed3e6689d",
                "h1.xml": "bdc9924af79cec7a4fe70a864abec2f97b418d4e8a573683b8a3949f00382455"}


def model_hashes() -> dict:
    return {name: hashlib.sha256((h1.MJCF.parent / name).read_bytes()).hexdigest() for name in MODEL_SHA256}


@pytest.fixture(scope="module")
def world():
    assert model_hashes() == MODEL_SHA256
    return H1World(h1.MJCF, h1.MAPPING, lump(h1.MJCF, h1.MAPPING))


def replay(world, plan, gains=hr.H1Gains(), **options):
    t, q, tau = plan
    controller = hr.H1Replay(world, t, q, tau, gains=gains, **options)
    d = world.data()
    d.qpos[:] = world.pose(q[0, PHI])
    return controller, run(world, d, controller, start=controller.start)


@pytest.fixture(scope="module")
def standing(world):
    return replay(world, hr.standing_plan(world), settle=0.5)


def test_the_world_poses_the_h1_at_planar_angles_with_its_feet_on_the_floor(world):
    home = hr.home_angles(world)
    assert home == pytest.approx([0.0, np.pi / 2 - 0.4, np.pi / 2 + 0.4, np.pi / 2], abs=1e-12)
    d = world.data()
    for turn in ([0.0, 0.0, 0.0, 0.0], [0.0, -0.2, 0.1, -0.1], [0.1, -0.1, 0.3, 0.2]):
        phi = home + np.array(turn)
        d.qpos[:] = world.pose(phi, x=0.3)
        mujoco.mj_kinematics(world.model, d)
        angles, ankle = world.planar_angles(d)
        assert angles == pytest.approx(phi, abs=1e-9)
        assert world.lowest_foot_point(d) == pytest.approx(0.0, abs=1e-12)
        assert world.planar_state(d)[0] == pytest.approx(world.body.body_coordinates(phi, ankle)[0], abs=1e-12)


def test_the_planar_rates_are_the_planar_states_derivative(world):
    """qd of planar_state against a central difference of q along MuJoCo's own integration of qvel."""
    rng = np.random.default_rng(0)
    d = world.data()
    d.qpos[:] = world.pose(hr.home_angles(world) + [0.05, -0.1, 0.2, 0.1])
    d.qvel[:] = rng.normal(0.0, 0.5, world.model.nv)
    mujoco.mj_forward(world.model, d)
    qd = world.planar_state(d)[1]
    h, states = 1e-6, []
    for sign in (1, -1):
        e = world.data()
        e.qpos[:] = d.qpos
        mujoco.mj_integratePos(world.model, e.qpos, d.qvel, sign * h)
        mujoco.mj_kinematics(world.model, e)
        states.append(world.planar_state(e)[0])
    assert qd == pytest.approx((states[0] - states[1]) / (2 * h), abs=1e-6)


def test_the_h1_stands_through_a_small_plan_on_its_feet_alone(world, standing):
    controller, r = standing
    assert model_hashes() == MODEL_SHA256  # the run changed no file
    verdict = hv.judge(world, r)
    assert verdict.stood and verdict.why is None, verdict.why
    assert verdict.other_bodies == () and not any(r.others)
    on_plan = r.t >= 0
    assert np.all(r.feet[on_plan])  # both feet on the floor, read from the contacts by body name
    # at rest the floor carries the robot's weight, m g of the model's own mass (51.437 kg)
    assert world.mass == pytest.approx(51.437, abs=1e-9)
    assert np.mean(r.grf[on_plan, 2]) / world.weight == pytest.approx(1.0, abs=1e-3)
    assert r.grf[on_plan, 2] == pytest.approx(r.foot_force[on_plan].sum(axis=1), abs=1e-9)
    assert abs(verdict.pelvis_travel) < 0.01 and np.all(np.abs(verdict.feet_travel) < 0.01)
    assert verdict.landing_force_mg == pytest.approx(1.0, abs=0.01)
    # every applied torque inside its ctrlrange; the plan's small torques never reach it
    assert np.all(r.ctrl >= world.ctrlrange[:, 0]) and np.all(r.ctrl <= world.ctrlrange[:, 1])
    assert not any(verdict.saturation.values())
    assert np.max(np.abs(r.q[on_plan][:, PHI[3]] - r.planned_torso[on_plan])) < 0.05
    # the centre of pressure at the end lies on the soles, between the feet
    d = world.data()
    d.qpos[:], d.qvel[:], d.ctrl[:] = r.qpos[-1], r.qvel[-1], r.ctrl[-1]
    mujoco.mj_forward(world.model, d)
    seen = world.contacts(d)
    ankle_x = d.xanchor[world.leg_joints[0, 0], 0]
    assert seen.foot and seen.others == () and abs(seen.cop[1]) < 0.05
    assert ankle_x - world.body.heel < seen.cop[0] < ankle_x + world.body.toe


def test_torques_beyond_ctrlrange_are_clipped_and_timed(world):
    """A plan asking five times the static torques: every applied torque within ctrlrange, the ankles' time
    beyond their range counted by the verdict."""
    t, q, tau = hr.standing_plan(world)
    controller, r = replay(world, (t, q, 5 * tau), settle=0.0, until=0.05)
    assert np.all(np.abs(r.ctrl) <= world.ctrlrange[:, 1])
    assert np.any(np.abs(r.request) > world.ctrlrange[:, 1])
    saturated = hv.saturation_time(world, r)
    assert saturated["left_ankle"] > 0 and saturated["right_ankle"] > 0 and saturated["left_elbow"] == 0


def test_a_limp_h1_is_judged_fallen_with_a_named_reason(world):
    controller, r = replay(world, hr.standing_plan(world), gains=hr.LIMP, settle=0.0, until=1.5)
    verdict = hv.judge(world, r)
    assert not verdict.stood and verdict.fall_time is not None
    assert any(reason in verdict.why for reason in ("MIN_PELVIS_HEIGHT", "MAX_PITCH", "MAX_ROLL", "MAX_YAW",
                                                     "touched the floor")), verdict.why
    assert 0 < verdict.fall_time < 1.5
    assert set(verdict.other_bodies) <= {world.model.body(b).name for b in range(world.model.nbody)}
    assert verdict.other_bodies and not set(verdict.other_bodies) & {"left_ankle_link", "right_ankle_link"}


def test_a_short_run_is_not_judged_standing(world, standing):
    controller, r = standing
    cut = type(r)(**{**r.__dict__, **{k: getattr(r, k)[:600] for k in
                                       ("t", "qpos", "qvel", "q", "qd", "request", "ctrl", "grf", "feet",
                                        "foot_force", "others", "planned_torso")}})
    verdict = hv.judge(world, cut)
    assert not verdict.stood and "before STAND_TIME" in verdict.why


def test_bad_plans_and_gains_are_refused_by_name(world):
    t, q, tau = hr.standing_plan(world)
    with pytest.raises(ValueError, match="q .* and torque"):
        hr.H1Replay(world, t, q[:, :6], tau)
    with pytest.raises(ValueError, match="increasing"):
        hr.H1Replay(world, t[::-1], q, tau)
    with pytest.raises(ValueError, match="leg_kp"):
        hr.H1Gains(leg_kp=(1.0, -1.0, 1.0))
    with pytest.raises(ValueError, match="phi"):
        world.pose([0.0, 1.0, 2.0])


def test_the_h1_crouches_and_rises_on_its_feet(world):
    plan = hr.crouch_plan(world)
    controller, r = replay(world, plan)
    verdict = hv.judge(world, r)
    assert verdict.stood, verdict.why
    assert not any(verdict.saturation.values())
    on_plan = (r.t >= 0) & (r.t <= plan[0][-1])
    knees = world.qpos_of(world.leg_joints[:, 1])
    planned = np.interp(r.t[on_plan], plan[0], controller.angles[:, 1])
    assert np.max(np.abs(r.qpos[on_plan][:, knees] - planned[:, None])) < 0.05
    assert np.max(planned) - np.min(planned) == pytest.approx(0.3, abs=1e-3)


def test_the_h1_stands_with_its_commands_two_milliseconds_late(world):
    """The delay line of sim.run (the 3D campaign's actuation delay): the resting torques hold the start
    until the first command arrives, and the standing plan still stands."""
    t, q, tau = hr.standing_plan(world)
    controller = hr.H1Replay(world, t, q, tau, settle=0.5)
    d = world.data()
    d.qpos[:] = world.pose(q[0, PHI])
    r = run(world, d, controller, start=controller.start, delay=2e-3)
    assert r.ctrl[0] == pytest.approx(np.clip(controller.resting, world.ctrlrange[:, 0], world.ctrlrange[:, 1]))
    verdict = hv.judge(world, r)
    assert verdict.stood, verdict.why


def test_touchdown_follows_a_flight_not_a_foot_lifted_for_a_few_ms():
    """h1_verdict.touchdown_index: a 2 ms lift while the legs push (the feet 1 mm up) is no flight; the
    touchdown is the first contact after both feet are LIFT_HEIGHT over the floor; a flight that never ends
    has none."""
    from types import SimpleNamespace
    t = np.arange(0.0, 1.0, 0.001)
    feet = np.ones((len(t), 2), dtype=bool)
    clearance = np.zeros(len(t))
    feet[100:102], clearance[100:102] = False, 0.001  # 2 ms lift
    feet[300:500], clearance[310:490] = False, 0.05    # the flight, 0.2 s
    run = SimpleNamespace(t=t, feet=feet)
    assert hv.touchdown_index(run, 0, clearance) == 500
    assert hv.touchdown_index(run, 400, clearance) == 500  # judged from inside the flight
    grounded = np.ones((len(t), 2), dtype=bool)
    assert hv.touchdown_index(SimpleNamespace(t=t, feet=grounded), 0, np.zeros(len(t))) == 0
    short = feet.copy()
    short[300:500] = True
    low = np.where(np.arange(len(t)) < 200, clearance, 0.0)
    assert hv.touchdown_index(SimpleNamespace(t=t, feet=short), 0, low) == 0  # only the 2 ms lift: no flight
    endless = feet.copy()
    endless[300:] = False
    assert hv.touchdown_index(SimpleNamespace(t=t, feet=endless), 0, np.where(t > 0.31, 0.05, clearance)) is None
