"""MODEL.md's "What every simulated jump must satisfy", on both configurations and both profiles."""

import numpy as np
import pytest

from biped.errors import SingularSystemError, UnreachableMotionError
from biped.engine.jump import simulate
from biped.model.parameters import Parameters
from biped.model.profiles import com_acceleration
from biped.engine.stance import simulate_stance

from conftest import jump

TOL = 1e-9
FORMULATIONS = ["reduced", "body"]


@pytest.mark.parametrize("formulation", FORMULATIONS)
def test_joint_constraints_hold(case, formulation):
    r = jump(case, formulation)
    assert r.max_constraint_residual <= TOL
    assert np.all(np.isfinite(r.q)) and np.all(np.isfinite(r.qd)) and np.all(np.isfinite(r.qdd))


@pytest.mark.parametrize("formulation", FORMULATIONS)
def test_stance_zmp_momentum_and_profile(case, formulation):
    r = jump(case, formulation)
    p, s = r.params, r.stance
    assert np.max(np.abs(r.zmp)) <= TOL
    assert np.max(np.abs(r.zmp_moment)) <= TOL * p.total_mass * p.g  # eq. (14) itself, N m
    assert np.max(np.abs(r.angular_momentum[s])) <= TOL
    assert np.allclose(r.com_acceleration[s, 1], com_acceleration(r.t[s], p.Ts, p.g, p.profile), rtol=0, atol=TOL)
    assert np.all(r.q[s][:, [0, 1, 2]] == 0.0)  # eqs. (1)-(3)


@pytest.mark.parametrize("formulation", FORMULATIONS)
def test_flight_ballistic_gap_and_momentum(case, formulation):
    r = jump(case, formulation)
    f = r.flight
    assert np.max(np.abs(r.angular_momentum[f])) <= TOL
    assert np.max(np.abs(r.ballistic_residual)) <= TOL
    assert np.max(np.abs(r.gap_residual)) <= TOL
    assert np.allclose(r.com_acceleration[f], [0.0, -r.params.g], atol=1e-6)
    assert np.all(r.q[f][:, 2] == 0.0)  # eq. (3): the foot stays flat


@pytest.mark.parametrize("formulation", FORMULATIONS)
def test_foot_at_rest_at_takeoff_and_landing(case, formulation):
    r = jump(case, formulation)
    assert np.max(np.abs(r.foot_velocity[r.takeoff_index])) <= TOL
    assert np.max(np.abs(r.foot_velocity[-1])) <= TOL
    assert abs(r.foot[-1, 1]) <= TOL
    assert r.flight_time == pytest.approx(2 * r.com_velocity[r.takeoff_index, 1] / r.params.g, rel=1e-12)
    assert abs(r.com[-1, 1] - r.com[r.takeoff_index, 1]) <= TOL


def test_phases_join_without_a_velocity_jump(case):
    r = jump(case)
    k = r.takeoff_index
    # the flight's first velocity, solved from its own system (eqs. 17-21 at the takeoff gap rates), is
    # the stance's last
    from biped.model.generated import scalar
    from biped.engine.linear_systems import solve3
    th = r.q[k, [5, 8, 11]].tolist()
    w = solve3(scalar.flight_reduced(th, r.gap.x(0.0, 1), r.gap.y(0.0, 1), r.params.model_constants))[:3]
    assert np.max(np.abs(np.array(w) - r.qd[k, [5, 8, 11]])) <= TOL


def test_formulations_agree(case):
    """The paper's 12 body coordinates and the 3 joint angles give the same jump.

    Two RK4 solutions of differently parametrised ODEs differ by their truncation errors: at the default
    dt = 1 ms positions agree to 1e-9 (measured max 5.6e-10 m); at dt = 0.5 ms everything agrees to 1e-9.
    """
    reduced, body = jump(case), jump(case, "body")
    assert np.max(np.abs(reduced.q - body.q)) <= TOL
    assert np.max(np.abs(reduced.qd - body.qd)) <= 1e-8
    for key in ("flight_time", "foot_horizontal_distance", "foot_max_height", "com_max_height"):
        assert abs(reduced.outcomes()[key] - body.outcomes()[key]) <= TOL
    fine_reduced, fine_body = jump(case, dt=5e-4), jump(case, "body", dt=5e-4)
    assert np.max(np.abs(fine_reduced.q - fine_body.q)) <= TOL / 10
    assert np.max(np.abs(fine_reduced.qd - fine_body.qd)) <= TOL


