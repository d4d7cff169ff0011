import numpy as np

from biped.engine.rk4 import integrate, rk4_step


def test_exact_for_cubic_quadrature():
    # x' = f(t) polynomial of degree 3: RK4 is Simpson's rule, exact
    f = lambda t, x: np.array([1 + 2 * t - 3 * t**2 + 4 * t**3])  # noqa: E731
    x = integrate(f, np.linspace(0.0, 2.0, 5), np.array([0.0]))
    exact = lambda t: t + t**2 - t**3 + t**4  # noqa: E731
    assert np.allclose(x[:, 0], exact(np.linspace(0, 2, 5)), atol=1e-13)


def test_fourth_order_on_exponential():
    f = lambda t, x: -x  # noqa: E731
    errors = []
    for n in (10, 20, 40, 80):
        x = integrate(f, np.linspace(0, 1, n + 1), np.array([1.0]))
        errors.append(abs(x[-1, 0] - np.exp(-1.0)))
    ratios = np.array(errors[:-1]) / np.array(errors[1:])
    assert np.all((ratios > 14) & (ratios < 18)), ratios


def test_step_is_pure_and_batched():
    x = np.array([[1.0, 2.0], [3.0, 4.0]])
    before = x.copy()
    y = rk4_step(lambda t, s: -s, 0.0, x, np.array([[0.1], [0.2]]))
    assert np.array_equal(x, before)
    assert np.allclose(y[0], before[0] * rk4_step(lambda t, s: -s, 0.0, 1.0, 0.1))
    assert np.allclose(y[1], before[1] * rk4_step(lambda t, s: -s, 0.0, 1.0, 0.2))


def test_rk4_step_floats_is_rk4_step_to_the_last_bit():
    from biped.engine.rk4 import rk4_step, rk4_step_floats

    def f(t, x):
        return np.array([x[1], -np.sin(x[0]) + 0.3 * t, x[0] * x[1]])

    def f_floats(t, x):
        return f(t, np.array(x)).tolist()

    x = np.array([0.3, -1.2, 0.7])
    assert np.array_equal(rk4_step(f, 0.1, x, 1e-3), rk4_step_floats(f_floats, 0.1, x.tolist(), 1e-3))
    times = np.linspace(0.0, 1.0, 11)
    assert np.array_equal(integrate(f, times, x), integrate(f_floats, times, x, floats=True))
