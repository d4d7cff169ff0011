"""biped.io.cache: a stored result is used for the same inputs and code, recomputed otherwise; and which
code a computation depends on (also the build graph's reading, tools/notebook_deps.py)."""

import subprocess
import sys

from biped.io.cache import cached, fingerprint
from biped.sources import ROOT, module_files


def test_a_stored_value_is_used_until_its_inputs_change(tmp_path):
    calls = []
    compute = lambda: calls.append(1) or {"x": [1.5, float("nan")]}  # noqa: E731
    first = cached(tmp_path, "a", {"D": 1.0}, compute, ["biped.model.gap"])
    again = cached(tmp_path, "a", {"D": 1.0}, compute, ["biped.model.gap"])
    assert len(calls) == 1 and again["x"][0] == first["x"][0] == 1.5
    cached(tmp_path, "a", {"D": 2.0}, compute, ["biped.model.gap"])
    assert len(calls) == 2
    (tmp_path / "a.json").write_text("{not json")
    cached(tmp_path, "a", {"D": 2.0}, compute, ["biped.model.gap"])
    assert len(calls) == 3
    cached("", "a", {"D": 2.0}, compute, ["biped.model.gap"])
    assert len(calls) == 4


def test_the_obstacle_search_depends_on_its_code_not_on_the_figures():
    files = {p.relative_to(ROOT).as_posix() for p in module_files(["biped.analysis.inverse_problem"])}
    assert {"biped/analysis/inverse_problem.py", "biped/engine/jump.py", "biped/analysis/checks.py",
            "biped/__init__.py", "biped/analysis/__init__.py"} <= files
    assert "biped/reports/figures.py" not in files and "biped/reports/index.py" not in files
    assert fingerprint({"D": 1}, ["biped.analysis.inverse_problem"]) != fingerprint({"D": 1}, ["biped.model.gap"])


def test_notebook_dependencies_are_what_each_notebook_imports():
    out = subprocess.run([sys.executable, str(ROOT / "tools" / "notebook_deps.py"), str(ROOT / "notebooks")],
                         capture_output=True, text=True, check=True).stdout
    deps = {line.split(" := ")[0]: set(line.split(" := ")[1].split()) for line in out.splitlines()}
    assert set(deps) == {f"DEPS_{p.stem}" for p in (ROOT / "notebooks").glob("*.ipynb")} | {"DEPS_index"}
    assert all((ROOT / f).is_file() for files in deps.values() for f in files)
    assert "biped/analysis/inverse_problem.py" in deps["DEPS_06_obstacle_jump"]
    assert "biped/analysis/inverse_problem.py" not in deps["DEPS_03_flight_and_jump"]
    assert "biped/analysis/batch.py" in deps["DEPS_05_jump_map"]
    assert "biped/reports/animation.py" in deps["DEPS_03_flight_and_jump"]
    # the front page's builder with what it imports (the Makefile's results.json and index.html rule)
    assert {"biped/reports/index.py", "biped/reports/figures.py", "biped/io/outputs.py"} <= deps["DEPS_index"]
    assert "biped/engine/kernel.py" not in deps["DEPS_index"]


def test_numba_cache_is_named_by_the_compiled_code_and_what_it_imports():
    """biped.jit's cache directory hashes the modules with compiled code and every module they import
    (what compiled code can call), and nothing else: editing figures or the landing keeps the cache."""
    from biped import sources

    compiled = set(sources.compiled_modules())
    assert {"biped.engine.kernel", "biped.engine.outcomes", "biped.model.samples", "biped.model.zmp",
            "biped.engine.linear_systems", "biped.model.gap", "biped.engine.rk4"} <= compiled
    files = {p.relative_to(ROOT).as_posix() for p in module_files(sorted(compiled))}
    assert {"biped/model/generated/compact.py", "biped/model/profiles.py", "biped/engine/phases.py",
            "biped/jit.py"} <= files
    assert not files & {"biped/reports/figures.py", "biped/engine/landing.py", "biped/reports/animation.py",
                        "biped/engine/jump.py", "biped/model/parameters.py"}
    for path in (ROOT / "biped").rglob("*.py"):  # every module that compiles code is in the hash
        if "= jit(" in path.read_text() or "@jit" in path.read_text():
            assert path.relative_to(ROOT).as_posix() in files, path
