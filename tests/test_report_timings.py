"""tools/report_timings.py: each run's papermill duration, its cells' sum, the rest, its slowest cells."""

import subprocess
import sys

import nbformat
import pytest

from conftest import ROOT

sys.path.insert(0, str(ROOT / "tools"))
import report_timings  # noqa: E402


def executed(folder, run, cells, duration):
    """An executed notebook as papermill leaves it: ``cells`` is [(source, seconds or None, tags)]."""
    nb = nbformat.v4.new_notebook()
    nb.metadata["papermill"] = {"duration": duration}
    for source, seconds, tags in cells:
        cell = nbformat.v4.new_code_cell(source) if seconds is not None else nbformat.v4.new_markdown_cell(source)
        cell.metadata["tags"] = tags
        if seconds is not None:
            cell.metadata["papermill"] = {"duration": seconds}
        nb.cells.append(cell)
    (folder / "notebooks").mkdir(parents=True, exist_ok=True)
    nbformat.write(nb, folder / "notebooks" / f"{run}.ipynb")


def test_runs_cells_and_the_kernels_share_are_read_from_papermills_record(tmp_path):
    executed(tmp_path, "b_run", [("# title", None, []), ("x = 1  # parameters", 0.01, ["parameters"]),
                                 ("x = 2", 0.02, ["injected-parameters"]), ("import numpy\nnumpy", 1.5, []),
                                 ("slow()", 4.0, []), ("", 0.25, [])], duration=7.0)
    executed(tmp_path, "a_run", [("pass", 1.0, [])], duration=2.0)
    r = report_timings.run_timings(tmp_path / "notebooks" / "b_run.ipynb")
    assert r["duration"] == 7.0 and r["cells"] == pytest.approx(5.76)  # papermill's injected cell left out
    assert r["slowest"][:2] == [(4.0, 4, "slow()"), (1.5, 3, "import numpy")]  # numbered as in the source
    text = report_timings.table(tmp_path, top=2)
    rows = text.splitlines()
    assert rows[2].startswith("| a_run | 2.0 | 1.0 | 1.0 |") and rows[3].startswith("| b_run | 7.0 | 5.8 | 1.2 |")
    assert "4.0 cell 4 `slow()`; 1.5 cell 3 `import numpy`" in rows[3] and "cell 5" not in rows[3]
    assert rows[4] == "| **2 runs** | **9.0** | **6.8** | **2.2** | |"


def test_a_folder_without_finished_runs_exits_2_with_one_line(tmp_path):
    tool = [sys.executable, str(ROOT / "tools" / "report_timings.py"), str(tmp_path)]
    result = subprocess.run(tool, capture_output=True, text=True, timeout=60)
    assert result.returncode == 2 and result.stderr.count("\n") == 1 and "no executed notebooks" in result.stderr
    executed(tmp_path, "half", [("pass", 1.0, [])], duration=None)
    result = subprocess.run(tool, capture_output=True, text=True, timeout=60)
    assert result.returncode == 2 and "no papermill duration" in result.stderr
