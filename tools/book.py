"""The reports as a book: Sphinx with myst-nb and sphinx-book-theme, offline, built incrementally.

    python tools/book.py REPORTS_DIR

Writes the book's sources into ``REPORTS_DIR/.build/book/src/`` and builds them with Sphinx (config:
``book/conf.py``; doctrees in ``REPORTS_DIR/.build/book/doctrees/``) into ``REPORTS_DIR/book/``, then writes
``REPORTS_DIR/index.html``, which sends the reader to ``book/index.html``. Sphinx's warnings (a broken
reference, say) are printed and kept in ``REPORTS_DIR/.build/book/warnings.txt``; they do not stop the build
(tests/test_book.py requires none in a full build, and follows every link).

The sources, each written only when its bytes change (so that Sphinx, which compares file times, rereads
only what changed: editing one notebook rebuilds that notebook's pages):

- ``index.md``: the front page (:func:`biped.reports.index.front_page`, from ``results.json``) and the
  table of contents: the chapters in the order of their notebooks' numbers, then the model and the docs;
- ``results.md``: every result in full (:func:`biped.reports.index.results_page`);
- one chapter per notebook ``notebooks/NN_name.ipynb``, ``NN_name/index.md`` (its title, first sentence and
  runs), with each of its runs ``notebooks/runs/NN_name/<run>.yaml`` as a sub-page ``NN_name/<run>.ipynb``:
  the executed notebook papermill wrote (the book never runs a notebook), retagged for myst-nb:
  papermill's injected cell removed, the ``parameters`` cell replaced by a table of this run's values, the
  exercises' ``solution`` cells folded away (``hide-cell``), stderr and widget state left out (widget state
  would make myst-nb load require.js and the widget manager from another host);
- ``MODEL.md`` and ``docs/*.md``: the repository's MODEL.md and docs pages, their links to other pages of the book kept
  and their links to source files made plain text (the book does not hold the sources).

Every "eq. (N)" (and "eqs. (N)-(M)", "eq. N") in a page other than the derivation's becomes a link to
the derivation's target ``eq-N`` (the ``<a id="eq-N">`` anchors of ``notebooks/01_derivation.ipynb``).
"""

from __future__ import annotations

import argparse
import html
import json
import os
import posixpath
import re
import shutil
import sys
from pathlib import Path

import skip_iri_format  # noqa: F401  (before nbformat: see tools/skip_iri_format.py)
import nbformat

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(Path(__file__).resolve().parent))
from biped.reports.index import first_sentence, front_page, results_page  # noqa: E402
from run_notebook import parameters_cell  # noqa: E402

#: The notebook that holds the equations' targets.
DERIVATION = "01_derivation"

#: Parameters of the build (paths it sets), not of the run.
NOT_SHOWN = ("output", "cache")

#: Output types a book page leaves out: widget state and views (they need a CDN's JavaScript).
WIDGET = "application/vnd.jupyter.widget-view+json"

#: "eq. (12)", "Eq. 12", "eqs. (19)-(20)", "eqs. 15-16": the first number is the link's target.
EQUATION = re.compile(r"\b[Ee]qs?\.(?:\s|&nbsp;)(?:\((?P<a>[0-9]{1,2})\)|(?P<b>[0-9]{1,2})(?![0-9]))"
                      r"(?:(?:\s?[-–]\s?|\sand\s|,\s)(?:\((?P<c>[0-9]{1,2})\)|(?P<d>[0-9]{1,2})(?![0-9])))?")

#: Pieces of markdown an equation link must not go into: code, math, links, HTML tags, headings' anchors.
PROTECTED = re.compile(r"(```.*?```|`[^`\n]*`|\$\$.*?\$\$|\$[^$\n]*\$|!?\[[^\]]*\]\([^)]*\)|<a\b.*?</a>|<[^>\n]+>)",
                       re.S)


