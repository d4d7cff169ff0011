import dataclasses
import math

import numpy as np
import pytest

from biped.analysis.checks import CheckLimits, averaged_peak, check_jump, evaluate, joint_flexion, summary
from biped.analysis.limits import PRESETS, preset, scaled

from conftest import jump


def test_paper_profile_pushes_at_takeoff_zero_force_does_not(case):
    r = jump(case)
    checks = check_jump(r)
    mg = r.params.total_mass * r.params.g
    if r.params.profile == "paper":
        assert checks["takeoff_vertical_grf"] == pytest.approx(2 * mg, rel=1e-9)
        assert checks["takeoff_force_continuous"] is False
    else:
        assert abs(checks["takeoff_vertical_grf"]) < 1e-6 * mg
        assert checks["takeoff_force_continuous"] is True


def test_required_friction_is_the_com_direction(case):
    # eq. (13): the reaction points from the foot centre to the CoM, so |R_x| / R_y = |x_cm| / y_cm
    r = jump(case)
    s = r.stance & (r.grf[:, 1] > 1.0)
    assert summary(r)["required_friction"] == pytest.approx(np.max(np.abs(r.com[s, 0]) / r.com[s, 1]), rel=1e-9)


def test_paper_jumps_pass_the_ground_checks_not_the_actuators(case):
    checks = check_jump(jump(case))
    assert checks["zmp_inside_support"] and checks["grf_ok"]
    # the paper's posture folds the torso onto the thigh (hip flexion pi): beyond h1's 2.5 rad, within the
    # geometric preset's pi
    assert checks["hip_max_flexion"] == pytest.approx(math.pi, abs=1e-9) and not checks["joint_limits_ok"]
    assert check_jump(jump(case), PRESETS["geometric"])["joint_limits_ok"]
    assert checks["unilateral_contact"] and checks["friction_ok"] and checks["above_ground"]
    # the knee turns faster than a Unitree H1's (14 rad/s): the actuator check, and so ok, fails
    assert checks["peak_speed_knee"] > CheckLimits().knee_speed and not checks["speed_ok"] and not checks["ok"]
    assert checks["torque_ok"]  # peaks 165-230 N m against 600 (knee) and 400 (hip)
    assert checks["min_point_height"] >= -1e-9
    assert set(checks) >= {"takeoff_vertical_grf", "min_vertical_grf", "required_friction", "zmp_inside_support",
                           "min_point_height", "joint_limits_ok", "ok"}


def test_failed_checks_are_flagged():
    r = jump("config1-paper")
    strict = CheckLimits(mu=0.1, hip_max=2.0)
    checks = check_jump(r, strict)
    assert not checks["friction_ok"] and not checks["joint_limits_ok"] and not checks["ok"]
    extremes = summary(r)
    extremes["min_vertical_grf"] = -5.0
    extremes["min_point_height"] = -0.01
    flags = evaluate(extremes, r.params.l0, r.params.total_mass * r.params.g)
    assert not flags["unilateral_contact"] and not flags["above_ground"] and not flags["ok"]


def test_flexion_is_continuous_and_zero_when_straight():
    q = np.zeros((4, 12))
    q[:, [5, 8, 11]] = [[1.0, 1.0, 1.0], [1.0, 1.0 + math.pi - 0.01, 1.0], [1.0, 1.0 + math.pi + 0.01, 1.0],
                        [1.0, 1.0 + math.pi + 0.02, 1.0]]
    flexion = joint_flexion(q)
    assert flexion[0, 0] == 0.0 and flexion[0, 1] == 0.0
    assert np.all(np.abs(np.diff(flexion[1:, 0])) < 0.05)  # no 2 pi jump across the fold


def test_limits_are_checked():
    with pytest.raises(ValueError, match="mu"):
        CheckLimits(mu=0.0)
    with pytest.raises(ValueError, match="knee_max"):
        CheckLimits(knee_max=math.nan)


