"""tools/run_notebook.py: a run is its file (name, keys, types), checked before any notebook runs; a
deleted run's products go; a run's products are its own."""

import json
import subprocess
import sys

import nbformat
import pytest

from conftest import ROOT

TOOL = ROOT / "tools" / "run_notebook.py"


def tool(*arguments):
    return subprocess.run([sys.executable, str(TOOL), *map(str, arguments)], capture_output=True, text=True,
                          timeout=300)


def make_notebook(folder, stem="01_tiny"):
    """A notebook whose parameters are run, output, x (float), n (int), name (str), flag (bool), pair (list);
    it writes figures/<run>.txt and runs/<run>.json."""
    nb = nbformat.v4.new_notebook()
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    params = nbformat.v4.new_code_cell(
        'run = "interactive"  # the run\'s name\noutput = ""  # folder of products\nx = 1.0  # m, a length\n'
        'n = 3  # a count\nname = "a"  # a label\nflag = False  # a switch\npair = (0.1, 0.2)  # s, a range\n'
        'angle = None  # rad (None: the default)\nsmoke = False  # fast')
    params.metadata["tags"] = ["parameters"]
    work = nbformat.v4.new_code_cell(
        "import json, sys\nfrom pathlib import Path\nout = Path(output)\n(out / 'figures').mkdir(parents=True)\n"
        "(out / 'figures' / f'{run}.txt').write_text(str(x))\n(out / 'runs').mkdir()\n"
        "(out / 'runs' / f'{run}.json').write_text(json.dumps({'x': x}))\n"
        "print('a warning on stderr', file=sys.stderr)")
    solution = nbformat.v4.new_code_cell("answer = 42\nassert answer == 42")
    solution.metadata["tags"] = ["solution"]
    nb.cells = [nbformat.v4.new_markdown_cell("# 1. A tiny notebook\n\nIt writes one figure. And stops."),
                params, work, solution]
    path = folder / f"{stem}.ipynb"
    nbformat.write(nb, path)
    return path


@pytest.fixture
def project(tmp_path):
    notebooks = tmp_path / "notebooks"
    (notebooks / "runs" / "01_tiny").mkdir(parents=True)
    make_notebook(notebooks)
    return notebooks, tmp_path / "reports"


def write_run(notebooks, name, text, folder="01_tiny"):
    path = notebooks / "runs" / folder / f"{name}.yaml"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return path


@pytest.mark.parametrize("text, expected", [
    ("- 1\n- 2\n", "holds a list; expected a mapping"),
    ("just a string\n", "holds a str; expected a mapping"),
    ("x: [1, 2\n", "not valid YAML"),
    ("phi_1: 2.0\n", "unknown key 'phi_1'; expected one of x, n, name, flag, pair, angle, smoke"),
    ("x: fast\n", "key 'x' is 'fast'; expected a number"),
    ("n: 2.5\n", "key 'n' is 2.5; expected an integer"),
    ("flag: 1\n", "key 'flag' is 1; expected true or false"),
    ("name: 3\n", "key 'name' is 3; expected a string"),
    ("pair: [1]\n", "key 'pair' is [1]; expected a list of 2 numbers"),
    ("x: true\n", "key 'x' is True; expected a number"),
    ("run: other\n", "key 'run' is set by the build"),
    ("output: /tmp\n", "key 'output' is set by the build"),
])
def test_a_bad_run_file_stops_the_build_naming_file_key_and_expectation(project, text, expected, capsys):
    """In-process (the tool's commands are functions; a subprocess would only add papermill's import)."""
    sys.path.insert(0, str(ROOT / "tools"))
    import run_notebook

    notebooks, reports = project
    bad = write_run(notebooks, "bad", text)
    assert run_notebook.check(str(notebooks / "runs"), str(reports)) == 2
    err = capsys.readouterr().err
    assert str(bad) in err and expected in err and "stopped before any notebook ran" in err, err
    assert not reports.exists()  # nothing made, not even an empty folder
    # the run step refuses it too, before the notebook starts
    assert run_notebook.main(str(notebooks / "01_tiny.ipynb"), str(bad), str(reports)) == 2
    err = capsys.readouterr().err
    assert expected in err and len(err.strip().splitlines()) == 1, err
    assert not reports.exists()


def test_the_command_line_says_it_in_one_line_without_a_traceback(project):
    notebooks, reports = project
    bad = write_run(notebooks, "bad", "- 1\n")
    result = tool("check", notebooks / "runs", reports)
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert result.stderr.splitlines() == [f"[reports] {bad}: holds a list; expected a mapping of parameter names to "
                                          f"values (or an empty file)", "[reports] stopped before any notebook ran"]
    assert not reports.exists()


def test_good_values_pass_the_check(project):
    notebooks, reports = project
    write_run(notebooks, "good", "x: 2\nn: 4\nname: b\nflag: true\npair: [0.2, 0.3]\nangle: 1.5\n")
    write_run(notebooks, "empty", "# nothing changed\nrun: empty  # the file's own name: allowed\n")
    result = tool("check", notebooks / "runs", reports)
    assert result.returncode == 0, result.stderr
    assert (reports / ".build" / "runs.txt").read_text() == "empty\ngood\n"


