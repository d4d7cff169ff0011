"""results.json, index.html (in a real browser) and the determinism of the reports' data."""

import functools
import http.server
import json
import threading

import numpy as np
import pytest

from biped.model.parameters import Parameters
from biped.reports.index import build
from browser import chromium, open_page

PARAMETER_NAMES = ["l0", "l1", "l2", "l3", "m0", "m1", "m2", "m3", "I0", "I1", "I2", "I3", "g", "Ts", "profile",
                   "kappa_y", "kappa_x", "dt", "tol", "phi1", "phi2", "phi3"]


def test_results_json_keys_and_types(smoke_reports):
    results = json.loads((smoke_reports / "results.json").read_text())
    assert set(results["runs"]) == {"config1", "config2", "config1_zero_force", "config2_zero_force",
                                    "config1_landing", "config2_landing", "optimal_jump"}
    for name, run in results["runs"].items():
        if name == "optimal_jump":  # the collocation's record (notebook 9): tests/test_optimal.py
            continue
        assert list(run["parameters"]) == PARAMETER_NAMES == list(Parameters.names())
        assert isinstance(run["parameters"]["profile"], str)
        assert all(isinstance(v, float) for k, v in run["parameters"].items() if k != "profile")
        takeoff = run["takeoff"]
        assert isinstance(takeoff["t"], float) and len(takeoff["com"]) == 2 and len(takeoff["com_velocity"]) == 2
        for key in ("flight_time", "foot_horizontal_distance", "foot_max_height", "com_max_height",
                    "max_constraint_residual", "max_abs_angular_momentum", "max_abs_zmp"):
            assert isinstance(run[key], float) and np.isfinite(run[key]), key
        assert run["max_constraint_residual"] <= 1e-9 and run["max_abs_zmp"] <= 1e-9
        if not name.endswith("_landing"):  # a landing run has no step-doubling estimate (biped.engine.jump)
            assert 0 <= run["integration_error"]["estimate"] <= run["parameters"]["tol"]
        assert set(run["peak_joint_speed"]) == {"ankle", "knee", "hip"}
        assert "foot_horizontal_distance" in run["paper"]
        assert isinstance(run["checks"]["ok"], bool)


def test_results_are_deterministic(smoke_reports, tmp_path):
    before = (smoke_reports / "results.json").read_bytes()
    index = (smoke_reports / "index.html").read_bytes()
    build(smoke_reports)
    assert (smoke_reports / "results.json").read_bytes() == before
    assert (smoke_reports / "index.html").read_bytes() == index


@pytest.fixture
def served(smoke_reports):
    handler = functools.partial(http.server.SimpleHTTPRequestHandler, directory=str(smoke_reports))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    yield f"http://127.0.0.1:{server.server_address[1]}"
    server.shutdown()
    server.server_close()


@pytest.mark.skipif(chromium() is None, reason="Debian's chromium is not installed (.ci/run installs it)")
def test_index_renders_table_and_every_image_and_link_loads(served):
    with open_page(f"{served}/index.html") as page:
        page.wait_for("document.readyState === 'complete'")
        page.wait_for("Array.from(document.images).every(i => i.complete)", timeout=30)
        rows = page.evaluate("document.querySelectorAll('#results tbody tr').length")
        assert rows >= 4  # two runs, each with the paper's row
        text = page.evaluate("document.querySelector('#results').innerText")
        assert "config1" in text and "1.22" in text
        broken = page.evaluate("Array.from(document.images).filter(i => !(i.naturalWidth > 0)).map(i => i.src)")
        assert broken == []
        assert page.evaluate("document.images.length") >= 10
        links = page.evaluate("Array.from(document.links).map(a => a.href)")
        assert len(links) >= 10
        status = page.evaluate(
            "Promise.all(Array.from(document.links).map(a => fetch(a.href, {method: 'HEAD'}).then(r => r.status)))",
            await_promise=True)
        assert set(status) == {200}, dict(zip(links, status))


