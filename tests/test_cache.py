"""biped.cache: a stored result is used for the same inputs and code, recomputed otherwise; and which
code a computation depends on (also the build graph's reading, tools/notebook_deps.py)."""

import subprocess
import sys

from biped.cache import cached, fingerprint
from biped.sources import ROOT, module_files


def test_a_stored_value_is_used_until_its_inputs_change(tmp_path):
    calls = []
    compute = lambda: calls.append(1) or {"x": [1.5, float("nan")]}  # noqa: E731
    first = cached(tmp_path, "a", {"D": 1.0}, compute, ["biped.gap"])
    again = cached(tmp_path, "a", {"D": 1.0}, compute, ["biped.gap"])
    assert len(calls) == 1 and again["x"][0] == first["x"][0] == 1.5
    cached(tmp_path, "a", {"D": 2.0}, compute, ["biped.gap"])
    assert len(calls) == 2
    (tmp_path / "a.json").write_text("{not json")
    cached(tmp_path, "a", {"D": 2.0}, compute, ["biped.gap"])
    assert len(calls) == 3
    cached("", "a", {"D": 2.0}, compute, ["biped.gap"])
    assert len(calls) == 4


def test_the_obstacle_search_depends_on_its_code_not_on_the_figures():
    files = {p.relative_to(ROOT).as_posix() for p in module_files(["biped.inverse_problem"])}
    assert {"biped/inverse_problem.py", "biped/jump.py", "biped/checks.py", "biped/__init__.py"} <= files
    assert "biped/figures.py" not in files and "biped/reports.py" not in files
    assert fingerprint({"D": 1}, ["biped.inverse_problem"]) != fingerprint({"D": 1}, ["biped.gap"])


def test_notebook_dependencies_are_what_each_notebook_imports():
    out = subprocess.run([sys.executable, str(ROOT / "tools" / "notebook_deps.py"), str(ROOT / "notebooks")],
                         capture_output=True, text=True, check=True).stdout
    deps = {line.split(" := ")[0]: set(line.split(" := ")[1].split()) for line in out.splitlines()}
    assert set(deps) == {f"DEPS_{p.stem}" for p in (ROOT / "notebooks").glob("*.ipynb")}
    assert all((ROOT / f).is_file() for files in deps.values() for f in files)
    assert "biped/inverse_problem.py" in deps["DEPS_06_obstacle_jump"]
    assert "biped/inverse_problem.py" not in deps["DEPS_03_flight_and_jump"]
    assert "biped/batch.py" in deps["DEPS_05_jump_map"] and "biped/animation.py" in deps["DEPS_03_flight_and_jump"]


def test_numba_cache_is_named_by_the_compiled_code_and_what_it_imports():
    """biped.jit's cache directory hashes the modules with compiled code and every module they import
    (what compiled code can call), and nothing else: editing figures or the landing keeps the cache."""
    from biped import sources

    compiled = set(sources.compiled_modules())
    assert {"biped.kernel", "biped.summary", "biped.samples", "biped.linear_systems", "biped.gap"} <= compiled
    files = {p.relative_to(ROOT).as_posix() for p in module_files(sorted(compiled))}
    assert {"biped/generated/compact.py", "biped/profiles.py", "biped/phases.py", "biped/jit.py"} <= files
    assert not files & {"biped/figures.py", "biped/landing.py", "biped/animation.py", "biped/jump.py"}
    for path in (ROOT / "biped").rglob("*.py"):  # every module that compiles code is in the hash
        if "= jit(" in path.read_text() or "@jit" in path.read_text():
            assert path.relative_to(ROOT).as_posix() in files, path
