"""The optimal jump's collocation (biped.analysis.collocation, issue 18): its equations of motion are the
derivation's, its interpolation is exact where it should be and converges at its order, a failed solve
is flagged, and bad input is refused by name."""

import math
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

from biped.analysis.collocation import dynamics, interpolation
from biped.analysis.collocation.guess import Guess
from biped.analysis.collocation.problem import H1, ROBUST, Margins, Problem
from biped.analysis.collocation.reading import active_constraints, interval_state
from biped.analysis.collocation.solution import ARRAYS, NotConvergedError, Solution, require_converged
from biped.analysis.collocation.solve import solve
from biped.analysis.checks import CheckLimits
from biped.engine.rk4 import integrate
from biped.model import equations as eq
from biped.model.parameters import Parameters

casadi = pytest.importorskip("casadi")

PARAMS = Parameters()


def random_states(n, seed):
    rng = np.random.default_rng(seed)
    s = rng.uniform(-1, 1, (n, 6)) + np.array([0, 0, 0, 1.0, 2.5, 0.5])
    return s, rng.normal(0, 2, (n, 6)), rng.normal(0, 10, (n, 6))


@pytest.fixture(scope="module")
def lagrange_numeric():
    s, s_d, s_dd, E = eq.lagrange_equations()
    constants = dict(zip(eq.CONSTANTS, PARAMS.model_constants))
    return sp.lambdify([list(s), list(s_d), list(s_dd)], E.xreplace(constants), "numpy")


def test_collocation_dynamics_are_lagrange_equations(lagrange_numeric):
    """M s_dd - b, as the collocation evaluates it on CasADi's symbols and as NumPy does, equals the
    left side of SymPy's Lagrange equations at random states (one definition of the dynamics)."""
    sx, vx, ax = (casadi.SX.sym(n, 6) for n in "sva")
    out = dynamics.lagrange_with(casadi.sin, casadi.cos)([sx[i] for i in range(6)], [vx[i] for i in range(6)],
                                                    PARAMS.model_constants)
    M = casadi.reshape(casadi.vertcat(*out[:36]), 6, 6).T
    f = casadi.Function("f", [sx, vx, ax], [M @ ax - casadi.vertcat(*out[36:])])
    for s, v, a in zip(*random_states(20, 1)):
        expected = np.ravel(lagrange_numeric(s, v, a))
        assert np.allclose(f(s, v, a).full().ravel(), expected, rtol=1e-10, atol=1e-9)
        M_np, b_np = dynamics.mass_matrix_and_bias(s, v, PARAMS)
        assert np.allclose(M_np @ a - b_np, expected, rtol=1e-10, atol=1e-9)
        assert np.allclose(M_np, M_np.T) and np.all(np.linalg.eigvalsh(M_np) > 0)  # a mass matrix


def test_support_dynamics_obey_newton():
    """Foot fixed: the ground force the forward dynamics returns is m (a_cm + g) (eq. 11) and the
    foot does not move."""
    from biped.model.kinematics import body_accelerations, body_coordinates, centre_of_mass

    for s, v, _ in zip(*random_states(10, 2)):
        s[:3], v[:3] = 0.0, 0.0
        a, force = dynamics.accelerations(s, v, [5.0, -30.0, 20.0], PARAMS, support=True)
        assert np.all(a[:3] == 0.0)
        qdd = body_accelerations(s[3:], v[3:], a[3:], a[:2], PARAMS)
        a_cm = centre_of_mass(qdd, PARAMS)[0]
        m = PARAMS.total_mass
        assert np.allclose(force[:2], [m * a_cm[0], m * (a_cm[1] + PARAMS.g)], rtol=1e-9, atol=1e-8)
        assert np.isfinite(body_coordinates(s[3:], s[:2], PARAMS)).all()


