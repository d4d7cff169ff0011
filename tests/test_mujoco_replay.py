"""The jump in MuJoCo: inverse dynamics, replays against the plan, and the landing judged by MuJoCo."""

import numpy as np
import pytest

from biped.mujoco import replay as mr
from biped.mujoco.plan import interpolate
from biped.mujoco.verdict import FALL_PITCH, REST_SPEED
from biped.analysis.inverse_dynamics import joint_loads

from conftest import jump


@pytest.fixture(scope="module")
def config1():
    return jump("config1-paper")


@pytest.mark.parametrize("case", ["config1-paper", "config2-zero-force"])
def test_mujoco_inverse_dynamics_equals_ours(case):
    """mj_inverse on our exact accelerations: joint torques to 1e-6 N m, the root's
    generalised force is our ground reaction (1e-6 N) and no moment about the ankle (ZMP there)."""
    trajectory = jump(case)
    ident = mr.inverse_dynamics(trajectory)
    assert ident.max_torque_error <= 1e-6
    assert ident.max_grf_error <= 1e-6
    assert np.max(np.abs(ident.ankle_moment)) <= 1e-6
    assert np.max(np.abs(joint_loads(trajectory).torque)) > 100  # not a comparison of zeros


def test_open_loop_replay_of_configuration_1_follows_the_plan(config1):
    """Our torques only: the CoM within 2 mm of the plan to touchdown, foot travel
    and touchdown as planned, friction used as planned, the centre of pressure at the ankle."""
    run = mr.replay(config1, hold_time=mr.SETTLE_TIME)
    c = mr.compare(run, config1)
    assert c["max_com_error"] <= 2e-3
    assert c["takeoff_time"] == pytest.approx(c["planned_takeoff_time"], abs=2e-3)
    assert c["touchdown_time"] == pytest.approx(c["planned_touchdown_time"], abs=5e-3)
    assert c["foot_horizontal_distance"] == pytest.approx(config1.foot_horizontal_distance, abs=2e-3)
    assert c["max_friction_used"] == pytest.approx(c["required_friction"], abs=0.01)
    assert c["max_cop_offset"] <= 2e-3
    assert not run.other_contact[: run.plan_end].any()
    assert -1e-5 < run.q[0, 1] < 0  # the foot starts pressed micrometres into the floor, carrying 3 m g


def test_open_loop_errors_shrink_with_the_time_step_no_order_dt_error_left(config1):
    """The replay's CoM error at takeoff does not grow with the step (a stale first RK4 stage, or a
    contact catching the robot, would make it proportional to dt)."""
    coarse = mr.compare(mr.replay(config1), config1)
    assert coarse["max_com_error"] <= 2e-3
    fine_jump = jump("config1-paper", dt=5e-4)
    fine = mr.compare(mr.replay(fine_jump), fine_jump)
    assert fine["max_com_error"] <= 1.5 * coarse["max_com_error"]


def test_the_papers_landing_falls_as_mujoco_shows(config1):
    """Holding the touchdown posture, the robot pitches forward and a link other than the foot hits the
    floor: read from MuJoCo's contacts and torso angle, not from any flag."""
    landed = mr.landing(config1, hold_time=1.0)
    run = landed.run
    assert not landed.stands and landed.fall is not None
    after = slice(landed.fall, None)
    assert run.other_contact[after].any()  # a link on the floor
    assert run.q[-1, 11] - run.q[run.plan_end, 11] < -FALL_PITCH  # pitched forward (clockwise)
    record = landed.record()
    assert 0 < record["fall_time"] < 1.0
    weight = run.params.total_mass * run.params.g
    assert record["peak_vertical_grf"] > 3 * weight
    assert set(record["peak_torque"]) == {"ankle", "knee", "hip"}


def test_a_delay_that_destabilises_the_controller_is_reported_not_a_nan(config1):
    run = mr.replay(config1, feedback=mr.TRACKING, delay=0.005)
    assert np.all(np.isfinite(run.q)) and np.all(np.isfinite(run.torque))
    c = mr.compare(run, config1)
    assert all(v is None or np.isfinite(v) for v in c.values())


def test_bad_arguments_are_refused(config1):
    with pytest.raises(ValueError, match="delay"):
        mr.replay(config1, delay=-1.0)


def test_recording_draws_the_mujoco_replay_beside_the_plan(config1, tmp_path):
    """/mujoco/<link> poses equal the replay's q (float32), the contact force arrow exists only while
    something touches the floor; the plan's /biped tree is unchanged."""
    from rerun.chunk import RrdReader

    from biped.model.kinematics import PHI, X, Y
    from biped.reports.recording import LINKS, write_recording
    from test_recording import temporal

    run = mr.replay(config1, hold_time=0.1)
    reader = RrdReader(write_recording(config1, tmp_path / "dynamics.rrd", replay=run))
    for i, link in enumerate(LINKS):
        rows = temporal(reader, f"/mujoco/{link}")
        assert np.array_equal(rows["step"], np.arange(len(run.t)))
        translation = np.array([r[0] for r in rows["Transform3D:translation"]])
        np.testing.assert_array_equal(translation[:, 0], run.q[:, X[i]].astype(np.float32))
        np.testing.assert_array_equal(translation[:, 1], run.q[:, Y[i]].astype(np.float32))
        angles = np.array([r[0]["angle"] for r in rows["Transform3D:rotation_axis_angle"]], dtype=np.float32)
        np.testing.assert_array_equal(angles, run.q[:, PHI[i]].astype(np.float32))
    arrows = temporal(reader, "/mujoco/contact_force")
    drawn = np.array([len(v) > 0 for v in arrows["Arrows3D:vectors"]])
    touching = np.linalg.norm(run.grf, axis=1) > 0
    assert np.array_equal(drawn, touching) and touching.any() and not touching.all()
    assert len(temporal(reader, "/biped/foot")["step"]) == len(config1.t)


