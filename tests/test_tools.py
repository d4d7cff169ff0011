"""tools/*.py: each parses its command line with argparse, has --help, and a wrong command line exits 2."""

import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor

import pytest

from conftest import ROOT

TOOLS = sorted((ROOT / "tools").glob("*.py"))


def tool(path, *arguments):
    return subprocess.run([sys.executable, str(path), *map(str, arguments)], capture_output=True, text=True,
                          timeout=120, cwd=ROOT)


def test_every_tool_has_help():
    assert {p.name for p in TOOLS} >= {"book.py", "compare_reports.py", "copy_mathjax.py", "notebook_deps.py",
                                       "report_timings.py", "run_notebook.py", "skip_iri_format.py"}
    with ThreadPoolExecutor(2) as pool:  # two at a time: each start imports its tool's packages
        results = dict(zip(TOOLS, pool.map(lambda p: tool(p, "--help"), TOOLS)))
    for path, result in results.items():
        assert result.returncode == 0, f"{path.name} --help: {result.stderr[-2000:]}"
        assert result.stdout.startswith(f"usage: tools/{path.name}"), path.name
        assert result.stderr == "", path.name


@pytest.mark.parametrize("name, arguments", [("book.py", ()), ("compare_reports.py", ("a",)),
                                             ("copy_mathjax.py", ("a", "b")), ("notebook_deps.py", ()),
                                             ("report_timings.py", ("a", "--cells", "x")),
                                             ("run_notebook.py", ("check", "a")), ("skip_iri_format.py", ("a",))])
def test_a_wrong_command_line_exits_2_with_the_usage(name, arguments):
    result = tool(ROOT / "tools" / name, *arguments)
    assert result.returncode == 2 and result.stderr.startswith("usage: ") and "Traceback" not in result.stderr


def test_run_notebook_keeps_its_command_lines():
    """``check RUNS REPORTS``, ``run NB RUN REPORTS`` and ``NB RUN REPORTS`` (the Makefile's and the tests')."""
    sys.path.insert(0, str(ROOT / "tools"))
    import run_notebook

    options = run_notebook.parse_args(["check", "notebooks/runs", "reports"])
    assert (options.command, options.runs, options.reports) == ("check", "notebooks/runs", "reports")
    for argv in (["run", "n.ipynb", "r.yaml", "reports"], ["n.ipynb", "r.yaml", "reports"]):
        options = run_notebook.parse_args(argv)
        assert (options.command, options.notebook, options.run_file, options.reports) == \
            ("run", "n.ipynb", "r.yaml", "reports")
    for argv in ([], ["n.ipynb", "r.yaml"], ["check", "a", "b", "c"]):
        with pytest.raises(SystemExit) as stop:
            run_notebook.parse_args(argv)
        assert stop.value.code == 2
