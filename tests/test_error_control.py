"""Step-doubling error control (biped.engine.jump, biped.engine.kernel): the estimate is honest, refinement works, and
a jump the steps cannot resolve fails instead of coming back as noise."""

import numpy as np
import pytest

from biped.analysis.batch import simulate_batch
from biped.errors import UnresolvedMotionError
from biped.engine.jump import simulate
from biped.model.parameters import Parameters
from biped.engine.outcomes import ESTIMATED, NOT_ESTIMATED, OUTCOMES

#: The near-singular jump of issue 10: with the old 0.05 rad-per-step rule it passed every check.
NEAR_SINGULAR = {"phi1": 0.907205, "phi2": 3.041642, "phi3": -0.01528, "Ts": 0.208197}


def reported(trajectory) -> np.ndarray:
    return trajectory.summary_array


@pytest.mark.parametrize("formulation", ["reduced", "body"])
def test_near_singular_jump_is_right_or_unresolved(formulation):
    params = Parameters(**NEAR_SINGULAR)
    try:
        r = simulate(params, formulation)
    except UnresolvedMotionError as error:
        assert error.estimate > params.tol and "integration error estimate" in str(error)
        assert f"t = {error.t:.6f} s" in str(error)
        return
    reference = simulate(params.replace(dt=params.dt / 16), "reduced")
    assert np.max(np.abs(reported(r) - reported(reference))) <= 1e-6


def test_near_edge_batch_agrees_with_the_single_path_at_dt_over_4_within_its_estimate():
    rng = np.random.default_rng(10)
    n = 24
    varying = {"phi1": rng.uniform(np.pi / 3 - 0.15, np.pi / 3 + 0.05, n), "phi2": rng.uniform(np.pi - 0.1, np.pi + 0.1, n),
               "phi3": rng.uniform(-0.1, 0.1, n), "Ts": rng.uniform(0.2, 0.22, n)}
    batch = simulate_batch(Parameters(), **varying)
    passing = np.flatnonzero(batch.ok)
    assert 0 < len(passing) < n  # near the edge: some jumps are resolved, some are not
    assert set(batch.failure[~batch.ok]) <= {"unresolved", "unreachable-stance", "singular-stance", "singular-flight"}
    for k in passing:
        params = Parameters().replace(**{name: float(v[k]) for name, v in varying.items()})
        fine = simulate(params.replace(dt=batch.dt_used[k] / 4))
        for i in ESTIMATED:
            value = batch.outcomes[OUTCOMES[i]][k]
            bound = batch.integration_error[k] * max(1.0, abs(value))
            assert abs(value - fine.summary_array[i]) <= bound + 1e-13, (k, OUTCOMES[i])


@pytest.mark.parametrize("changes", [{}, {"phi1": np.pi / 3 + 0.02}, {"profile": "zero-force"},
                                     {"Ts": 0.18, "phi3": 0.05}])
def test_estimate_is_within_a_factor_3_of_the_true_error_on_smooth_jumps(changes):
    """True error: against dt/16 (RK4: 65536 times smaller). Outcomes whose true error is below 1e-12
    (round-off, or exact by construction like the flight time) are not compared."""
    params = Parameters().replace(**changes)
    r = simulate(params)
    reference = simulate(params.replace(dt=params.dt / 16))
    compared = 0
    for i in ESTIMATED:
        name = OUTCOMES[i]
        true = abs(r.summary_array[i] - reference.summary_array[i])
        estimate = r.integration_error["by_outcome"][name]
        if true > 1e-12:
            assert true / 3 <= estimate <= 3 * true, (name, true, estimate)
            compared += 1
    assert compared >= 8
    worst_true = max(abs(r.summary_array[i] - reference.summary_array[i]) / max(1.0, abs(r.summary_array[i]))
                     for i in ESTIMATED)
    assert worst_true / 3 <= r.integration_error["estimate"] <= 3 * worst_true


def test_a_tight_tolerance_refines_dt():
    coarse = simulate(Parameters(dt=4e-3))
    tight = simulate(Parameters(dt=4e-3, tol=coarse.integration_error["estimate"] / 20))
    assert tight.integration_error["dt"] < 4e-3 and tight.params.dt == tight.integration_error["dt"]
    assert tight.integration_error["estimate"] <= tight.params.tol


def test_tol_is_validated():
    for bad in (0.0, -1e-6, float("nan"), "small"):
        with pytest.raises(ValueError, match="tol"):
            Parameters(tol=bad)


def test_not_estimated_are_named_outcomes():
    assert set(NOT_ESTIMATED) < set(OUTCOMES)
    assert len(ESTIMATED) == len(OUTCOMES) - len(NOT_ESTIMATED)


def test_the_finer_run_is_summarised_on_the_estimated_outcomes_only():
    """summarize(estimated_only=True), what the error control computes at dt/2, gives every estimated
    outcome exactly as the full summary does and leaves the others NaN."""
    import numpy as np

    from biped.engine import outcomes as summary
    from biped.engine.jump import simulate
    from biped.model.kinematics import geometry
    from biped.model.parameters import Parameters

    r = simulate(Parameters())
    p = r.params
    arrays = (r.t, np.ascontiguousarray(r.q), np.ascontiguousarray(r.qd), np.ascontiguousarray(r.qdd))
    constants = (geometry(p), np.asarray(p.masses, dtype=float),
                 np.asarray(p.inertias, dtype=float), p.g)
    full = summary.summarize(*arrays, r.takeoff_index, *constants)
    short = summary.summarize(*arrays, r.takeoff_index, *constants, True)
    np.testing.assert_array_equal(short[summary.ESTIMATED], full[summary.ESTIMATED])
    left_out = [summary.OUTCOMES.index(name) for name in summary.NOT_ESTIMATED if name != "takeoff_t"]
    assert np.isnan(short[left_out]).all() and np.isfinite(full[left_out]).all()
