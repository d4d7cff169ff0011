import math

import pytest

from biped.model.parameters import CONFIGURATIONS, Parameters


def test_defaults_are_model_md():
    p = Parameters()
    assert p.lengths == (0.2, 0.5, 0.5, 0.6)
    assert p.masses == (1.0, 3.0, 5.0, 20.0)
    assert (p.g, p.Ts, p.kappa_y, p.kappa_x, p.dt, p.profile) == (9.81, 0.203, 0.8, 1.0, 1e-3, "paper")
    assert p.initial_angles == (math.pi / 3 - 0.1, math.pi, 0.0)


def test_inertias_are_uniform_bars_unless_given():
    p = Parameters()
    for inertia, mass, length in zip(p.inertias, p.masses, p.lengths):
        assert inertia == pytest.approx(mass * length**2 / 12, rel=1e-15)
    assert Parameters(I3=1.5).I3 == 1.5
    # a derived inertia follows a changed mass; a given one stays
    assert Parameters().replace(m3=10.0).I3 == pytest.approx(10.0 * 0.36 / 12)
    assert Parameters(I3=1.5).replace(m3=10.0).I3 == 1.5


def test_configurations_by_name():
    assert Parameters.configuration(2).phi1 == CONFIGURATIONS["config2"]["phi1"]
    assert Parameters.configuration("config1", Ts=0.3).Ts == 0.3
    with pytest.raises(ValueError, match="config"):
        Parameters.configuration(3)


@pytest.mark.parametrize("name, value", [
    ("l1", 0.0), ("l0", -0.2), ("m3", -1.0), ("m0", 0), ("Ts", 0.0), ("Ts", -0.1), ("dt", 0.0),
    ("g", -9.81), ("I2", 0.0), ("phi1", math.nan), ("kappa_y", math.inf), ("l2", math.nan), ("Ts", "abc"),
])
def test_bad_values_name_the_parameter(name, value):
    with pytest.raises(ValueError, match=rf"^{name}: "):
        Parameters(**{name: value})


def test_unknown_profile_and_parameter():
    with pytest.raises(ValueError, match="^profile: unknown profile 'fast'"):
        Parameters(profile="fast")
    with pytest.raises(ValueError, match="^Tss: unknown parameter"):
        Parameters.from_dict({"Tss": 0.2})
    with pytest.raises(TypeError):
        Parameters(Tss=0.2)  # a misspelled keyword in code raises too


def test_frozen_and_round_trip():
    p = Parameters.configuration(2, profile="zero-force")
    with pytest.raises(Exception):
        p.Ts = 1.0
    assert Parameters.from_dict(p.as_dict()) == p
    assert list(p.as_dict()) == list(Parameters.names())


def test_booleans_and_absurd_steps_are_refused():
    with pytest.raises(ValueError, match="^Ts: True is not a number"):
        Parameters(Ts=True)
    with pytest.raises(ValueError, match="^dt: 1e-09 s is too small"):
        Parameters(dt=1e-9)
