"""The reports' book (tools/book.py, book/conf.py) as a reader sees it, offline: every page in Chromium with
every other host unreachable, its math typeset, its navigation, the search, the equation links, the front
page's length; every link of every page followed; the front page's verdict from a synthetic results.json."""

import functools
import html.parser
import http.server
import os
import re
import sys
import threading
import time
from pathlib import Path
from urllib.parse import unquote, urlsplit

import pytest

from biped.reports.index import front_page, verdict_rows
from browser import chromium, open_page
from conftest import ROOT

sys.path.insert(0, str(ROOT / "tools"))
import book  # noqa: E402

#: Where the tests leave screenshots for a person to look at (TEST_OUTPUT, default tests/output/).
SCREENSHOTS = Path(os.environ.get("TEST_OUTPUT", Path(__file__).resolve().parent / "output"))

TEX_LEFT = re.compile(r"\\(frac|phi|theta|ddot|dot|left|right|begin|cos|sin|displaystyle)\b|\$[^$\n]+\$")

TYPESET = ("MathJax.Hub && MathJax.Hub.queue.pending === 0 && MathJax.Hub.queue.running === 0 "
           "&& document.querySelectorAll('.MathJax_Processing, .MathJax_Preview:not(:empty)').length === 0")

needs_chromium = pytest.mark.skipif(chromium() is None, reason="Debian's chromium is not installed (.ci/run installs it)")


def pages(reports: Path) -> list[str]:
    """Every page of the book, as paths from ``reports``."""
    return sorted(p.relative_to(reports).as_posix() for p in (reports / "book").rglob("*.html")
                  if "_static" not in p.parts)


@pytest.fixture(scope="module")
def served(smoke_reports):
    handler = functools.partial(http.server.SimpleHTTPRequestHandler, directory=str(smoke_reports))
    handler.log_message = lambda *arguments: None
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    yield f"http://127.0.0.1:{server.server_address[1]}"
    server.shutdown()
    server.server_close()


# -- what the pages hold, read from the files ----------------------------------------------------------

class _Links(html.parser.HTMLParser):
    def __init__(self):
        super().__init__()
        self.links, self.ids = [], set()

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if attrs.get("id"):
            self.ids.add(attrs["id"])
        if tag == "a" and attrs.get("name"):
            self.ids.add(attrs["name"])
        for key in ("href", "src"):
            if attrs.get(key) and not (tag == "link" and attrs.get("rel") == "preload"):
                self.links.append(attrs[key])


@functools.lru_cache(maxsize=None)
def _parsed(path: Path) -> _Links:
    parser = _Links()
    parser.feed(path.read_text(errors="replace"))
    return parser


def test_the_book_has_a_chapter_per_notebook_with_its_runs_and_the_docs(smoke_reports):
    found = pages(smoke_reports)
    for notebook in sorted((ROOT / "notebooks").glob("[0-9]*.ipynb")):
        assert f"book/{notebook.stem}/index.html" in found, notebook.stem
        for run_file in (ROOT / "notebooks" / "runs" / notebook.stem).glob("*.yaml"):
            assert f"book/{notebook.stem}/{run_file.stem}.html" in found, run_file
    assert "book/MODEL.html" in found and "book/search.html" in found
    assert {f"book/docs/{d.stem}.html" for d in (ROOT / "docs").glob("*.md")} <= set(found)
    index = (smoke_reports / "index.html").read_text()
    assert "book/index.html" in index


def test_sphinx_warns_of_nothing_in_a_full_build(smoke_reports):
    assert (smoke_reports / ".build" / "book" / "warnings.txt").read_text() == ""


def test_every_link_of_every_page_resolves_inside_the_reports_folder(smoke_reports):
    """Each href and src of each page: a file in the reports folder, and its #fragment an id of that page."""
    checked = fragments = 0
    for name in pages(smoke_reports) + ["index.html"]:
        page = smoke_reports / name
        for link in _parsed(page).links:
            parts = urlsplit(link)
            if parts.scheme or link.startswith("//"):
                assert parts.scheme == "mailto", f"{name}: links to another host: {link}"
                continue
            target = (page.parent / unquote(parts.path)).resolve() if parts.path else page.resolve()
            assert target.exists(), f"{name}: {link} does not resolve"
            assert smoke_reports.resolve() in target.parents, f"{name}: {link} leaves the reports folder"
            checked += 1
            if parts.fragment and target.suffix == ".html":
                assert unquote(parts.fragment) in _parsed(target).ids, f"{name}: {link}: no such anchor"
                fragments += 1
    assert checked > 1000 and fragments > 100, (checked, fragments)


