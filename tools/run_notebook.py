"""Run the reports' notebooks headless with papermill for `make reports`: run files checked first, each
run all or nothing, products named by run and removed with their run file.

    python tools/run_notebook.py check RUNS_DIR REPORTS_DIR      # before any notebook runs
    python tools/run_notebook.py [run] NOTEBOOK RUN.yaml REPORTS_DIR

A run is its file ``RUNS_DIR/<notebook>/<run>.yaml``: the run's name is the file's name (injected as the
notebook's ``run`` parameter, with ``output`` and ``cache``; none may be set in the file), and the file is a mapping
of the notebook's parameter names (those of its cell tagged ``parameters``) to values of the types of the
defaults there.

``check`` stops the build (exit 2, one line per problem naming the file, the key and what was expected)
on a run file that is not such a mapping and on a run name used by two notebooks; then it removes the
products and the executed notebook and HTML of every run whose file is gone (their entries leave
``results.json`` when the index is rebuilt), finishes a set that an interruption left half written, and
rewrites ``REPORTS_DIR/.build/runs.txt`` (the list of runs, which the index depends on) when the list
changed.

``run`` executes one notebook into a staging folder (``REPORTS_DIR/.build/<run>/``, with figures/,
animations/, data/, recordings/, runs/); only when every cell has run do the products, the executed notebook
and the list of what the run wrote (``REPORTS_DIR/.build/products/<run>.txt``) replace the run's old ones
as one set, with the products the run no longer makes removed in the same change
(:func:`biped.io.outputs.write_set`: after any interruption REPORTS_DIR holds the whole old set or, once the
journal is rolled forward by the next write or ``check``, the whole new one). A product whose name another
run already owns stops the run. A cell that raises leaves REPORTS_DIR as it was, prints the notebook, the cell and the
error, and exits 1.
"""

from __future__ import annotations

import argparse
import ast
import contextlib
import json
import os
import re
import shutil
import sys
import tempfile
import time
from pathlib import Path

import skip_iri_format  # noqa: F401  (before nbformat: see tools/skip_iri_format.py)
import nbformat
import papermill
import yaml

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from biped.io.outputs import recover, write_set  # noqa: E402  (the package's set-writing, see biped.io.outputs)

PRODUCTS = ("figures", "animations", "data", "recordings", "runs")

#: Parameters the build sets: a run file may not. ``cache``: REPORTS_DIR/.build/cache (biped.io.cache).
INJECTED = ("run", "output", "cache")

#: What the kernel prints on every start or stop and says nothing about the run.
NOISE = ("Kernel is running over TCP without encryption", "KeyboardInterrupt caught in kernel")


class RunFileError(ValueError):
    """A run file that is not a mapping of the notebook's parameters to values of the right type."""


# -- the notebook's parameters -------------------------------------------------------------------------

def parameters_cell(notebook: Path) -> dict[str, tuple[object, str]]:
    """name -> (default, comment) of the notebook's cell tagged ``parameters`` (literals only)."""
    nb = nbformat.read(notebook, as_version=4)
    cells = [c for c in nb.cells if "parameters" in c.metadata.get("tags", [])]
    if len(cells) != 1:
        raise RunFileError(f"{notebook}: expected exactly one cell tagged 'parameters', found {len(cells)}")
    source = cells[0].source
    lines = source.splitlines()
    found = {}
    for statement in ast.parse(source).body:
        name = statement.targets[0].id
        line = lines[statement.lineno - 1]
        comment = line.split("#", 1)[1].strip() if "#" in line[statement.end_col_offset:] else ""
        found[name] = (ast.literal_eval(statement.value), comment)
    return found


def _expected(default) -> tuple[str, callable]:
    """What a value must be to replace ``default``: a description and a test."""
    number = lambda v: isinstance(v, (int, float)) and not isinstance(v, bool)  # noqa: E731
    if isinstance(default, bool):
        return "true or false", lambda v: isinstance(v, bool)
    if isinstance(default, int):
        return "an integer", lambda v: isinstance(v, int) and not isinstance(v, bool)
    if isinstance(default, float) or default is None:
        return "a number", number
    if isinstance(default, str):
        return "a string", lambda v: isinstance(v, str)
    if isinstance(default, (list, tuple)):
        if default and all(isinstance(d, (list, tuple)) for d in default):
            width = len(default[0])
            return (f"a list of lists of {width} numbers",
                    lambda v: isinstance(v, list) and all(isinstance(e, list) and len(e) == width
                                                          and all(map(number, e)) for e in v))
        return (f"a list of {len(default)} numbers",
                lambda v: isinstance(v, list) and len(v) == len(default) and all(map(number, v)))
    return type(default).__name__, lambda v: isinstance(v, type(default))