def test_interpolation_is_exact_for_quadratic_acceleration():
    """Simpson's weights integrate a quadratic acceleration exactly, at the midpoint and the end."""
    rng = np.random.default_rng(3)
    c = rng.normal(size=3)
    a = lambda x: c[0] + c[1] * x + c[2] * x ** 2  # noqa: E731  (h = 1)
    for x in (0.5, 1.0, 0.3):
        v = c[0] * x + c[1] * x ** 2 / 2 + c[2] * x ** 3 / 3
        s = c[0] * x ** 2 / 2 + c[1] * x ** 3 / 6 + c[2] * x ** 4 / 12
        assert math.isclose(interpolation.velocity_weights(x, a(0), a(0.5), a(1)), v, rel_tol=1e-12, abs_tol=1e-14)
        assert math.isclose(interpolation.position_weights(x, a(0), a(0.5), a(1)), s, rel_tol=1e-12, abs_tol=1e-14)
    assert math.isclose(interpolation.position_weights(1.0, 1.0, 0.0, 0.0), 1 / 6)


def _flight_reference(n):
    """A flight with a smooth torque history integrated finely (RK4, 0.1 ms), at n intervals over 0.3 s:
    nodes and midpoints as a Solution's flight would hold them."""
    T = 0.3
    torque = lambda t: np.array([0.0, 40 * math.sin(9 * t), -30 * math.cos(7 * t)])  # noqa: E731

    def f(t, x):
        a, _ = dynamics.accelerations(x[:6], x[6:], torque(t), PARAMS, support=False)
        return np.concatenate([x[6:], a])

    times = np.linspace(0, T, 2 * n * 30 + 1)
    x0 = np.concatenate([[0, 0.2, 0, 1.0, 2.6, 0.3], [1.0, 2.0, 0, -1.0, 2.0, 0.5]])
    xs = integrate(f, times, x0)
    nodes, mids = xs[::60], xs[30::60]
    acc = lambda t, x: f(t, x)[6:]  # noqa: E731
    return T, times[::60], nodes, mids, acc, torque


@pytest.mark.parametrize("n", [4])
def test_interval_prediction_converges_at_fourth_order(n):
    """The transcription's state within an interval (from the node, its midpoint and the next node's
    accelerations) approaches the true motion as h^4: halving h cuts the error by more than 8."""
    errors = []
    for m in (n, 2 * n):
        T, t, nodes, mids, acc, torque = _flight_reference(m)
        worst = 0.0
        for k in range(m):
            sol = Solution(durations=(T, T, T), t=t[k:k + 2], phase=np.array([1, 1], np.int8),
                              s=nodes[k:k + 2, :6], s_d=nodes[k:k + 2, 6:],
                              s_dd=np.array([acc(t[k], nodes[k]), acc(t[k + 1], nodes[k + 1])]),
                              s_dd_mid=np.array([acc(t[k] + (t[1] - t[0]) / 2, mids[k]), np.zeros(6)]),
                              torque=np.array([torque(t[k]), torque(t[k + 1])]),
                              torque_mid=np.array([torque(t[k] + (t[1] - t[0]) / 2), np.zeros(3)]),
                              force=np.zeros((2, 3)), force_mid=np.zeros((2, 3)), travel=0.0, effort=0.0,
                              solver={"converged": True})
            s, v, _, _ = interval_state(sol, 0, [t[k + 1] - t[k]])
            worst = max(worst, float(np.max(np.abs(s[0] - nodes[k + 1, :6]))))
        errors.append(worst)
    assert errors[1] < errors[0] / 8, errors


def test_bad_input_names_the_parameter():
    with pytest.raises(ValueError, match="objective"):
        Problem(objective="height")
    with pytest.raises(ValueError, match="travel"):
        Problem(objective="effort")
    with pytest.raises(ValueError, match="nodes"):
        Problem(nodes=(1, 5, 5))
    with pytest.raises(ValueError, match="durations"):
        Problem(durations=((0.2, 0.1), (0.1, 1), (0.1, 1)))
    with pytest.raises(TypeError, match="limits"):
        Problem(limits={"mu": 1.0})
    with pytest.raises(ValueError, match="fraction"):
        Margins(fraction=-0.1)
    with pytest.raises(ValueError, match="grading"):
        Problem(grading=(1.0, 0.0, 1.0))
    with pytest.raises(ValueError, match="check_points"):
        Problem(check_points=(0.5,))
    for bad in (-0.01, math.nan):
        with pytest.raises(ValueError, match="rest_offset"):
            Problem(rest_offset=bad)
    with pytest.raises(ValueError, match="friction"):
        Margins(friction=0.0)
    with pytest.raises(ValueError, match="support"):
        Margins(support=-0.1)
    # refused before anything is built: friction above the checks' mu is no margin, and a rest the ZMP
    # margin does not allow
    with pytest.raises(ValueError, match="friction: 1.5 is above the checks' mu"):
        solve(PARAMS, Problem(margins=Margins(friction=1.5)), _rest_guess())
    with pytest.raises(ValueError, match="rest_offset: 0.07 m is not inside the foot's 0.05 m"):
        solve(PARAMS, Problem(margins=ROBUST, rest_offset=0.07), _rest_guess())