def test_dynamics_record_has_the_issues_keys(config1):
    record = mr.dynamics_record(config1, landed=mr.landing(config1, hold_time=0.5))
    assert record["engine"] == {"name": "MuJoCo", "version": mr.mujoco.__version__}
    assert record["inverse_dynamics_error"] <= 1e-6
    for mode in ("open_loop", "tracking"):
        assert {"max_com_error", "touchdown_time", "foot_horizontal_distance"} <= set(record[mode])
        assert record[mode]["touchdown_time"] is not None
    assert {"stands", "fall_time", "peak_vertical_grf", "peak_torque"} <= set(record["landing"])


def _standing_still(phi1, config1, duration=0.2):
    """A Trajectory that only stands at rest in posture (phi1, pi/2, pi/2), foot on the floor."""
    from biped.model.kinematics import body_coordinates
    from biped.engine.trajectory import Trajectory

    params = config1.params
    n = int(round(duration / params.dt)) + 1  # the plan's own step, 1 ms
    t = np.linspace(0.0, duration, n)
    q = np.repeat(body_coordinates([[phi1, np.pi / 2, np.pi / 2]], (0.0, 0.0), params), n, axis=0)
    zeros = np.zeros_like(q)
    return Trajectory(t=t, q=q, qd=zeros, qdd=zeros.copy(), phase=np.zeros(n, np.int8), params=params,
                      gap=config1.gap)


def test_the_verdict_can_say_stands_and_falls(config1):
    """Positive and negative controls for the verdict: upright over the foot it stands (slightly leaning
    too, the CoM 2 cm ahead of the ankle); leaning with the CoM 0.18 m ahead, outside the foot, it falls."""
    upright = mr.landing(_standing_still(np.pi / 2, config1), hold_time=1.0)
    assert upright.stands and upright.fall is None and not upright.run.other_contact.any()
    assert mr.landing(_standing_still(np.pi / 2 - 0.05, config1), hold_time=1.0).stands
    leaning = mr.landing(_standing_still(np.pi / 2 - 0.4, config1), hold_time=1.5)
    assert not leaning.stands and leaning.fall is not None


def test_torques_across_a_phase_change_are_the_new_phases():
    """Between the last sample of one phase and the first of the next the interpolation extrapolates
    the new phase back (the value just after takeoff), linear inside a phase, the last value beyond."""
    t = np.array([0.0, 1.0, 2.0, 3.0, 4.0])
    values = np.array([[0.0], [1.0], [10.0], [11.0], [12.0]])  # phase 0 up to t = 1, then a jump
    phase = np.array([0, 0, 1, 1, 1])
    got = interpolate(t, values, phase, [0.5, 1.5, 2.5, 9.0])[:, 0]
    np.testing.assert_allclose(got, [0.5, 9.5, 10.5, 12.0])


@pytest.mark.parametrize("run", ["config1_landing", "config2_landing"])
def test_the_landing_aware_jump_stands_where_the_papers_falls(run, config1):
    """Notebook 3's landing runs (their own run files' parameters), replayed through their landing
    phase and then held: MuJoCo shows only the foot on the floor, the CoM at rest over the foot, the
    peak vertical force a few m g; the paper's jump, held at touchdown, falls."""
    import yaml

    from biped.engine.jump import simulate
    from biped.engine.landing import LandingPlan
    from biped.model.parameters import Parameters

    from conftest import ROOT

    values = yaml.safe_load((ROOT / "notebooks" / "runs" / "03_flight_and_jump" / f"{run}.yaml").read_text())
    plan = LandingPlan(**{k: values[k] for k in ("touchdown_height", "drop", "rise", "rise_time")})
    params = Parameters.configuration(values["config"], kappa_y=values["kappa_y"], kappa_x=values["kappa_x"])
    trajectory = simulate(params, landing=plan)
    assert 2 in set(trajectory.phase)
    landed = mr.landing(trajectory, hold_time=1.0)
    run_ = landed.run
    end = len(run_.t) - 1
    assert landed.stands and landed.fall is None
    assert not run_.other_contact.any() and run_.foot_contact[end]
    assert abs(run_.com[end, 0] - run_.q[end, 0]) <= params.l0 / 2
    assert np.linalg.norm(run_.com_velocity[end]) < REST_SPEED
    weight = params.total_mass * params.g
    assert landed.record()["peak_vertical_grf"] < 10 * weight
    assert not mr.landing(config1, hold_time=1.0).stands