def test_equations_are_targets_and_other_chapters_link_to_them(smoke_reports):
    derivation = _parsed(smoke_reports / "book" / "01_derivation" / "derivation.html")
    assert {f"eq-{n}" for n in range(1, 22)} <= derivation.ids
    links = []
    for name in pages(smoke_reports):
        if "01_derivation" in name:
            continue
        text = (smoke_reports / name).read_text()
        links += [(name, href) for href in re.findall(r'<a class="eq-link" href="([^"]+)"', text)]
    chapters = {name.split("/")[1] for name, _ in links if name.count("/") == 2}
    assert len(links) >= 10 and len(chapters) >= 3, (len(links), chapters)
    assert all(re.search(r"01_derivation/derivation\.html#eq-([1-9]|1[0-9]|2[01])$", href) for _, href in links)


def test_run_pages_leave_out_the_injected_cell_stderr_build_paths_and_show_their_parameters(smoke_reports):
    for page in (smoke_reports / "book").glob("0*/*.html"):
        text = page.read_text()
        assert "injected-parameters" not in text and "output-stderr" not in text and "it/s]" not in text, page
        if page.stem != "index":
            assert "Parameters of this run" in text, page
        assert "require.js" not in text and "jupyter-widgets" not in text, page
    derivation = (smoke_reports / "book" / "01_derivation" / "derivation.html").read_text()
    assert derivation.count("tag_hide-cell") >= 4  # the exercises' solutions, folded away


def test_the_notebooks_markdown_tables_are_tables(smoke_reports):
    """A table a notebook prints as Markdown (the checks, the solves, the campaigns) reaches the page as an
    HTML table in the cell's output, never as its lines of '|' (CommonMark, myst-nb's default, has no tables)."""
    tables = 0
    for page in (smoke_reports / "book").glob("0*/*.html"):
        text = re.sub(r"<(pre|script|style)\b.*?</\1>", "", page.read_text(), flags=re.S)
        visible = re.sub(r"<[^>]+>", " ", text)
        # a delimiter row left as text ("---", or the em dash Sphinx's smart quotes make of it)
        assert not re.search(r"\|\s*(-{3,}|—)\s*\|", visible), f"{page.name}: a Markdown table shown as text"
        # a cell's output runs from its cell_output container to the next cell
        outputs = [chunk.split('class="cell docutils')[0] for chunk in text.split('class="cell_output')[1:]]
        tables += sum(chunk.count("<table") for chunk in outputs)
    assert tables >= 10, f"{tables} tables in the notebooks' outputs"


def test_link_equations_leaves_code_math_and_links_alone():
    linked = book.link_equations("eq. (12) and eqs. (19)-(20), `eq. (3)`, $eq. (4)$, [eq. (5)](x.md), eq. (22), "
                                 "(eq. 3) (eqs. 15-16)", "docs/a.md", "01_derivation/derivation.html")
    assert linked.count('class="eq-link"') == 4
    assert '(<a class="eq-link" href="../01_derivation/derivation.html#eq-3">eq. 3</a>)' in linked
    assert '(<a class="eq-link" href="../01_derivation/derivation.html#eq-15">eqs. 15-16</a>)' in linked
    assert '<a class="eq-link" href="../01_derivation/derivation.html#eq-12">eq. (12)</a>' in linked
    assert 'href="../01_derivation/derivation.html#eq-19">eqs. (19)-(20)</a>' in linked
    assert "`eq. (3)`" in linked and "$eq. (4)$" in linked and "[eq. (5)](x.md)" in linked and "eq. (22)" in linked


# -- the front page's verdict, from a synthetic results.json -------------------------------------------

