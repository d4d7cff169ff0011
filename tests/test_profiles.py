import numpy as np
import pytest
from scipy.integrate import quad

from biped.model.profiles import com_acceleration, com_vertical_velocity, stance_times

G, TS = 9.81, 0.203


def test_paper_profile_eq12():
    assert com_acceleration(0.0, TS, G) == 2 * G
    assert com_acceleration(0.9 * TS, TS, G) == pytest.approx(2 * G)
    assert com_acceleration(TS, TS, G) == pytest.approx(G)
    assert com_acceleration(0.95 * TS, TS, G) == pytest.approx(1.5 * G)


def test_zero_force_profile_ends_at_minus_g():
    assert com_acceleration(TS, TS, G, "zero-force") == pytest.approx(-G)
    assert com_acceleration(0.5 * TS, TS, G, "zero-force") == 2 * G


def test_scalar_and_array_agree():
    t = np.linspace(0, TS, 101)
    for profile in ("paper", "zero-force"):
        assert np.allclose(com_acceleration(t, TS, G, profile), [com_acceleration(x, TS, G, profile) for x in t],
                           rtol=0, atol=1e-12)


def test_velocity_is_the_integral():
    for profile in ("paper", "zero-force"):
        for t in (0.05, 0.9 * TS, 0.95 * TS, TS):
            integral, _ = quad(lambda s: com_acceleration(s, TS, G, profile), 0, t, points=[0.9 * TS], limit=200)
            assert com_vertical_velocity(t, TS, G, profile) == pytest.approx(integral, rel=1e-12)


def test_stepping_rule_splits_at_the_corner():
    t = stance_times(TS, 1e-3)
    assert t[0] == 0 and t[-1] == pytest.approx(TS, abs=1e-15)
    assert len(t) == 183 + 21 + 1
    assert np.any(np.isclose(t, 0.9 * TS, atol=1e-15))
    assert np.max(np.diff(t)) <= 1e-3
    with pytest.raises(ValueError, match="profile"):
        com_acceleration(0.1, TS, G, "fast")
