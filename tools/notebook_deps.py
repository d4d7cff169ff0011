"""Which files each notebook's run depends on, as a make fragment (`make reports` includes it).

    python tools/notebook_deps.py NOTEBOOKS_DIR > reports/.build/deps.mk

For each notebook ``NN_name.ipynb``: ``DEPS_NN_name :=`` the ``biped`` modules its code cells import,
with every ``biped`` module those import in turn (``biped/model/generated/`` included), read from the source
(``import`` and ``from ... import`` statements, relative ones resolved). So restyling a figure in
``biped/reports/figures.py`` reruns the notebooks that draw figures and not, say, the derivation, and a module no
notebook imports reruns nothing. ``DEPS_index`` is the same for the front page's builder
(``biped/reports/index.py`` and what it imports).
"""

from __future__ import annotations

import argparse
import ast
import sys
from pathlib import Path

import skip_iri_format  # noqa: F401  (before nbformat: see tools/skip_iri_format.py)
import nbformat

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
from biped.sources import imported, module_files  # noqa: E402  (the same reading of imports as the cache's)


def notebook_imports(notebook: Path) -> set[str]:
    nb = nbformat.read(notebook, as_version=4)
    names = set()
    for cell in nb.cells:
        if cell.cell_type == "code":
            source = "\n".join(line for line in cell.source.splitlines() if not line.lstrip().startswith(("%", "!")))
            names |= imported(ast.parse(source), "")
    return names


def main(folder: str) -> str:
    lines = []
    for notebook in sorted(Path(folder).glob("*.ipynb")):
        files = sorted(p.relative_to(ROOT).as_posix() for p in module_files(notebook_imports(notebook)))
        lines.append(f"DEPS_{notebook.stem} := {' '.join(files)}")
    # the front page's builder, which reads what the runs wrote (biped.reports.index)
    files = sorted(p.relative_to(ROOT).as_posix() for p in module_files(["biped.reports.index"]))
    lines.append(f"DEPS_index := {' '.join(files)}")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    parser = argparse.ArgumentParser(prog="tools/notebook_deps.py", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("folder", metavar="NOTEBOOKS_DIR", help="the folder of the notebooks NN_name.ipynb")
    sys.stdout.write(main(parser.parse_args().folder))
