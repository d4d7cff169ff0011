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
import os  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
from concurrent.futures import FIRST_COMPLETED, ThreadPoolExecutor, wait  # noqa: E402
from pathlib import Path  # noqa: E402

import tiers  # noqa: E402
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


def smoke_parameters(run_file: Path, reports: Path) -> dict:
    """The run file's parameters with ``smoke: true`` (notebook 9: notebook 8's records of this build, not the
    checkout's reports/)."""
    parameters = {**(yaml.safe_load(run_file.read_text()) or {}), "smoke": True}
    if run_file.parent.name == "09_optimal_jump":
        parameters["safe_runs"] = str(reports / "runs")
    return parameters


def run_all(run_files: list[Path], reports: Path, workers: int) -> dict[Path, subprocess.CompletedProcess]:
    """Every run of ``run_files`` with smoke parameters into ``reports``, ``workers`` at a time (threads, each
    waiting on its notebook's process), started in the order of :func:`tiers.smoke_order`; a run of a
    notebook in :data:`tiers.AFTER` starts once every run of the notebooks it reads has ended. After a run
    fails no other starts. Returns each started run's process by its run file."""
    pending, running, done = tiers.smoke_order(run_files), {}, {}
    with ThreadPoolExecutor(workers) as pool:
        while pending or running:
            waiting = {f.parent.name for f in pending} | {f.parent.name for f in running.values()}
            failed = any(r.returncode for r in done.values())
            while pending and len(running) < workers and not failed:
                ready = next((f for f in pending if not set(tiers.AFTER.get(f.parent.name, ())) & waiting), None)
                if ready is None:
                    break
                pending.remove(ready)
                notebook = ROOT / "notebooks" / f"{ready.parent.name}.ipynb"
                running[pool.submit(run_notebook, notebook, smoke_parameters(ready, reports), reports,
                                    ready.stem)] = ready
            if not running:
                break
            finished, _ = wait(running, return_when=FIRST_COMPLETED)
            for future in finished:
                done[running.pop(future)] = future.result()
    return done


@pytest.fixture(scope="session")
def smoke_reports(tmp_path_factory):
    """A reports/ folder made by every notebook run with ``smoke: true`` (across the machine's cores), results.json
    and the book (with the MathJax copy), as `make reports` makes them."""
    from biped.reports.index import build

    sys.path.insert(0, str(ROOT / "tools"))
    import book
    from copy_mathjax import copy

    reports = tmp_path_factory.mktemp("smoke") / "reports"
    results = run_all(RUN_FILES, reports, os.cpu_count() or 1)
    for run_file, result in results.items():
        assert result.returncode == 0, \
            f"{run_file.parent.name}.ipynb ({run_file.stem}) failed:\n{result.stderr[-3000:]}"
    assert len(results) == len(RUN_FILES)
    copy(reports / "mathjax")
    build(reports)
    book.build(reports)
    return reports


# -- the tiers: `make test` runs the tests not marked slow (-m "not slow"), `make test-all` every test ------
def pytest_collection_modifyitems(config, items):
    tiers.mark(items)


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


@pytest.fixture(scope="session")
def rerun_env(tmp_path_factory):
    """Environment for the ``rerun`` CLI: its own config and data folders, analytics off (no banner,
    nothing sent, the user's own settings untouched)."""
    home = tmp_path_factory.mktemp("rerun-home")
    env = dict(os.environ, XDG_CONFIG_HOME=str(home / "config"), XDG_DATA_HOME=str(home / "data"))
    rerun = str(Path(sys.executable).with_name("rerun"))
    subprocess.run([rerun, "analytics", "disable"], env=env, capture_output=True, check=True, timeout=60)
    return env
