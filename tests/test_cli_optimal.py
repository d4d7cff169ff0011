"""``python -m biped optimal`` (biped.cli.optimal): its help, its refusals (exit 2, one line, nothing written,
no solve started), its summary and its .npz; and one real solve of a coarse mesh (slow tier)."""

import json
import subprocess
import sys

import numpy as np
import pytest

from biped.analysis.collocation import bound
from biped.analysis.collocation.solution import ARRAYS, Solution
from biped.cli import optimal as command
from biped.cli.main import main

casadi = pytest.importorskip("casadi")


def test_help_names_every_option():
    result = subprocess.run([sys.executable, "-m", "biped", "optimal", "--help"], capture_output=True, text=True,
                            timeout=120)
    assert result.returncode == 0
    for option in ("--distance D", "--limits NAME", "--robust, --no-robust", "--nodes NS,NF,NL", "--starts N",
                   "--processes P", "--landing-grf MG", "--out F.npz"):
        assert option in result.stdout, option


@pytest.mark.parametrize("args, message", [
    (["--distance", "-1"], "--distance: -1 must be a positive distance, m"),
    (["--distance", "0"], "--distance: 0 must be a positive distance, m"),
    (["--distance", "abc"], "--distance: 'abc' is not a number"),
    (["--distance", "nan"], "--distance: nan must be a positive distance"),
    (["--limits", "h2"], "--limits: unknown preset 'h2'; expected one of paper_scale, h1"),
    (["--nodes", "4,4"], "--nodes: '4,4' must be three whole numbers"),
    (["--nodes", "4,1,4"], "--nodes: 4,1,4: each must be from 2 to 100"),
])
def test_bad_values_exit_2_with_one_line_and_no_file(tmp_path, args, message):
    out = tmp_path / "out.npz"
    result = subprocess.run([sys.executable, "-m", "biped", "optimal", *args, "--out", str(out)],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], lines
    assert list(tmp_path.iterdir()) == [] and result.stdout == ""


@pytest.fixture
def no_solve(monkeypatch):
    """A solve that must not start (a refusal comes before it)."""
    def refuse(*args, **kwargs):
        raise AssertionError("the solve started")

    monkeypatch.setattr(bound, "solve_bound", refuse)
    monkeypatch.setattr(bound, "safe_guess", refuse)


