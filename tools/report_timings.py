"""Where a `make reports` spent its time in the notebooks: papermill's own record, run by run and cell by cell.

    python tools/report_timings.py REPORTS_DIR [--cells N]

Papermill writes into every executed notebook (``REPORTS_DIR/notebooks/<run>.ipynb``) the run's duration
(``metadata.papermill.duration``: from the kernel's start to the last cell's end) and each cell's
(``cells[i].metadata.papermill.duration``). This prints, as a Markdown table, each run's duration, the sum
of its cells and the rest (kernel start-up and papermill's bookkeeping), and its ``N`` slowest cells
(default 3) by their number in the source notebook and their first line; then the totals. The time
``tools/run_notebook.py`` spends before the kernel starts and after it stops, the HTML conversion and the
index are not in the notebooks: time those from `make reports`' own lines.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import skip_iri_format  # noqa: E402,F401  (before nbformat: see tools/skip_iri_format.py)
import nbformat  # noqa: E402


def run_timings(executed: Path) -> dict:
    """``run``, ``duration`` (s), ``cells`` (s, their sum) and ``slowest``: (seconds, cell number counted
    from 1 among the notebook's cells, first line) for every timed code cell, slowest first."""
    nb = nbformat.read(executed, as_version=4)
    record = nb.metadata.get("papermill", {})
    if record.get("duration") is None:
        raise ValueError(f"{executed}: no papermill duration in its metadata (not a finished papermill run)")
    cells = []
    number = 0
    for cell in nb.cells:
        if "injected-parameters" in cell.metadata.get("tags", []):
            continue  # papermill's own cell: not a cell of the source notebook
        number += 1
        seconds = cell.metadata.get("papermill", {}).get("duration")
        if cell.cell_type == "code" and seconds is not None:
            first = cell.source.strip().splitlines()[0] if cell.source.strip() else ""
            cells.append((float(seconds), number, first))
    cells.sort(key=lambda c: (-c[0], c[1]))
    return {"run": executed.stem, "duration": float(record["duration"]), "cells": sum(c[0] for c in cells),
            "slowest": cells}


def table(reports: Path, top: int = 3) -> str:
    runs = [run_timings(p) for p in sorted((Path(reports) / "notebooks").glob("*.ipynb"))]
    if not runs:
        raise ValueError(f"{reports}/notebooks: no executed notebooks (run `make reports` first)")
    lines = ["| run | papermill (s) | cells (s) | kernel and papermill (s) | slowest cells (s) |",
             "| --- | --- | --- | --- | --- |"]
    for r in runs:
        slowest = "; ".join(f"{s:.1f} cell {n} `{first[:40]}`" for s, n, first in r["slowest"][:top])
        lines.append(f"| {r['run']} | {r['duration']:.1f} | {r['cells']:.1f} | {r['duration'] - r['cells']:.1f} | "
                     f"{slowest} |")
    total, cells = sum(r["duration"] for r in runs), sum(r["cells"] for r in runs)
    lines.append(f"| **{len(runs)} runs** | **{total:.1f}** | **{cells:.1f}** | **{total - cells:.1f}** | |")
    return "\n".join(lines)


if __name__ == "__main__":
    parser = argparse.ArgumentParser(prog="tools/report_timings.py", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("reports", type=Path, metavar="REPORTS_DIR", help="a report build (its notebooks/)")
    parser.add_argument("--cells", type=int, default=3, metavar="N", help="slowest cells shown per run (default 3)")
    options = parser.parse_args()
    try:
        print(table(options.reports, options.cells))
    except (ValueError, OSError) as error:
        print(f"report_timings: {error}", file=sys.stderr)
        sys.exit(2)
