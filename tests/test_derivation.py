"""The derivation notebook as a lesson: in the paper's order, math that typesets, exercises that check.

The notebooks' smoke runs (tests/test_notebooks.py) execute every cell, the exercises' solutions
included; these tests check the notebook's structure.
"""

import re

import nbformat
import pytest

from conftest import ROOT

DERIVATION = ROOT / "notebooks" / "01_derivation.ipynb"
NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb"))

#: $$...$$ or $...$ (not across a blank line), the math nbconvert/MathJax typesets in markdown
MATH = re.compile(r"\$\$(.+?)\$\$|\$(.+?)\$", re.S)


def _markdown(notebook):
    return [c.source for c in nbformat.read(notebook, as_version=4).cells if c.cell_type == "markdown"]


def math_in(markdown: str) -> list[str]:
    return [a or b for a, b in MATH.findall(markdown.replace(r"\$", ""))]


def test_math_finder_sees_inline_and_display_math():
    assert math_in(r"a $\cos\phi_2$ and $$\ddot x \\ y$$ b") == [r"\cos\phi_2", r"\ddot x \\ y"]


@pytest.mark.parametrize("notebook", NOTEBOOKS, ids=lambda p: p.stem)
def test_no_doubled_backslash_inside_math(notebook):
    """In a markdown cell's source `\\\\` inside math is a TeX line break: `$\\\\cos$` shows a stray 'cos'."""
    bad = [m for source in _markdown(notebook) for m in math_in(source) if "\\\\" in m]
    assert not bad, f"{notebook.name}: doubled backslashes in {bad[:5]}"


def _equation_headings():
    """(first, last) equation numbers of each level-2 heading that names equations, in order."""
    ranges = []
    for source in _markdown(DERIVATION):
        for heading in re.findall(r"^## (Eqs?\. .+)$", source, flags=re.M):
            numbers = [int(n) for n in re.match(r"Eqs?\. \((\d+)\)(?:-\((\d+)\))?", heading).groups() if n]
            ranges.append((numbers[0], numbers[-1]))
    return ranges


def test_sections_name_eqs_1_to_21_in_increasing_order():
    ranges = _equation_headings()
    covered = [n for first, last in ranges for n in range(first, last + 1)]
    assert covered == list(range(1, 22)), ranges  # each of 1-21 once, in increasing order


def test_table_at_the_top_lists_every_equation_and_links_to_its_section():
    sources = _markdown(DERIVATION)
    table = next(s for s in sources if s.startswith("## The 21 equations at a glance"))
    rows = re.findall(r"^\| \((\d+)\)(?:-\((\d+)\))? \|", table, flags=re.M)
    listed = [n for a, b in rows for n in range(int(a), int(b or a) + 1)]
    assert listed == list(range(1, 22))
    headings = {h.replace(" ", "-") for s in sources for h in re.findall(r"^#+ (.+)$", s, flags=re.M)}
    links = re.findall(r"\]\(#(\S+?)\) \|", table)  # the check column: the last cell of a row
    assert len(links) == 15 and set(links) <= headings, set(links) - headings


def test_exercises_have_solution_cells_that_assert():
    cells = nbformat.read(DERIVATION, as_version=4).cells
    solutions = [c for c in cells if "solution" in c.metadata.get("tags", [])]
    assert 3 <= len(solutions) <= 4
    for cell in solutions:
        assert cell.cell_type == "code" and re.search(r"^\s*assert ", cell.source, flags=re.M), cell.source[:80]
    first = cells.index(solutions[0])
    assert any(c.cell_type == "markdown" and c.source.startswith("## Exercises") for c in cells[:first])
    # every solution follows its question (a markdown cell naming the exercise)
    for n, cell in enumerate(solutions, start=1):
        question = cells[cells.index(cell) - 1]
        assert question.cell_type == "markdown" and f"Exercise {n}" in question.source


def test_derivation_notebook_saved_the_schematic_and_its_figures(smoke_reports):
    for stem in ("schematic", "derivation_eq12_profiles", "derivation_stance_conditioning", "derivation_flight_system"):
        for suffix in (".png", ".svg"):
            assert (smoke_reports / "figures" / f"{stem}{suffix}").stat().st_size > 1000, stem


def test_table_names_functions_that_exist():
    from biped.model import equations

    table = next(s for s in _markdown(DERIVATION) if s.startswith("## The 21 equations at a glance"))
    named = set()
    for row in re.findall(r"^\| \(\d+\).*$", table, flags=re.M):
        named |= set(re.findall(r"`(\w+)`", row.split(" | ")[3]))  # the column "stated by biped.model.equations"
    assert len(named) >= 14
    missing = sorted(n for n in named if not callable(getattr(equations, n, None)))
    assert not missing, missing
