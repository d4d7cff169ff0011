import dataclasses
import math

import numpy as np
import pytest

from biped.analysis.checks import (CheckLimits, ankle_angle, averaged_peak, check_jump, evaluate, joint_flexion,
                                   summary)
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
    # the paper's posture folds the torso onto the thigh (hip flexion pi): beyond paper_scale's 2.5 rad, within
    # the geometric preset's pi
    assert checks["hip_max_flexion"] == pytest.approx(math.pi, abs=1e-9) and not checks["joint_limits_ok"]
    assert check_jump(jump(case), PRESETS["geometric"])["joint_limits_ok"]
    assert checks["unilateral_contact"] and checks["friction_ok"] and checks["above_ground"]
    # the knee turns faster than a Unitree H1's (14 rad/s): the actuator check, and so ok, fails
    assert checks["ankle_range_ok"]  # the shank stays above the sole: within paper_scale's 0..pi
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


def test_a_presets_thresholds_name_it_and_no_others_do():
    from biped.analysis.limits import preset_name, scaled

    for name, limits in PRESETS.items():
        assert preset_name(limits) == name and preset_name(limits.as_dict()) == name
    assert preset_name(scaled(PRESETS["h1"], 1.5)) is None and preset_name(None) is None


def test_presets_hold_their_sources_numbers_and_the_default_is_paper_scale():
    paper = PRESETS["paper_scale"]
    assert CheckLimits() == paper == preset("paper_scale")
    assert list(PRESETS) == ["paper_scale", "h1", "h1_2", "geometric"]
    # paper_scale: this project's body judged by two H1 legs' motors (h1.urdf) and the project's own ranges
    assert (paper.ankle_torque, paper.knee_torque, paper.hip_torque) == (80.0, 600.0, 400.0)  # two H1 legs
    assert (paper.ankle_speed, paper.knee_speed, paper.hip_speed) == (9.0, 14.0, 23.0)
    assert (paper.ankle_power, paper.knee_power, paper.hip_power) == (180.0, 2100.0, 2300.0)
    assert (paper.knee_min, paper.knee_max, paper.hip_min, paper.hip_max) == (0.0, 2.05, -math.pi / 6, 2.5)
    assert (paper.ankle_min, paper.ankle_max) == (0.0, math.pi)  # the shank above the sole
    assert (paper.max_grf, paper.grf_window, paper.mu) == (3.5, 0.005, 1.0)
    # h1: the Menagerie H1's own ranges (tests/test_robots.py holds them to the lumped MJCF), its motors twice
    h1 = PRESETS["h1"]
    assert (h1.knee_min, h1.knee_max, h1.hip_min, h1.hip_max) == (-0.26, 2.05, -1.57, 1.57)
    assert (h1.ankle_min, h1.ankle_max) == pytest.approx((0.7008, 2.0908), abs=1e-4)
    assert (h1.ankle_torque, h1.knee_torque, h1.hip_torque) == (80.0, 600.0, 400.0)
    # h1_2: unitree_rl_gym's h1_2.urdf (hip pitch -3.14..2.5, ankle pitch -0.897334..0.523598 at 60 N m)
    h12 = PRESETS["h1_2"]
    assert (h12.knee_min, h12.knee_max, h12.hip_min, h12.hip_max) == (-0.26, 2.05, -2.5, 3.14)
    assert (h12.ankle_min, h12.ankle_max) == pytest.approx((0.6735, 2.0944), abs=1e-4)
    assert (h12.ankle_torque, h12.knee_torque, h12.hip_torque) == (120.0, 600.0, 400.0)
    assert (h12.ankle_power, h12.knee_power, h12.hip_power) == (270.0, 2100.0, 2300.0)
    # every preset but paper_scale's ranges shares its speeds, landing force and friction
    for other in (h1, h12, PRESETS["geometric"]):
        assert (other.ankle_speed, other.knee_speed, other.hip_speed, other.mu) == (9.0, 14.0, 23.0, 1.0)
    with pytest.raises(ValueError, match="unknown preset 'h2'; expected one of paper_scale, h1, h1_2, geometric"):
        preset("h2")
    double = scaled(paper, 2.0)
    assert double.hip_torque == 800.0 and double.knee_power == 4200.0 and double.knee_speed == 14.0
    assert (double.ankle_min, double.ankle_max) == (paper.ankle_min, paper.ankle_max)
    with pytest.raises(ValueError, match="factor"):
        scaled(paper, 0.0)
    with pytest.raises(ValueError, match="grf_window"):
        CheckLimits(grf_window=-1.0)
    with pytest.raises(ValueError, match="joint limits"):
        CheckLimits(ankle_min=2.0, ankle_max=1.0)
    with pytest.raises(ValueError, match="ankle_max"):
        CheckLimits(ankle_max=math.inf)


def test_the_ankle_range_fails_at_its_bounds(case):
    """A jump whose ankle angle phi1 - phi0 leaves the range fails ``ankle_range_ok`` and ``ok``, and only
    those flags change; on the bound itself it passes."""
    r = jump(case)
    checks = check_jump(r)
    low, high = checks["ankle_min_angle"], checks["ankle_max_angle"]
    angle = r.q[:, 5] - r.q[:, 2]  # the paper's foot stays flat, the shank within (0, pi): no unwrapping
    # the interpolant's extremes hold the samples' and differ from them by less than the step's reach
    assert low <= np.min(angle) and high >= np.max(angle)
    assert np.min(angle) - low < 1e-4 and high - np.max(angle) < 1e-4
    on = check_jump(r, CheckLimits(ankle_min=low, ankle_max=high))
    assert on["ankle_range_ok"] and on["ok"] == checks["ok"]
    for limits in (CheckLimits(ankle_min=low + 1e-6), CheckLimits(ankle_max=high - 1e-6)):
        beyond = check_jump(r, limits)
        assert not beyond["ankle_range_ok"] and not beyond["ok"]
        assert {k for k in checks if checks[k] != beyond[k]} == {"ankle_range_ok", "ok", "limits"} - (
            set() if checks["ok"] else {"ok"})
    # the batched engine's extremes have no ankle: its checks leave the ankle out
    extremes = summary(r)
    del extremes["ankle_min"], extremes["ankle_max"]
    flags = evaluate(extremes, r.params.l0, r.params.total_mass * r.params.g, CheckLimits(ankle_min=3.0, ankle_max=3.1))
    assert "ankle_range_ok" not in flags and "ankle_min_angle" not in flags


def test_the_ankle_angle_is_unwrapped_from_the_branch_nearest_a_right_angle():
    q = np.zeros((4, 12))
    q[:, 2] = [0.0, 0.0, 0.3, -0.3]  # foot
    q[:, 5] = [math.pi / 2 + 2 * math.pi, math.pi - 0.01, math.pi + 0.3 + 0.02, -math.pi - 0.3 + 0.03]
    angle = ankle_angle(q)
    assert angle[0] == pytest.approx(math.pi / 2, abs=1e-12)
    assert angle[1:] == pytest.approx([math.pi - 0.01, math.pi + 0.02, math.pi + 0.03], abs=1e-12)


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
