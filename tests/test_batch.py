"""The batch against the single-jump path (the same kernel on N configurations), and its own properties
(chunking, determinism, the bound on steps)."""

import numpy as np
import pytest

from biped.analysis import checks
import time

from biped.analysis.batch import FAILURES, configurations, simulate_batch
from biped.engine.outcomes import OUTCOMES
from biped.errors import JumpError, SingularSystemError, UnreachableMotionError, UnresolvedMotionError
from biped.engine.jump import simulate
from biped.model.parameters import CONFIGURATIONS, Parameters

TOL = 1e-12  # the batch and the single path run the same compiled kernel
SINGULAR = {"phi1": 1.0, "phi2": 1.0, "phi3": 1.0}  # all links in line: the stance system is singular


def single_path(params: Parameters) -> dict:
    """Outcomes (:attr:`Trajectory.summary`) and check flags of one jump through simulate."""
    r = simulate(params)
    flags = checks.evaluate(checks.summary(r), params.l0, params.total_mass * params.g)
    return dict(r.summary), {k: bool(v) for k, v in flags.items() if v.dtype == bool}, r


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
        expected, flags, r = single_path(params)
    except SingularSystemError as error:
        assert batch.failure[k] == f"singular-{error.phase}"
        assert batch.failure_time[k] == pytest.approx(error.t, abs=1e-12)
        assert all(np.isnan(batch.outcomes[name][k]) for name in OUTCOMES)
        assert not batch.checks["ok"][k]
        return
    assert batch.failure[k] == "" and np.isnan(batch.failure_time[k])
    for name, value in expected.items():
        assert abs(batch.outcomes[name][k] - value) <= TOL, name
    # the batch's outcomes hold no ankle angle: its checks are the single path's without the ankle's range,
    # which these jumps pass, so ``ok`` agrees too
    assert set(flags) - set(batch.checks) == {"ankle_range_ok"} and flags["ankle_range_ok"]
    for name, value in flags.items():
        if name != "ankle_range_ok":
            assert bool(batch.checks[name][k]) == value, name
    assert batch.integration_error[k] == r.integration_error["estimate"] <= params.tol
    assert batch.dt_used[k] == r.integration_error["dt"]


def test_the_singular_configuration_is_marked_and_the_others_go_on(batch):
    assert list(batch.failure).count("singular-stance") == 1 and batch.failure[3] == "singular-stance"
    assert batch.failure_time[3] == 0.0
    alone = simulate_batch(Parameters(), **{k: v[:3] + v[4:] for k, v in VARYING.items()})
    for name in OUTCOMES:
        assert np.array_equal(np.delete(batch.outcomes[name], 3), alone.outcomes[name])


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
        except UnresolvedMotionError as error:
            assert result.failure[k] == "unresolved" and result.integration_error[k] == error.estimate
            assert result.failure_time[k] == error.t
            assert np.isnan(result.outcomes["foot_horizontal_distance"][k]) and not result.checks["ok"][k]
        except JumpError as error:  # the motion diverged
            assert result.failure[k] == f"non-finite-{error.phase}"
            assert result.failure_time[k] == error.t
        else:
            assert result.failure[k] == "" and result.integration_error[k] <= params.tol
    assert set(result.failure) <= {""} | set(FAILURES)


def test_chunking_changes_nothing():
    varying = wide_configurations(40, seed=5)
    small = simulate_batch(Parameters(), chunk_size=7, **varying)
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
    assert {"ok", "friction_ok", "integration_error", "dt_used", "failure", "failure_time", "Ts", "phi1"} <= set(arrays)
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
    with pytest.raises(ValueError, match="workers: not a parameter"):  # parallelism is the sweep's (Dask)
        simulate_batch(Parameters(), workers=2, Ts=[0.2])


def test_jumps_beyond_the_step_bound_fail_at_once():
    """``--Ts 100 100``: each jump would take ~1.5e6 RK4 steps with its error control; it fails before any."""
    start = time.perf_counter()
    result = simulate_batch(Parameters(), Ts=np.linspace(99.0, 100.0, 1000))
    assert time.perf_counter() - start < 1.0
    assert set(result.failure) == {"too-many-steps"}
    assert np.all(np.isnan(result.outcomes["foot_horizontal_distance"])) and not np.any(result.checks["ok"])
    # the single path: Parameters refuses Ts above 10 s; Ts = 10 s at dt = 0.1 ms is 5e5 steps at dt
    start = time.perf_counter()
    with pytest.raises(JumpError, match="more than 1000000 RK4 steps"):
        simulate(Parameters(Ts=10.0, dt=1e-4))
    assert time.perf_counter() - start < 1.0
