"""The notebooks: committed clean, each with one parameters cell, each running headless (smoke)."""

import json

import nbformat
import numpy as np
import pytest

from conftest import ROOT, RUN_FILES, run_notebook, smoke_parameters

NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb"))


def test_notebooks_are_numbered_and_each_has_runs():
    names = [nb.stem for nb in NOTEBOOKS]
    assert names == sorted(names) and all(n[:2].isdigit() for n in names)
    assert {f.parent.name for f in RUN_FILES} == set(names)


@pytest.mark.parametrize("notebook", NOTEBOOKS, ids=lambda p: p.stem)
def test_committed_without_outputs_with_one_parameters_cell(notebook):
    nb = nbformat.read(notebook, as_version=4)
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert all(not c.outputs and c.execution_count is None for c in code), "strip outputs before committing"
    tagged = [c for c in code if "parameters" in c.metadata.get("tags", [])]
    assert len(tagged) == 1
    assert "smoke" in tagged[0].source and "output" in tagged[0].source
    # literals only: every line is a comment or `name = literal` (numbers, strings, tuples and lists of them)
    import ast
    for statement in ast.parse(tagged[0].source).body:
        assert isinstance(statement, ast.Assign) and len(statement.targets) == 1, ast.dump(statement)
        ast.literal_eval(statement.value)


@pytest.mark.parametrize("run_file", RUN_FILES, ids=lambda p: p.stem)
def test_run_files_name_only_parameters_of_their_notebook(run_file):
    import yaml
    nb = nbformat.read(ROOT / "notebooks" / f"{run_file.parent.name}.ipynb", as_version=4)
    cell = next(c for c in nb.cells if "parameters" in c.metadata.get("tags", []))
    import ast
    names = {s.targets[0].id for s in ast.parse(cell.source).body}
    assert set(yaml.safe_load(run_file.read_text()) or {}) <= names


def test_one_notebook_run_headless(tmp_path):
    """The fast tier's one notebook run (tests/tiers.py): the support phase's run of configuration 1, smoke
    parameters, into a reports folder of its own."""
    run_file = ROOT / "notebooks" / "runs" / "02_support_phase" / "support_config1.yaml"
    reports = tmp_path / "reports"
    result = run_notebook(ROOT / "notebooks" / "02_support_phase.ipynb", smoke_parameters(run_file, reports),
                          reports, run_file.stem)
    assert result.returncode == 0, result.stderr[-3000:]
    assert (reports / "notebooks" / "support_config1.ipynb").exists()
    for stem in ("fig2_com_support_config1", "fig3_support_support_config1"):
        assert (reports / "figures" / f"{stem}.png").stat().st_size > 1000


def test_derivation_notebook_ran_and_drew_the_jacobian(smoke_reports):
    assert (smoke_reports / "notebooks" / "derivation.ipynb").exists()
    assert (smoke_reports / "figures" / "derivation_jacobian_sparsity.png").stat().st_size > 1000


@pytest.mark.parametrize("config", ["config1", "config2"])
def test_support_notebook_wrote_figs_2_and_3(smoke_reports, config):
    for stem in (f"fig2_com_support_{config}", f"fig3_support_support_{config}", f"stance_quantities_support_{config}"):
        for suffix in (".png", ".svg"):
            assert (smoke_reports / "figures" / f"{stem}{suffix}").stat().st_size > 1000


@pytest.mark.parametrize("config, figure", [("config1", 4), ("config2", 5), ("config1_zero_force", 4),
                                            ("config2_zero_force", 5)])
def test_jump_notebook_wrote_figures_data_and_record(smoke_reports, config, figure):
    for stem in (f"fig{figure}_jump_{config}", f"paths_{config}", f"gap_{config}"):
        assert (smoke_reports / "figures" / f"{stem}.png").exists() and (smoke_reports / "figures" / f"{stem}.svg").exists()
    data = np.load(smoke_reports / "data" / f"{config}.npz")
    assert data["q"].shape == (len(data["t"]), 12) and data["qd"].shape == data["q"].shape
    assert set(np.unique(data["phase"])) == {0, 1}
    record = json.loads((smoke_reports / "runs" / f"{config}.json").read_text())
    assert record["parameters"]["phi1"] == pytest.approx({"config1": np.pi / 3 - 0.1, "config2": np.pi / 3 + 0.02}[config[:7]])
    assert record["parameters"]["profile"] == ("zero-force" if config.endswith("zero_force") else "paper")
    # the paper: "the torso is almost horizontal at the top of the flight"; here it is pitched up
    assert 10 <= record["torso_pitch_at_apex"] <= 35


def test_map_notebook_counts_every_jump(smoke_reports):
    record = json.loads((smoke_reports / "runs" / "jump_map.json").read_text())
    n = record["grid"]
    assert sum(record["phi1_Ts"].values()) == n * n == sum(record["phi1_phi2"].values())
    assert record["phi1_Ts"].get("feasible", 0) > 0
    for stem in ("map_phi1_Ts", "map_phi1_Ts_causes", "map_phi1_phi2", "map_phi1_phi2_causes"):
        assert (smoke_reports / "figures" / f"{stem}.png").exists()
    data = np.load(smoke_reports / "data" / "jump_map_phi1_Ts.npz")
    assert len(data["phi1"]) == n * n and "failure" in data.files and "foot_horizontal_distance" in data.files


