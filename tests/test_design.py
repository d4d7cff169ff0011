import math

import pytest

from biped.analysis import design as designer
from biped.analysis.checks import check_jump
from biped.analysis.limits import PRESETS
from biped.engine.jump import simulate
from biped.engine.landing import LandingPlan
from biped.model.parameters import Parameters

H1 = PRESETS["paper_scale"]


def test_margins_are_zero_on_a_limit_and_name_every_limit():
    checks = {f"peak_{k}_{j}": getattr(H1, f"{j}_{k}") / 2 for j in ("ankle", "knee", "hip")
              for k in ("torque", "speed", "power")}
    weight = 100.0
    checks.update({"max_vertical_grf_averaged": H1.max_grf * weight, "required_friction": 0.25,
                   "knee_max_flexion": H1.knee_max, "knee_min_flexion": H1.knee_min + 0.1,
                   "hip_max_flexion": 1.0, "hip_min_flexion": H1.hip_min})
    m = designer.margins(checks, H1, weight)
    assert m["landing force"] == pytest.approx(0.0) and m["knee flexion max"] == 0.0 and m["hip flexion min"] == 0.0
    assert m["knee torque"] == pytest.approx(0.5) and m["friction"] == pytest.approx(0.75)
    assert m["knee flexion min"] == pytest.approx(0.1 / (H1.knee_max - H1.knee_min))
    assert len(m) == 9 + 2 + 4


def test_screen_predicts_the_simulated_touchdown():
    # the closed-form screen (ballistic CoM, capture gap) against the whole landing-aware jump
    c = designer.Candidate((math.pi / 3 - 0.1, math.pi, math.pi, 0.203, 0.5, 1.5, 0.55, 0.25, 0.0), "paper", "paper")  # config1_landing
    base = Parameters()
    row = designer.screen([c], base, H1, base.dt)[0]
    r = simulate(c.parameters(base, base.dt), landing=c.plan(1e-4), error_control=False)
    assert row["Tf"] == pytest.approx(r.flight_time, abs=2e-3)
    assert row["D"] == pytest.approx(r.foot_horizontal_distance, abs=0.02)


def test_screen_of_the_torso_family_predicts_the_touchdown_and_keeps_the_zmp_in_the_foot():
    # the safe 0.5 m jump's takeoff (docs/safe-jump.md) with a torso-pitch landing: the screen replaces the
    # touchdown offset by the one of least point-mass ZMP; the simulated landing then lands there
    values = (0.7711876399902858, 2.301121373193855, 2.301121373193855 - 1.2453043861993367, 0.11068972119742909,
              0.7732427468987686, 1.293482691794272, 0.85, 0.25, 0.0, -0.2, 0.5, 1.0, 0.6)
    candidates = [designer.Candidate(values, "zero-force", "torso")]
    base = Parameters()
    row = designer.screen(candidates, base, H1, 2e-3)[0]
    c = candidates[0]
    assert c.values[9] != -0.2 and row["zmp"] <= base.l0 / 2
    r = simulate(c.parameters(base, 2e-3), landing=c.plan(1e-4), error_control=False)
    assert r.com[r.touchdown_index, 0] - r.foot[r.touchdown_index, 0] == pytest.approx(c.values[9], abs=1e-8)
    assert row["Tf"] == pytest.approx(r.flight_time, abs=2e-3)
    assert row["D"] == pytest.approx(r.foot_horizontal_distance, abs=0.02)


def test_a_failed_design_names_the_limit_that_binds():
    d = designer.design(1.0, simulations=20, samples=300, seed=0)
    assert not d.feasible or d.margin >= 0
    if not d.feasible and d.params is not None:
        assert d.binding in d.margins and d.margins[d.binding] == min(d.margins.values()) and d.margin < 0
        assert d.binding in d.message
    assert d.row()["D"] == 1.0


def test_the_search_is_bounded_by_a_count_of_simulations_unless_only_a_budget_is_given():
    """The count by default and over a budget, so the answer is the same at any speed; a budget alone bounds
    by wall time (here none: nothing is simulated)."""
    first = designer.design(0.5, simulations=3, budget=1e-9, samples=100)
    again = designer.design(0.5, simulations=3, samples=100)
    assert first.simulated == again.simulated == 3 and first.reaching > 0
    assert {**first.row(), "seconds": 0} == {**again.row(), "seconds": 0}
    assert designer.design(0.5, budget=1e-9, samples=100).simulated == 0