def test_the_limits_are_the_paper_scale_preset():
    """One definition: the collocation's limits are biped.analysis.limits' paper_scale preset (H1, the
    name notebook 9 imports, is it), its landing force the preset's max_grf over grf_window (no second
    copy)."""
    from biped.analysis.collocation.problem import PAPER_SCALE
    from biped.analysis.limits import preset

    lim = PAPER_SCALE
    assert lim == preset("paper_scale") and Problem().limits == lim and H1 is lim
    assert (lim.knee_min, lim.knee_max, lim.hip_max) == (0.0, 2.05, 2.5)
    assert lim.hip_min == CheckLimits().hip_min and lim.knee_torque == 600.0 and lim.hip_power == 2300.0
    assert (lim.max_grf, lim.grf_window) == (3.5, 0.005)
    from biped.analysis import collocation

    modules = [__import__(f"biped.analysis.collocation.{m.stem}", fromlist=["_"])
               for m in sorted(Path(collocation.__file__).parent.glob("*.py")) if m.stem != "__init__"]
    assert modules and not any(hasattr(m, "JumpLimits") for m in modules)


def test_mesh_widths_are_graded_and_sum_to_one():
    problem = Problem(nodes=(10, 5, 8), grading=(0.25, 1.0, 4.0))
    w = [problem.widths(p) for p in range(3)]
    assert all(abs(x.sum() - 1.0) < 1e-12 and np.all(x > 0) for x in w)
    assert w[0][-1] / w[0][0] == pytest.approx(0.25) and np.allclose(w[1], 0.2)
    assert w[2][-1] / w[2][0] == pytest.approx(4.0) and np.all(np.diff(w[2]) > 0)


def test_flat_foot_flight_holds_the_foot_and_obeys_lagrange():
    """Flight with the foot held flat: phi0'' = 0, and the ankle torque it returns, put into the free
    six-coordinate dynamics with the same knee and hip torques, gives back the same accelerations."""
    for s, v, _ in zip(*random_states(10, 4)):
        v[2] = 0.0
        torque = np.array([3.0, -40.0, 25.0])
        a, tau1 = dynamics.flat_foot_flight(s, v, torque, PARAMS)
        assert a[2] == 0.0
        free, _ = dynamics.accelerations(s, v, [tau1, torque[1], torque[2]], PARAMS, support=False, foot_flat=False)
        assert np.allclose(free, a, atol=1e-9)
        other, _ = dynamics.accelerations(s, v, torque, PARAMS, support=False, foot_flat=False)
        assert not np.allclose(other, a)  # the given ankle torque is not the one that holds the foot


def _rest_guess():
    """A crude guess without any simulation: the start posture held through three phases."""
    s0 = np.array([0, 0, 0, 1.2, 2.8, 1.4])
    t = np.linspace(0, 1.5, 31)
    phase = np.repeat(np.array([0, 1, 2], np.int8), [10, 10, 11])
    weight = PARAMS.total_mass * PARAMS.g
    force = np.where(phase[:, None] == 1, 0.0, [0.0, weight, 0.0])
    return Guess(t=t, s=np.repeat(s0[None], 31, 0), s_d=np.zeros((31, 6)), s_dd=np.zeros((31, 6)),
                    torque=np.zeros((31, 3)), force=force, phase=phase)


