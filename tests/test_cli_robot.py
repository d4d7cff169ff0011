"""``--robot NAME`` of ``python -m biped jump`` and ``design`` (biped.cli.jump, biped.cli.design; issue 27):
the robot's body and start, its own limit preset unless ``--limits`` says otherwise, one line naming both,
the robot in the jump's JSON and in the design cache's key."""

import json
import subprocess
import sys

import pytest

from biped.analysis.limits import PRESETS
from biped.cli.main import main
from biped.robots.registry import H1_CROUCH, ROBOTS, robot_parameters

#: A stance the lumped H1 can make from its crouch (its leg straightens before the default Ts = 0.203 s).
H1_JUMP = ["jump", "--robot", "h1", "--set", "Ts=0.1"]


def run(argv, capsys):
    code = main(argv)
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def number_lines(out: str) -> list[str]:
    """The printed takeoff and flight lines."""
    return [line for line in out.splitlines() if line.startswith(("takeoff at", "flight time", "CoM max height"))]


def test_the_h1_jump_is_the_h1s_judged_by_its_limits_and_says_so(tmp_path, capsys):
    code, out, _ = run([*H1_JUMP, "--output", str(tmp_path)], capsys)
    assert code == 0
    first = out.splitlines()[0]
    assert first == f"robot h1 ({ROBOTS['h1'].about}), judged by the h1 limits"
    _, paper_out, _ = run(["jump"], capsys)
    assert len(number_lines(out)) == 3 and len(number_lines(paper_out)) == 3
    assert all(a != b for a, b in zip(number_lines(out), number_lines(paper_out)))
    record = json.loads((tmp_path / "config1.json").read_text())
    h1 = robot_parameters("h1").as_dict()
    assert record["robot"] == "h1" and record["parameters"]["Ts"] == 0.1
    assert {k: record["parameters"][k] for k in ("m3", "l1", "com1", "heel", "toe")} == \
        {k: h1[k] for k in ("m3", "l1", "com1", "heel", "toe")}
    assert (record["parameters"]["phi1"], record["parameters"]["phi2"], record["parameters"]["phi3"]) == H1_CROUCH
    assert record["checks"]["limits"] == PRESETS["h1"].as_dict() != PRESETS["paper_scale"].as_dict()
    assert "ankle_range_ok" in record["checks"]
    print(out)


def test_set_wins_over_the_robots_crouch_and_limits_over_its_preset(tmp_path, capsys):
    code, out, _ = run([*H1_JUMP, "--set", "phi3=1.25", "--limits", "paper_scale", "--output", str(tmp_path)],
                       capsys)
    assert code == 0 and out.splitlines()[0].endswith("judged by the paper_scale limits")
    record = json.loads((tmp_path / "config1.json").read_text())
    assert record["parameters"]["phi3"] == 1.25 and record["parameters"]["phi1"] == H1_CROUCH[0]
    assert record["checks"]["limits"] == PRESETS["paper_scale"].as_dict()
    code, out, _ = run(["jump", "--robot", "paper", "--limits", "h1"], capsys)
    assert code == 0 and out.splitlines()[0] == f"robot paper ({ROBOTS['paper'].about}), judged by the h1 limits"


def test_jump_without_robot_is_the_paper_robot(tmp_path, capsys):
    code, plain, _ = run(["jump", "--config", "2", "--output", str(tmp_path / "a")], capsys)
    code_paper, paper, _ = run(["jump", "--config", "2", "--robot", "paper", "--output", str(tmp_path / "a")],
                               capsys)
    assert code == code_paper == 0 and plain == paper
    assert plain.splitlines()[0] == f"robot paper ({ROBOTS['paper'].about}), judged by the paper_scale limits"
    record = json.loads((tmp_path / "a" / "config2.json").read_text())
    assert record["robot"] == "paper" and record["checks"]["limits"] == PRESETS["paper_scale"].as_dict()


def test_the_h1s_default_stance_either_jumps_or_says_why_in_one_line():
    """``jump --robot h1`` with every other value the default: a jump, or (its leg straightening in the
    default 0.203 s stance) exit 1 and one line naming the stance."""
    result = subprocess.run([sys.executable, "-m", "biped", "jump", "--robot", "h1"], capture_output=True, text=True)
    if result.returncode == 0:
        assert result.stdout.startswith("robot h1 (")
    else:
        lines = result.stderr.strip().splitlines()
        assert result.returncode == 1 and len(lines) == 1 and "stance phase" in lines[0] and result.stdout == ""


@pytest.mark.parametrize("command", [["jump", "--output"], ["design", "--distance", "0.1", "--cache"]])
def test_an_unknown_robot_exits_2_with_one_line_naming_the_known_ones(tmp_path, command):
    out = tmp_path / "out"
    result = subprocess.run([sys.executable, "-m", "biped", *command, str(out), "--robot", "nope"],
                            capture_output=True, text=True)
    lines = result.stderr.strip().splitlines()
    assert result.returncode == 2 and result.stdout == ""
    assert len(lines) == 1 and "--robot: unknown robot 'nope'; expected one of paper, h1" in lines[0]
    assert not out.exists() or list(out.iterdir()) == []


def test_design_of_the_h1_answers_and_says_for_which_robot(capsys):
    code, out, _ = run(["design", "--distance", "0.1", "--robot", "h1", "--simulations", "2", "--samples", "20",
                        "--cache", ""], capsys)
    lines = out.splitlines()
    assert (code == 0) == lines[0].startswith("SAFE: ") and (code == 3) == lines[0].startswith("NOT SAFE: ")
    assert lines[-1] == f"robot h1 ({ROBOTS['h1'].about}), judged by the h1 limits"


def test_the_design_cache_keeps_the_robots_apart(tmp_path, capsys):
    """One folder, the same target and limits for both robots: two files, each keyed by its robot and body;
    an H1 answer put where the paper's belongs is not served for the paper (it is computed again)."""
    args = ["design", "--distance", "0.1", "--limits", "h1", "--simulations", "3", "--samples", "200",
            "--cache", str(tmp_path)]
    run([*args, "--robot", "h1"], capsys)
    code, paper_out, _ = run([*args, "--robot", "paper"], capsys)
    paper_file, h1_file = tmp_path / "design_D0.1_H0_h1_s0_torso.json", tmp_path / "design_h1_D0.1_H0_h1_s0_torso.json"
    assert sorted(tmp_path.iterdir()) == sorted([paper_file, h1_file])
    paper, h1 = (json.loads(path.read_text()) for path in (paper_file, h1_file))
    assert (paper["key"]["robot"], h1["key"]["robot"]) == ("paper", "h1") and paper["fingerprint"] != h1["fingerprint"]
    assert paper["key"]["body"]["m3"] != h1["key"]["body"]["m3"]
    assert {k: v for k, v in paper["key"].items() if k not in ("robot", "body")} == \
        {k: v for k, v in h1["key"].items() if k not in ("robot", "body")}
    assert paper["value"]["parameters"] != h1["value"]["parameters"]
    assert paper["value"]["margin"] != h1["value"]["margin"]
    h1_file.replace(paper_file)  # the H1's answer under the paper's name
    assert main([*args, "--robot", "paper"]) == code
    again = json.loads(paper_file.read_text())
    assert again["key"]["robot"] == "paper" and again["value"]["margin"] == paper["value"]["margin"]  # computed again
    assert capsys.readouterr().out.splitlines()[-1] == paper_out.splitlines()[-1]
