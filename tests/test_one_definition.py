"""Each formula of the engine is written once in biped/ (issue 10): a search of the package's source for
a fragment that only that formula has, expecting it in one file only."""

import re
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "biped"

#: formula -> (the module that defines it, a regular expression only its definition matches)
FORMULAS = {
    "profile of eq. (12)": ("profiles.py", r"end \* g \* s \+ 2\.0 \* g \* \(1\.0 - s\)"),
    "integral of eq. (12)": ("profiles.py", r"end \* s \* s / 2\.0"),
    "stance step counts": ("profiles.py", r"ceil\(\(Ts - corner\) / dt"),
    "stance projection": ("phases.py", r"vv \* miss_u"),
    "ballistic CoM, eqs. (15)-(16)": ("phases.py", r"0\.5 \* g \* tau"),
    "planned foot": ("phases.py", r"com_x - gap_x"),
    "flight step count": ("phases.py", r"ceil\(Tf / dt - "),
    "gap polynomials' closed form": ("gap.py", r"16 \* d0x \* \(kappa_x - 1\)"),
    "Horner's scheme": ("gap.py", r"result = result \* \w+ \+"),
    "joint constraint residuals, eqs. (1)-(9)": ("samples.py", r"l1 / 2 \* \w+\.cos\(p1\)"),
    "joint flexion (unwrapped)": ("samples.py", r"wrapped = |np\.unwrap\("),
    "lowest point / point heights": ("samples.py", r"\(1, -lengths\[1\] / 2\)"),
    "centroidal angular momentum": ("samples.py", r"com\[k, 0\]\) \* qd"),
    "ZMP moment, eq. (14)": ("samples.py", r"\(qdd\[k, 3 \* i \+ 1\] \+ g\)"),
    "RK4 step of the reduced formulation": ("kernel.py", r"sixth \* \(w0 \+ 2\.0 \*"),
    "step-doubling estimate": ("phases.py", r"16\.0 / 15\.0"),
    "outcome names": ("summary.py", r"\"foot_horizontal_distance\", \"foot_max_height\""),
    "planned flight time Tf = 2 vy0 / g": ("gap.py", r"2\.0 \* (\w+|\w+\([^()]*\)) / (params\.)?g\b"),
    "the step bound: 3 x the steps at dt (dt and dt/2) against MAX_STEPS":
        ("phases.py", r"3 \* (\w+|\w+\([^()]*\)) > (phases\.)?MAX_STEPS"),
    "hash of the package's sources (Numba's cache, the sweep's workers)": ("sources.py", r"rglob\(\"\*\.py\"\)"),
    "exception of a held signal": ("outputs.py", r"^class \w+\((KeyboardInterrupt|BaseException)\)"),
    "signal handlers put in place and back (the hold)":
        ("outputs.py", r"signal\.signal\([\w.]+, (?!signal\.SIG_IGN\))|signal\.raise_signal\("),
}



def sources():
    return {path.relative_to(PACKAGE).as_posix(): path.read_text() for path in PACKAGE.rglob("*.py")}


@pytest.mark.parametrize("formula", FORMULAS)
def test_written_once(formula):
    module, pattern = FORMULAS[formula]
    found = {name for name, text in sources().items() if re.search(pattern, text, re.MULTILINE)}
    assert found == {module}, f"{formula}: found in {sorted(found)}"


def test_one_bound_on_steps_and_one_count():
    """The sweep's up-front refusal is the single jump's bound (issue 10): no module keeps its own bound on
    RK4 steps or its own count of them (biped/sweep.py had MAX_STEPS_PER_JUMP and steps_per_jump)."""
    text = sources()
    bounds = {name: found for name, t in text.items() if (found := re.findall(r"^(MAX_\w*STEPS\w*) *=", t, re.M))}
    assert bounds == {"phases.py": ["MAX_STEPS"], "parameters.py": ["MAX_STANCE_STEPS"]}, bounds
    counts = {name: found for name, t in text.items() if (found := re.findall(r"^def (\w*steps\w*)\(", t, re.M))}
    assert counts == {"profiles.py": ["stance_steps"], "phases.py": ["flight_steps"], "kernel.py": ["planned_steps"],
                      "sweep.py": ["longest_jump_steps"]}, counts  # the last calls kernel.planned_steps
    assert "planned_steps(" in text["sweep.py"] and "over_step_bound(" in text["sweep.py"]
    assert not re.search(r"/ dt\b|ceil\(|/ (params\.)?g\b", text["sweep.py"])  # no step count, no flight time


def test_one_signal_hold_and_one_source_digest():
    """The sweep holds its signals with biped.outputs.SignalHold and names its code by
    biped.sources.source_digest; Numba's cache and the stored results hash sources with biped.sources too."""
    text = sources()
    assert "SignalHold(" in text["sweep.py"] and "SignalHold(" in text["outputs.py"]
    assert "source_digest()" in text["sweep.py"] and "compiled_digest()" in text["jit.py"]
    assert "files_digest(" in text["cache.py"]
    assert not re.search(r"hashlib|sha256", text["sweep.py"])


def test_no_second_engine():
    """The reduced formulation has one integrator: no Python RK4 of it, no compact restatement."""
    text = sources()
    assert "reduced_systems.py" not in text
    assert not re.search(r"integrate_phase\(rates, times, np\.concatenate\(\[theta0", text["stance.py"])
    assert "def _horner" not in "".join(text.values())