def test_one_default_bound_in_the_api_the_command_and_notebook_8():
    import ast
    import inspect

    import nbformat

    from biped.cli.main import build_parser
    from conftest import ROOT

    defaults = {k: v.default for k, v in inspect.signature(designer.design).parameters.items()}
    assert (defaults["simulations"], defaults["budget"], defaults["samples"]) == (None, None, designer.SAMPLES)
    args = build_parser().parse_args(["design", "--distance", "1"])
    assert (args.simulations, args.budget, args.samples) == (None, None, designer.SAMPLES)  # None: SIMULATIONS
    nb = nbformat.read(ROOT / "notebooks" / "08_safe_jump.ipynb", as_version=4)
    cell = next(c for c in nb.cells if "parameters" in c.metadata.get("tags", []))
    values = {s.targets[0].id: ast.literal_eval(s.value) for s in ast.parse(cell.source).body}
    assert (values["simulations"], values["samples"]) == (designer.SIMULATIONS, designer.SAMPLES)


def test_the_envelope_is_bounded_by_a_count_of_simulations_and_repeats_exactly():
    """explore simulates the first `simulations` screened candidates whatever the machine's speed: the same
    rows twice, a prefix of a longer exploration's rows, and notebook 8's default is the API's."""
    import ast

    import nbformat

    from conftest import ROOT

    two = designer.explore(simulations=2, samples=100)
    assert two == designer.explore(simulations=2, samples=100)
    four = designer.explore(simulations=4, samples=100)
    assert 0 < len(two) <= 2 and len(two) <= len(four) <= 4 and four[:len(two)] == two
    nb = nbformat.read(ROOT / "notebooks" / "08_safe_jump.ipynb", as_version=4)
    cell = next(c for c in nb.cells if "parameters" in c.metadata.get("tags", []))
    values = {s.targets[0].id: ast.literal_eval(s.value) for s in ast.parse(cell.source).body}
    assert values["explore_simulations"] == designer.EXPLORE_SIMULATIONS


@pytest.mark.parametrize("kwargs, name", [({"simulations": 0}, "simulations"), ({"simulations": 1.5}, "simulations"),
                                          ({"simulations": True}, "simulations"), ({"samples": 0}, "samples")])
def test_bad_exploration_arguments(kwargs, name):
    with pytest.raises(ValueError, match=f"^{name}: "):
        designer.explore(**kwargs)


@pytest.mark.parametrize("kwargs, name", [({"D": 0.0}, "D"), ({"D": 1.0, "budget": -1.0}, "budget"),
                                          ({"D": 1.0, "budget": math.inf}, "budget"),
                                          ({"D": 1.0, "simulations": 0}, "simulations"),
                                          ({"D": 1.0, "simulations": 2.5}, "simulations"),
                                          ({"D": 1.0, "obstacle": -0.1}, "obstacle"),
                                          ({"D": 1.0, "samples": 0}, "samples"),
                                          ({"D": 1.0, "samples": None}, "samples"),
                                          ({"D": 1.0, "family": "other"}, "family")])
def test_bad_arguments(kwargs, name):
    D = kwargs.pop("D")
    with pytest.raises(ValueError, match=f"^{name}: "):
        designer.design(D, **kwargs)


def test_landing_jump_error_estimate_covers_the_landing():
    # the step-doubling estimate of a landing-aware jump compares its landing too, and is within tol
    p = Parameters.configuration(2, kappa_y=0.5, dt=2e-3)
    r = simulate(p, landing=LandingPlan(touchdown_height=0.5, drop=0.25, rest_tolerance=1e-4))
    e = r.integration_error
    assert e["estimate"] <= p.tol and {"final_com_offset", "landing_drop", "final_phi2"} <= set(e["by_outcome"])
    assert r.params.dt == e["dt"] <= p.dt
    checks = check_jump(r)
    assert checks["limits"] == H1.as_dict()