def write_if_changed(path: Path, data: str | bytes) -> bool:
    """Write ``data`` to ``path`` unless it already holds it (its time then stays, for Sphinx)."""
    data = data.encode() if isinstance(data, str) else data
    if path.exists() and path.read_bytes() == data:
        return False
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_bytes(data)
    os.replace(tmp, path)
    return True


def link_equations(markdown: str, page: str, target: str) -> str:
    """``markdown`` with every eq. (N), N in 1..21, outside code, math and links, linked to ``target#eq-N``
    (``target`` the derivation's page, ``page`` this one, both as output paths from the book's root)."""
    href = posixpath.relpath(target, posixpath.dirname(page) or ".")

    def linked(match):
        first, last = match.group("a") or match.group("b"), match.group("c") or match.group("d")
        if not all(1 <= int(n) <= 21 for n in (first, last) if n):
            return match.group(0)
        return f'<a class="eq-link" href="{href}#eq-{int(first)}">{match.group(0)}</a>'

    pieces = PROTECTED.split(markdown)
    return "".join(p if i % 2 else EQUATION.sub(linked, p) for i, p in enumerate(pieces))


# -- a run's page --------------------------------------------------------------------------------------

def _shown(value) -> str:
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, bool):
        return "true" if value else "false"
    return str(value)


def parameters_table(nb, source_notebook: Path, run: str) -> str:
    """Markdown: the run's parameters (papermill's record of them over the defaults)."""
    given = nb.metadata.get("papermill", {}).get("parameters", {})
    defaults = parameters_cell(source_notebook) if source_notebook.exists() else {}
    names = list(defaults) + [k for k in given if k not in defaults]
    rows = []
    for name in names:
        if name in NOT_SHOWN:
            continue
        value = given.get(name, defaults.get(name, (None, ""))[0])
        comment = defaults.get(name, (None, ""))[1]
        mark = " (this run)" if name in given and name != "run" else ""
        shown = "the configuration's" if value is None and "None:" in comment else _shown(value)
        rows.append(f"| `{name}` | {html.escape(shown)}{mark} | {html.escape(comment)} |")
    return (f"**Parameters of this run** (`{run}`; the run file is `notebooks/runs/{source_notebook.stem}/{run}.yaml`)"
            "\n\n| parameter | value | meaning |\n| --- | --- | --- |\n" + "\n".join(rows))


def run_page(executed: Path, source_notebook: Path, page: str, derivation_page: str, pages: dict[Path, str]) -> str:
    """The executed notebook as the book's input (JSON text)."""
    nb = nbformat.read(executed, as_version=4)
    run = executed.stem
    cells = []
    for cell in nb.cells:
        tags = list(cell.metadata.get("tags", []))
        if "injected-parameters" in tags:
            continue
        if "parameters" in tags:  # the table keeps the cell's id: the page's bytes depend on the run only
            cells.append(nbformat.v4.new_markdown_cell(parameters_table(nb, source_notebook, run),
                                                       id=cell.get("id", "parameters")))
            continue
        if "solution" in tags:
            cell.metadata["tags"] = tags + ["hide-cell"]
        if cell.cell_type == "code":
            outputs = []
            for output in cell.outputs:
                if output.get("output_type") == "stream" and output.get("name") == "stderr":
                    continue
                data = output.get("data")
                if data is not None and WIDGET in data:
                    data.pop(WIDGET)
                    if not data:
                        continue
                outputs.append(output)
            cell.outputs = outputs
        elif cell.cell_type == "markdown":
            cell.source = doc_page(cell.source, source_notebook, page, pages,
                                   derivation_page if source_notebook.stem != DERIVATION else None)
        cells.append(cell)
    nb.cells = cells
    nb.metadata.pop("widgets", None)
    nb.metadata.pop("papermill", None)  # its times change every run; the page would be rebuilt for nothing
    return nbformat.writes(nb) + "\n"


