"""The torso-pitch landing (biped.engine.torso_landing): the paths followed, the ZMP an output that the
inverse dynamics confirms, rest at the end, H_cm not held at zero, the validity checks."""

import math
from functools import lru_cache

import numpy as np
import pytest

from biped.analysis.inverse_dynamics import joint_loads
from biped.engine.jump import simulate
from biped.engine.landing import LandingPlan, landing_record
from biped.engine.torso_landing import PolynomialPath
from biped.errors import UnreachableMotionError
from biped.model.momentum import centroidal_angular_momentum
from biped.model.parameters import Parameters

#: The safe 0.5 m jump's takeoff (docs/safe-jump.md) with a torso-pitch landing that keeps the ZMP in the foot.
PARAMS = dict(phi1=0.7711876399902858, phi2=2.301121373193855, phi3=1.2453043861993367, Ts=0.11068972119742909,
              profile="zero-force", kappa_y=0.7732427468987686, kappa_x=1.293482691794272)
PLAN = LandingPlan(touchdown_height=0.85, drop=0.25, rise=0.0, torso="hold", touchdown_offset=-0.08, settle_time=0.5)


@lru_cache(maxsize=None)
def run(dt=2e-3, plan=PLAN):
    return simulate(Parameters.configuration(1, dt=dt, **PARAMS), landing=plan, error_control=False)


def test_polynomial_path_meets_its_conditions():
    path = PolynomialPath.solve((0.3, -1.2, 0.0, 2.0), (0.0, 0.0, 0.0), 0.7)
    assert [path.derivative(0.0, k) for k in range(4)] == pytest.approx([0.3, -1.2, 0.0, 2.0], abs=1e-12)
    assert [path.derivative(0.7, k) for k in range(3)] == pytest.approx([0.0, 0.0, 0.0], abs=1e-11)
    assert path.derivative(1.5) == pytest.approx(0.0, abs=1e-11) and path.derivative(1.5, 1) == 0.0
    h = 1e-6
    assert path.derivative(0.2, 1) == pytest.approx((path.derivative(0.2 + h) - path.derivative(0.2 - h)) / (2 * h),
                                                    rel=1e-7)
    with pytest.raises(ValueError, match="duration"):
        PolynomialPath.solve((0.0,), (1.0,), 0.0)


def test_com_and_torso_follow_their_paths_to_rounding():
    r = run()
    paths, land = r.landing_info.paths, r.landing
    s = r.t[land] - r.t[r.touchdown_index]
    offset = r.com[land] - r.foot[land]
    assert np.max(np.abs(offset - paths.targets(s)[:2].T)) < 1e-12
    assert np.max(np.abs(r.q[land, 11] - paths.targets(s)[2])) < 1e-14
    velocity = r.com_velocity[land]
    assert np.max(np.abs(velocity - paths.targets(s, 1)[:2].T)) < 1e-9
    assert np.max(np.abs(r.qd[land, 11] - paths.targets(s, 1)[2])) < 1e-9
    m = np.asarray(r.params.masses)
    acc = np.stack([r.qdd[land][:, [0, 3, 6, 9]] @ m, r.qdd[land][:, [1, 4, 7, 10]] @ m], axis=1) / m.sum()
    assert np.max(np.abs(acc - paths.targets(s, 2)[:2].T)) < 1e-8
    assert r.max_constraint_residual < 1e-9


def test_zmp_equals_the_centre_of_pressure_of_the_inverse_dynamics():
    r = run()
    loads = joint_loads(r)
    land = r.landing & r.zmp_mask
    # the foot at rest with its centre of mass at the ankle: tau_ankle = x_cop R_y, R_y = F1_y + m0 g
    cop = loads.torque[land, 0] / (loads.force[land, 0, 1] + r.params.masses[0] * r.params.g)
    zmp = r.zmp[r.landing[r.zmp_mask]]
    assert np.max(np.abs(cop - zmp)) < 1e-9
    assert np.max(np.abs(zmp)) <= r.params.l0 / 2
    assert np.max(np.abs(zmp)) > 1e-3  # the ZMP is free, not held at the foot centre
    assert np.max(np.abs(loads.foot_residual[r.landing])) < 1e-6


def test_ends_at_rest_standing_and_h_cm_is_not_imposed():
    r = run()
    rec = landing_record(r)
    assert rec["at_rest"] and rec["ends_standing"]
    assert abs(rec["final_com_offset"]) < 1e-12 and rec["final_max_rate"] < 1e-9
    assert rec["final_angles"][2] == pytest.approx(float(r.q[r.touchdown_index, 11]), abs=1e-12)  # "hold"
    h = centroidal_angular_momentum(r.q[r.landing], r.qd[r.landing], r.params)
    assert np.max(np.abs(h)) > 0.1  # kg m^2/s: H_cm moves in this landing
    assert rec["plan"]["torso"] == "hold" and rec["plan"]["touchdown_offset"] == -0.08


