"""Run one notebook headless with papermill for `make reports`, all or nothing.

    python tools/run_notebook.py NOTEBOOK PARAMETERS.yaml REPORTS_DIR

The run's name is the parameters file's stem. The notebook writes its products into a staging folder
(its ``output`` parameter: REPORTS_DIR/.build/<run>/, with figures/, data/, recordings/, runs/); only when
every cell has run are they moved into REPORTS_DIR, the executed notebook last (it is make's target).
A cell that raises leaves REPORTS_DIR as it was, prints the notebook, the cell and the error, and exits 1.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
import sys
import time
from pathlib import Path

import nbformat
import papermill
import yaml

PRODUCTS = ("figures", "data", "recordings", "runs")


#: What the kernel prints on every start or stop and says nothing about the run.
NOISE = ("Kernel is running over TCP without encryption", "KeyboardInterrupt caught in kernel")


@contextlib.contextmanager
def quiet_kernel():
    """Pass the kernel's stderr (inherited file descriptor 2) through, less its start-up noise."""
    sys.stderr.flush()
    saved = os.dup(2)
    with tempfile.TemporaryFile(mode="w+b") as captured:
        os.dup2(captured.fileno(), 2)
        try:
            yield
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            captured.seek(0)
            for line in captured.read().decode(errors="replace").splitlines():
                if not any(n in line for n in NOISE):
                    print(line, file=sys.stderr)


def failed_cell(executed: Path, notebook: Path) -> str:
    """'cell N ("first line"): Error: message' for the first cell whose output is an error.

    N counts the cells of the source notebook from 1 (papermill's injected cells are not counted).
    """
    try:
        nb = nbformat.read(executed, as_version=4)
        source_ids = [c.get("id") for c in nbformat.read(notebook, as_version=4).cells]
    except Exception:  # noqa: BLE001 - the partial notebook may be unreadable
        return "before any cell ran"
    for cell in nb.cells:
        for output in cell.get("outputs", []):
            if output.get("output_type") == "error":
                where = (f"cell {source_ids.index(cell.get('id')) + 1}" if cell.get("id") in source_ids
                         else "the injected parameters cell")
                first = cell.source.strip().splitlines()[0][:60] if cell.source.strip() else ""
                return f"{where} ({first!r}): {output['ename']}: {output['evalue']}"
    return "unknown cell"


def main(notebook: str, parameters_file: str, reports: str) -> int:
    notebook, parameters_file, reports = Path(notebook), Path(parameters_file), Path(reports).resolve()
    run = parameters_file.stem
    parameters = yaml.safe_load(parameters_file.read_text()) or {}
    staging = reports / ".build" / run
    shutil.rmtree(staging, ignore_errors=True)
    staging.mkdir(parents=True)
    parameters["output"] = str(staging)
    executed = staging / f"{run}.ipynb"
    print(f"[reports] {run}: running {notebook} ...", flush=True)
    start = time.perf_counter()
    try:
        with quiet_kernel():
            papermill.execute_notebook(str(notebook), str(executed), parameters=parameters,
                                       cwd=str(notebook.parent), kernel_name="python3", progress_bar=False,
                                       log_output=False, request_save_on_cell_execute=False)
    except Exception as error:  # noqa: BLE001 - report any failure of the run, then fail
        where = failed_cell(executed, notebook)
        print(f"[reports] FAILED {notebook} (run {run}) at {where}", file=sys.stderr)
        print(f"[reports] {type(error).__name__}; the partial notebook is {executed}; "
              f"nothing in {reports} was changed", file=sys.stderr)
        return 1
    for kind in PRODUCTS:
        source = staging / kind
        if source.is_dir():
            (reports / kind).mkdir(parents=True, exist_ok=True)
            for item in sorted(source.iterdir()):
                item.replace(reports / kind / item.name)
    (reports / "notebooks").mkdir(parents=True, exist_ok=True)
    executed.replace(reports / "notebooks" / executed.name)
    shutil.rmtree(staging, ignore_errors=True)
    print(f"[reports] {run}: done in {time.perf_counter() - start:.1f} s", flush=True)
    return 0


if __name__ == "__main__":
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    sys.exit(main(*sys.argv[1:]))
