"""The batched engine against the single-jump path, and its own properties (chunking, determinism)."""

import numpy as np
import pytest

from biped import checks
from biped.batch import FAILURES, OUTCOMES, configurations, simulate_batch
from biped.errors import JumpError, SingularSystemError, UnreachableMotionError, UnresolvedMotionError
from biped.jump import simulate
from biped.parameters import CONFIGURATIONS, Parameters

TOL = 1e-9
SINGULAR = {"phi1": 1.0, "phi2": 1.0, "phi3": 1.0}  # all links in line: the stance system is singular


def single_path(params: Parameters) -> dict:
    """Outcomes and check extremes of one jump through simulate + Trajectory + checks.summary."""
    r = simulate(params)
    values = dict(r.outcomes())
    takeoff = values.pop("takeoff")
    values.update(takeoff_t=takeoff["t"], takeoff_com_x=takeoff["com"][0], takeoff_com_y=takeoff["com"][1],
                  takeoff_com_velocity_x=takeoff["com_velocity"][0],
                  takeoff_com_velocity_y=takeoff["com_velocity"][1])
    values.update(checks.summary(r))
    flags = checks.evaluate(checks.summary(r), params.l0, params.total_mass * params.g)
    return values, {k: bool(v) for k, v in flags.items() if v.dtype == bool}


def mixed_configurations():
    """The paper's configurations with both profiles, random ones near them, and a singular one."""
    rng = np.random.default_rng(11)
    rows = [dict(CONFIGURATIONS[c], profile=p) for c in CONFIGURATIONS for p in ("paper", "zero-force")]
    for _ in range(6):
        base = CONFIGURATIONS[rng.choice(list(CONFIGURATIONS))]
        rows.append({"phi1": base["phi1"] + rng.uniform(-0.05, 0.05), "phi2": base["phi2"] + rng.uniform(-0.05, 0.05),
                     "phi3": base["phi3"] + rng.uniform(-0.05, 0.05), "Ts": rng.uniform(0.17, 0.2),
                     "kappa_y": rng.uniform(0.7, 0.9), "kappa_x": rng.uniform(0.9, 1.1),
                     "profile": str(rng.choice(["paper", "zero-force"]))})
    rows.insert(3, dict(SINGULAR))
    defaults = Parameters()
    return [{name: row.get(name, getattr(defaults, name)) for name in
             ("phi1", "phi2", "phi3", "Ts", "kappa_y", "kappa_x", "profile")} for row in rows]


ROWS = mixed_configurations()
VARYING = {name: [row[name] for row in ROWS] for name in ROWS[0]}


@pytest.fixture(scope="module")
def batch():
    return simulate_batch(Parameters(), **VARYING)


@pytest.mark.parametrize("k", range(len(ROWS)))
def test_agrees_with_the_single_path(batch, k):
    params = Parameters().replace(**ROWS[k])
    try:
        expected, flags = single_path(params)
    except SingularSystemError as error:
        assert batch.failure[k] == f"singular-{error.phase}"
        assert batch.failure_time[k] == pytest.approx(error.t, abs=1e-12)
        assert all(np.isnan(batch.outcomes[name][k]) for name in OUTCOMES)
        assert not batch.checks["ok"][k]
        return
    assert batch.failure[k] == "" and np.isnan(batch.failure_time[k])
    for name, value in expected.items():
        assert abs(batch.outcomes[name][k] - value) <= TOL, name
    for name, value in flags.items():
        assert bool(batch.checks[name][k]) == value, name
    assert batch.outcomes["max_link_rate"][k] * params.dt < 0.05  # these jumps are well resolved


def test_the_singular_configuration_is_marked_and_the_others_go_on(batch):
    assert list(batch.failure).count("singular-stance") == 1 and batch.failure[3] == "singular-stance"
    assert batch.failure_time[3] == 0.0
    alone = simulate_batch(Parameters(), **{k: v[:3] + v[4:] for k, v in VARYING.items()})
    for name in OUTCOMES:
        assert np.array_equal(np.delete(batch.outcomes[name], 3), alone.outcomes[name])


def test_compact_and_generated_systems_give_the_same_jumps():
    some = {k: v[:5] for k, v in VARYING.items()}
    compact, generated = simulate_batch(Parameters(), **some), simulate_batch(Parameters(), systems="generated", **some)
    assert np.array_equal(compact.failure, generated.failure)
    for name in OUTCOMES:
        assert np.allclose(compact.outcomes[name], generated.outcomes[name], rtol=0, atol=TOL, equal_nan=True), name