def test_a_rebuilt_run_gives_the_same_bytes(smoke_reports, tmp_path):
    """Figures (PNG and SVG), data and the run's record are byte-identical from one build to the next."""
    import yaml

    from conftest import ROOT, run_notebook

    run_file = ROOT / "notebooks" / "runs" / "03_flight_and_jump" / "config1.yaml"
    again = tmp_path / "reports"
    result = run_notebook(ROOT / "notebooks" / "03_flight_and_jump.ipynb",
                          {**yaml.safe_load(run_file.read_text()), "smoke": True}, again, "config1")
    assert result.returncode == 0, result.stderr
    compared = [p.relative_to(again) for p in again.rglob("*")
                if p.is_file() and p.parts[-2] in ("figures", "data", "runs", "animations")]
    assert len(compared) >= 10
    for relative in compared:
        assert (again / relative).read_bytes() == (smoke_reports / relative).read_bytes(), relative


# -- what a reader sees, offline --------------------------------------------------------------------
import os  # noqa: E402
import re  # noqa: E402
from pathlib import Path  # noqa: E402

#: Where the tests leave screenshots for a person to look at (TEST_OUTPUT, default tests/output/).
SCREENSHOTS = Path(os.environ.get("TEST_OUTPUT", Path(__file__).resolve().parent / "output"))

TEX_LEFT = re.compile(r"\\(frac|phi|theta|ddot|dot|left|right|begin|cos|sin|displaystyle)\b|\$[^$\n]+\$")

TYPESET = ("MathJax.Hub && MathJax.Hub.queue.pending === 0 && MathJax.Hub.queue.running === 0 "
           "&& document.querySelectorAll('.MathJax_Processing, .MathJax_Preview:not(:empty)').length === 0")


def _pages(reports):
    return ["index.html"] + sorted(p.relative_to(reports).as_posix() for p in (reports / "html").glob("*.html"))


@pytest.mark.skipif(chromium() is None, reason="Debian's chromium is not installed (.ci/run installs it)")
def test_every_page_typesets_its_math_offline(smoke_reports, served):
    """Each HTML report and index.html in Chromium with every other host unreachable: no TeX left in the
    visible text, the derivation's math typeset, nothing fetched from elsewhere; screenshots kept."""
    SCREENSHOTS.mkdir(parents=True, exist_ok=True)
    pages = _pages(smoke_reports)
    assert len(pages) >= 8
    for name in pages:
        with open_page(f"{served}/{name}", offline=True) as page:
            page.wait_for("document.readyState === 'complete'")
            has_math = page.evaluate("typeof MathJax !== 'undefined'")
            assert has_math or name == "index.html", f"{name}: MathJax did not load from the reports' copy"
            if has_math:
                page.wait_for(TYPESET, timeout=90)
            text = page.evaluate("document.body.innerText")
            left = sorted({m.group(0) for m in TEX_LEFT.finditer(text)})
            assert not left, f"{name}: TeX left in the visible text: {left[:10]}"
            outside = page.evaluate("performance.getEntriesByType('resource').map(r => r.name)"
                                    ".filter(u => !u.startsWith(location.origin))")
            assert outside == [], f"{name}: fetched from elsewhere: {outside}"
            assert ".build" not in text, f"{name}: a build path is shown"
            if name == "html/derivation.html":
                typeset = page.evaluate("document.querySelectorAll('.MathJax, .MathJax_Display').length")
                assert typeset > 100, f"derivation: only {typeset} math elements typeset"
                page.screenshot(SCREENSHOTS / "derivation.png")
            if name == "index.html":
                page.screenshot(SCREENSHOTS / "index.png")
    assert (SCREENSHOTS / "derivation.png").stat().st_size > 10_000
    assert (SCREENSHOTS / "index.png").stat().st_size > 10_000


def test_reports_leave_out_injected_cell_stderr_and_solutions(smoke_reports):
    for page in (smoke_reports / "html").glob("*.html"):
        text = page.read_text()
        assert "injected-parameters" not in text and "Parameters of this run" in text, page.name
        assert "output-stderr" not in text and "it/s]" not in text, page.name