def test_a_solve_that_does_not_converge_is_flagged():
    problem = Problem(objective="effort", travel=0.3, nodes=(3, 3, 3), max_iter=2)
    solution = solve(PARAMS, problem, _rest_guess())
    assert solution.converged is False and solution.solver["iterations"] <= 2
    with pytest.raises(NotConvergedError, match="did not converge"):
        require_converged(solution)
    for name in ARRAYS:
        assert np.all(np.isfinite(getattr(solution, name)))


def test_verify_refuses_what_is_not_a_trajectory():
    from biped.mujoco.verify import verify

    with pytest.raises(TypeError, match="trajectory"):
        verify({"t": [0.0]})


def test_verify_refuses_a_landing_that_is_not_a_landing_function():
    """The nominal-landing hook is checked before MuJoCo runs, and what it returns is checked too."""
    from biped.engine.jump import simulate
    from biped.model.parameters import Parameters
    from biped.mujoco.verify import verify

    r = simulate(Parameters.configuration(1), error_control=False)
    with pytest.raises(TypeError, match="landing: 'tracked' is not a function"):
        verify(r, landing="tracked")
    with pytest.raises(TypeError, match="landing: returned NoneType"):
        verify(r, landing=lambda tr: None)


def test_optimal_notebook_writes_its_record(smoke_reports):
    """Notebook 9's record is under results.json runs.optimal_jump with the solver's keys; a converged
    solve brings checks, dynamics and the data file, a failed one neither (never drawn as a result)."""
    import json

    results = json.loads((smoke_reports / "results.json").read_text())
    record = results["runs"]["optimal_jump"]
    # (results.json holds no wall-clock time: the solver's seconds are in timings.json)
    assert set(record["solver"]) == {"name", "version", "converged", "iterations", "objective"}
    assert record["solver"]["name"] == "casadi+ipopt" and record["solver"]["version"] == casadi.__version__
    # the safe jump's row: one of this build's notebook-8 records that passes every check, else the 0.50 m jump
    named = [n for n in ("safe_jump_far", "safe_jump") if f"notebook 8, {n})" in record["safe_jump_row"]]
    if named:
        assert json.loads((smoke_reports / "runs" / f"{named[0]}.json").read_text())["checks"]["ok"]
    else:
        assert record["safe_jump_row"] == "safe 0.50 m jump, paper's method (docs/safe-jump.md)"
    data_file = smoke_reports / "data" / "optimal_jump.npz"
    if record["solver"]["converged"]:
        assert {"checks", "dynamics", "defects"} <= set(record)
        data = np.load(data_file)
        assert set(data.files) >= {"t", "q", "qd", "phase", "torque", "grf"}
        assert np.all(np.diff(data["t"]) > 0) and np.max(np.diff(data["t"])) <= PARAMS.dt + 1e-12
        rest = record["problem"]["rest_offset"]
        if rest is not None:  # starts and ends static, the CoM within rest_offset of the foot centre
            from biped.model.kinematics import centre_of_mass

            com = centre_of_mass(data["q"][[0, -1]], PARAMS)[:, 0] - data["q"][[0, -1], 0]
            assert np.all(np.abs(com) <= rest + 1e-6)
            weight = PARAMS.total_mass * PARAMS.g
            assert abs(data["grf"][0, 1] - weight) < 1e-3 * weight and abs(data["grf"][-1, 1] - weight) < 1e-3 * weight
    else:
        assert "checks" not in record and not data_file.exists()