def read_run_file(run_file: Path, notebook: Path) -> dict:
    """The run file's parameters, checked against the notebook's parameters cell; raises RunFileError."""
    try:
        values = yaml.safe_load(run_file.read_text())
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        where = f" (line {mark.line + 1})" if mark is not None else ""
        raise RunFileError(f"{run_file}: not valid YAML{where}; expected a mapping of parameter names to values") from None
    except (OSError, UnicodeDecodeError) as error:
        raise RunFileError(f"{run_file}: cannot be read ({error})") from None
    if values is None:
        return {}
    if not isinstance(values, dict):
        raise RunFileError(f"{run_file}: holds a {type(values).__name__}; expected a mapping of parameter names "
                           f"to values (or an empty file)")
    known = parameters_cell(notebook)
    if values.get("run") == run_file.stem:  # says what the file's name says: redundant, harmless
        values = {k: v for k, v in values.items() if k != "run"}
    for key, value in values.items():
        if key in INJECTED:
            raise RunFileError(f"{run_file}: key {key!r} is set by the build (the run's name is the file's "
                               f"name); remove it")
        if key not in known:
            raise RunFileError(f"{run_file}: unknown key {key!r}; expected one of "
                               f"{', '.join(k for k in known if k not in INJECTED)} "
                               f"(the parameters of {notebook.name})")
        description, fits = _expected(known[key][0])
        if not fits(value):
            shown = repr(value)
            shown = shown if len(shown) <= 40 else shown[:37] + "..."
            raise RunFileError(f"{run_file}: key {key!r} is {shown}; expected {description}")
    return values


# -- the set of runs -----------------------------------------------------------------------------------

def run_files(runs_dir: Path) -> list[Path]:
    return sorted(Path(runs_dir).glob("*/*.yaml"))


#: A run's file and its notebook's folder are named with these characters only: make splits names at spaces
#: and reads ``:``, ``#``, ``%``, ``$`` and ``;`` itself; ``.`` would clash with ``runs/<run>.<part>.json``.
NAME = re.compile(r"[A-Za-z0-9_-]+")
ALLOWED = "letters, digits, '_' and '-'"


def bad_names(runs_dir: Path) -> list[str]:
    """One line per file or folder under ``runs_dir`` whose name the build cannot use."""
    problems = []
    for path in sorted(Path(runs_dir).rglob("*")):
        relative = path.relative_to(runs_dir)
        if path.is_dir():
            if len(relative.parts) == 1 and not NAME.fullmatch(path.name):
                problems.append(f"{path}/: a folder of runs is named after its notebook, with {ALLOWED} only")
            continue
        if len(relative.parts) != 2 or path.suffix != ".yaml":
            problems.append(f"{path}: not a run file; a run file is {runs_dir}/<notebook>/<run>.yaml")
        elif not NAME.fullmatch(path.stem):
            problems.append(f"{path}: a run's name (the file's name less .yaml) may hold {ALLOWED} only")
    return problems


def check_runs(runs_dir: Path, notebooks_dir: Path) -> list[str]:
    """Every problem of the run files, one line each (empty: all good)."""
    problems, owner = bad_names(runs_dir), {}
    if problems:
        return problems
    for run_file in run_files(runs_dir):
        notebook = notebooks_dir / f"{run_file.parent.name}.ipynb"
        if not notebook.exists():
            problems.append(f"{run_file}: no notebook {notebook} for this folder of runs")
            continue
        if run_file.stem in owner:
            problems.append(f"run {run_file.stem!r} is named by two files: {owner[run_file.stem]} and {run_file} "
                            f"(a run's name is its file's name; rename one)")
        owner.setdefault(run_file.stem, run_file)
        try:
            read_run_file(run_file, notebook)
        except RunFileError as error:
            problems.append(str(error))
    return problems


def _products_list(reports: Path, run: str) -> Path:
    return reports / ".build" / "products" / f"{run}.txt"


def remove_run(reports: Path, run: str) -> list[str]:
    """Remove a run's products, executed notebook, HTML and list of products, as one change; return what
    was removed."""
    listing = _products_list(reports, run)
    names = listing.read_text().splitlines() if listing.exists() else []
    names += [f"notebooks/{run}.ipynb", f"html/{run}.html", listing.relative_to(reports).as_posix()]
    removed = [name for name in names if (reports / name).is_file()]
    write_set(reports, {}, remove=removed)
    shutil.rmtree(reports / ".build" / run, ignore_errors=True)
    return removed


def _mover(source: Path):
    """A writer for :func:`write_set` that moves a finished file into its staged place (one rename)."""
    return lambda staged: os.replace(source, staged)


def check(runs_dir: str, reports: str) -> int:
    runs_dir, reports = Path(runs_dir), Path(reports)
    problems = check_runs(runs_dir, runs_dir.parent)
    for problem in problems:
        print(f"[reports] {problem}", file=sys.stderr)
    if problems:
        print("[reports] stopped before any notebook ran", file=sys.stderr)
        return 2
    live = {f.stem for f in run_files(runs_dir)}
    if (reports / ".build").is_dir():
        recover(reports)
        known = {p.stem for p in (reports / ".build" / "products").glob("*.txt")}
        known |= {p.stem for p in (reports / "notebooks").glob("*.ipynb")}
        for run in sorted(known - live):
            removed = remove_run(reports, run)
            print(f"[reports] {run}: its run file is gone; removed {len(removed)} files", flush=True)
    listing = reports / ".build" / "runs.txt"
    text = "".join(f"{r}\n" for r in sorted(live))
    if not listing.exists() or listing.read_text() != text:
        listing.parent.mkdir(parents=True, exist_ok=True)
        listing.write_text(text)
    return 0


