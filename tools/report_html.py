"""An executed notebook as the HTML report a reader sees, offline: `make reports`' HTML step.

    python tools/report_html.py EXECUTED.ipynb OUT.html
    python tools/report_html.py --stale HTML_DIR [--depends FILE ...] -- EXECUTED.ipynb ...

The second form (`make reports`) converts, in one process, every page ``HTML_DIR/<run>.html`` that is
missing or older than its executed notebook or than any ``--depends`` file, and leaves the others alone:
nbconvert's start-up (about 1.5 s) is paid once, not once a page (each page then takes 0.3-0.5 s).

- Math is typeset by the MathJax copy in ``reports/mathjax/`` (tools/copy_mathjax.py), loaded by
  :data:`MATHJAX_URL`, relative to OUT.html in ``reports/html/``, so that the reports folder can be moved
  or zipped; nothing is loaded from another host.
- Papermill's injected cell and the notebook's own ``parameters`` cell (defaults a run may have changed)
  are replaced by one small table: each parameter, this run's value and its comment (unit, meaning);
  ``output`` (a build path) is left out.
- Cells tagged ``solution`` (the exercises' answers) are left out; they still ran.
- What cells wrote to stderr (progress bars, warnings) is left out: tools/run_notebook.py printed it on
  the terminal.
- Nothing is loaded from another host: nbconvert's template links require.js from a CDN (only widgets
  need it, and no report has any), so that tag is taken out, and a report that would still load a script
  from elsewhere is an error.

The HTML is written to a temporary file beside OUT.html and moved into place.
"""

from __future__ import annotations

import argparse
import html
import os
import re
import sys
from pathlib import Path

import skip_iri_format  # noqa: F401  (before nbformat: see tools/skip_iri_format.py)
import nbformat
from nbconvert import HTMLExporter
from nbconvert.preprocessors import Preprocessor

sys.path.insert(0, str(Path(__file__).resolve().parent))
from run_notebook import parameters_cell  # noqa: E402

#: MathJax as the HTML loads it: the reports' copy, its combined TeX configuration and tools/copy_mathjax.py's.
MATHJAX_URL = "../mathjax/MathJax.js?config=TeX-AMS-MML_HTMLorMML-full,Safe,biped"

#: Cells whose input and output the HTML leaves out.
HIDDEN_TAGS = ("solution", "injected-parameters")

#: Parameters of the build (paths it sets), not of the run.
NOT_SHOWN = ("output", "cache")


def _shown(value) -> str:
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, bool):
        return "true" if value else "false"
    return str(value)


def parameters_table(nb, source_notebook: Path | None, run: str) -> str:
    """Markdown: the run's parameters (papermill's record of them over the defaults)."""
    given = nb.metadata.get("papermill", {}).get("parameters", {})
    defaults = parameters_cell(source_notebook) if source_notebook and source_notebook.exists() else {}
    names = list(defaults) + [k for k in given if k not in defaults]
    rows = []
    for name in names:
        if name in NOT_SHOWN:
            continue
        value = given.get(name, defaults.get(name, (None, ""))[0])
        comment = defaults.get(name, (None, ""))[1]
        mark = " (this run)" if name in given and name not in ("run",) else ""
        shown = "the configuration's" if value is None and "None:" in comment else _shown(value)
        rows.append(f"| `{name}` | {html.escape(shown)}{mark} | {html.escape(comment)} |")
    folder = Path(nb.metadata.get("papermill", {}).get("input_path", "")).stem
    return (f"**Parameters of this run** (`{run}`; the run file is `notebooks/runs/{folder}/{run}.yaml`)\n\n"
            "| parameter | value | meaning |\n| --- | --- | --- |\n" + "\n".join(rows))


class ReaderView(Preprocessor):
    """The changes of the module docstring, on the notebook nbconvert is about to render."""

    source_notebook = None
    run = ""

    def preprocess(self, nb, resources):
        cells = []
        for cell in nb.cells:
            tags = cell.metadata.get("tags", [])
            if "parameters" in tags:  # the table keeps the cell's id: the page's bytes depend on the run only
                cells.append(nbformat.v4.new_markdown_cell(parameters_table(nb, self.source_notebook, self.run),
                                                           id=cell.get("id", "parameters")))
                continue
            if any(t in tags for t in HIDDEN_TAGS):
                continue
            if cell.cell_type == "code":
                cell.outputs = [o for o in cell.outputs
                                if not (o.get("output_type") == "stream" and o.get("name") == "stderr")]
            cells.append(cell)
        nb.cells = cells
        return nb, resources


def convert(executed: Path, out: Path, mathjax_url: str = MATHJAX_URL) -> None:
    nb = nbformat.read(executed, as_version=4)
    input_path = nb.metadata.get("papermill", {}).get("input_path")
    view = ReaderView()
    view.run = executed.stem  # the run's name is its file's name, as tools/run_notebook.py names the notebook
    view.source_notebook = (Path(input_path) if input_path and Path(input_path).is_absolute()
                            else Path(__file__).resolve().parent.parent / "notebooks" / Path(input_path or "").name)
    nb.metadata.pop("widgets", None)
    exporter = HTMLExporter(mathjax_url=mathjax_url)
    exporter.register_preprocessor(view, enabled=True)
    body, _ = exporter.from_notebook_node(nb)
    body = body.replace(f'<script src="{exporter.require_js_url}"></script>', "")
    outside = re.findall(r'<script[^>]+src="(https?://[^"]+)"', body)
    if outside:
        raise SystemExit(f"[reports] {executed}: the HTML would load {outside[0]} from another host")
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(f".{out.name}.tmp")
    tmp.write_text(body)
    os.replace(tmp, out)


def stale(html_dir: Path, executed: list[Path], depends: list[Path]) -> list[tuple[Path, Path]]:
    """(notebook, page) of every page of ``html_dir`` missing or older than its notebook or a ``depends`` file."""
    newest_tool = max((p.stat().st_mtime_ns for p in depends), default=0)
    pairs = []
    for notebook in executed:
        page = html_dir / f"{notebook.stem}.html"
        if not page.exists() or page.stat().st_mtime_ns < max(notebook.stat().st_mtime_ns, newest_tool):
            pairs.append((notebook, page))
    return pairs


def main(arguments: list[str]) -> int:
    if "--stale" not in arguments:
        if len(arguments) != 2:
            sys.exit(__doc__)
        convert(Path(arguments[0]), Path(arguments[1]))
        return 0
    parser = argparse.ArgumentParser(prog="tools/report_html.py", usage=__doc__.split("\n\n")[1])
    parser.add_argument("--stale", type=Path, required=True, metavar="HTML_DIR")
    parser.add_argument("--depends", type=Path, nargs="*", default=[], metavar="FILE")
    parser.add_argument("executed", type=Path, nargs="*", metavar="EXECUTED.ipynb")
    options = parser.parse_args(arguments)
    for notebook, page in stale(options.stale, options.executed, options.depends):
        convert(notebook, page)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
