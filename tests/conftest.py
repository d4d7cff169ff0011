"""Shared fixtures: the paper's jumps, simulated once per session."""

import itertools

import pytest

from biped.engine.jump import simulate
from biped.model.parameters import Parameters

CASES = [f"{c}-{p}" for c, p in itertools.product(("config1", "config2"), ("paper", "zero-force"))]


def params_of(case: str) -> Parameters:
    config, profile = case.split("-", 1)
    return Parameters.configuration(config, profile=profile)


_cache = {}


def jump(case: str, formulation: str = "reduced", **changes):
    key = (case, formulation, tuple(sorted(changes.items())))
    if key not in _cache:
        _cache[key] = simulate(params_of(case).replace(**changes), formulation)
    return _cache[key]


@pytest.fixture(params=CASES)
def case(request):
    return request.param


# -- notebooks run headless, once per test session, with smoke parameters ----------------------------
import subprocess  # noqa: E402
import sys  # noqa: E402
from pathlib import Path  # noqa: E402

import yaml  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
RUN_FILES = sorted((ROOT / "notebooks" / "runs").glob("*/*.yaml"))


def run_notebook(notebook: Path, parameters: dict, reports: Path, run: str):
    """tools/run_notebook.py on ``notebook`` with ``parameters`` (written to a run file named ``run``)."""
    folder = reports.parent / "run-files"
    folder.mkdir(exist_ok=True)
    run_file = folder / f"{run}.yaml"
    run_file.write_text(yaml.safe_dump(parameters))
    return subprocess.run([sys.executable, str(ROOT / "tools" / "run_notebook.py"), str(notebook), str(run_file),
                           str(reports)], capture_output=True, text=True, timeout=600)


@pytest.fixture(scope="session")
def smoke_reports(tmp_path_factory):
    """A reports/ folder made by every notebook run with ``smoke: true``, results.json and the book (with the
    MathJax copy), as `make reports` makes them."""
    from biped.reports.index import build

    sys.path.insert(0, str(ROOT / "tools"))
    import book
    from copy_mathjax import copy

    reports = tmp_path_factory.mktemp("smoke") / "reports"
    for run_file in RUN_FILES:
        parameters = {**(yaml.safe_load(run_file.read_text()) or {}), "smoke": True}
        if run_file.parent.name == "09_optimal_jump":  # notebook 8's records of this build, not the checkout's reports/
            parameters["safe_runs"] = str(reports / "runs")
        notebook = ROOT / "notebooks" / f"{run_file.parent.name}.ipynb"
        result = run_notebook(notebook, parameters, reports, run_file.stem)
        assert result.returncode == 0, f"{notebook.name} ({run_file.stem}) failed:\n{result.stderr[-3000:]}"
    copy(reports / "mathjax")
    build(reports)
    book.build(reports)
    return reports


# -- a test leaves nothing in the tree ---------------------------------------------------------------
#: What a test run may leave in the checkout: the environment, the report build's products, Python's
#: caches and the screenshots kept for a person to look at (tests/test_reports.py, TEST_OUTPUT).
MAY_LEAVE = (".venv/", "reports/", ".pytest_cache/", "tests/output/")


def stray_files() -> set[str]:
    """Files in the checkout that git does not track, ignored ones included (MUJOCO_LOG.TXT, say), less
    :data:`MAY_LEAVE` and ``__pycache__``; empty outside a git checkout."""
    try:
        listed = subprocess.run(["git", "status", "--porcelain", "-z", "--ignored", "--untracked-files=all", "--",
                                 ".", *(f":!{p}" for p in MAY_LEAVE)], cwd=ROOT, capture_output=True, check=True,
                                timeout=60).stdout.decode()
    except (OSError, subprocess.SubprocessError):
        return set()
    entries = [e[3:] for e in listed.split("\0") if e[:2] in ("??", "!!")]
    return {e for e in entries if "__pycache__/" not in e}


def pytest_sessionstart(session):
    session.config._stray_before = stray_files()


def pytest_sessionfinish(session, exitstatus):
    left = sorted(stray_files() - getattr(session.config, "_stray_before", set()))
    if left:
        print(f"\nthe tests left files in the checkout: {left}", file=sys.stderr)
        session.exitstatus = 1