# -- one run -------------------------------------------------------------------------------------------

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


def echo_stderr(executed: Path, run: str) -> None:
    """What the cells wrote to stderr (warnings, progress), on the terminal: the HTML leaves it out."""
    for cell in nbformat.read(executed, as_version=4).cells:
        for output in cell.get("outputs", []):
            if output.get("output_type") == "stream" and output.get("name") == "stderr":
                for line in output["text"].replace("\r", "\n").splitlines():
                    if line.strip():
                        print(f"[reports] {run}: {line}", file=sys.stderr)


def owners(reports: Path) -> dict[str, str]:
    """product (relative path) -> the run that wrote it."""
    found = {}
    for listing in sorted((reports / ".build" / "products").glob("*.txt")):
        for name in listing.read_text().splitlines():
            found[name] = listing.stem
    return found


def main(notebook: str, parameters_file: str, reports: str) -> int:
    notebook, parameters_file, reports = Path(notebook), Path(parameters_file), Path(reports).resolve()
    run = parameters_file.stem
    if not NAME.fullmatch(run):
        print(f"[reports] {parameters_file}: a run's name (the file's name less .yaml) may hold {ALLOWED} only",
              file=sys.stderr)
        return 2
    try:
        parameters = read_run_file(parameters_file, notebook)
    except RunFileError as error:
        print(f"[reports] {error}", file=sys.stderr)
        return 2
    (reports / ".build").mkdir(parents=True, exist_ok=True)
    recover(reports)
    staging = reports / ".build" / run
    shutil.rmtree(staging, ignore_errors=True)
    staging.mkdir(parents=True)
    declared = parameters_cell(notebook)
    build = {"run": run, "cache": str(reports / ".build" / "cache")}
    parameters = {**parameters, "output": str(staging), **{k: v for k, v in build.items() if k in declared}}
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
    echo_stderr(executed, run)
    moves = [(str(item), f"{kind}/{item.name}") for kind in PRODUCTS if (staging / kind).is_dir()
             for item in sorted((staging / kind).iterdir())]
    taken = owners(reports)
    clashes = sorted(t for _, t in moves if taken.get(t, run) != run)
    if clashes:
        print(f"[reports] FAILED run {run}: {', '.join(clashes)} already written by run "
              f"{taken[clashes[0]]!r}; products must be named after their run", file=sys.stderr)
        shutil.rmtree(staging, ignore_errors=True)
        return 1
    # the old set goes, the new set comes, the executed notebook (make's target) last
    stale = [name for name, owner in taken.items() if owner == run and name not in {t for _, t in moves}]
    listing = "".join(f"{t}\n" for _, t in moves)
    files = {target: _mover(Path(source)) for source, target in moves}
    files[_products_list(reports, run).relative_to(reports).as_posix()] = lambda p: p.write_text(listing)
    files[f"notebooks/{executed.name}"] = _mover(executed)
    write_set(reports, files, remove=stale)
    shutil.rmtree(staging, ignore_errors=True)
    print(f"[reports] {run}: done in {time.perf_counter() - start:.1f} s", flush=True)
    return 0


def parse_args(argv: list[str]) -> argparse.Namespace:
    """The command line of the module docstring: ``check RUNS_DIR REPORTS_DIR`` or ``[run] NOTEBOOK RUN.yaml
    REPORTS_DIR`` (``run`` may be left out); a wrong one exits 2 with the usage."""
    parser = argparse.ArgumentParser(prog="tools/run_notebook.py", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    commands = parser.add_subparsers(dest="command", required=True, metavar="{check,run}")
    checking = commands.add_parser("check", help="vet every run file and tidy the reports (before any notebook runs)")
    checking.add_argument("runs", metavar="RUNS_DIR", help="notebooks/runs: one folder per notebook of run files")
    checking.add_argument("reports", metavar="REPORTS_DIR", help="the reports folder")
    running = commands.add_parser("run", help="execute one notebook with one run file (the default command)")
    running.add_argument("notebook", metavar="NOTEBOOK", help="the notebook, NN_name.ipynb")
    running.add_argument("run_file", metavar="RUN.yaml", help="its run file (the run's name is the file's)")
    running.add_argument("reports", metavar="REPORTS_DIR", help="the reports folder")
    if argv and argv[0] not in ("check", "run") and not argv[0].startswith("-"):
        argv = ["run", *argv]
    return parser.parse_args(argv)


if __name__ == "__main__":
    options = parse_args(sys.argv[1:])
    if options.command == "check":
        sys.exit(check(options.runs, options.reports))
    sys.exit(main(options.notebook, options.run_file, options.reports))