def wide_configurations(n, seed):
    rng = np.random.default_rng(seed)
    return {"phi1": rng.uniform(np.pi / 3 - 0.3, np.pi / 3 + 0.3, n), "phi2": rng.uniform(np.pi - 0.4, np.pi + 0.4, n),
            "phi3": rng.uniform(-0.4, 0.4, n), "Ts": rng.uniform(0.1, 0.3, n),
            "profile": rng.choice(["paper", "zero-force"], n)}


def test_failures_are_those_of_the_single_path():
    """Far from the paper's configurations many jumps fail; the cause is the single path's exception."""
    varying = {k: np.append(v, SINGULAR.get(k, v[0])) for k, v in wide_configurations(40, seed=11).items()}
    result = simulate_batch(Parameters(), chunk_size=10, **varying)
    assert {"singular-stance", "unreachable-stance", "non-finite-stance"} <= set(result.failure)
    for k in range(41):
        params = Parameters().replace(**{name: (str(v[k]) if name == "profile" else float(v[k]))
                                         for name, v in varying.items()})
        try:
            simulate(params)
        except SingularSystemError as error:
            assert result.failure[k] == f"singular-{error.phase}"
            assert result.failure_time[k] == pytest.approx(error.t, abs=1e-12)
        except UnreachableMotionError as error:
            assert result.failure[k] == ("no-flight" if error.phase == "flight" else "unreachable-stance")
            assert result.failure_time[k] == error.t
        except UnresolvedMotionError:
            assert result.failure[k] == "unresolved" and not result.resolved[k]
            assert np.isnan(result.outcomes["foot_horizontal_distance"][k]) and not result.checks["ok"][k]
        except JumpError as error:  # the motion diverged
            assert result.failure[k] == f"non-finite-{error.phase}"
            assert result.failure_time[k] == pytest.approx(error.t, abs=2 * params.dt)
        else:
            assert result.failure[k] == "" and result.resolved[k]
    assert set(result.failure) <= {""} | set(FAILURES)


def test_chunking_and_workers_change_nothing():
    varying = wide_configurations(40, seed=5)
    small = simulate_batch(Parameters(), chunk_size=7, workers=2, **varying)
    large = simulate_batch(Parameters(), chunk_size=1000, **varying)
    for name, value in small.arrays().items():
        assert np.array_equal(value, large.arrays()[name], equal_nan=value.dtype.kind == "f"), name


def test_repeats_exactly():
    varying = wide_configurations(15, seed=8)
    first, second = simulate_batch(Parameters(), **varying), simulate_batch(Parameters(), **varying)
    for name, value in first.arrays().items():
        assert np.array_equal(value, second.arrays()[name], equal_nan=value.dtype.kind == "f"), name


def test_results_are_arrays_of_one_length(batch):
    arrays = batch.arrays()
    assert {len(v) for v in arrays.values()} == {len(ROWS)}
    assert set(OUTCOMES) <= set(arrays)
    assert {"ok", "friction_ok", "resolved", "failure", "failure_time", "Ts", "phi1"} <= set(arrays)
    assert arrays["failure"].dtype.kind == "U" and arrays["ok"].dtype == bool


@pytest.mark.parametrize("changes, message", [
    ({"Ts": [0.2, -0.1]}, "Ts: -0.1 (configuration 1)"),
    ({"Ts": [0.2, 1e-4]}, "Ts: 0.0001 (configuration 1) is smaller than dt"),
    ({"phi1": [1.0, np.nan]}, "phi1: nan (configuration 1)"),
    ({"profile": ["paper", "flat"]}, "profile: 'flat' (configuration 1)"),
    ({"Tss": [0.2]}, "Tss: not a parameter"),
    ({"phi1": [1.0, 1.1], "Ts": [0.2, 0.2, 0.2]}, "configurations: the varying parameters have different lengths"),
])
def test_bad_values_raise_naming_the_parameter(changes, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)")):
        configurations(Parameters(), **changes)


def test_bad_options_raise():
    with pytest.raises(ValueError, match="chunk_size"):
        simulate_batch(Parameters(), chunk_size=0, Ts=[0.2])
    with pytest.raises(ValueError, match="workers"):
        simulate_batch(Parameters(), workers=0, Ts=[0.2])
    with pytest.raises(ValueError, match="systems"):
        simulate_batch(Parameters(), systems="fast", Ts=[0.2])
