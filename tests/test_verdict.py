"""The safety verdict (biped/mujoco/verdict.py's safety): stands, lands within the preset's force, no joint
at its torque limit for long, each with its margin; and verdicts that do not flip on a plan perturbed by 1e-6."""

import numpy as np
import pytest

from biped.analysis.limits import PRESETS
from biped.engine.jump import simulate
from biped.engine.landing import LandingPlan
from biped.model.parameters import Parameters
from biped.mujoco import campaign as cp
from biped.mujoco.sim import Replay
from biped.mujoco.verdict import FALL_PITCH, SATURATION_TIME, Landing, longest_saturation, safety


def _standing_run(n=400, dt=1e-3, force_mg=1.0, saturated=()):
    """A robot at rest over its foot from touchdown (sample 0) on: the floor carries ``force_mg`` weights,
    and the knee is at the h1 limit over the samples ``saturated``."""
    p = Parameters.configuration(1)
    q = np.zeros((n, 12))
    q[:, 11] = 1.4
    torque = np.zeros((n, 3))
    torque[list(saturated), 1] = -PRESETS["paper_scale"].knee_torque
    grf = np.zeros((n, 2))
    grf[:, 1] = force_mg * p.total_mass * p.g
    run = Replay(t=np.arange(n) * dt, q=q, qd=np.zeros((n, 12)), torque=torque, grf=grf, cop=np.zeros(n),
                 foot_contact=np.ones(n, bool), other_contact=np.zeros(n, bool), plan_end=n // 2, params=p,
                 planned_torso=q[:, 11].copy())
    return Landing(run=run, touchdown=0, fall=None, stands=True)


def test_a_trial_is_safe_when_it_stands_lands_softly_and_saturates_briefly():
    h1 = PRESETS["paper_scale"]
    soft = safety(_standing_run(force_mg=1.0), h1)
    assert soft.safe and soft.stands and soft.landing_force == pytest.approx(1.0, rel=1e-12)
    assert soft.force_margin == pytest.approx(h1.max_grf - 1.0, rel=1e-12)
    assert soft.longest_saturation == 0.0 and soft.saturation_margin == SATURATION_TIME
    assert soft.tilt_margin == pytest.approx(FALL_PITCH) and soft.support_margin > 0
    hard = safety(_standing_run(force_mg=h1.max_grf * 1.01), h1)
    assert hard.stands and not hard.safe and hard.force_margin < 0
    # the knee at its limit for 10 samples of 1 ms: 10 ms, within the allowed time; for 30, beyond it
    brief = safety(_standing_run(saturated=range(100, 110)), h1)
    assert brief.longest_saturation == pytest.approx(0.010, abs=1e-12) and brief.safe
    long = safety(_standing_run(saturated=list(range(100, 110)) + list(range(120, 150))), h1)
    assert long.longest_saturation == pytest.approx(0.030, abs=1e-12) and not long.safe
    assert long.saturation_margin == pytest.approx(SATURATION_TIME - 0.030, abs=1e-12)
    fallen = _standing_run()
    assert not safety(Landing(run=fallen.run, touchdown=0, fall=5, stands=False), h1).safe
    record = long.record()
    assert set(record["margins"]) == {"support", "tilt", "force", "saturation"} and record["safe"] is False


def test_the_longest_saturation_is_the_longest_stretch_of_any_joint():
    landed = _standing_run(saturated=range(10, 15))
    run = landed.run
    limit = np.array([PRESETS["paper_scale"].ankle_torque, PRESETS["paper_scale"].knee_torque, PRESETS["paper_scale"].hip_torque])
    assert longest_saturation(run, limit) == pytest.approx(0.005, abs=1e-12)
    assert longest_saturation(run, limit * 1.01) == 0.0  # below every limit


def test_marginal_trials_count_neither_as_standing_nor_as_safe():
    records = [{"stands": True, "safe": True, "marginal": False}, {"stands": True, "safe": True, "marginal": True},
               {"stands": True, "safe": False}, {"stands": False, "safe": False, "marginal": True}]
    assert cp.count_standing(records) == 2 and cp.count_safe(records) == 1 and cp.count_marginal(records) == 2


@pytest.fixture(scope="module")
def landing_jump():
    p = Parameters.configuration(2, kappa_y=0.5, dt=2e-3)
    return simulate(p, landing=LandingPlan(touchdown_height=0.5, drop=0.25, rest_tolerance=1e-4), error_control=False)


def test_the_perturbed_plan_is_within_its_relative_size(landing_jump):
    plan = cp.perturbed_plan(landing_jump, 1e-6, seed=4)
    for name in ("q", "qd", "qdd"):
        a, b = getattr(plan, name), getattr(landing_jump, name)
        assert np.all(np.abs(a - b) <= 1e-6 * np.abs(b) * (1 + 1e-12)) and not np.array_equal(a, b)
    assert np.array_equal(plan.t, landing_jump.t) and np.array_equal(plan.phase, landing_jump.phase)
    with pytest.raises(ValueError, match="relative"):
        cp.perturbed_plan(landing_jump, -1.0)


@pytest.mark.slow  # two trials of the closed loop, each run twice: about 30 s
def test_no_trials_verdict_flips_on_the_plan_perturbed_by_1e_6(landing_jump):
    """The closed loop without a landing plan (the collocation optimum's controller), two seeded trials:
    each run again on the plan perturbed by 1e-6 (relative, every sample) keeps its stands and safe."""
    records = cp.campaign(landing_jump, 2, closed_loop=True, limits=PRESETS["paper_scale"], workers=1)
    for r in records:
        assert r["marginal"] is False
        assert (r["perturbed_plan"]["stands"], r["perturbed_plan"]["safe"]) == (r["stands"], r["safe"])
    assert cp.count_standing(records) == sum(r["stands"] for r in records)


def test_the_support_margin_is_measured_from_the_soles_centre_of_a_general_body():
    """The lumped H1's sole reaches 0.035 m behind and 0.14 m ahead of its ankle: the margin is half its
    0.175 m less the CoM's distance from the sole's centre, not from the foot's CoM."""
    from types import SimpleNamespace

    from biped.model.kinematics import foot_centre_offset
    from biped.mujoco.verdict import support_margin
    from biped.robots.registry import robot_parameters

    p = robot_parameters("h1")
    fx, _ = foot_centre_offset(p)
    for d in (-0.05, 0.0, 0.03, 0.1):
        q = np.zeros((1, 12))
        q[0, 0] = 0.3 + fx  # the foot's CoM with the sole centred at x = 0.3
        run = SimpleNamespace(params=p, q=q, com=np.array([[0.3 + d, 0.8]]))
        assert support_margin(run, 0) == pytest.approx((p.heel + p.toe) / 2 - abs(d), abs=1e-12)
    paper = SimpleNamespace(params=Parameters(), q=np.zeros((1, 12)), com=np.array([[0.04, 0.8]]))
    assert support_margin(paper, 0) == Parameters().l0 / 2 - 0.04
