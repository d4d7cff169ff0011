import numpy as np
import pytest

from biped.model.generated import batched
from biped.engine.linear_systems import MAX_CONDITION, solve3, solve3_batched, solve_dense
from biped.model.profiles import com_acceleration

from conftest import jump


def test_solve3_agrees_with_numpy():
    rng = np.random.default_rng(1)
    for _ in range(20):
        A, b = rng.normal(size=(3, 3)), rng.normal(size=3)
        x0, x1, x2, condition = solve3(tuple(A.ravel()) + tuple(b))
        assert np.allclose([x0, x1, x2], np.linalg.solve(A, b))
        scaled = A / np.max(np.abs(A), axis=1, keepdims=True)
        assert condition == pytest.approx(np.linalg.cond(scaled, 1))


def test_batched_and_dense_agree_and_flag_singular():
    rng = np.random.default_rng(2)
    A, b = rng.normal(size=(5, 3, 3)), rng.normal(size=(5, 3))
    A[2] = [[1, 2, 3], [2, 4, 6], [0, 1, 1]]
    entries = list(A.reshape(5, 9).T) + list(b.T)
    x, condition = solve3_batched(entries)
    y, condition_dense = solve_dense(entries, 3)
    ok = np.arange(5) != 2
    assert np.allclose(x[ok], np.linalg.solve(A[ok], b[ok][..., None])[..., 0])
    assert np.allclose(y[ok], x[ok])
    assert not condition[2] < MAX_CONDITION and not condition_dense[2] < MAX_CONDITION
    assert solve3((1, 2, 3, 2, 4, 6, 0, 1, 1, 1, 1, 1))[3] == np.inf


@pytest.mark.parametrize("config", ["config1", "config2"])
def test_paper_jumps_stay_well_conditioned(config):
    r = jump(f"{config}-paper")
    p = r.params
    th, thd = r.q[:, [5, 8, 11]].T, r.qd[:, [5, 8, 11]].T
    _, c_stance = solve3_batched(batched.stance_reduced(th, thd, com_acceleration(np.minimum(r.t, p.Ts), p.Ts, p.g),
                                                        p.model_constants))
    _, c_flight = solve3_batched(batched.flight_reduced(th, 0.0, 0.0, p.model_constants))
    _, c_body = solve_dense(batched.stance_body(r.q.T, r.qd.T, 0.0, p.model_constants), 12)
    assert max(c_stance.max(), c_flight.max(), c_body.max()) < 1e4


