import numpy as np
import pytest

from biped.analysis.checks import check_jump
from biped.analysis.limits import PRESETS
from biped.analysis.inverse_problem import VARIABLES, solve_jump, wall_clearance
from biped.engine.jump import simulate

from conftest import jump


@pytest.mark.parametrize("D, H", [(1.0, 0.5)])
def test_solved_targets_hold_when_simulated(D, H):
    design = solve_jump(D, H)
    assert design.feasible, design.message
    r = simulate(design.params)  # the answer, simulated afresh at the default dt
    assert abs(r.foot_horizontal_distance - D) <= 1e-3
    assert wall_clearance(r, D) >= H - 1e-3
    # the search's constraints, by its preset (geometric): the ground and joint checks and the joint speed limits
    checks = check_jump(r, PRESETS["geometric"])
    assert all(checks[k] for k in ("unilateral_contact", "friction_ok", "zmp_inside_support", "above_ground",
                                   "joint_limits_ok", "grf_ok", "speed_ok"))
    assert set(design.row()["parameters"]) == set(VARIABLES)


@pytest.mark.parametrize("D, H", [(3.0, 1.5), (1.4, 0.8)])
def test_unreachable_target_says_so(D, H):
    """(1.4, 0.8) was solved before the search kept the joints within their speed limits (CheckLimits,
    Unitree H1); within them the best jump lands 1.235 m ahead, 0.712 m over the wall."""
    design = solve_jump(D, H)
    assert not design.feasible
    assert design.message.startswith("no feasible jump found")
    assert design.violations


def test_wall_clearance_of_the_paper_jump():
    r = jump("config1-paper")
    D = r.foot_horizontal_distance
    over = wall_clearance(r, D)  # a wall half way: the foot is near its apex there
    assert 0.8 < over <= r.foot_max_height
    assert wall_clearance(r, 10.0) < 0  # a wall the foot never reaches


@pytest.mark.parametrize("D, H, name", [(0.0, 0.5, "D"), (-1.0, 0.5, "D"), (1.0, -0.1, "H"), (np.nan, 0.5, "D")])
def test_bad_targets(D, H, name):
    with pytest.raises(ValueError, match=f"^{name}: "):
        solve_jump(D, H)