@pytest.mark.parametrize("out, message", [
    ("missing/out.npz", "--out: the folder {tmp}/missing does not exist"),
    ("out.txt", "--out: {tmp}/out.txt must be a file name ending in .npz"),
    ("folder.npz", "--out: {tmp}/folder.npz: exists and is a folder"),
])
def test_an_out_that_cannot_be_written_is_refused_before_the_solve(tmp_path, capsys, no_solve, out, message):
    (tmp_path / "folder.npz").mkdir()
    assert main(["optimal", "--out", str(tmp_path / out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message.format(tmp=tmp_path) in err[0], err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["folder.npz"]


def _solution(travel, converged=True):
    z = np.arange(54.0).reshape(9, 6)
    return Solution(durations=(0.3, 0.3, 0.5), t=np.arange(9.0), phase=np.repeat(np.array([0, 1, 2], np.int8), 3),
                    s=z, s_d=z + 1, s_dd=z + 2, s_dd_mid=z + 3, torque=z[:, :3], torque_mid=z[:, 3:],
                    force=-z[:, :3], force_mid=-z[:, 3:], travel=travel, effort=0.25,
                    solver={"name": "casadi+ipopt", "converged": converged, "status": "Solve_Succeeded",
                            "iterations": 12, "objective": -travel, "seconds": 1.5, "stages": [{"iterations": 12}]})


@pytest.fixture
def canned(monkeypatch):
    """The solve replaced by answers given in advance (``canned.answers``); the problems it was asked are in
    ``canned.asked``."""
    class Canned:
        answers: list = []
        asked: list = []
        options: dict = {}

    def solve_bound(params, stages, guess, **options):
        Canned.asked, Canned.options = stages, options
        return Canned.answers

    monkeypatch.setattr(bound, "solve_bound", solve_bound)
    monkeypatch.setattr(bound, "safe_guess", lambda: None)
    monkeypatch.setattr(command, "violation", lambda params, problem, solution: 3e-9)
    monkeypatch.setattr(command, "check", lambda params, problem, solution: {"ok": False, "grf_ok": False})
    return Canned


def test_the_answer_is_printed_and_written_whole(tmp_path, capsys, canned):
    canned.answers = [_solution(1.2), _solution(1.0)]
    out = tmp_path / "least.npz"
    assert main(["optimal", "--distance", "1.0", "--nodes", "4,4,5", "--no-robust", "--out", str(out)]) == 0
    assert [(p.objective, p.travel, p.nodes, p.rest_offset) for p in canned.asked] == [
        ("travel", None, (4, 4, 5), None), ("effort", 1.0, (4, 4, 5), None)]
    text = capsys.readouterr().out
    assert "the least effort for 1 m: converged (Solve_Succeeded), 12 iterations" in text
    assert "constraint violation 3.0e-09" in text and "travel 1.0000 m" in text and "FAIL: grf_ok" in text
    data = np.load(out)
    expected = canned.answers[-1]
    assert all(np.array_equal(data[k], getattr(expected, k)) for k in ARRAYS)
    assert data["converged"] and data["iterations"] == 12 and data["constraint_violation"] == 3e-9
    assert data["travel"] == 1.0 and str(data["status"]) == "Solve_Succeeded"
    assert json.loads(str(data["solver"]))["stages"] == [{"iterations": 12}]
    assert json.loads(str(data["problem"]))["travel"] == 1.0
    assert [p.name for p in tmp_path.iterdir()] == ["least.npz"]


def test_a_solve_that_does_not_converge_exits_3_and_says_so(tmp_path, capsys, canned):
    canned.answers = [_solution(1.2, converged=False)]
    out = tmp_path / "far.npz"
    assert main(["optimal", "--out", str(out)]) == 3
    assert "the farthest jump: NOT CONVERGED" in capsys.readouterr().out
    assert not np.load(out)["converged"]  # written, flagged


def test_a_distance_beyond_the_farthest_jump_exits_3_and_writes_nothing(tmp_path, capsys, canned):
    canned.answers = [_solution(1.2)]  # solve_bound stops after the farthest
    assert main(["optimal", "--distance", "2", "--out", str(tmp_path / "x.npz")]) == 3
    assert "no jump of 2 m within these limits: the farthest reaches 1.2000 m" in capsys.readouterr().out
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("args, message", [
    (["--starts", "0"], "--starts: '0' must be a whole number from 1 to 8"),
    (["--starts", "9"], "--starts: 9 is more than the 8 there are"),
    (["--starts", "two"], "--starts: 'two' must be a whole number from 1 to 8"),
    (["--processes", "0"], "--processes: '0' must be a whole number from 1"),
    (["--landing-grf", "0"], "--landing-grf: 0 must be a positive force, m g"),
    (["--landing-grf", "inf"], "--landing-grf: inf must be a positive force, m g"),
    (["--landing-grf", "4"], "--landing-grf: landing_grf: 4.0 m g is above the checks' max_grf 3.5: not a margin"),
])
def test_bad_starts_and_landing_ceilings_exit_2_before_the_solve(tmp_path, capsys, no_solve, args, message):
    assert main(["optimal", *args, "--out", str(tmp_path / "x.npz")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0], err
    assert list(tmp_path.iterdir()) == []


def test_the_starts_are_printed_with_the_best_and_how_many_reached_it(capsys, canned):
    starts = [{"label": f"s{k}", "travel": t, "iterations": 100 + k, "status": "Solve_Succeeded"}
              for k, t in enumerate((1.5, 1.6, 1.6))]
    best = _solution(1.6)
    canned.answers = [type(best)(**{**best.__dict__, "solver": {**best.solver, "starts": starts, "start": "s1",
                                                                "agree": 2}})]
    assert main(["optimal", "--starts", "3", "--processes", "2", "--landing-grf", "2.5"]) == 0
    assert canned.options == {"starts": 3, "processes": 2}
    assert canned.asked[0].margins.landing_grf == 2.5 and canned.asked[0].margins.fraction == bound.ROBUST.fraction
    text = capsys.readouterr().out
    assert "start 2 (s2): travel 1.600000 m, 102 iterations, Solve_Succeeded" in text
    assert "best: s1, reached by 2 of 3 starts" in text


def test_the_command_knows_every_start():
    from biped.analysis.collocation.starts import MAX_STARTS

    assert command.MAX_STARTS == MAX_STARTS


@pytest.mark.slow
def test_a_real_solve_of_a_coarse_mesh(tmp_path):
    """The farthest jump on the 4/4/5 mesh as the best of three starts, solved by the command in two
    spawned processes (a few minutes here): it converges, its constraints hold, each start has its line,
    and the file holds the best with every start's record. (From the safe jump alone the coarse mesh's
    solve stops at a 5 cm jump: a local optimum the other starts pass.)"""
    out = tmp_path / "far.npz"
    result = subprocess.run([sys.executable, "-m", "biped", "optimal", "--nodes", "4,4,5", "--starts", "3",
                             "--processes", "2", "--out", str(out)], capture_output=True, text=True, timeout=1500)
    assert result.returncode == 0, result.stderr
    assert "the farthest jump: converged" in result.stdout
    assert all(f"start {k} (" in result.stdout for k in range(3)) and "best: " in result.stdout
    data = np.load(out)
    assert data["converged"] and data["constraint_violation"] < 1e-7 and 0.3 < data["travel"] < 2.0
    assert data["s"].shape == (4 + 4 + 5 + 3, 6) and data["iterations"] > 0
    records = json.loads(str(data["solver"]))["starts"]
    assert len(records) == 3 and max(r["travel"] for r in records if r["converged"]) == data["travel"]


def test_the_h1s_bound_is_asked_of_its_own_body_limits_and_start(capsys, monkeypatch):
    """``--robot h1``: the lumped H1's Parameters, its h1 limits, margins a quarter of its sole, and the
    staged start from its crouch (biped.robots.optimal)."""
    from biped.analysis.limits import PRESETS
    from biped.robots.registry import H1_CROUCH

    calls = []

    def solve_bound(params, stages, guess, **options):
        calls.append(dict(params=params, stages=stages, guess=guess, options=options))
        return [_solution(0.2)]

    monkeypatch.setattr(bound, "solve_bound", solve_bound)
    monkeypatch.setattr(command, "violation", lambda params, problem, solution: 3e-9)
    monkeypatch.setattr(command, "check", lambda params, problem, solution: {"ok": True})
    assert main(["optimal", "--robot", "h1", "--nodes", "4,4,5"]) == 0
    text = capsys.readouterr().out
    assert text.startswith("robot h1, judged by the h1 limits\n") and "from the H1's crouch" in text
    coarse, fine = calls  # first the coarse mesh in stages from the crouch, then the problem's from its answer
    for call in calls:
        p = call["params"]
        assert p.total_mass == pytest.approx(51.437, abs=1e-9) and (p.heel, p.toe) == pytest.approx((0.035, 0.14))
    (first,), (problem,) = coarse["stages"], fine["stages"]
    assert first.nodes == (6, 5, 6) and problem.nodes == (4, 4, 5)
    for p in (first, problem):
        assert p.limits == PRESETS["h1"]
        assert p.margins.zmp == pytest.approx(0.175 / 4) and p.rest_offset == pytest.approx(0.175 / 4)
    assert coarse["options"]["start_travel"] == 0.1 and coarse["guess"].label == "h1_crouch"
    assert np.allclose(coarse["guess"].s[:, 3:], H1_CROUCH) and "start_travel" not in fine["options"]


@pytest.mark.parametrize("argv, message", [
    (["--robot", "nope"], "--robot: unknown robot 'nope'; expected one of paper, h1"),
    (["--robot", "h1", "--starts", "2"], "--starts: the fixed starts are the paper's body's; --robot h1 has one start"),
])
def test_a_bad_robot_is_refused_before_the_solve(capsys, no_solve, argv, message):
    assert main(["optimal", *argv]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0], err