def title_and_line(notebook: Path) -> tuple[str, str]:
    """The notebook's first heading and the first sentence under it."""
    nb = nbformat.read(notebook, as_version=4)
    for cell in nb.cells:
        text = cell.source.strip().splitlines()
        if cell.cell_type == "markdown" and text and text[0].startswith("# "):
            paragraphs = "\n".join(text[1:]).strip().split("\n\n")
            return text[0][2:].strip(), first_sentence(paragraphs[0]) if paragraphs and paragraphs[0] else ""
    return notebook.stem, ""


# -- MODEL.md and the docs -----------------------------------------------------------------------------

LINK = re.compile(r"(!?)\[([^\]]*)\]\(([^)\s]+)\)")


def doc_page(text: str, source: Path, page: str, pages: dict[Path, str], derivation_page: str | None) -> str:
    """A markdown file of the repository as a book page (``page``: its source's path in the book): links to
    pages of the book point to their source there, images are kept, links to anything else (source files)
    become their text."""
    def relinked(match):
        bang, label, target = match.groups()
        if re.match(r"[a-z]+:", target) or target.startswith("#"):
            return match.group(0)
        path, _, anchor = target.partition("#")
        resolved = (source.parent / path).resolve()
        if bang:
            return match.group(0)
        if resolved in pages:
            href = posixpath.relpath(pages[resolved], posixpath.dirname(page) or ".")
            return f"[{label}]({href}{'#' + anchor if anchor else ''})"
        return label
    text = LINK.sub(relinked, text)
    return link_equations(text, page, derivation_page) if derivation_page else text


# -- the whole book ------------------------------------------------------------------------------------

def chapters(notebooks_dir: Path, reports: Path) -> list[dict]:
    """One per notebook with at least one executed run: name, title, line, runs (in their files' order)."""
    found = []
    for notebook in sorted(notebooks_dir.glob("[0-9]*.ipynb")):
        runs = [f.stem for f in sorted((notebooks_dir / "runs" / notebook.stem).glob("*.yaml"))
                if (reports / "notebooks" / f"{f.stem}.ipynb").exists()]
        if runs:
            title, line = title_and_line(notebook)
            found.append({"name": notebook.stem, "title": title, "line": line, "runs": runs})
    return found