def test_obstacle_notebook_solved_its_target(smoke_reports):
    record = json.loads((smoke_reports / "runs" / "obstacle.json").read_text())
    assert record["feasible"], record["message"]
    solution = record["solution"]
    assert abs(solution["landing_distance"] - record["target"]["D"]) <= 1e-3
    assert solution["clearance"] >= record["target"]["H"] - 1e-3
    assert (smoke_reports / "recordings" / "obstacle_D1_H0.5.rrd").exists()
    data = np.load(smoke_reports / "data" / "obstacle_D1_H0.5.npz")
    assert data["torque"].shape == (len(data["t"]), 3) and data["grf"].shape == (len(data["t"]), 2)
    # the search keeps the geometric preset (hip up to pi); by paper_scale it fails the hip range honestly
    assert record["jump"]["checks_geometric"]["ok"] and "peak_torque" in record["jump"]


def test_calibration_notebook_fitted(smoke_reports):
    record = json.loads((smoke_reports / "runs" / "calibration.json").read_text())
    assert set(record) >= {"fit", "defaults", "elasticities"}
    assert 0.1 <= record["fit"]["Ts"] <= 0.4
    assert (smoke_reports / "figures" / "calibration_sensitivity_config1.png").exists()


def test_a_failing_cell_names_notebook_and_cell_and_changes_nothing(tmp_path):
    nb = nbformat.v4.new_notebook()
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    params = nbformat.v4.new_code_cell("output = ''\nsmoke = False")
    params.metadata["tags"] = ["parameters"]
    nb.cells = [params,
                nbformat.v4.new_code_cell("from pathlib import Path\n(Path(output) / 'figures').mkdir()\n"
                                          "(Path(output) / 'figures' / 'half.png').write_text('x')"),
                nbformat.v4.new_code_cell("raise RuntimeError('deliberate failure')")]
    notebook = tmp_path / "99_broken.ipynb"
    nbformat.write(nb, notebook)
    reports = tmp_path / "reports"
    result = run_notebook(notebook, {}, reports, "broken")
    assert result.returncode != 0
    assert "99_broken.ipynb" in result.stderr and "cell 3" in result.stderr and "deliberate failure" in result.stderr
    assert not (reports / "figures").exists() and not (reports / "notebooks").exists()


@pytest.mark.parametrize("config", ["config1", "config2", "config1_landing", "config2_landing"])
def test_dynamics_notebook_lands_its_record_under_the_jump_run(smoke_reports, config):
    """Notebook 07's MuJoCo record of jump run X ends up under results.json runs.X.dynamics; the paper's
    landings fall, the landing-aware ones stand."""
    results = json.loads((smoke_reports / "results.json").read_text())
    dynamics = results["runs"][config]["dynamics"]
    assert "parameters" in results["runs"][config]  # merged into the jump's record, not replacing it
    assert dynamics["engine"]["name"] == "MuJoCo" and dynamics["inverse_dynamics_error"] <= 1e-6
    for mode in ("open_loop", "tracking"):
        assert set(dynamics[mode]) >= {"max_com_error", "touchdown_time", "foot_horizontal_distance"}
        assert dynamics[mode]["max_com_error"] <= 2e-3
    landing = dynamics["landing"]
    if config.endswith("_landing"):
        assert landing["stands"] is True and landing["fall_time"] is None
    else:
        assert landing["stands"] is False and landing["fall_time"] > 0  # the paper's landing falls
    assert set(landing["peak_torque"]) == {"ankle", "knee", "hip"} and landing["peak_vertical_grf"] > 0
    assert (smoke_reports / "recordings" / f"dynamics_{config}.rrd").stat().st_size > 1000
    assert (smoke_reports / "figures" / f"mujoco_landing_{config}.png").exists()


def test_safe_jump_notebook_wrote_its_products(smoke_reports):
    record = json.loads((smoke_reports / "runs" / "safe_jump.json").read_text())
    assert set(record["checks"]) >= {"ok", "grf_ok", "max_vertical_grf_averaged"}
    assert record["checks"]["limits"]["max_grf"] == 3.5
    assert record["integration_error"]["estimate"] <= record["parameters"]["tol"]  # the landing included
    campaign = record["dynamics"]["campaign"]
    assert len(campaign) == 2 and all(set(c) >= {"seed", "perturbation", "stands", "peak_vertical_grf_mg",
                                                 "peak_torque"} for c in campaign)
    assert "stands" in record["dynamics"]["landing"] and record["design"]["message"]
    data = np.load(smoke_reports / "data" / "safe_jump.npz")
    assert set(data.files) == {"t", "q", "qd", "phase", "torque", "grf"}
    for path in ("recordings/safe_jump.rrd", "animations/safe_jump.gif", "runs/safe_jump_far.json"):
        assert (smoke_reports / path).exists()


def test_h1_notebook_wrote_its_record_under_its_robot_and_preset(smoke_reports):
    """Notebook 10: its record names robot and preset; the lumped H1 weighs what the MJCF weighs and its CoM is
    MuJoCo's subtree_com (to 1e-9); the bound, when it converged, carries its checks and its 3D verdict."""
    record = json.loads((smoke_reports / "runs" / "h1_jump.json").read_text())
    assert (record["robot"], record["preset"]) == ("h1", "h1")
    lumped = record["lumped"]
    assert abs(sum(lumped["mass"]) - lumped["mjcf_mass"]) < 1e-9 and lumped["com_error_vs_subtree_com"] < 1e-9
    assert (smoke_reports / "figures" / "h1_lumped_body_h1_jump.png").stat().st_size > 1000
    assert record["designed"]["robot"] == "h1" and isinstance(record["designed"]["feasible"], bool)
    if record["solver"]["converged"]:
        assert "ankle_range_ok" in record["checks"] and isinstance(record["dynamics"]["landing"]["stands"], bool)
        assert (smoke_reports / "figures" / "h1_replay_h1_jump.png").stat().st_size > 1000
    results = json.loads((smoke_reports / "results.json").read_text())
    assert results["runs"]["h1_jump"]["robot"] == "h1"
