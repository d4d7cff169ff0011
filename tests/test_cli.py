import json
import math
import subprocess
import sys

import numpy as np
import pytest

from biped.cli.main import main
from biped.model.parameters import Parameters


def test_jump_prints_and_writes(tmp_path, capsys):
    assert main(["jump", "--config", "2", "--set", "kappa_y=0.7", "--output", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "foot horizontal distance" in out
    data = np.load(tmp_path / "config2.npz")
    assert set(data.files) == {"t", "q", "qd", "phase", "torque", "grf"} and data["q"].shape[1] == 12
    assert data["torque"].shape == (len(data["t"]), 3) and data["grf"].shape == (len(data["t"]), 2)
    record = json.loads((tmp_path / "config2.json").read_text())
    assert set(Parameters.names()) <= set(record["parameters"])
    assert record["parameters"]["kappa_y"] == 0.7 and record["parameters"]["I3"] == pytest.approx(0.6)
    for key in ("takeoff", "flight_time", "foot_horizontal_distance", "foot_max_height", "com_max_height",
                "max_constraint_residual", "max_abs_angular_momentum", "max_abs_zmp", "checks", "peak_torque",
                "peak_power"):
        assert key in record
    assert len(data["t"]) == len(data["q"])


@pytest.mark.parametrize("args, message", [
    (["--set", "Ts=-1"], "Ts: -1.0 must be positive"),
    (["--set", "l1=0"], "l1: 0.0 must be positive"),
    (["--set", "Tss=0.2"], "Tss: unknown parameter"),
    (["--set", "profile=fast"], "profile: unknown profile 'fast'"),
    (["--set", "m3=abc"], "m3: 'abc' is not a number"),
    (["--set", "phi1=nan"], "phi1: nan is not finite"),
    (["--config", "7"], "config: unknown configuration"),
    (["--drop", "0.2"], "--drop: only with --landing"),
    (["--landing", "--drop", "-1"], "landing drop: -1.0 must be a positive finite number"),
    (["--landing", "--rise", "x"], "rise: 'x' is not a number"),
    (["--limits", "h2"], "--limits: unknown preset 'h2'"),
])
def test_bad_values_exit_2_with_one_line_and_no_file(tmp_path, args, message):
    out = tmp_path / "out"
    result = subprocess.run([sys.executable, "-m", "biped", "jump", *args, "--output", str(out)],
                            capture_output=True, text=True)
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0]
    assert not out.exists() or list(out.iterdir()) == []


def test_singular_jump_exits_1_and_writes_nothing(tmp_path, capsys):
    code = main(["jump", "--set", "phi1=1", "--set", "phi2=1", "--set", "phi3=1", "--output", str(tmp_path)])
    assert code == 1
    assert "condition number" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("args, message", [
    (["--formulation", "x"], "invalid choice: 'x'"),
    (["--set"], "expected one argument"),
    (["--name", "../escape"], "--name: '../escape' must be a plain file name stem"),
    (["--set", "dt=1e-300"], "dt: 1e-300 s is too small"),
])
def test_argument_errors_are_one_line_too(tmp_path, args, message):
    result = subprocess.run([sys.executable, "-m", "biped", "jump", *args, "--output", str(tmp_path / "out")],
                            capture_output=True, text=True)
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0]
    assert not (tmp_path / "out").exists() and not (tmp_path / "escape.npz").exists()


def test_jump_with_landing_carries_its_integration_error_and_the_checks(tmp_path, capsys):
    # notebook 3's config2_landing: the landing phase integrated with step doubling like the rest
    assert main(["jump", "--config", "2", "--set", "kappa_y=0.5", "--landing", "--touchdown-height", "0.5",
                 "--rise", "0.4", "--rise-time", "0.8", "--output", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "integration error" in out and "not estimated" not in out and "checks                    FAIL" in out
    record = json.loads((tmp_path / "config2.json").read_text())
    error = record["integration_error"]
    assert 0 < error["estimate"] <= record["parameters"]["tol"] and error["largest_in"]
    assert "final_com_offset" in error["by_outcome"]  # the landing's states are in the estimate
    assert record["landing"]["phase"] and record["landing"]["ends_standing"]
    assert record["checks"]["limits"]["max_grf"] == 3.5 and not record["checks"]["grf_ok"]  # 7.5 m g
    data = np.load(tmp_path / "config2.npz")
    assert set(np.unique(data["phase"])) == {0, 1, 2}


def test_jump_names_the_ankle_when_its_range_fails(tmp_path, capsys):
    """The paper's jump by the Unitree H1's own limits: its shank leans over the toes to an ankle angle of
    0.58 rad, below the H1's 0.70; the default preset (paper_scale) allows 0..pi."""
    assert main(["jump", "--config", "1", "--limits", "h1"]) == 0
    verdict = next(line for line in capsys.readouterr().out.splitlines() if line.startswith("checks "))
    assert "FAIL" in verdict and "ankle_range_ok" in verdict and "joint_limits_ok" in verdict
    assert main(["jump", "--config", "1", "--output", str(tmp_path)]) == 0
    checks = json.loads((tmp_path / "config1.json").read_text())["checks"]
    assert checks["ankle_range_ok"] and checks["limits"]["ankle_max"] == math.pi and "ankle_range_ok" not in \
        next(line for line in capsys.readouterr().out.splitlines() if line.startswith("checks "))


def test_design_answers_and_says_when_none_is_safe(tmp_path, capsys):
    code = main(["design", "--distance", "1.0", "--simulations", "5", "--samples", "60", "--cache", str(tmp_path)])
    out = capsys.readouterr().out
    assert (code == 0) == out.startswith("SAFE: ") and (code == 3) == out.startswith("NOT SAFE: ")
    assert list(tmp_path.glob("design_D1_H0_paper_scale_s0_torso.json"))  # kept by its inputs
    assert main(["design", "--distance", "1.0", "--simulations", "5", "--samples", "60", "--cache", str(tmp_path)]) \
        == code
    assert capsys.readouterr().out == out  # the stored answer


@pytest.mark.parametrize("args, message", [
    (["--distance", "0"], "--distance: 0.0 must be positive"),
    (["--distance", "1", "--obstacle", "-1"], "--obstacle: -1.0 must be >= 0"),
    (["--distance", "1", "--limits", "x"], "--limits: unknown preset 'x'"),
    (["--distance", "abc"], "distance: 'abc' is not a number"),
    (["--distance", "1", "--simulations", "0"], "--simulations: 0 must be positive"),
    (["--distance", "1", "--simulations", "2.5"], "--simulations: '2.5' is not a whole number"),
    (["--distance", "1", "--samples", "0"], "--samples: 0 must be positive"),
    (["--distance", "1", "--budget", "0"], "--budget: 0.0 must be positive"),
    (["--distance", "1", "--simulations", "5", "--budget", "2"], "--budget: not allowed with argument --simulations"),
])
def test_design_bad_values_exit_2(args, message, tmp_path, capsys):
    """In-process (argparse's own refusals exit through SystemExit); nothing searched, nothing written."""
    try:
        code = main(["design", *args, "--cache", str(tmp_path / "cache")])
    except SystemExit as stop:
        code = stop.code
    err = capsys.readouterr().err
    assert code == 2 and message in err and err.count("\n") <= 7
    assert not (tmp_path / "cache").exists()
