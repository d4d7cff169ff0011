"""The tiers of the tests (tests/tiers.py): which tests `make test` runs, and the parallel smoke build's order."""

import subprocess
import threading
import time

import conftest
import tiers
from conftest import ROOT, RUN_FILES


def test_every_slow_entry_names_a_test():
    """A renamed test would silently leave the full tier for the fast one: each entry of SLOW whose file was
    collected names one of its tests."""
    files = {node.split("::")[0] for node in tiers.collected}
    stale = [entry for entry in tiers.SLOW if entry.split("::")[0] in files
             and not any(node.startswith(entry) for node in tiers.collected)]
    assert stale == []


def test_the_smoke_order_starts_the_longest_and_holds_every_run():
    order = tiers.smoke_order(RUN_FILES)
    assert sorted(order) == sorted(RUN_FILES) and order[0].parent.name == "08_safe_jump"
    assert set(tiers.SMOKE_LONGEST_FIRST) == {f.parent.name for f in RUN_FILES}


def test_runs_go_in_parallel_and_notebook_9_waits_for_notebook_8(monkeypatch, tmp_path):
    lock, running, spans = threading.Lock(), [0], {}
    most = [0]

    def fake(notebook, parameters, reports, run):
        with lock:
            running[0] += 1
            most[0] = max(most[0], running[0])
        start = time.perf_counter()
        time.sleep(0.05 if notebook.stem != "08_safe_jump" else 0.2)
        with lock:
            running[0] -= 1
            spans[run] = (notebook.stem, start, time.perf_counter())
        return subprocess.CompletedProcess([], 0, "", "")

    monkeypatch.setattr(conftest, "run_notebook", fake)
    done = conftest.run_all(RUN_FILES, tmp_path / "reports", 3)
    assert set(done) == set(RUN_FILES) and most[0] == 3
    last_8 = max(end for stem, _, end in spans.values() if stem == "08_safe_jump")
    assert all(start >= last_8 for stem, start, _ in spans.values() if stem == "09_optimal_jump")


def test_after_a_failed_run_no_other_starts(monkeypatch, tmp_path):
    def fake(notebook, parameters, reports, run):
        return subprocess.CompletedProcess([], 1 if run == "safe_jump" else 0, "", "failed")

    monkeypatch.setattr(conftest, "run_notebook", fake)
    done = conftest.run_all(RUN_FILES, tmp_path / "reports", 1)
    assert [f.stem for f in done] == [f.stem for f in tiers.smoke_order(RUN_FILES)][:len(done)]
    assert done[ROOT / "notebooks" / "runs" / "08_safe_jump" / "safe_jump.yaml"].returncode == 1
    assert len(done) < len(RUN_FILES)


def test_the_fast_tier_has_one_notebook_run_and_no_smoke_build():
    assert not tiers.slow("tests/test_notebooks.py::test_one_notebook_run_headless", ("tmp_path",))
    assert tiers.slow("tests/test_notebooks.py::test_map_notebook_counts_every_jump", ("smoke_reports",))
    assert not tiers.slow("tests/test_jump.py::test_formulations_agree[config1-paper]", ("case",))
    assert tiers.slow("tests/test_jump.py::test_formulations_agree[config2-paper]", ("case",))