def test_active_constraints_name_what_is_at_its_bound():
    """A torque at its bound (with the margin) in the stance is named, with its phase; nothing else of a
    robot standing still is."""
    weight = PARAMS.total_mass * PARAMS.g
    phase = np.repeat(np.array([0, 1, 2], np.int8), 3)
    t = np.concatenate([[0, 0.15, 0.3], 0.3 + np.array([0, 0.15, 0.3]), 0.6 + np.array([0, 0.25, 0.5])])
    s = np.repeat(np.array([[0, 0, 0, 1.2, 2.8, 1.4]]), 9, 0)
    torque = np.zeros((9, 3))
    torque[1, 1] = 0.98 * 600.0
    force = np.where(phase[:, None] == 1, 0.0, [0.0, weight, 0.0])
    z = np.zeros((9, 6))
    sol = Solution(durations=(0.3, 0.3, 0.5), t=t, phase=phase, s=s, s_d=z, s_dd=z, s_dd_mid=z, torque=torque,
                      torque_mid=np.zeros((9, 3)), force=force, force_mid=force.copy(), travel=0.0, effort=0.0,
                      solver={"converged": True})
    assert active_constraints(sol, PARAMS) == {"knee torque": "stance"}
    # the rest's bounds at the ends and the torso's range throughout (phi3 = 1.4: 0.171 rad from upright)
    from dataclasses import replace

    from biped.analysis.collocation.dynamics import com_x
    offset = com_x(s[0], PARAMS, np.sin, np.cos)
    held = Problem(rest_torso=0.171, torso_range=0.171, rest_offset=abs(offset) * 1.005)
    found = active_constraints(sol, PARAMS, held)
    assert found["torso range"] == "stance, flight, landing" and found["rest torso"] == "start, end"
    assert found["rest CoM offset"] == "start, end"  # the landing's sole centre at travel 0, as the stance's
    assert "rest torso" not in active_constraints(sol, PARAMS, replace(held, rest_torso=0.3))


# -- the collocation in parts (issue 25) ----------------------------------------------------------------
def test_the_collocation_is_in_short_parts():
    """No module of biped/analysis/collocation/ over 500 lines, no function over 60 (issue 25: the solve was
    one function of 238 lines that built the program, picked the start, called IPOPT and read the answer)."""
    import ast

    from biped.analysis import collocation

    folder = Path(collocation.__file__).parent
    for path in sorted(folder.glob("*.py")):
        text = path.read_text()
        assert len(text.splitlines()) <= 500, path.name
        for node in ast.walk(ast.parse(text)):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                assert node.end_lineno - node.lineno + 1 <= 60, f"{path.name}: {node.name}"


def test_the_start_and_the_reading_are_inverses():
    """A program's initial point read back as a Solution (read_solution) and set again in a new program of
    the same problem (Transcription.start_at) gives the same point, to the rounding of the torques' and
    forces' scaling; so the reading and the constraint evaluation address the same variables."""
    from biped.analysis.collocation.solve import read_solution
    from biped.analysis.collocation.transcription import Transcription

    problem = Problem(objective="effort", travel=0.3, nodes=(2, 3, 2), support_points=(0.25,), contact_points=(0.9,))
    first = Transcription(PARAMS, problem)
    first.start(_rest_guess())
    at_start = lambda e: first.opti.value(e, first.opti.initial())  # noqa: E731
    solution = read_solution(first, at_start, False, 0.0, {"return_status": "start", "iter_count": 0})
    assert [int(np.sum(solution.phase == c)) for c in (0, 1, 2)] == [3, 4, 3]
    second = Transcription(PARAMS, problem)
    second.start_at(solution)
    x1, x2 = (np.ravel(n.opti.value(n.opti.x, n.opti.initial())) for n in (first, second))
    assert x1.shape == x2.shape and np.allclose(x1, x2, rtol=1e-14, atol=1e-12)


def test_the_constraint_violation_of_a_stopped_solve_is_large_and_refuses_another_mesh():
    from biped.analysis.collocation.transcription import constraint_violation

    problem = Problem(objective="effort", travel=0.3, nodes=(2, 2, 2), support_points=(0.25,),
                      contact_points=(0.9,), max_iter=3)
    solution = solve(PARAMS, problem, _rest_guess())
    assert not solution.converged
    assert 1e-6 < constraint_violation(PARAMS, problem, solution) < math.inf
    with pytest.raises(ValueError, match="nodes per phase"):
        constraint_violation(PARAMS, Problem(nodes=(3, 2, 2)), solution)