def _jump(**extra):
    return {"parameters": {"profile": "paper"}, "foot_horizontal_distance": 1.2, "flight_time": 0.79,
            "foot_max_height": 0.92, "peak_torque": {"ankle": 1.0, "knee": 179.0, "hip": 230.0},
            "peak_power": {"ankle": 1.0, "knee": 1400.0, "hip": 2600.0}, "checks": {"ok": False}, **extra}


def test_the_verdict_shows_the_safe_and_optimal_jumps_only_when_their_runs_exist(tmp_path):
    paper = {"config1": _jump(paper={"foot_horizontal_distance": 1.22},
                              dynamics={"landing": {"stands": False, "fall_time": 0.21}}),
             "config2": _jump(foot_horizontal_distance=0.51)}
    campaign = [{"seed": s, "perturbation": 0.05, "stands": s != 3, "peak_vertical_grf_mg": 4.0 + s,
                 "peak_torque": {"ankle": 50.0, "knee": 150.0 + s, "hip": 120.0}} for s in range(5)]
    more = {"safe_jump": _jump(foot_horizontal_distance=0.8, checks={"ok": True},
                               dynamics={"landing": {"stands": True, "peak_vertical_grf_mg": 3.4712,
                                                     "grf_window": 0.005}, "campaign": campaign}),
            "optimal_jump": _jump(foot_horizontal_distance=0.9, checks={"ok": True},
                                  solver={"name": "SLSQP", "version": "1.16", "converged": True, "iterations": 41,
                                          "objective": 12.5, "seconds": 3.2})}
    bare = verdict_rows(paper)
    assert [r["run"] for r in bare] == ["config1", "config2"]
    assert bare[0]["stands"] is False and "falls 0.21 s after touchdown" in bare[0]["notes"][0]
    assert bare[0]["paper_travel"] == 1.22 and bare[0]["peak_torque"] == 230.0
    rows = {r["run"]: r for r in verdict_rows({**paper, **more})}
    assert list(rows) == ["config1", "config2", "safe_jump", "optimal_jump"]
    assert rows["safe_jump"]["stands"] is True and rows["safe_jump"]["checks"] is True
    assert "stands in 4 of 5 perturbed MuJoCo replays" in rows["safe_jump"]["notes"]
    assert "peak vertical force 8.0 m g in them" in rows["safe_jump"]["notes"]
    assert "MuJoCo's unperturbed landing peaks at 3.47 m g (5 ms mean)" in rows["safe_jump"]["notes"]
    assert not any("unperturbed" in n for n in rows["config1"]["notes"])  # no force measured, none said
    assert rows["safe_jump"]["campaign"] == (4, 5) and rows["config1"]["campaign"] is None
    assert rows["config1"]["torques"] == (1.0, 179.0, 230.0) and rows["config1"]["powers"] == (1.0, 1400.0, 2600.0)
    # the 5 ms force in weights, the speeds from the checks, the CoM's rise over takeoff
    weighed = _jump(parameters={"m0": 1.0, "m1": 3.0, "m2": 5.0, "m3": 20.0, "g": 10.0},
                    checks={"ok": True, "max_vertical_grf_averaged": 1015.0, "peak_speed_ankle": 2.0,
                            "peak_speed_knee": 15.3, "peak_speed_hip": 15.8},
                    com_max_height=1.5, takeoff={"com": [0.2, 0.75]})
    row = verdict_rows({"safe_jump": weighed})[0]
    assert row["force_mg"] == pytest.approx(3.5) and row["speeds"] == (2.0, 15.3, 15.8)
    assert row["rise"] == pytest.approx(0.75) and rows["config1"]["rise"] is None and rows["config1"]["force_mg"] is None
    assert rows["optimal_jump"]["notes"] == ["SLSQP 1.16: converged in 41 iterations, 3.2 s, objective 12.5"]
    failed = verdict_rows({"optimal_jump": _jump(solver={"name": "SLSQP", "converged": False})})
    assert failed[0]["notes"] == ["SLSQP: did not converge"]
    page = front_page(tmp_path, {"runs": {**paper, **more}}, [])
    assert "id='verdict-safe_jump'" in page and "id='verdict-optimal_jump'" in page
    assert "<td>4 of 5</td>" in page and "<td>1 / 179 / 230</td>" in page and "<td>0.00 / 1.40 / 2.60</td>" in page
    # the demands beside the limits they are judged by (the paper_scale preset's, the last row); the notes as a list
    demands = page[page.index("<table id='demands'>"):]
    assert "limits (<code>paper_scale</code>)" in demands and "<td>80 / 600 / 400</td>" in demands and "<td>3.5</td>" in demands
    assert "<ul id='verdict-notes'>" in page and "falls 0.21 s after touchdown" in page
    assert "id='verdict-safe_jump'" not in front_page(tmp_path, {"runs": paper}, [])