def test_front_page_shows_animations_figures_checks_and_notebooks(smoke_reports):
    page = (smoke_reports / "index.html").read_text()
    for run in ("config1", "config2", "config1_zero_force", "config2_zero_force"):
        gif = smoke_reports / "animations" / f"{run}.gif"
        assert gif.stat().st_size > 10_000 and f"src='animations/{run}.gif'" in page
    for stem in ("fig2_com_support_config1", "fig3_support_support_config2", "fig4_jump_config1", "fig5_jump_config2"):
        assert f"src='figures/{stem}.png'" in page
    checks = page[page.index("<table id='checks'>"):]
    checks = checks[: checks.index("</table>")]
    assert checks.count("<tr>") >= 8 and "takeoff_force_continuous" in checks and "N</td>" in checks
    assert "Why <code>takeoff_force_continuous</code> fails" in page
    order = [page.index(f"run <code>{r}</code>") if f"run <code>{r}</code>" in page else page.index(f"<code>{r}</code></a>")
             for r in ("derivation", "support_config1", "config1", "calibration", "jump_map", "obstacle")]
    assert order == sorted(order)
    for section in ("id='calibration'", "id='map'", "id='obstacle-targets'", "make view RUN=config1", "make serve",
                    "hip's limit", "almost horizontal"):
        assert section in page, section
    sha = re.search(r"name=\"results-sha256\" content=\"([0-9a-f]{64})\"", page).group(1)
    import hashlib
    assert hashlib.sha256((smoke_reports / "results.json").read_bytes()).hexdigest() == sha


def test_front_page_renders_dynamics_and_landing_when_present(tmp_path):
    """The MuJoCo and landing sections appear with their data, and the verdict when both say so."""
    from biped.reports.index import index_page

    def jump(**extra):
        return {"parameters": {"profile": "paper"}, "foot_horizontal_distance": 1.2, "checks": {"ok": True}, **extra}
    results = {"runs": {
        "config1": jump(dynamics={"engine": "mujoco 3", "inverse_dynamics_error": 1e-6,
                                  "open_loop": {"max_com_error": 0.3}, "tracking": {"max_com_error": 0.01},
                                  "landing": {"stands": False, "fall_time": 1.31, "peak_vertical_grf": 4000.0}}),
        "config1_landing": jump(integration_error={"estimate": 1.5e-9, "largest_in": "flight_time"},
                                landing={"stands": True}),
    }}
    page = index_page(tmp_path, results)
    assert "mujoco 3" in page and "tracking.max_com_error" in page and "landing.fall_time" in page
    assert "integration error (m, rad)" in page and "<td>1.5e-09</td>" in page  # the estimate, not the dict
    assert "executable to touchdown and fall after it" in page and "the landing-aware jump stands" in page
    bare = index_page(tmp_path, {"runs": {"config1": jump()}})
    assert "id='dynamics'" not in bare and "Verdict" not in bare


def test_every_relative_link_of_the_pages_resolves_in_the_reports_folder(smoke_reports):
    """A reader offline (or with the reports folder moved or zipped) follows every relative link of every
    page: the derivation's [MODEL.md](../MODEL.md) finds reports/MODEL.md, the Makefile's copy."""
    import re

    pages = sorted((smoke_reports / "html").glob("*.html")) + [smoke_reports / "index.html"]
    checked = 0
    for page in pages:
        for link in re.findall(r'(?:href|src)="([^"#?]+)[^"]*"', page.read_text()):
            if re.match(r"[a-z]+:", link) or link.startswith("/"):
                continue
            target = (page.parent / link).resolve()
            assert target.exists(), f"{page.name}: {link} does not resolve"
            assert smoke_reports.resolve() in target.parents, f"{page.name}: {link} leaves the reports folder"
            checked += 1
    assert checked >= 10  # the smoke build has 18
    assert "../MODEL.md" in (smoke_reports / "html" / "derivation.html").read_text()