def test_the_stages_and_the_options():
    from biped.analysis.collocation.problem import WIDE
    from biped.analysis.collocation.solve import ipopt_options, stage_plan

    problem = Problem(nodes=(3, 3, 3), tol=1e-7, max_iter=50)
    plan = stage_plan(problem)
    assert [(p.objective, p.travel, p.limits) for p in plan] == [("effort", 0.5, WIDE), ("effort", 0.5, H1),
                                                                ("travel", None, H1)]
    assert plan[-1] is problem and all(p.nodes == (3, 3, 3) for p in plan)
    assert len(stage_plan(problem, wide=False)) == 2 and stage_plan(problem, start_travel=None) == [problem]
    options = ipopt_options(problem)
    assert (options["ipopt.tol"], options["ipopt.max_iter"], options["ipopt.print_level"]) == (1e-7, 50, 0)
    assert ipopt_options(problem, verbose=True)["ipopt.print_level"] == 5


def _parameters_cell(notebook: str) -> dict:
    """The literals of a notebook's ``parameters`` cell."""
    import ast
    import json

    cells = json.loads((Path(__file__).resolve().parents[1] / "notebooks" / notebook).read_text())["cells"]
    (cell,) = [c for c in cells if "parameters" in c.get("metadata", {}).get("tags", [])]
    tree = ast.parse("".join(cell["source"]))
    return {n.targets[0].id: ast.literal_eval(n.value) for n in tree.body if isinstance(n, ast.Assign)}


def test_the_bound_starts_as_notebook_9_does():
    """``python -m biped optimal``'s defaults (biped.analysis.collocation.bound) are notebook 9's parameters:
    the safe jump it starts from, its plan, the robust design and its rest, the mesh."""
    from biped.analysis.collocation import bound

    cell = _parameters_cell("09_optimal_jump.ipynb")
    assert bound.SAFE_JUMP == cell["safe_params"] and bound.SAFE_PLAN == cell["safe_plan"]
    assert f"config{bound.CONFIG[-1]}" == cell["config"] and cell["robust"] is True
    assert bound.ROBUST_REST == cell["rest_offset"] and Problem().nodes == tuple(cell["nodes"])
    far, least = bound.problems(1.0)
    assert (far.objective, least.objective, least.travel) == ("travel", "effort", 1.0)
    assert far.margins == ROBUST and far.rest_offset == cell["rest_offset"]
    plain = bound.problems(None, robust=False, nodes=(4, 4, 5))
    assert len(plain) == 1 and plain[0].margins == Margins() and plain[0].rest_offset is None
    assert plain[0].nodes == (4, 4, 5)


def _solution(travel, converged=True):
    z = np.zeros((9, 6))
    return Solution(durations=(0.3, 0.3, 0.5), t=np.arange(9.0), phase=np.repeat(np.array([0, 1, 2], np.int8), 3),
                    s=z, s_d=z, s_dd=z, s_dd_mid=z, torque=np.zeros((9, 3)), torque_mid=np.zeros((9, 3)),
                    force=np.zeros((9, 3)), force_mid=np.zeros((9, 3)), travel=travel, effort=0.1,
                    solver={"converged": converged, "status": "x", "iterations": 1, "objective": 0.0, "seconds": 0.0})


def test_the_bound_solves_the_least_effort_from_the_farthest_jump(monkeypatch):
    """As notebook 9: the least effort from the farthest jump's answer, one restart each; a distance beyond
    a converged farthest jump is not solved."""
    from biped.analysis.collocation import bound

    calls = []

    def fake(params, problem, guess, start_travel, restarts):
        calls.append((problem.objective, guess.label, start_travel, restarts))
        return _solution(1.2)

    monkeypatch.setattr(bound, "solve_staged", fake)
    monkeypatch.setattr(bound, "guess_from_solution", lambda s: Guess(*[None] * 7, label="from the farthest"))
    start = Guess(*[None] * 7, label="safe")
    assert len(bound.solve_bound(PARAMS, bound.problems(1.0), start)) == 2
    assert calls == [("travel", "safe", None, 1), ("effort", "from the farthest", None, 1)]
    calls.clear()
    assert len(bound.solve_bound(PARAMS, bound.problems(1.5), start)) == 1 and len(calls) == 1
