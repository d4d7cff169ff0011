"""The compact reduced systems against the generated ones they restate."""

import numpy as np

from biped.generated import batched
from biped.parameters import Parameters
from biped.reduced_systems import SHIFT_LIMIT, ReducedSystems

P = Parameters(I3=0.9, m2=4.5, l3=0.55)  # not the defaults, and an inertia not tied to m l^2 / 12
RNG = np.random.default_rng(4)
N = 200
TH = RNG.uniform(-7, 7, (3, N))
THD = RNG.normal(0, 5, (3, N))
A_CM = RNG.normal(0, 20, N)
GX, GY = RNG.normal(size=(2, N))


def close(mine, generated):
    for k, (a, b) in enumerate(zip(mine, generated)):
        a, b = np.broadcast_arrays(np.asarray(a, dtype=float), np.asarray(b, dtype=float))
        assert np.allclose(a, b, rtol=1e-13, atol=1e-13 * np.max(np.abs(b), initial=1.0)), k


def test_stance_system_is_the_generated_one():
    R = ReducedSystems(P)
    close(R.stance(R.trig(TH), THD, A_CM), batched.stance_reduced(TH, THD, A_CM, P.model_constants))


def test_flight_system_is_the_generated_one():
    R = ReducedSystems(P)
    close(R.flight(R.trig(TH), GX, GY), batched.flight_reduced(TH, GX, GY, P.model_constants))


def test_com_offset_and_rates_are_derivatives():
    R = ReducedSystems(P)
    h = 1e-6
    thdd = RNG.normal(size=(3, N))
    offset = lambda s: np.array(R.com_offset(R.trig(TH + s * THD + 0.5 * s * s * thdd)))  # noqa: E731
    v, a = R.com_rates(R.trig(TH), THD, thdd)
    assert np.allclose(v, (offset(h) - offset(-h)) / (2 * h), atol=1e-7)
    assert np.allclose(a, (offset(h) - 2 * offset(0) + offset(-h)) / h**2, atol=1e-3)


def test_shifted_trig_is_trig_of_the_sum():
    delta = RNG.uniform(-1, 1, (3, N)) * RNG.choice([1e-9, 1e-3, SHIFT_LIMIT, 3 * SHIFT_LIMIT], (3, N))
    trig = ReducedSystems.trig(TH)
    assert np.max(np.abs(ReducedSystems.shifted_trig(trig, TH, delta) - ReducedSystems.trig(TH + delta))) < 1e-15


def test_shifted_trig_of_arrays_in_any_memory_order():
    delta = RNG.uniform(-1, 1, (3, N)) * RNG.choice([1e-3, 3 * SHIFT_LIMIT], (3, N))
    th_f, delta_f = np.asfortranarray(TH), np.asfortranarray(delta)
    trig_f = np.asfortranarray(ReducedSystems.trig(TH))
    assert np.array_equal(ReducedSystems.shifted_trig(trig_f, th_f, delta_f),
                          ReducedSystems.shifted_trig(ReducedSystems.trig(TH), TH, delta))