def test_actuator_checks_compare_inverse_dynamics_with_the_limits():
    from biped.analysis.inverse_dynamics import joint_loads
    r = jump("config1-paper")
    loads = joint_loads(r)
    checks = check_jump(r)
    assert checks["peak_torque_hip"] == pytest.approx(np.max(np.abs(loads.torque[:, 2])), rel=1e-12)
    assert checks["peak_power_knee"] == pytest.approx(np.max(np.abs(loads.power[:, 1])), rel=1e-12)
    assert checks["peak_speed_knee"] == pytest.approx(np.max(np.abs(r.qd[:, 8] - r.qd[:, 5])), rel=1e-12)
    generous = dataclasses.replace(PRESETS["geometric"], **{f"{j}_{k}": 1e6 for j in ("ankle", "knee", "hip")
                                                            for k in ("torque", "speed", "power")})
    assert check_jump(r, generous)["actuators_ok"] and check_jump(r, generous)["ok"]
    tight = CheckLimits(hip_torque=200.0)  # one H1 hip: the paper's 230 N m is beyond it
    assert not check_jump(r, tight)["torque_ok"]
    with pytest.raises(ValueError, match="knee_torque"):
        CheckLimits(knee_torque=0.0)
    # a summary without inverse dynamics (the batched engine's) leaves the actuator checks out
    assert "actuators_ok" not in evaluate(summary(r), r.params.l0, r.params.total_mass * r.params.g)


def test_presets_hold_the_h1_numbers_and_the_default_is_h1():
    h1 = PRESETS["h1"]
    assert CheckLimits() == h1 == preset("h1")
    assert (h1.ankle_torque, h1.knee_torque, h1.hip_torque) == (80.0, 600.0, 400.0)  # two H1 legs
    assert (h1.ankle_speed, h1.knee_speed, h1.hip_speed) == (9.0, 14.0, 23.0)
    assert (h1.ankle_power, h1.knee_power, h1.hip_power) == (180.0, 2100.0, 2300.0)
    assert (h1.knee_max, h1.hip_max, h1.max_grf, h1.grf_window) == (2.05, 2.5, 3.5, 0.005)
    with pytest.raises(ValueError, match="unknown preset 'h2'"):
        preset("h2")
    double = scaled(h1, 2.0)
    assert double.hip_torque == 800.0 and double.knee_power == 4200.0 and double.knee_speed == 14.0
    with pytest.raises(ValueError, match="factor"):
        scaled(h1, 0.0)
    with pytest.raises(ValueError, match="grf_window"):
        CheckLimits(grf_window=-1.0)


def test_averaged_peak_of_a_spike_and_of_a_plateau():
    t = np.linspace(0.0, 0.1, 101)  # 1 ms samples
    spike = np.where(np.abs(t - 0.05) < 1e-9, 1000.0, 0.0)  # a triangle of 2 ms base
    area = np.trapezoid(spike, t)
    assert averaged_peak(t, spike, 0.005) == pytest.approx(area / 0.005, rel=1e-12)  # the whole spike in a window
    assert averaged_peak(t, spike, 0.0) == 1000.0
    plateau = np.where((t > 0.02) & (t < 0.08), 500.0, 0.0)
    assert averaged_peak(t, plateau, 0.005) == pytest.approx(500.0, rel=1e-12)
    ramp = t * 1000.0  # the mean over the last 5 ms of a line is its value 2.5 ms before the end
    assert averaged_peak(t, ramp, 0.005) == pytest.approx(97.5, rel=1e-12)


def test_landing_force_is_judged_on_the_averaged_peak():
    r = jump("config1-paper")
    mg = r.params.total_mass * r.params.g
    checks = check_jump(r)
    # the paper's stance: 3 m g (eq. 12, yddot = 2 g), within h1's 3.5 m g
    assert checks["max_vertical_grf_averaged"] == pytest.approx(3 * mg, rel=1e-6) and checks["grf_ok"]
    assert not check_jump(r, CheckLimits(max_grf=2.9))["grf_ok"]