def test_every_number_says_its_robot_and_preset_and_the_h1_has_its_own_checks_and_paragraph(tmp_path):
    """A record names its robot (``paper`` when it does not) and its limits (its ``preset``, else the preset
    its checks' thresholds are); the checks tables are one per robot and preset, each labelled; the demands
    against paper_scale list this project's body only; the H1's record gets its paragraph."""
    from dataclasses import asdict

    from biped.analysis.limits import PRESETS, scaled
    from biped.reports.book_html import robot_and_preset
    from biped.reports.results_page import results_page

    paper_checks = {"ok": True, "limits": asdict(PRESETS["paper_scale"])}
    h1_checks = {"ok": True, "ankle_range_ok": True, "limits": asdict(PRESETS["h1"])}
    runs = {"config1": _jump(checks=paper_checks),
            "h1_jump": _jump(robot="h1", preset="h1", foot_horizontal_distance=0.161, checks=h1_checks,
                             designed={"D": 0.1, "feasible": False, "margin": -0.171, "binding": "hip flexion max"},
                             dynamics={"replay_3d": {"stood": False, "why": "the pelvis rolled +0.4 rad"}})}
    assert robot_and_preset(runs["config1"]) == ("paper", "paper_scale")
    assert robot_and_preset(runs["h1_jump"]) == ("h1", "h1")
    assert robot_and_preset({"checks": {"limits": asdict(scaled(PRESETS["h1"], 2.0))}}) == ("paper", "custom")
    assert robot_and_preset({}) == ("paper", "none")
    page = front_page(tmp_path, {"runs": runs}, [])
    rows = {r["run"]: r for r in verdict_rows(runs)}
    assert (rows["h1_jump"]["robot"], rows["h1_jump"]["limits"]) == ("h1", "h1")
    assert "<td class='text'>h1, h1</td>" in page and "<td class='text'>paper, paper_scale</td>" in page
    demands = page[page.index("<table id='demands'>"):page.index("</table>", page.index("<table id='demands'>"))]
    assert "config1" in demands and "h1_jump" not in demands
    assert "Its bound by collocation travels **0.161 m** and passes every check" in page
    assert "finds no jump of 0.1 m that passes every check (the best misses by 0.17 of a limit" in page
    assert "**falls** (the pelvis rolled +0.4 rad)" in page
    results = results_page(tmp_path, {"runs": runs})
    assert "<table id='checks'>" in results and "<table id='checks-h1-h1'>" in results
    assert results.index("<code>paper</code>, judged by the <code>paper_scale</code>") < results.index(
        "<code>h1</code>, judged by the <code>h1</code>")
    h1_table = results[results.index("<table id='checks-h1-h1'>"):]
    assert "allowed [-1.570, 1.570]" in h1_table  # the hip range in the h1 table is the h1 preset's


# -- in Chromium, offline --------------------------------------------------------------------------------

