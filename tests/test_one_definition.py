"""Each formula of the engine is written once in biped/ (issue 10): a search of the package's source for
a fragment that only that formula has, expecting it in one file only."""

import re
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "biped"

#: formula -> (the module that defines it, a regular expression only its definition matches)
FORMULAS = {
    "profile of eq. (12)": ("model/profiles.py", r"end \* g \* s \+ 2\.0 \* g \* \(1\.0 - s\)"),
    "integral of eq. (12)": ("model/profiles.py", r"end \* s \* s / 2\.0"),
    "stance step counts": ("model/profiles.py", r"ceil\(\(Ts - corner\) / dt"),
    "stance projection": ("engine/phases.py", r"vv \* miss_u"),
    "ballistic CoM, eqs. (15)-(16)": ("engine/phases.py", r"0\.5 \* g \* tau"),
    "planned foot": ("engine/phases.py", r"com_x - gap_x"),
    "flight step count": ("engine/phases.py", r"ceil\(Tf / dt - "),
    "gap polynomials' closed form": ("model/gap.py", r"16 \* d0x \* \(kappa_x - 1\)"),
    "Horner's scheme": ("model/gap.py", r"result = result \* \w+ \+"),
    "joint constraint residuals, eqs. (1)-(9)": ("model/samples.py", r"x1 - a1 \* \w+\.cos\(p1\)"),
    "joint flexion (unwrapped)": ("model/samples.py", r"wrapped = |np\.unwrap\("),
    "lowest point / point heights": ("model/samples.py", r"\(1, -body\[1, 1\], -body\[1, 2\]\)"),
    "centroidal angular momentum, eqs. (13), (21)": ("model/momentum.py", r"com\[k, 0\]\) \* qd"),
    "ZMP moment, eq. (14)": ("model/zmp.py", r"\(qdd\[k, 3 \* i \+ 1\] \+ g\)"),
    "ZMP abscissa: eq. (14)'s moment over R_y": ("model/zmp.py", r"moment\w* / (vertical_force|force\[\w+, 1\]|\w+\[:, 1\])"),
    "ground reaction force, eq. (11)": ("model/zmp.py", r"masses\[3\] \* qdd\[k, 10\]"),
    "RK4's stage, x + h k": ("engine/rk4.py", r"return x \+ h \* k\b|\+ \(0\.5 \* h\) \* k|\b(\w+) \+ half \* \w+ for \1\b"),
    "RK4's update, x + h/6 (k1 + 2 k2 + 2 k3 + k4)": ("engine/rk4.py", r"2\.0 \* \w+ \+ 2\.0 \* \w+ \+ \w+\)"),
    "step-doubling estimate": ("engine/phases.py", r"16\.0 / 15\.0"),
    "outcome names": ("engine/outcomes.py", r"\"foot_horizontal_distance\", \"foot_max_height\""),
    "planned flight time Tf = 2 vy0 / g": ("model/gap.py", r"2\.0 \* (\w+|\w+\([^()]*\)) / (params\.)?g\b"),
    "the step bound: 3 x the steps at dt (dt and dt/2) against MAX_STEPS":
        ("engine/phases.py", r"3 \* (\w+|\w+\([^()]*\)) > (phases\.)?MAX_STEPS"),
    "hash of the package's sources (Numba's cache, the sweep's workers)": ("sources.py", r"rglob\(\"\*\.py\"\)"),
    "exception of a held signal": ("io/signals.py", r"^class \w+\((KeyboardInterrupt|BaseException)\)"),
    "signal handlers put in place and back (the hold)":
        ("io/signals.py", r"signal\.signal\([\w.]+, (?!signal\.SIG_IGN\))|signal\.raise_signal\("),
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
    RK4 steps or its own count of them (the sweep had MAX_STEPS_PER_JUMP and steps_per_jump)."""
    text = sources()
    bounds = {name: found for name, t in text.items() if (found := re.findall(r"^(MAX_\w*STEPS\w*) *=", t, re.M))}
    assert bounds == {"engine/phases.py": ["MAX_STEPS"], "model/parameters.py": ["MAX_STANCE_STEPS"]}, bounds
    counts = {name: found for name, t in text.items() if (found := re.findall(r"^def (\w*steps\w*)\(", t, re.M))}
    assert counts == {"model/profiles.py": ["stance_steps"], "engine/phases.py": ["flight_steps"],
                      "engine/kernel.py": ["planned_steps"], "analysis/sweep.py": ["longest_jump_steps"]}, counts
    sweep = text["analysis/sweep.py"]  # longest_jump_steps calls kernel.planned_steps
    assert "planned_steps(" in sweep and "over_step_bound(" in sweep
    assert not re.search(r"/ dt\b|ceil\(|/ (params\.)?g\b", sweep)  # no step count, no flight time


def test_one_signal_hold_and_one_source_digest():
    """The sweep holds its signals with biped.io.signals.SignalHold and names its code by
    biped.sources.source_digest; Numba's cache and the stored results hash sources with biped.sources too."""
    text = sources()
    assert "SignalHold(" in text["cli/sweep.py"] and "SignalHold(" in text["io/outputs.py"]
    assert "source_digest()" in text["analysis/sweep.py"] and "compiled_digest()" in text["jit.py"]
    assert "files_digest(" in text["io/cache.py"]
    assert not re.search(r"hashlib|sha256", text["analysis/sweep.py"] + text["cli/sweep.py"])


def test_the_kernel_steps_with_the_rk4_module():
    """The compiled kernel's RK4 is biped.engine.rk4's stage and update compiled, not a copy (issue 16)."""
    kernel = sources()["engine/kernel.py"]
    assert "stage = jit(rk4.stage)" in kernel and "update = jit(rk4.update)" in kernel
    assert kernel.count("update(") >= 9 and kernel.count("stage(") >= 24  # 6 + 3 updates, 4 x 3 x 2 stages
    assert not re.search(r"/ 6\.0|\b\w+ \+ (half|h) \* \w+", kernel)


def test_the_zmp_is_computed_in_the_zmp_module():
    """Everything that needs the ZMP calls biped.model.zmp (issue 16: it was computed in four places)."""
    text = sources()
    assert "zmp_abscissa(" in text["engine/outcomes.py"] and "zmp_moment_samples(" in text["engine/outcomes.py"]
    assert "zmp_x(" in text["engine/trajectory.py"]
    assert {name for name, t in text.items() if re.search(r"def \w*zmp\w*\(", t)} == {
        "model/zmp.py", "engine/trajectory.py", "model/equations_support.py"}
    # the trajectory's properties call zmp.zmp_x and zmp.zmp_moment; equations_support.py is the SymPy derivation


def test_no_second_engine():
    """The reduced formulation has one integrator: no Python RK4 of it, no compact restatement."""
    text = sources()
    assert "reduced_systems.py" not in text
    assert not re.search(r"integrate_phase\(rates, times, np\.concatenate\(\[theta0", text["engine/stance.py"])
    assert "def _horner" not in "".join(text.values())


# -- the coordinates' index lists and the whole-body CoM: biped.model.kinematics -----------------------
#: A literal list or tuple of three or more integers on one line (``[0, 3, 6, 9]``, ``(5, 8, 11)``).
INTEGER_SEQUENCE = re.compile(r"[\[(][ \t]*(\d+(?:[ \t]*,[ \t]*\d+){2,})[ \t]*,?[ \t]*[\])]")
#: A slice every third coordinate (``q[:, 0::3]``).
EVERY_THIRD = re.compile(r"\b\d*::3\b")
#: The whole-body CoM written out: a product with the masses (``m @ q[...]``, ``q[...] @ masses``), the
#: four links' terms summed and divided (``(m0 * x0 + m1 * x1 + ...) / M``, ``(masses[0] * q[k, 0] + ...) /
#: m``; not eq. (11)'s ground reaction, which sums the links' m_i a_i undivided), a division by the total
#: mass (not a weight, ``total_mass * g``), a symbolic sum over the links.
COM_SUM = re.compile(r"\bmasses\)?[ \t]*@|@[ \t]*(?:np\.asarray\()?[\w.]*\bmasses\b"
                     r"|\bm0 \* \w+(?:\[[^]]*\])? \+ m1 \*[^\n]*\) /"
                     r"|\bmasses\[0\] \* [^+\n]+ \+ masses\[1\] \*[^\n]*\) /"
                     r"|/[ \t]*\(?[\w.]*\btotal_mass\b(?![ \t]*\*)"
                     r"|sum\(m\[i\] \* link\(i\)")

#: Where the whole-body CoM may be written out: its one numeric home (:mod:`biped.model.kinematics`:
#: ``centre_of_mass``, ``com_weights``, ``com_chain``); the SymPy derivation that states it (eqs. 12,
#: 17-18), which tests/test_kinematics.py holds kinematics to; and the compiled twin the kernel's outcomes
#: and the angular momentum call from Numba, which cannot call the NumPy one
#: (:func:`test_the_compiled_centre_of_mass_is_kinematics`).
COM_HOMES = {"model/kinematics.py", "model/equations_support.py", "model/samples.py"}


def coordinate_index_lists(text: str) -> list[str]:
    """The literal index lists of the 12 (or 24, with the rates) coordinates in ``text``: every third
    index (``[0, 3, 6, 9]``, ``[5, 8, 11]``, ``[17, 20, 23]``), Lagrange's (0, 1, 2, 5, 8, 11), ``0::3``."""
    found = []
    for match in INTEGER_SEQUENCE.finditer(text):
        numbers = [int(n) for n in re.split(r"[ \t]*,[ \t]*", match.group(1))]
        if max(numbers) < 24 and (all(b - a == 3 for a, b in zip(numbers, numbers[1:]))
                                   or numbers == [0, 1, 2, 5, 8, 11]):
            found.append(match.group(0))
    return found + EVERY_THIRD.findall(text)


@pytest.mark.parametrize("text, expected", [
    ("q[:, [0, 3, 6, 9]] += x", ["[0, 3, 6, 9]"]), ("th = x[[5, 8, 11]]", ["[5, 8, 11]"]),
    ("w = x[[17, 20, 23]]", ["[17, 20, 23]"]), ("S = (0, 1, 2, 5, 8, 11)", ["(0, 1, 2, 5, 8, 11)"]),
    ("q[..., 1::3]", ["1::3"]), ("q[:, X + RATES]", []), ("colour = (230, 25, 75)", []), ("(0, 0, 1)", []),
])
def test_the_index_list_finder_finds_index_lists(text, expected):
    assert coordinate_index_lists(text) == expected


@pytest.mark.parametrize("text, found", [
    ("vy = float(np.asarray(params.masses) @ qd[-1, Y] / params.total_mass)", True),
    ("com = q[takeoff, X] @ masses", True), ("x = q[..., X] @ m - q[..., 0]  # m = com_weights(params)", False),
    ("return (m0 * x0 + m1 * x1 + m2 * x2 + m3 * x3) / params.total_mass", True),
    ("out[k, 0] = (masses[0] * q[k, 0] + masses[1] * q[k, 3] + masses[2] * q[k, 6]) / m", True),
    ("out[k, 0] = masses[0] * qdd[k, 0] + masses[1] * qdd[k, 3] + masses[2] * qdd[k, 6]", False),
    ("weight = params.total_mass * params.g", False), ("force / (p.total_mass * p.g)", False),
    ("xs = sum(m[i] * link(i)[0] for i in range(4)) / M_TOTAL", True),
])
def test_the_com_finder_finds_com_sums(text, found):
    assert bool(COM_SUM.search(text)) == found


def test_the_coordinates_index_lists_are_named_in_kinematics():
    """No module of biped/ but biped/model/kinematics.py spells the coordinates' index lists: the others
    use its X, Y, PHI, ANGLES and RATES (``q[:, X]``, ``x[ANGLES + RATES]``; issue 25)."""
    found = {name: lists for name, text in sources().items()
             if name != "model/kinematics.py" and (lists := coordinate_index_lists(text))}
    assert not found, f"literal coordinate index lists (use biped.model.kinematics' X, Y, PHI, ANGLES, RATES): {found}"


def test_the_whole_body_com_is_computed_in_kinematics():
    """No module of biped/ writes out the whole-body CoM but its homes (:data:`COM_HOMES`): the others
    call kinematics.centre_of_mass, or com_weights where their arithmetic must stay as it was (issue 25)."""
    found = {name: [m.group(0) for m in COM_SUM.finditer(text)] for name, text in sources().items()
             if name not in COM_HOMES and COM_SUM.search(text)}
    assert not found, f"whole-body CoM sums outside biped.model.kinematics: {found}"


def test_the_former_com_copies_call_kinematics():
    """The engine's former copies of the CoM sum (issue 25) call biped.model.kinematics.centre_of_mass."""
    text = sources()
    for name in ("engine/stance.py", "engine/jump.py", "engine/torso_landing.py", "engine/landing.py",
                 "engine/flight.py"):
        assert "centre_of_mass(" in text[name] and "import" in text[name], name


def test_the_compiled_centre_of_mass_is_kinematics():
    """The compiled twin (biped.model.samples.centre_of_mass, for the kernel's outcomes) gives
    kinematics.centre_of_mass's CoM to rounding, on random states of random robots."""
    import numpy as np

    from biped.model import samples
    from biped.model.kinematics import centre_of_mass
    from biped.model.parameters import Parameters

    rng = np.random.default_rng(25)
    for _ in range(20):
        params = Parameters(**{f"m{i}": float(rng.uniform(0.5, 40.0)) for i in range(4)})
        q = rng.normal(size=(50, 12))
        compiled = samples.centre_of_mass(q, np.asarray(params.masses, dtype=float))
        np.testing.assert_allclose(compiled, centre_of_mass(q, params), rtol=1e-14, atol=1e-15)
