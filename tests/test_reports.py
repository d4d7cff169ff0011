"""results.json and the determinism of the reports' data (the pages: tests/test_book.py)."""

import json

import numpy as np

from biped.model.parameters import Parameters
from biped.reports.index import CLOCK, build, split_clock

PARAMETER_NAMES = ["l0", "l1", "l2", "l3", "m0", "m1", "m2", "m3", "I0", "I1", "I2", "I3", "g", "Ts", "profile",
                   "kappa_y", "kappa_x", "dt", "tol", "phi1", "phi2", "phi3", "com0", "com1", "com2", "com3",
                   "perp0", "perp1", "perp2", "perp3", "ankle_height", "heel", "toe"]


def test_results_json_keys_and_types(smoke_reports):
    results = json.loads((smoke_reports / "results.json").read_text())
    assert set(results["runs"]) == {"config1", "config2", "config1_zero_force", "config2_zero_force",
                                    "config1_landing", "config2_landing", "safe_jump", "safe_jump_far",
                                    "optimal_jump", "h1_jump"}
    for name, run in results["runs"].items():
        if name in ("optimal_jump", "h1_jump"):  # the collocation's records (notebooks 9, 10): tests/test_optimal.py,
            continue                            # tests/test_notebooks.py
        assert list(run["parameters"]) == PARAMETER_NAMES == list(Parameters.names())
        assert isinstance(run["parameters"]["profile"], str)
        assert all(isinstance(v, float) for k, v in run["parameters"].items() if k != "profile")
        takeoff = run["takeoff"]
        assert isinstance(takeoff["t"], float) and len(takeoff["com"]) == 2 and len(takeoff["com_velocity"]) == 2
        for key in ("flight_time", "foot_horizontal_distance", "foot_max_height", "com_max_height",
                    "max_constraint_residual", "max_abs_angular_momentum", "max_abs_zmp"):
            assert isinstance(run[key], float) and np.isfinite(run[key]), key
        assert run["max_constraint_residual"] <= 1e-9 and run["max_abs_zmp"] <= 1e-9
        # every jump, a landing-aware one included (its landing too: biped.engine.jump.LANDING_OUTCOMES)
        assert 0 <= run["integration_error"]["estimate"] <= run["parameters"]["tol"]
        assert set(run["peak_joint_speed"]) == {"ankle", "knee", "hip"}
        if not name.startswith("safe_jump"):  # the designer's jumps are no configuration of the paper's
            assert "foot_horizontal_distance" in run["paper"]
        assert isinstance(run["checks"]["ok"], bool)


def test_wall_clock_times_are_split_off_and_nothing_else_is():
    record = {"a": 1.0, "seconds": 2.5, "solver": {"iterations": 3, "seconds": 0.1, "stages": [{"seconds": 4},
                                                                                            {"x": [1, 2]}]},
              "flag": {"seconds": True}, "label": "seconds"}
    kept, times = split_clock(record)
    assert kept == {"a": 1.0, "solver": {"iterations": 3, "stages": [{}, {"x": [1, 2]}]}, "flag": {"seconds": True},
                    "label": "seconds"}
    assert times == {"seconds": 2.5, "solver/seconds": 0.1, "solver/stages/0/seconds": 4}
    assert split_clock(kept) == (kept, {})


def test_results_json_holds_no_wall_clock_time(smoke_reports):
    """results.json is the same on every machine; the build's clock readings are in timings.json."""
    text = (smoke_reports / "results.json").read_text()
    assert f'"{CLOCK}":' not in text
    times = json.loads((smoke_reports / "timings.json").read_text())
    assert times and all(k.endswith(f"/{CLOCK}") or k == CLOCK for k in times)


def test_results_are_deterministic(smoke_reports, tmp_path):
    before = (smoke_reports / "results.json").read_bytes()
    build(smoke_reports)
    assert (smoke_reports / "results.json").read_bytes() == before


def test_a_rebuilt_run_gives_the_same_bytes(smoke_reports, tmp_path):
    """Figures (PNG and SVG), data and the run's record are byte-identical from one build to the next."""
    import yaml

    from conftest import ROOT, run_notebook

    run_file = ROOT / "notebooks" / "runs" / "03_flight_and_jump" / "config1.yaml"
    again = tmp_path / "reports"
    result = run_notebook(ROOT / "notebooks" / "03_flight_and_jump.ipynb",
                          {**yaml.safe_load(run_file.read_text()), "smoke": True}, again, "config1")
    assert result.returncode == 0, result.stderr
    compared = [p.relative_to(again) for p in again.rglob("*")
                if p.is_file() and p.parts[-2] in ("figures", "data", "runs", "animations")]
    assert len(compared) >= 10
    for relative in compared:
        assert (again / relative).read_bytes() == (smoke_reports / relative).read_bytes(), relative