@pytest.mark.parametrize("formulation", FORMULATIONS)
def test_rk4_error_falls_as_dt_to_the_fourth(formulation):
    """Halving dt divides the stance's global error by about 16 (reference: dt / 16).

    dt = Ts / (10 k) makes both stance segments whole numbers of steps, so each halving halves every step.
    """
    p = Parameters()
    reference = simulate_stance(p.replace(dt=p.Ts / 160), formulation)
    errors = []
    for k in (1, 2, 4):
        s = simulate_stance(p.replace(dt=p.Ts / (10 * k)), formulation)
        errors.append(max(np.max(np.abs(s.q[-1] - reference.q[-1])), np.max(np.abs(s.qd[-1] - reference.qd[-1]))))
    ratios = np.array(errors[:-1]) / np.array(errors[1:])
    assert np.all((ratios > 12) & (ratios < 20)), ratios


def test_paper_outcomes():
    one, two = jump("config1-paper"), jump("config2-paper")
    assert one.foot_horizontal_distance == pytest.approx(1.22, rel=0.05)
    assert 0.87 <= one.foot_max_height <= 1.0
    assert two.foot_horizontal_distance == pytest.approx(0.5, rel=0.10)
    assert two.foot_max_height == pytest.approx(one.foot_max_height, rel=0.05)
    # MODEL.md's independent implementation, to two digits
    assert (round(one.foot_horizontal_distance, 2), round(one.foot_max_height, 2)) == (1.21, 0.92)
    assert (round(two.foot_horizontal_distance, 2), round(two.foot_max_height, 2)) == (0.51, 0.93)


def test_paper_profile_leaves_twice_the_weight_at_takeoff():
    paper, zero = jump("config1-paper"), jump("config1-zero-force")
    mg = paper.params.total_mass * paper.params.g
    assert paper.grf[paper.takeoff_index, 1] == pytest.approx(2 * mg, rel=1e-9)
    assert abs(zero.grf[zero.takeoff_index, 1]) <= 1e-9 * mg
    assert np.all(paper.grf[paper.flight] == 0.0)


@pytest.mark.parametrize("formulation", FORMULATIONS)
def test_links_in_line_raise_a_singular_system_error(formulation):
    with pytest.raises(SingularSystemError) as info:
        simulate(Parameters(phi1=1.0, phi2=1.0, phi3=1.0), formulation)
    error = info.value
    assert error.phase == "stance" and error.t == 0.0 and error.condition > 1e8
    assert "stance phase" in str(error) and "t = 0.000000 s" in str(error) and "condition number" in str(error)


def test_no_upward_velocity_is_unreachable():
    # a stance so short that the robot never leaves the ground upward cannot happen with these
    # profiles (ydd_cm >= g); a negative g flips the profile: the CoM is pushed down, no flight
    with pytest.raises(UnreachableMotionError, match="flight phase"):
        from biped.engine.flight import takeoff_gap
        r = jump("config1-paper")
        qd = r.qd[r.takeoff_index].copy()
        qd[[1, 4, 7, 10]] -= 10.0
        takeoff_gap(r.q[r.takeoff_index], qd, r.params)


def test_trajectory_is_frozen_and_repeatable(case):
    r = jump(case)
    with pytest.raises(ValueError):
        r.q[0, 0] = 1.0
    again = simulate(r.params)
    assert np.array_equal(again.q, r.q) and np.array_equal(again.t, r.t)
    assert set(r.arrays()) == {"t", "q", "qd", "phase"}
    assert r.phase[r.takeoff_index] == 0 and r.phase[r.takeoff_index + 1] == 1


def test_a_motion_the_steps_cannot_resolve_raises():
    """Ts = 0.22 s: the links whip round at hundreds of rad/s in flight; the error estimate stays far
    above tol at every dt tried, and the jump is not returned."""
    from biped.errors import UnresolvedMotionError

    with pytest.raises(UnresolvedMotionError, match="flight phase: integration error estimate") as info:
        simulate(Parameters(Ts=0.22))
    assert info.value.estimate > 1e-6 and info.value.t > 0.22
    r = jump("config1-paper")  # the paper's jump is well resolved at dt
    assert r.integration_error["estimate"] < 1e-8 and r.integration_error["dt"] == r.params.dt == 1e-3
