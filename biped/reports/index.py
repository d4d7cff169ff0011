"""The reports' front matter: ``results.json``, from which the book's front page and results page are made.

``python -m biped.reports.index REPORTS_DIR`` reads ``REPORTS_DIR/runs/*.json`` (one per run, written by the
notebooks) and writes ``REPORTS_DIR/results.json`` (every jump under ``"runs"``, keyed by run name, and
the other runs' records under their own names), deterministically (the same runs give the same bytes).
A record's wall-clock times (every ``"seconds"`` entry: a search's or a solver's time) depend on the machine,
so they are kept out of ``results.json``, in ``REPORTS_DIR/timings.json`` (:func:`split_clock`).

tools/book.py makes the book's pages from it with :func:`biped.reports.front_page.front_page` (the
question, the verdict of :func:`biped.reports.front_page.verdict_rows`, the paper's numbers and ours, two
animations, the chapters) and :func:`biped.reports.results_page.results_page` (every result in full: the
results and checks tables, MuJoCo and the landing, the calibration, the map of jumps, the obstacle
targets, the recordings and the data files), and names each chapter by :func:`first_sentence` of its
notebook. What the pages say is computed from the records; nothing here reads a notebook.
"""

from __future__ import annotations

import json
import re
import sys
from pathlib import Path

from ..io.outputs import write_set
from .front_page import front_page, verdict_rows  # noqa: F401  (tools/book.py and the tests import them from here)
from .results_page import results_page  # noqa: F401  (the same)


def collect(reports: Path) -> dict:
    """Every run record: jumps (records with ``"parameters"``) under ``"runs"``, the rest by name.

    A record ``runs/<run>.dynamics.json`` (or any ``<run>.<part>.json``) is merged into the jump
    ``<run>`` under ``<part>``, so that other notebooks can add to a jump's entry.
    """
    results = {"runs": {}}
    parts = []
    for path in sorted((reports / "runs").glob("*.json")):
        record = json.loads(path.read_text())
        if "." in path.stem:
            parts.append((path.stem.split(".", 1), record))
        elif "parameters" in record:
            results["runs"][path.stem] = record
        else:
            results[path.stem] = record
    for (run, part), record in parts:
        results["runs"].setdefault(run, {})[part] = record
    return results


#: Where a notebook's first sentence ends: a full stop before a capital, not after an abbreviation.
_SENTENCE_END = re.compile(r"(?<!\beq)(?<!\beqs)(?<!\bFig)(?<!\bFigs)(?<!\bSec)(?<!\be\.g)(?<!\bi\.e)\.\s+(?=[A-Z(])")


def first_sentence(markdown: str) -> str:
    """The first sentence of a paragraph of markdown, plain (no backticks, no emphasis, one line)."""
    text = " ".join(markdown.split()).replace("`", "").replace("**", "").replace("*", "")
    return _SENTENCE_END.split(text, maxsplit=1)[0].rstrip(".") + "." if text else ""


#: The key of a wall-clock time, s, in a record.
CLOCK = "seconds"


def split_clock(record, path: str = ""):
    """``record`` without its wall-clock times (every :data:`CLOCK` entry, at any depth), and those times
    by their place (``"runs/optimal_jump/solver/seconds"``, say) in a flat dict."""
    if isinstance(record, dict):
        kept, times = {}, {}
        for key, value in record.items():
            place = f"{path}/{key}" if path else str(key)
            if key == CLOCK and isinstance(value, (int, float)) and not isinstance(value, bool):
                times[place] = value
            else:
                kept[key], inner = split_clock(value, place)
                times.update(inner)
        return kept, times
    if isinstance(record, list):
        parts = [split_clock(v, f"{path}/{k}") for k, v in enumerate(record)]
        return [p[0] for p in parts], {k: v for p in parts for k, v in p[1].items()}
    return record, {}


def build(reports: Path) -> None:
    """Write ``results.json`` without wall-clock times and ``timings.json`` with them (see the module
    docstring); tools/book.py makes the pages from the first."""
    reports = Path(reports)
    results, times = split_clock(collect(reports))
    text = json.dumps(results, indent=2) + "\n"
    timings = json.dumps(times, indent=2, sort_keys=True) + "\n"
    write_set(reports, {"results.json": lambda p: p.write_text(text), "timings.json": lambda p: p.write_text(timings)})


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: python -m biped.reports.index REPORTS_DIR")
    build(Path(sys.argv[1]))
    print(f"[reports] wrote {sys.argv[1]}/results.json")