@needs_chromium
def test_every_page_offline_typesets_its_math_and_has_navigation(smoke_reports, served):
    """One browser, every page: no TeX left in the visible text, math typeset where there is any, nothing
    fetched from another host, no build path shown, links to at least 6 other pages; screenshots kept."""
    SCREENSHOTS.mkdir(parents=True, exist_ok=True)
    found = pages(smoke_reports)
    assert len(found) >= 30
    with open_page("about:blank", offline=True, width=1280, height=1000, timeout=60) as page:
        for name in found:
            page.navigate(f"{served}/{name}")
            page.wait_for(f"location.pathname === '/{name}' && document.readyState === 'complete'", timeout=60)
            if page.evaluate("document.querySelector('.math') !== null"):
                page.wait_for("typeof MathJax !== 'undefined' && MathJax.Hub !== undefined", timeout=30)
                page.wait_for(TYPESET, timeout=120)
                typeset = page.evaluate("document.querySelectorAll('.MathJax, .MathJax_Display').length")
                assert typeset > 0, f"{name}: no math typeset"
            text = page.evaluate("(() => { const m = document.querySelector('main').cloneNode(true); "
                                 "m.querySelectorAll('pre, code, script').forEach(e => e.remove()); "
                                 "document.body.appendChild(m); const t = m.innerText; m.remove(); return t; })()")
            left = sorted({m.group(0) for m in TEX_LEFT.finditer(text)})
            assert not left, f"{name}: TeX left in the visible text: {left[:10]}"
            outside = page.evaluate("performance.getEntriesByType('resource').map(r => r.name)"
                                    ".filter(u => !u.startsWith(location.origin))")
            assert outside == [], f"{name}: fetched from elsewhere: {outside}"
            if re.match(r"book/0\d", name):  # a notebook's page (the docs may speak of reports/.build)
                assert ".build" not in text, f"{name}: a build path is shown"
            others = page.evaluate(
                "new Set(Array.from(document.querySelectorAll('nav a[href], .prev-next-area a[href]'))"
                ".map(a => a.href.split('#')[0]).filter(h => h.endsWith('.html') && h !== location.href)).size")
            assert others >= 6, f"{name}: navigation to {others} other pages"
            if name == "book/01_derivation/derivation.html":
                assert page.evaluate("document.querySelectorAll('.MathJax, .MathJax_Display').length") > 100
                assert page.evaluate("document.querySelector('.prev-next-area a.right-next') !== null")
                page.screenshot(SCREENSHOTS / "derivation.png")
        page.navigate(f"{served}/index.html")  # the redirect to the book's front page
        page.wait_for("location.pathname === '/book/index.html' && document.readyState === 'complete'")
        page.wait_for("Array.from(document.images).every(i => i.complete)", timeout=30)
        height = page.evaluate("document.documentElement.scrollHeight")
        assert height <= 8000, f"the front page is {height} px tall at 1280 px wide"
        assert page.evaluate("Array.from(document.images).filter(i => !(i.naturalWidth > 0)).length") == 0
        assert page.evaluate("document.querySelectorAll('main img[src$=\".gif\"]').length") == 2
        text = page.evaluate("document.querySelector('#verdict').innerText")
        assert "config1" in text and "1.22" in text
        assert page.evaluate("document.querySelectorAll('ol.chapters li').length") >= 7
        page.screenshot(SCREENSHOTS / "index.png")
    assert (SCREENSHOTS / "index.png").stat().st_size > 10_000


@needs_chromium
def test_search_finds_the_zero_moment_point_on_several_pages_offline(served):
    with open_page(f"{served}/book/search.html?q=zero+moment+point", offline=True, width=1280) as page:
        page.wait_for("document.querySelector('#search-results .search-summary') !== null", timeout=60)
        found = page.evaluate("Array.from(document.querySelectorAll('#search-results li a')).map(a => a.href)")
    assert len(set(found)) >= 2, found


@needs_chromium
def test_an_equation_link_lands_on_its_equation_offline(smoke_reports, served):
    source = smoke_reports / "book" / "03_flight_and_jump" / "config1.html"
    href = re.search(r'<a class="eq-link" href="([^"]+)"', source.read_text()).group(1)
    with open_page(f"{served}/book/03_flight_and_jump/config1.html", offline=True) as page:
        page.wait_for("document.readyState === 'complete'")
        page.evaluate(f"document.querySelector('a.eq-link[href=\"{href}\"]').click()")
        number = href.rsplit("eq-", 1)[1]
        page.wait_for(f"location.hash === '#eq-{number}' && document.getElementById('eq-{number}') !== null")
        time.sleep(0.5)
        assert page.evaluate("location.pathname") == "/book/01_derivation/derivation.html"
