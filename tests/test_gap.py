import numpy as np
import sympy as sp

from biped.model import equations as eq
from biped.model.gap import GapPolynomials

TAKEOFF = dict(d0x=-0.02, d0y=0.77, vx0=1.53, vy0=3.88, g=9.81, kappa_x=1.1, kappa_y=0.8)


def test_closed_form_equals_the_sympy_solution():
    gap = GapPolynomials.solve(**TAKEOFF)
    solution = eq.gap_coefficients()
    d0x, d0y, Tf, kx, ky = sp.symbols("d0x d0y Tf kappa_x kappa_y", real=True)
    values = {d0x: TAKEOFF["d0x"], d0y: TAKEOFF["d0y"], Tf: 2 * TAKEOFF["vy0"] / 9.81, kx: TAKEOFF["kappa_x"],
              ky: TAKEOFF["kappa_y"], eq.vx_cm0: TAKEOFF["vx0"], eq.vy_cm0: TAKEOFF["vy0"], eq.g: 9.81}
    for k in range(5):
        assert np.isclose(gap.bx[k], float(solution[eq.b_coef[k]].xreplace(values)), rtol=1e-12, atol=1e-12)
    for k in range(6):
        assert np.isclose(gap.ay[k], float(solution[eq.a_coef[k]].xreplace(values)), rtol=1e-12, atol=1e-12)


def test_conditions_of_model_md():
    gap = GapPolynomials.solve(**TAKEOFF)
    Tf, g = gap.Tf, TAKEOFF["g"]
    assert np.isclose(Tf, 2 * 3.88 / 9.81)
    assert np.allclose([gap.x(0), gap.x(0, 1), gap.x(Tf / 2), gap.x(Tf), gap.x(Tf, 1)],
                       [-0.02, 1.53, 1.1 * -0.02, -0.02, 1.53], atol=1e-12)
    assert np.allclose([gap.y(0), gap.y(0, 1), gap.y(Tf / 2), gap.y(Tf / 2, 1), gap.y(Tf), gap.y(Tf, 1)],
                       [0.77, 3.88, 0.8 * 0.77, 0.0, 0.77, 3.88 - g * Tf], atol=1e-12)


def test_derivatives_match_finite_differences_and_batches():
    gap = GapPolynomials.solve(**TAKEOFF)
    tau, h = np.linspace(0.05, 0.7, 7), 1e-6
    assert np.allclose(gap.y(tau, 1), (gap.y(tau + h) - gap.y(tau - h)) / (2 * h), atol=1e-7)
    assert np.allclose(gap.x(tau, 2), (gap.x(tau + h, 1) - gap.x(tau - h, 1)) / (2 * h), atol=1e-6)
    batch = GapPolynomials.solve(*(np.array([v, v]) for v in TAKEOFF.values()))
    assert batch.bx.shape == (5, 2)
    assert np.allclose(batch.y(0.3)[0], gap.y(0.3))