def sources(reports: Path, src: Path, notebooks_dir: Path = ROOT / "notebooks") -> None:
    """Write the book's sources into ``src`` (see the module docstring); remove the ones no longer made."""
    results = json.loads((reports / "results.json").read_text())
    found = chapters(notebooks_dir, reports)
    derivation = next((c for c in found if c["name"] == DERIVATION), None)
    derivation_page = f"{DERIVATION}/{derivation['runs'][0]}.html" if derivation else "index.html"
    docs = sorted((ROOT / "docs").glob("*.md"))
    pages = {(ROOT / "MODEL.md").resolve(): "MODEL.md", **{d.resolve(): f"docs/{d.name}" for d in docs}}
    pages.update({(notebooks_dir / f"{c['name']}.ipynb").resolve(): f"{c['name']}/index.md" for c in found})
    written = {}

    def put(relative: str, data):
        written[relative] = True
        write_if_changed(src / relative, data)

    for chapter in found:
        name = chapter["name"]
        rows = []
        for run in chapter["runs"]:
            values = nbformat.read(reports / "notebooks" / f"{run}.ipynb", as_version=4).metadata.get(
                "papermill", {}).get("parameters", {})
            changed = ", ".join(f"`{k}` = {_shown(v)}" for k, v in values.items()
                                if k not in NOT_SHOWN and k != "run") or "the notebook's defaults"
            rows.append(f"| [{run}]({run}.ipynb) | {changed} |")
            put(f"{name}/{run}.ipynb", run_page(reports / "notebooks" / f"{run}.ipynb", notebooks_dir / f"{name}.ipynb",
                                                f"{name}/{run}.ipynb", derivation_page, pages))
        toc = "\n".join(f"{run} <{run}>" for run in chapter["runs"])
        put(f"{name}/index.md",
            f"# {chapter['title']}\n\n{link_equations(chapter['line'], f'{name}/index.html', derivation_page)}\n\n"
            f"The notebook `notebooks/{name}.ipynb`, run by `make reports` once per run file "
            f"`notebooks/runs/{name}/<run>.yaml`:\n\n| run | what the run file sets |\n| --- | --- |\n"
            + "\n".join(rows) + f"\n\n```{{toctree}}\n:hidden:\n{toc}\n```\n")
    put("MODEL.md", doc_page((ROOT / "MODEL.md").read_text(), ROOT / "MODEL.md", "MODEL.md", pages,
                             derivation_page))
    for doc in docs:
        put(f"docs/{doc.name}", doc_page(doc.read_text(), doc, f"docs/{doc.name}", pages, derivation_page))
    for image in sorted((ROOT / "docs").glob("*.png")):
        put(f"docs/{image.name}", image.read_bytes())
        put(image.name, image.read_bytes())  # MODEL.md's docs/schematic.png, from the book's root
    put("results.md", results_page(reports, results, "../"))
    listed = [f"{c['name']}/index" for c in found]
    put("index.md", front_page(reports, results, [{**c, "href": f"{c['name']}/index.html"} for c in found], "../")
        + "\n\n```{toctree}\n:hidden:\n:caption: Chapters\n\n" + "\n".join(listed) + "\nresults\n```\n\n"
        + "```{toctree}\n:hidden:\n:caption: The model and the project\n\nMODEL\n"
        + "\n".join(f"docs/{d.stem}" for d in docs) + "\n```\n")
    for path in sorted(src.rglob("*"), reverse=True):
        relative = path.relative_to(src).as_posix()
        if path.is_file() and relative not in written:
            path.unlink()
        elif path.is_dir() and not any(path.iterdir()):
            path.rmdir()


REDIRECT = """<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<meta name="results-sha256" content="{sha}">
<meta http-equiv="refresh" content="0; url=book/index.html">
<title>Forward jump of a 4-link biped: reports</title></head>
<body><p>The reports are a book: <a href="book/index.html">book/index.html</a>.</p></body></html>
"""


def build(reports: Path, quiet: bool = True) -> None:
    import hashlib

    from sphinx.cmd.build import build_main

    reports = Path(reports).resolve()
    src = reports / ".build" / "book" / "src"
    sources(reports, src)
    arguments = ["-b", "html", "-c", str(ROOT / "book"), "-d", str(reports / ".build" / "book" / "doctrees"),
                 "-w", str(reports / ".build" / "book" / "warnings.txt"), "-j", "1"] + (["-q"] if quiet else []) + [str(src), str(reports / "book")]
    status = build_main(arguments)
    if status:
        raise SystemExit(f"[reports] the book did not build (sphinx-build exited {status}; its errors are above)")
    # Sphinx leaves the page of a removed source (a deleted run file's run) in place: remove it
    book = reports / "book"
    kept = {d.relative_to(src).with_suffix(".html").as_posix() for d in src.rglob("*") if d.suffix in (".md", ".ipynb")}
    kept |= {"search.html", "genindex.html"}
    for page in sorted(book.rglob("*.html")):
        relative = page.relative_to(book)
        if relative.parts[0] not in ("_static", "_images", "_sources") and relative.as_posix() not in kept:
            page.unlink()
    sha = hashlib.sha256((reports / "results.json").read_bytes()).hexdigest()
    write_if_changed(reports / "index.html", REDIRECT.format(sha=sha))
    os.utime(reports / "index.html")  # make's target: newer than what it was made from, even when unchanged
    print(f"[reports] wrote the book: {reports / 'book' / 'index.html'} ({len(list(book.rglob('*.html')))} pages)")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(prog="tools/book.py", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("reports", type=Path, metavar="REPORTS_DIR", help="the report build (results.json, notebooks/)")
    build(parser.parse_args().reports)
