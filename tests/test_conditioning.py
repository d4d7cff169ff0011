"""The stance system's condition number over postures (biped.analysis.conditioning)."""

import numpy as np
import pytest

from biped.analysis.conditioning import stance_condition
from biped.engine.linear_systems import MAX_CONDITION
from biped.model.parameters import Parameters

P = Parameters()


@pytest.mark.parametrize("formulation", ["body", "reduced"])
def test_the_straight_body_is_singular_and_the_paper_postures_are_not(formulation):
    line = [[1.0, 1.0, 1.0], [P.phi1, P.phi1, P.phi1]]
    assert np.all(stance_condition(line, P, formulation) > MAX_CONDITION)
    paper = [Parameters.configuration(c).initial_angles for c in (1, 2)]
    assert np.all(stance_condition(paper, P, formulation) < 1e3)


def test_a_straight_knee_alone_is_not_singular():
    assert np.all(stance_condition([[P.phi1, P.phi1, t] for t in (0.0, 0.5, 2.0)], P) < 1e4)


def test_body_condition_is_the_integrators():
    """The same number the single-jump path checks (linear_systems.solve_dense on the generated system)."""
    from biped.model.generated import scalar
    from biped.model.kinematics import body_coordinates
    from biped.engine.linear_systems import solve_dense

    theta = np.array([0.9, 2.0, 0.4])
    q = body_coordinates(theta, (0.0, 0.0), P)[0]
    _, expected = solve_dense(scalar.stance_body(q.tolist(), [0.0] * 12, 5.0, P.model_constants), 12)
    assert stance_condition([theta], P)[0] == pytest.approx(expected, rel=1e-9)


def test_unknown_formulation_raises():
    with pytest.raises(ValueError, match="formulation"):
        stance_condition([[1.0, 2.0, 3.0]], P, "bodies")
