import numpy as np
import pytest

from biped.analysis.limits import PRESETS
from biped.engine.jump import simulate
from biped.engine.landing import LandingPlan
from biped.model.parameters import Parameters
from biped.mujoco import campaign as cp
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
    limit = np.array([PRESETS["h1"].ankle_torque, 200.0, 150.0])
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
    assert set(record) >= {"seed", "perturbation", "stands", "peak_vertical_grf_mg", "peak_torque"}
    assert record["perturbation"] == cp.perturbation(3) and isinstance(record["stands"], bool)
    assert np.isfinite(record["peak_vertical_grf_mg"]) and record["peak_vertical_grf_mg"] > 0
    h1 = PRESETS["h1"]
    assert record["peak_torque"]["knee"] <= h1.knee_torque * (1 + 1e-9)


def test_closed_loop_replans_and_stands_nominally(landing_jump):
    from biped.mujoco.closed_loop import closed_loop_landing

    plan = LandingPlan(touchdown_height=0.5, drop=0.25, rest_tolerance=1e-4)
    landed, info = closed_loop_landing(landing_jump, plan, torque_limit=[80.0, 600.0, 400.0])
    assert info["takeoff_replan"] and info["touchdown_replan"] and info["replan_error"] is None
    # the re-planned landing puts the foot where the plan did, to the tracking error
    assert abs(info["foot_x"] - landing_jump.q[landing_jump.touchdown_index, 0]) < 0.01
    assert landed.stands and landed.run.diverged_at is None
    record = cp.trial(landing_jump, 0, plan=plan)
    assert "replan" in record and isinstance(record["stands"], bool)