def test_touchdown_offset_is_the_plans():
    r = run()
    k = r.touchdown_index
    assert r.com[k, 0] - r.foot[k, 0] == pytest.approx(PLAN.touchdown_offset, abs=1e-9)
    assert r.com[k, 1] - r.foot[k, 1] == pytest.approx(PLAN.touchdown_height, abs=1e-8)  # the flight's RK4, 2 ms


def test_the_default_landing_is_unchanged_and_the_plan_is_checked():
    assert "torso" not in LandingPlan().as_dict()
    for bad in (dict(torso="up"), dict(torso=True), dict(torso=math.nan), dict(settle_time=0.0),
                dict(touchdown_offset=math.inf)):
        with pytest.raises(ValueError, match="landing"):
            LandingPlan(**bad)


def test_a_zmp_outside_the_foot_is_refused():
    plan = LandingPlan(touchdown_height=0.85, drop=0.15, rise=0.0, torso="hold", touchdown_offset=-0.16,
                       settle_time=0.5)
    with pytest.raises(UnreachableMotionError, match="ZMP leaves the foot"):
        run(plan=plan)


def test_a_general_body_lands_with_the_zmp_in_its_own_support_polygon():
    """The torso-pitch landing of a general body (the ankle off the sole's centre and above it): the ZMP, an
    output, measured from the sole's ends, inside the sole, and the CoM at rest over the sole's centre."""
    from test_landing import GENERAL_BODY, sole_frame_zmp

    from biped.model.kinematics import support_polygon
    plan = LandingPlan(touchdown_height=0.55, drop=0.25, torso="hold", touchdown_offset=0.0, settle_time=0.8)
    r = simulate(Parameters.configuration(1, kappa_x=1.5, kappa_y=0.5, **GENERAL_BODY), landing=plan)
    zmp, centre = sole_frame_zmp(r)
    heel, toe = support_polygon(r.params)
    assert heel < zmp.min() and zmp.max() < toe and np.max(np.abs(zmp)) > 0.01  # the ZMP moves, within the sole
    rec = landing_record(r)
    assert rec["max_abs_zmp"] == pytest.approx(np.max(np.abs(zmp)), abs=1e-12)
    assert rec["ends_standing"] and abs(r.com[-1, 0] - centre[-1, 0]) < 1e-12
    k = r.touchdown_index
    assert r.com[k, 0] - centre[k, 0] == pytest.approx(plan.touchdown_offset, abs=1e-9)
    assert r.com[k, 1] - centre[k, 1] == pytest.approx(plan.touchdown_height, abs=1e-8)


def test_the_h1_lands_with_the_zmp_in_its_own_sole():
    """The lumped H1 (biped.robots, its exact general body): a takeoff the designer screens for it and a
    torso-pitch landing; the ZMP, measured from the sole's ends, stays within its sole of 0.035 m behind and
    0.14 m ahead of the ankle, and the robot ends standing with its CoM over the sole's centre."""
    from test_landing import sole_frame_zmp

    from biped.model.kinematics import support_polygon
    from biped.robots import h1
    from biped.robots.lump import lump
    params = lump(h1.MJCF, h1.MAPPING).parameters(phi1=0.665697, phi2=2.403783, phi3=0.765540, Ts=0.092984,
                                                  profile="zero-force", kappa_y=0.619188, kappa_x=1.080684)
    plan = LandingPlan(touchdown_height=0.718018, drop=0.263975, rise=0.201425, torso=1.513842,
                       touchdown_offset=-0.062058, settle_time=0.679595, torso_time=0.950058)
    r = simulate(params, landing=plan)
    zmp, centre = sole_frame_zmp(r)
    heel, toe = support_polygon(r.params)
    assert heel < zmp.min() and zmp.max() < toe and np.max(np.abs(zmp)) > 0.01
    assert landing_record(r)["ends_standing"] and abs(r.com[-1, 0] - centre[-1, 0]) < 1e-12
    assert np.max(np.abs(centre[r.landing, 1])) <= 1e-12  # the sole on the ground, the ankle 0.07 m above it
    ankle = r.ankle[r.landing]
    assert np.max(np.abs(ankle[:, 1] - 0.07)) <= 1e-12
    assert np.max(np.abs(centre[r.landing, 0] - ankle[:, 0] - 0.0525)) <= 1e-12  # (toe - heel) / 2 ahead of it
