"""Compare two report builds: what a user sees must not change when only the code's layout does.

    python tools/compare_reports.py REPORTS_A REPORTS_B

Every product of a run (``results.json``, ``runs/``, ``data/*.npz``, ``figures/``, ``animations/``) is
compared byte for byte. A Rerun recording (``recordings/*.rrd``) is compared by content: every chunk's
entity, timelines and components, less Rerun's row ids (time-based, new at every write). Executed notebooks
and HTML pages carry timestamps and are not compared. Prints one line per differing or missing file and a
count per folder; exits 1 when anything differs.
"""

from __future__ import annotations

import argparse
import sys
from collections import Counter
from pathlib import Path

#: Folders (and top-level files) compared byte for byte.
BYTES = ("results.json", "runs", "data", "figures", "animations")


def products(root: Path, top: str) -> set[str]:
    path = root / top
    if path.is_file():
        return {top}
    return {p.relative_to(root).as_posix() for p in path.rglob("*") if p.is_file()} if path.is_dir() else set()


def recording_content(path: Path) -> list:
    """A recording's chunks as sorted (entity, columns) pairs, Rerun's row ids left out."""
    from rerun.chunk import RrdReader  # only this comparison needs rerun

    rows = []
    for chunk in RrdReader(str(path)).stream().to_chunks():
        batch = chunk.to_record_batch()
        columns = {}
        for name in batch.schema.names:
            if name == "rerun.controls.RowId":
                continue
            column = batch.column(name)
            if "duration" in str(column.type) or "timestamp" in str(column.type):
                column = column.cast("int64")  # nanoseconds, which Python's timedelta cannot hold
            columns[name] = column.to_pylist()
        rows.append((chunk.entity_path, repr(sorted(columns.items()))))
    return sorted(rows)


def compare(a: Path, b: Path) -> list[str]:
    """The differences between builds ``a`` and ``b``, one line each (empty: the same)."""
    problems, same = [], Counter()
    for top in (*BYTES, "recordings"):
        in_a, in_b = products(a, top), products(b, top)
        problems += [f"only in {a}: {f}" for f in sorted(in_a - in_b)]
        problems += [f"only in {b}: {f}" for f in sorted(in_b - in_a)]
        for name in sorted(in_a & in_b):
            if top == "recordings" and name.endswith(".rrd"):
                equal = recording_content(a / name) == recording_content(b / name)
            else:
                equal = (a / name).read_bytes() == (b / name).read_bytes()
            if equal:
                same[top] += 1
            else:
                problems.append(f"differs: {name}")
    print("the same: " + ", ".join(f"{top} {n}" for top, n in same.items()))
    return problems


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog="tools/compare_reports.py", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("a", type=Path, metavar="REPORTS_A", help="one report build (a folder with results.json)")
    parser.add_argument("b", type=Path, metavar="REPORTS_B", help="the other")
    options = parser.parse_args(argv)  # a wrong command line: the usage and exit status 2
    a, b = options.a, options.b
    for folder in (a, b):
        if not (folder / "results.json").is_file():
            print(f"{folder}: no results.json (not a report build)", file=sys.stderr)
            return 2
    problems = compare(a, b)
    for line in problems:
        print(line)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