def test_a_run_name_in_two_notebooks_stops_the_build_naming_both_files(project):
    notebooks, reports = project
    make_notebook(notebooks, "02_other")
    first = write_run(notebooks, "same", "x: 1.0\n")
    second = write_run(notebooks, "same", "x: 2.0\n", folder="02_other")
    result = tool("check", notebooks / "runs", reports)
    assert result.returncode == 2
    assert str(first) in result.stderr and str(second) in result.stderr and "'same'" in result.stderr


def test_the_run_is_named_by_its_file_and_a_deleted_run_file_removes_its_products(project):
    from biped.reports.index import build

    notebooks, reports = project
    mine = write_run(notebooks, "myrun", "x: 2.5\n")
    write_run(notebooks, "keep", "")
    for run_file in sorted((notebooks / "runs" / "01_tiny").glob("*.yaml")):
        result = tool("run", notebooks / "01_tiny.ipynb", run_file, reports)
        assert result.returncode == 0, result.stderr
    assert "[reports] myrun: a warning on stderr" in result.stderr  # stderr goes to the terminal
    assert (reports / "figures" / "myrun.txt").read_text() == "2.5"  # named by the file, not the default
    assert not (reports / "figures" / "interactive.txt").exists()
    build(reports)
    assert "myrun" in json.loads((reports / "results.json").read_text())
    mine.unlink()
    result = tool("check", notebooks / "runs", reports)
    assert result.returncode == 0, result.stderr
    assert "myrun: its run file is gone" in result.stdout
    assert not (reports / "figures" / "myrun.txt").exists() and not (reports / "runs" / "myrun.json").exists()
    assert not (reports / "notebooks" / "myrun.ipynb").exists()
    assert (reports / "figures" / "keep.txt").exists()
    build(reports)
    results = json.loads((reports / "results.json").read_text())
    assert "myrun" not in results and "keep" in results
    assert (reports / ".build" / "runs.txt").read_text() == "keep\n"


def test_a_product_another_run_wrote_is_not_overwritten(project, tmp_path):
    notebooks, reports = project
    first = write_run(notebooks, "first", "x: 1.0\n")
    assert tool("run", notebooks / "01_tiny.ipynb", first, reports).returncode == 0
    # a notebook that (wrongly) names its product after something other than its run
    nb = nbformat.read(notebooks / "01_tiny.ipynb", as_version=4)
    nb.cells[2].source = nb.cells[2].source.replace("f'{run}.txt'", "'first.txt'")
    nbformat.write(nb, notebooks / "01_tiny.ipynb")
    second = write_run(notebooks, "second", "x: 9.0\n")
    result = tool("run", notebooks / "01_tiny.ipynb", second, reports)
    assert result.returncode == 1 and "figures/first.txt already written by run 'first'" in result.stderr
    assert (reports / "figures" / "first.txt").read_text() == "1.0"


def test_a_run_leaves_one_set_and_no_staging(project):
    from biped.io.outputs import leftovers

    notebooks, reports = project
    run_file = write_run(notebooks, "r", "x: 3.0\n")
    for _ in range(2):
        assert tool("run", notebooks / "01_tiny.ipynb", run_file, reports).returncode == 0
    assert leftovers(reports) == []
    assert not (reports / ".build" / "r").exists()
    assert (reports / ".build" / "products" / "r.txt").read_text() == "figures/r.txt\nruns/r.json\n"
    assert (reports / "figures" / "r.txt").read_text() == "3.0"


@pytest.mark.parametrize("name", ["my run.yaml", "a:b.yaml", "x$y.yaml", "c#1.yaml", "50%.yaml", "v1.2.yaml",
                                  "config1.yml", "notes.txt"])
def test_a_file_name_the_build_cannot_use_stops_it_in_one_line_naming_the_file(project, name):
    notebooks, reports = project
    bad = notebooks / "runs" / "01_tiny" / name
    bad.write_text("x: 1.0\n")
    result = tool("check", notebooks / "runs", reports)
    assert result.returncode == 2 and "Traceback" not in result.stderr
    first, stopped = result.stderr.splitlines()
    assert first.startswith(f"[reports] {bad}: ") and stopped == "[reports] stopped before any notebook ran"
    assert ("letters, digits, '_' and '-'" in first) != name.endswith((".yml", ".txt")), first
    assert not reports.exists()


def test_make_reports_stops_on_a_run_name_with_a_space_before_any_notebook_runs(tmp_path):
    """The Makefile itself, on a copy of the project's runs with 'my run.yaml' added."""
    import shutil

    project = tmp_path / "project"
    shutil.copytree(ROOT / "notebooks", project / "notebooks")
    for name in ("Makefile", "matplotlibrc", "environment.txt"):
        shutil.copy(ROOT / name, project / name)
    shutil.copytree(ROOT / "tools", project / "tools")
    (project / ".venv").symlink_to(ROOT / ".venv")
    (project / "notebooks" / "runs" / "03_flight_and_jump" / "my run.yaml").write_text("config: config1\n")
    result = subprocess.run(["make", "-o", ".venv/.installed", "reports"], cwd=project, capture_output=True,
                            text=True, timeout=120)
    assert result.returncode != 0
    lines = [line for line in result.stderr.splitlines() if line.startswith("[reports]")]
    assert lines == ["[reports] notebooks/runs/03_flight_and_jump/my run.yaml: a run's name (the file's name less "
                     ".yaml) may hold letters, digits, '_' and '-' only", "[reports] stopped before any notebook ran"]
    assert "No rule to make target" not in result.stderr and not (project / "reports" / "notebooks").exists()
