import numpy as np
import pytest
import sympy as sp

from biped.model import equations as eq
from biped.analysis.inverse_dynamics import JOINTS, joint_loads

from conftest import jump


def test_every_link_balances(case):
    """Torques and forces close the chain: the foot's equations of motion hold to 1e-8."""
    r = jump(case)
    loads = joint_loads(r)
    assert np.max(np.abs(loads.foot_residual)) <= 1e-8
    assert np.all(np.isfinite(loads.torque)) and np.all(loads.grf[r.flight] == 0.0)
    assert np.allclose(loads.grf[r.stance], r.grf[r.stance])


def test_ankle_is_passive(case):
    """ZMP at the ankle in stance and H_cm = 0 with a flat foot in flight leave no torque at the ankle."""
    loads = joint_loads(jump(case))
    assert np.max(np.abs(loads.torque[:, 0])) <= 1e-8
    assert np.max(np.abs(loads.torque[:, 1:])) > 10.0


@pytest.mark.parametrize("case_name", ["config1-paper", "config2-zero-force"])
def test_newton_euler_equals_lagrange(case_name):
    r = jump(case_name)
    s, s_d, s_dd, E = eq.lagrange_equations()
    constants = dict(zip(eq.CONSTANTS, r.params.model_constants))
    f = sp.lambdify([list(s), list(s_d), list(s_dd)], E.xreplace(constants), "numpy")
    cols = [0, 1, 2, 5, 8, 11]
    loads = joint_loads(r)
    for k in np.linspace(0, len(r.t) - 1, 25).round().astype(int):
        e = np.ravel(f(r.q[k, cols], r.qd[k, cols], r.qdd[k, cols]))
        tau3 = e[5]
        tau2 = e[4] + tau3
        tau1 = e[3] + tau2
        assert np.allclose(loads.torque[k], [tau1, tau2, tau3], rtol=1e-9, atol=1e-8)
        assert np.allclose(loads.grf[k], e[:2], rtol=1e-9, atol=1e-8)
        assert abs(e[2] + tau1) <= 1e-8  # no ground moment at the foot centre: the ZMP is there


def test_peaks_by_joint():
    peaks = joint_loads(jump("config1-paper")).peaks()
    assert set(peaks) == {"peak_torque", "peak_power"}
    assert set(peaks["peak_torque"]) == set(JOINTS) == set(peaks["peak_power"])
    assert peaks["peak_torque"]["hip"] > 0 and peaks["peak_power"]["knee"] > 0
