"""The reports' front matter: ``results.json``, and the book's front page and results page computed from it.

``python -m biped.reports.index REPORTS_DIR`` reads ``REPORTS_DIR/runs/*.json`` (one per run, written by the
notebooks) and writes ``REPORTS_DIR/results.json`` (every jump under ``"runs"``, keyed by run name, and
the other runs' records under their own names), deterministically (the same runs give the same bytes).

tools/book.py makes the book's pages from it with :func:`front_page` (the question, the verdict of
:func:`verdict_rows`, the paper's numbers and ours, two animations, the chapters) and :func:`results_page`
(every result in full: the results and checks tables, MuJoCo and the landing, the calibration, the map of
jumps, the obstacle targets, the recordings and the data files). Both return MyST markdown with HTML tables;
what they say is computed here, from the records, and nothing here reads a notebook.
"""

from __future__ import annotations

import html
import json
import math
import re
import sys
from dataclasses import asdict
from pathlib import Path

from ..analysis.checks import CheckLimits
from ..analysis.limits import preset
from ..io.outputs import write_set
from .figures import CAUSE_COLOURS

e = html.escape

#: Columns of the results table: (key in a run's record, heading, format).
TABLE = [
    ("foot_horizontal_distance", "foot travel (m)", "{:.3f}"),
    ("foot_max_height", "foot max height (m)", "{:.3f}"),
    ("com_max_height", "CoM max height (m)", "{:.3f}"),
    ("flight_time", "flight time (s)", "{:.3f}"),
    ("torso_pitch_at_apex", "torso pitch at CoM apex (deg)", "{:+.1f}"),
    ("max_constraint_residual", "max constraint residual (m)", "{:.1e}"),
    ("max_abs_angular_momentum", "max |H<sub>cm</sub>| (kg m²/s)", "{:.1e}"),
    ("max_abs_zmp", "max |ZMP| (m)", "{:.1e}"),
]

#: The physical checks (biped.analysis.checks), one row each: (key, unit, what it asks, pass flag or None,
#: how the value is shown).
CHECKS = [
    ("min_vertical_grf", "N", "smallest vertical ground reaction R<sub>y</sub> in the stance: the ground can push, not pull",
     "unilateral_contact", "{:.0f}"),
    ("required_friction", "–", "largest |R<sub>x</sub>|/R<sub>y</sub> in the stance, against the friction coefficient μ = {mu:g}",
     "friction_ok", "{:.3f}"),
    ("zmp_inside_support", "–", "ZMP within the foot, |x<sub>ZMP</sub>| ≤ l<sub>0</sub>/2 (eq. 14 puts it at the centre)",
     "zmp_inside_support", None),
    ("min_point_height", "m", "lowest point of the robot over the jump: nothing below the ground", "above_ground",
     "{:.3f}"),
    ("knee_min_flexion", "rad", "knee flexion range over the jump, allowed [{knee_min:.3f}, {knee_max:.3f}]",
     "joint_limits_ok", "{:.3f}"),
    ("hip_max_flexion", "rad", "hip flexion range over the jump, allowed [{hip_min:.3f}, {hip_max:.3f}]: the paper's "
     "postures start at π, on the limit", "joint_limits_ok", "{:.3f}"),
    ("max_vertical_grf", "N", "largest vertical ground reaction over the jump, against {max_grf:g} m g",
     "grf_ok", "{:.0f}"),
    ("peak_torque", "N m", "peak joint torque ankle / knee / hip, against the actuators' {ankle_torque:g} / "
     "{knee_torque:g} / {hip_torque:g}", "torque_ok", "{:.0f}"),
    ("peak_speed", "rad/s", "peak joint speed ankle / knee / hip, against {ankle_speed:g} / {knee_speed:g} / "
     "{hip_speed:g}", "speed_ok", "{:.1f}"),
    ("peak_power", "W", "peak joint power ankle / knee / hip, against {ankle_power:g} / {knee_power:g} / "
     "{hip_power:g}", "power_ok", "{:.0f}"),
    ("takeoff_vertical_grf", "N", "vertical ground reaction at takeoff: zero if the force is continuous when the foot "
     "leaves the ground", "takeoff_force_continuous", "{:.0f}"),
]

#: The joints of the per-joint checks, in the order they are shown.
JOINTS = ("ankle", "knee", "hip")

#: Figures of the paper, in order: (stem, caption).
PAPER_FIGURES = [
    ("fig2_com_support_config1", "Fig. 2 (a): the centre of mass in the support phase, configuration 1"),
    ("fig2_com_support_config2", "Fig. 2 (b): the centre of mass in the support phase, configuration 2"),
    ("fig3_support_support_config1", "Fig. 3 (a): stick figures of the support phase, configuration 1"),
    ("fig3_support_support_config2", "Fig. 3 (b): stick figures of the support phase, configuration 2"),
    ("fig4_jump_config1", "Fig. 4: the whole jump from configuration 1 (the paper: 1.22 m)"),
    ("fig5_jump_config2", "Fig. 5: the whole jump from configuration 2 (the paper: 0.5 m), at the scale of Fig. 4"),
]

PAPER_JUMPS = ("config1", "config2")


def collect(reports: Path) -> dict:
    """Every run record: jumps (records with ``"parameters"``) under ``"runs"``, the rest by name.

    A record ``runs/<run>.dynamics.json`` (or any ``<run>.<part>.json``) is merged into the jump
    ``<run>`` under ``<part>``, so that other notebooks can add to a jump's entry.
    """
    results = {"runs": {}}
    parts = []
    for path in sorted((reports / "runs").glob("*.json")):
        record = json.loads(path.read_text())
        if "." in path.stem:
            parts.append((path.stem.split(".", 1), record))
        elif "parameters" in record:
            results["runs"][path.stem] = record
        else:
            results[path.stem] = record
    for (run, part), record in parts:
        results["runs"].setdefault(run, {})[part] = record
    return results


def _fmt(value, fmt="{}") -> str:
    if isinstance(value, bool):
        return "pass" if value else "FAILED"
    if isinstance(value, float):
        return fmt.format(value) if math.isfinite(value) else "–"
    if isinstance(value, list):
        return "–".join(_fmt(v, fmt) for v in value)
    return str(value)


def _cell(value, fmt="{}") -> str:
    if isinstance(value, bool):
        return "<td class='ok'>pass</td>" if value else "<td class='fail'>FAILED</td>"
    return f"<td>{e(_fmt(value, fmt))}</td>"


def _jumps(runs: dict) -> dict:
    """The jump records (those with parameters), paper runs first."""
    names = sorted(runs, key=lambda n: (n not in PAPER_JUMPS, n))
    return {n: runs[n] for n in names if "parameters" in runs[n]}


def _results_table(runs: dict) -> str:
    # the step-doubling estimate of the largest error over the outcomes (m or rad; biped.engine.phases)
    extra = [("integration_error", "integration error (m, rad)", "{:.1e}")] if any(
        "integration_error" in r for r in runs.values()) else []
    columns = TABLE + extra
    head = "".join(f"<th>{h}</th>" for _, h, _ in columns)
    rows = []
    for name, record in runs.items():
        paper = record.get("paper", {})
        ok = record.get("checks", {}).get("ok")
        profile = record.get("parameters", {}).get("profile", "")
        def value(key):
            entry = record.get(key)
            if isinstance(entry, dict):  # an extreme ("max") or the integration error's "estimate"
                return entry.get("max", entry.get("estimate"))
            return "not estimated" if entry is None and key == "integration_error" else entry
        rows.append(f"<tr><th scope='row'>{e(name)}</th><td class='text'>{e(profile)}</td>"
                    + "".join(_cell(value(k), f) for k, _, f in columns)
                    + (_cell(ok) if ok is not None else "<td></td>") + "</tr>")
        if paper and profile == "paper":
            paper_row = {**paper, "torso_pitch_at_apex": "almost horizontal"}
            rows.append(f"<tr class='paper'><th scope='row'>{e(name)}: the paper</th><td></td>"
                        + "".join(_cell(paper_row.get(k, "")) for k, _, _ in columns) + "<td></td></tr>")
    return (f"<table id='results'><thead><tr><th>run</th><th>profile</th>{head}<th>physical checks (ok)</th></tr>"
            f"</thead><tbody>{''.join(rows)}</tbody></table>")


def _checks_table(runs: dict) -> str:
    with_checks = {n: r for n, r in runs.items() if "checks" in r}
    if not with_checks:
        return ""
    limits = {**asdict(CheckLimits()), **next(iter(with_checks.values()))["checks"].get("limits", {})}
    head = "".join(f"<th>{e(n)}</th>" for n in with_checks)
    rows = []
    for key, unit, meaning, flag, fmt in CHECKS:
        cells = []
        for record in with_checks.values():
            c = record["checks"]
            passed = c.get(flag)
            if key in ("knee_min_flexion", "hip_max_flexion"):
                joint = key.split("_")[0]
                shown = f"{c.get(f'{joint}_min_flexion', float('nan')):.3f} to {c.get(f'{joint}_max_flexion', float('nan')):.3f}"
            elif fmt is None:
                shown = ""
            elif key in ("peak_torque", "peak_speed", "peak_power"):
                shown = " / ".join(_fmt(c.get(f"{key}_{joint}"), fmt) for joint in JOINTS)
            else:
                shown = _fmt(c.get(key), fmt)
            verdict = "" if passed is None else ("pass" if passed else "FAILED")
            cells.append(f"<td class='{'ok' if passed else 'fail' if passed is not None else ''}'>"
                         f"{e(shown)} {verdict}</td>")
        label = flag + {"knee_min_flexion": " (knee)", "hip_max_flexion": " (hip)"}.get(key, "")
        rows.append(f"<tr><th scope='row' class='text'><code>{e(label)}</code></th><td class='text'>{meaning.format(**limits)}</td>"
                    f"<td>{e(unit)}</td>{''.join(cells)}</tr>")
    ok_cells = "".join(_cell(r["checks"].get("ok")) for r in with_checks.values())
    rows.append(f"<tr class='total'><th scope='row' class='text'><code>ok</code></th><td class='text'>all of the rows above but the "
                f"last</td><td></td>{ok_cells}</tr>")
    return f"""<table id='checks'><thead><tr><th>check</th><th>what it asks</th><th>unit</th>{head}</tr></thead>
<tbody>{''.join(rows)}</tbody></table>
<p class='note'><b>Why <code>takeoff_force_continuous</code> fails for the paper's profile.</b> The paper's CoM
acceleration (eq. 12) ends the stance at ÿ<sub>cm</sub> = g, so the ground still pushes with
R<sub>y</sub> = m(ÿ<sub>cm</sub> + g) = 2mg at the instant of takeoff, and the force drops to zero in no time: the
robot leaves the ground while pushing on it, which no real contact does. The paper's text says the force is zero
there; its equation does not make it so. The <code>zero-force</code> profile (the runs
<code>*_zero_force</code>) brings R<sub>y</sub> to 0 at takeoff and passes. <b><code>ok</code></b> is the
conjunction of the checks a jump needs to be possible at all (unilateral contact, friction, ZMP in the foot, no
point below the ground, joint limits) and of the actuator limits (ground force, joint torque, speed and power,
nominal figures for a robot of this size: <code>biped.analysis.checks.CheckLimits</code>); the takeoff force is reported beside it, not in it, since the paper's own
jumps fail it by construction.</p>"""


def _figure(reports: Path | None, stem: str, caption: str, css: str = "") -> str:
    """A figure of ``reports/figures/``; nothing when ``reports`` is None (the figures are in their chapters)."""
    if reports is None:
        return ""
    png = reports / "figures" / f"{stem}.png"
    if not png.exists():
        return ""
    svg = png.with_suffix(".svg")
    target = svg if svg.exists() else png
    return (f"<figure class='{css}'><a href='{e(target.relative_to(reports).as_posix())}'>"
            f"<img src='{e(png.relative_to(reports).as_posix())}' alt='{e(caption)}'></a>"
            f"<figcaption>{e(caption)}</figcaption></figure>")


def _animations(reports: Path, runs: dict) -> str:
    items = []
    for path in sorted((reports / "animations").glob("*.gif"), key=lambda p: (p.stem not in PAPER_JUMPS, p.stem)):
        record = runs.get(path.stem, {})
        profile = record.get("parameters", {}).get("profile", "")
        travel = record.get("foot_horizontal_distance")
        caption = f"{path.stem} ({profile} profile)" + (f": the foot lands {travel:.3f} m ahead" if travel else "")
        items.append(f"<figure class='animation'><img src='{e(path.relative_to(reports).as_posix())}' "
                     f"alt='animation of the jump {e(path.stem)}'><figcaption>{e(caption)}</figcaption></figure>")
    if not items:
        return ""
    return ("<h2 id='jumps'>The jumps</h2><p>Each jump drawn from its simulated trajectory, four times slower than "
            "real time (shank blue, thigh green, torso red; the CoM's path in black, the foot's in grey).</p>"
            f"<div class='row'>{''.join(items)}</div>")  # noqa: E501


#: Where a notebook's first sentence ends: a full stop before a capital, not after an abbreviation.
_SENTENCE_END = re.compile(r"(?<!\beq)(?<!\beqs)(?<!\bFig)(?<!\bFigs)(?<!\bSec)(?<!\be\.g)(?<!\bi\.e)\.\s+(?=[A-Z(])")


def first_sentence(markdown: str) -> str:
    """The first sentence of a paragraph of markdown, plain (no backticks, no emphasis, one line)."""
    text = " ".join(markdown.split()).replace("`", "").replace("**", "").replace("*", "")
    return _SENTENCE_END.split(text, maxsplit=1)[0].rstrip(".") + "." if text else ""


def _notebooks(reports: Path) -> str:
    """One entry per notebook, in reading order (its number): its title, its first sentence, its runs' HTML."""
    notebooks = {}
    for page in sorted((reports / "html").glob("*.html")):
        executed = reports / "notebooks" / f"{page.stem}.ipynb"
        title, line, source = page.stem, "", page.stem
        if executed.exists():
            nb = json.loads(executed.read_text())
            source = Path(nb.get("metadata", {}).get("papermill", {}).get("input_path", "")).stem or page.stem
            for cell in nb.get("cells", []):
                text = "".join(cell.get("source", "")).strip().splitlines()
                if cell.get("cell_type") == "markdown" and text and text[0].startswith("# "):
                    title = text[0][2:].strip()
                    paragraphs = "\n".join(text[1:]).strip().split("\n\n")
                    line = first_sentence(paragraphs[0]) if paragraphs and paragraphs[0] else ""
                    break
        entry = notebooks.setdefault(source, {"title": title, "line": line, "pages": []})
        entry["pages"].append(page)
    items = []
    for source in sorted(notebooks):
        n = notebooks[source]
        pages = n["pages"]
        first = pages[0].relative_to(reports).as_posix()
        runs = ", ".join(f"<a href='{e(p.relative_to(reports).as_posix())}'><code>{e(p.stem)}</code></a>" for p in pages)
        items.append(f"<li><a href='{e(first)}'>{e(n['title'])}</a><br><span class='line'>{e(n['line'])}</span>"
                     f"<br><span class='run'>{'runs' if len(pages) > 1 else 'run'}: {runs}</span></li>")
    return f"<ol id='notebooks'>{''.join(items)}</ol>"


def _calibration(results: dict) -> str:
    c = results.get("calibration")
    if not c:
        return ""
    fit, defaults = c.get("fit", {}), c.get("defaults", {})
    residuals = ", ".join(f"{100 * v:+.1f} %" for v in fit.get("relative_residuals", []))
    return (f"<h2 id='calibration'>Calibration</h2><p>The paper gives no lengths, masses or stance time. A "
            f"least-squares fit of the stance time T<sub>s</sub> and the tuck ratio κ<sub>y</sub> to the paper's three "
            f"numbers (configuration 1's travel and height, configuration 2's travel) gives "
            f"<b>T<sub>s</sub> = {fit.get('Ts', float('nan')):.4f} s</b> and <b>κ<sub>y</sub> = "
            f"{fit.get('kappa_y', float('nan')):.3f}</b> (relative residuals {e(residuals)}); the defaults used "
            f"everywhere are the rounded T<sub>s</sub> = {defaults.get('Ts', float('nan')):g} s and κ<sub>y</sub> = "
            f"{defaults.get('kappa_y', float('nan')):g}. One T<sub>s</sub> cannot give both travels exactly: their "
            f"ratio is set by the initial lean.</p>")


def _swatch(cause: str) -> str:
    colour = CAUSE_COLOURS.get(cause, "#000000")
    return f"<span class='swatch' style='background:{colour}'></span>"


def _jump_map(reports: Path, results: dict) -> str:
    m = results.get("jump_map")
    if not m:
        return ""
    maps = [k for k in ("phi1_Ts", "phi1_phi2") if k in m]
    causes = sorted({c for k in maps for c in m[k]}, key=lambda c: (c != "feasible", c))
    head = "".join(f"<th>{e(k.replace('_', ' × '))}</th>" for k in maps)
    rows = "".join(f"<tr><th scope='row' class='text'>{_swatch(c)}{e(c)}</th>"
                   + "".join(f"<td>{m[k].get(c, 0)}</td>" for k in maps) + "</tr>" for c in causes)
    edges = m.get("largest_feasible_Ts", {})
    edge = " ".join(f"From {e(n)}, jumps stay feasible up to T<sub>s</sub> = {v:.4f} s "
                    f"({1e3 * (v - m.get('Ts', v)):+.1f} ms from the T<sub>s</sub> = {m.get('Ts', float('nan')):g} s "
                    f"they use)." for n, v in edges.items())
    figures = "".join(_figure(reports, s, c, css) for s, c, css in (
        ("map_phi1_Ts", "Foot travel and height over φ1 × Ts (infeasible cells coloured by cause)", "full"),
        ("map_phi1_Ts_causes", "Why jumps fail over φ1 × Ts", "half"),
        ("map_phi1_phi2_causes", "Why jumps fail over φ1 × φ2", "half"),
        ("map_phi1_phi2", "Foot travel and height over φ1 × φ2 (infeasible cells coloured by cause)", "full")))
    return (f"<h2 id='map'>The map of jumps</h2><p>{m.get('jumps', '')} jumps on two {m.get('grid', '')} × "
            f"{m.get('grid', '')} grids with the batched engine, counted by outcome (the first failure or check each "
            f"fails; one colour per cause in every map):</p><table id='map-counts'><thead><tr><th>outcome</th>{head}"
            f"</tr></thead><tbody>{rows}</tbody></table>"
            f"<p><b>The paper's configurations sit on the edge of what works.</b> Both start with the torso folded flat "
            f"onto the thigh, hip flexion exactly π, which is the hip's limit: they pass the joint-limit check on the "
            f"limit itself. And the stance time is close to the largest that works. {edge} Beyond it the leg comes "
            f"close to straight before takeoff and the motion cannot be resolved.</p><div class='row'>{figures}</div>")


def _obstacle(reports: Path, results: dict) -> str:
    o = results.get("obstacle")
    if not o:
        return ""
    rows = [o.get("solution", {})] + list(o.get("targets", []))
    variables = sorted({k for r in rows for k in r.get("parameters", {})},
                       key=lambda k: ["phi1", "phi2", "phi3", "Ts", "kappa_y"].index(k)
                       if k in ["phi1", "phi2", "phi3", "Ts", "kappa_y"] else 9)
    body = "".join(
        f"<tr><td>{r.get('D', '')}</td><td>{r.get('H', '')}</td>"
        + (_cell(bool(r.get("feasible"))).replace("pass", "found").replace("FAILED", "none found"))
        + "".join(f"<td>{_fmt(r.get(k), '{:.3f}')}</td>" for k in ("landing_distance", "clearance"))
        + "".join(f"<td>{_fmt(r.get('parameters', {}).get(v), '{:.3f}')}</td>" for v in variables)
        + f"<td>{_fmt(r.get('peak_torque'), '{:.0f}')}</td></tr>" for r in rows if r)
    head = "".join(f"<th>{e(v)}</th>" for v in variables)
    figure = _figure(reports, f"obstacle_D{o['target']['D']:g}_H{o['target']['H']:g}",
                     f"The jump over a {o['target']['H']:g} m wall landing {o['target']['D']:g} m ahead")
    return (f"<h2 id='obstacle'>The jump over an obstacle</h2><p>The inverse problem the paper leaves for later: "
            f"initial angles, stance time and tuck ratio for a landing distance D and a wall of height H at D/2, every "
            f"physical check a constraint, least joint effort.</p><table id='obstacle-targets'><thead><tr><th>D (m)"
            f"</th><th>H (m)</th><th>jump</th><th>lands (m)</th><th>foot over the wall (m)</th>{head}"
            f"<th>peak torque (N m)</th></tr></thead><tbody>{body}</tbody></table>{figure}")


def _flatten(record: dict, prefix: str = "") -> list[tuple[str, object]]:
    """Nested records as ("a.b", value) rows; tables inside a record (lists of records) are left out."""
    rows = []
    for key, value in record.items():
        if isinstance(value, dict):
            rows += _flatten(value, f"{prefix}{key}.")
        elif isinstance(value, list) and any(isinstance(v, (dict, list)) for v in value):
            continue
        elif not isinstance(value, list) or len(value) <= 4:
            rows.append((f"{prefix}{key}", value))
    return rows


def _records_table(records: dict, table_id: str) -> str:
    """One row per key of the flattened records, one column per record."""
    flat = {n: dict(_flatten(r)) for n, r in records.items()}
    keys = []
    for rows in flat.values():
        keys += [k for k in rows if k not in keys]
    head = "".join(f"<th>{e(n)}</th>" for n in flat)
    body = "".join(f"<tr><th scope='row' class='text'><code>{e(k)}</code></th>"
                   + "".join(_cell(rows.get(k, ""), "{:.3g}") for rows in flat.values()) + "</tr>" for k in keys)
    return f"<table id='{table_id}'><thead><tr><th>quantity</th>{head}</tr></thead><tbody>{body}</tbody></table>"


def _dynamics(runs: dict) -> str:
    """The MuJoCo validation (``runs.<run>.dynamics``) and the landing runs (``<config>_landing``), where
    they exist."""
    with_dynamics = {n: r["dynamics"] for n, r in runs.items() if isinstance(r.get("dynamics"), dict)}
    landing = {n: r for n, r in runs.items() if n.endswith("_landing") and "parameters" in r}
    if not with_dynamics and not landing:
        return ""
    parts = ["<h2 id='dynamics'>Is the jump executable? A physics engine's answer</h2>"]
    if with_dynamics:
        parts.append("<p>The planned motion replayed in a rigid-body engine: its inverse dynamics against this "
                     "project's, the replay open loop and with joint tracking against the plan, and what happens "
                     "after touchdown (times in s, forces in N, torques in N m, lengths in m).</p>"
                     + _records_table(with_dynamics, "dynamics-table"))
    if landing:
        parts.append("<p>The landing-aware runs plan a landing phase after touchdown, so that the robot can take "
                     "the impact and come to rest:</p>" + _results_table(landing))
        touchdowns = {n: runs[n]["landing"] for n in list(PAPER_JUMPS) + list(landing)
                      if isinstance(runs.get(n, {}).get("landing"), dict)}
        if touchdowns:
            parts.append("<p>At touchdown and after (the paper's jumps have no landing phase):</p>"
                         + _records_table(touchdowns, "landing-table"))
    verdict = _verdict(runs)
    if verdict:
        parts.append(f"<p class='verdict'><b>Verdict:</b> {verdict}</p>")
    return "".join(parts)


def _stands(record: dict):
    """Whether the jump ends standing: the engine's verdict where there is one, else the landing phase's."""
    dynamics = record.get("dynamics") if isinstance(record.get("dynamics"), dict) else {}
    if isinstance(dynamics.get("landing"), dict) and "stands" in dynamics["landing"]:
        return dynamics["landing"]["stands"], dynamics["landing"].get("fall_time")
    landing = record.get("landing") if isinstance(record.get("landing"), dict) else {}
    return landing.get("stands", landing.get("ends_standing")), None


def _verdict(runs: dict) -> str:
    """'executable to touchdown, falls after it; the landing-aware jump stands', from the records."""
    falls = {n: _stands(runs[n])[1] for n in PAPER_JUMPS if n in runs and _stands(runs[n])[0] is False}
    stands = [n for n, r in runs.items() if n.endswith("_landing") and _stands(r)[0] is True]
    if not falls or not stands:
        return ""
    when = ", ".join(f"{n} {t:.2f} s after touchdown" if isinstance(t, (int, float)) else n for n, t in falls.items())
    return (f"the paper's jumps are executable to touchdown and fall after it ({e(when)}); "
            f"the landing-aware jump stands ({e(', '.join(stands))}).")


def _torso(runs: dict) -> str:
    pitches = {n: runs[n]["torso_pitch_at_apex"] for n in PAPER_JUMPS if "torso_pitch_at_apex" in runs.get(n, {})}
    if not pitches:
        return ""
    shown = " and ".join(f"{v:.0f}° ({e(n)})" for n, v in pitches.items())
    return (f"<p><b>The torso at the top of the flight.</b> The paper remarks that the torso is almost horizontal at "
            f"the top of the flight. Here the torso pitch φ<sub>3</sub> at the CoM's apex is {shown} above the "
            f"horizontal: the zero-angular-momentum flight turns the torso up as the legs tuck, by more for the "
            f"longer jump.</p>")


def _recordings(reports: Path, prefix: str = "") -> str:
    items = "".join(f"<li><a href='{e(prefix + p.relative_to(reports).as_posix())}'>{e(p.name)}</a> "
                    f"<code>make view RUN={e(p.stem)}</code></li>"
                    for p in sorted((reports / "recordings").glob("*.rrd")))
    return (f"<h2 id='recordings'>The recordings</h2><p>Every jump as a Rerun recording: every link's pose at every "
            f"RK4 step, the CoM and ZMP, the forces, the checks and the torques on a timeline. Open one in the native "
            f"viewer with <code>make view RUN=config1</code>, or all of them in Rerun's web viewer with "
            f"<code>make serve</code> (then open the address it prints, on 127.0.0.1; no GPU needed).</p>"
            f"<ul id='recordings-list'>{items}</ul>")


def _files(reports: Path, folder: str, suffix: str) -> list[Path]:
    return sorted((reports / folder).glob(f"*{suffix}")) if (reports / folder).is_dir() else []


#: The jumps of the front page's verdict after the paper's, each where its run exists: (run, what it is).
#: A designer's run that says its distance (``design.D``) is named by it.
VERDICT_RUNS = (("config1_landing", "the landing-aware jump"), ("safe_jump", "the designer's jump for 1 m"),
                ("safe_jump_far", "the designer's farthest safe jump"), ("optimal_jump", "the optimal jump (collocation)"))


def _largest(value):
    """The largest of a per-joint record (``{"ankle": .., "knee": .., "hip": ..}``) or a number."""
    if isinstance(value, dict):
        numbers = [v for v in value.values() if isinstance(v, (int, float)) and not isinstance(v, bool)]
        return max(numbers) if numbers else None
    return value if isinstance(value, (int, float)) and not isinstance(value, bool) else None


def _campaign(dynamics: dict) -> dict | None:
    """How many of the perturbed MuJoCo replays stand, and the largest force and torque among them."""
    cases = dynamics.get("campaign") if isinstance(dynamics, dict) else None
    if not isinstance(cases, list) or not cases:
        return None
    grf = [c["peak_vertical_grf_mg"] for c in cases if isinstance(c.get("peak_vertical_grf_mg"), (int, float))]
    torque = [t for t in (_largest(c.get("peak_torque")) for c in cases) if t is not None]
    return {"cases": len(cases), "stand": sum(1 for c in cases if c.get("stands") is True),
            "peak_vertical_grf_mg": max(grf) if grf else None, "peak_torque": max(torque) if torque else None}


def verdict_rows(runs: dict) -> list[dict]:
    """The front page's verdict, one row a jump: the paper's jumps, then :data:`VERDICT_RUNS` where their
    runs exist. Each row: run, what, travel and paper travel (m), flight time (s), peak torque (N m, the
    largest joint's), checks (the ``ok`` of the physical checks), stands (does it end standing: MuJoCo's
    landing where there is one, else the landing phase's; None: nobody says) and what else is known."""
    rows = []
    for run, what in [(n, "the paper's jump") for n in PAPER_JUMPS] + list(VERDICT_RUNS):
        record = runs.get(run)
        if not isinstance(record, dict) or "foot_horizontal_distance" not in record:
            continue
        dynamics = record.get("dynamics") if isinstance(record.get("dynamics"), dict) else {}
        stands, fall_time = _stands(record)
        notes = []
        if stands is False and isinstance(fall_time, (int, float)):
            notes.append(f"falls {fall_time:.2f} s after touchdown in MuJoCo")
        elif stands is False:
            notes.append("cannot stop at touchdown")
        landing = dynamics.get("landing") if isinstance(dynamics.get("landing"), dict) else {}
        if _number(landing.get("peak_vertical_grf_mg")) is not None:  # the run's own window, as its checks'
            window = _number(landing.get("grf_window"))
            notes.append(f"MuJoCo's unperturbed landing peaks at {landing['peak_vertical_grf_mg']:.2f} m g"
                         + (f" ({window * 1000:g} ms mean)" if window else ""))
        campaign = _campaign(dynamics)
        if campaign:
            notes.append(f"stands in {campaign['stand']} of {campaign['cases']} perturbed MuJoCo replays")
            if campaign["peak_vertical_grf_mg"] is not None:
                notes.append(f"peak vertical force {campaign['peak_vertical_grf_mg']:.1f} m g in them")
        solver = record.get("solver") if isinstance(record.get("solver"), dict) else None
        if solver:
            name = " ".join(str(solver[k]) for k in ("name", "version") if solver.get(k) is not None)
            if solver.get("converged"):
                notes.append(f"{name}: converged in {solver.get('iterations', '?')} iterations"
                             + (f", {solver['seconds']:.1f} s" if isinstance(solver.get("seconds"), (int, float)) else "")
                             + (f", objective {solver['objective']:.4g}" if isinstance(solver.get("objective"), (int, float))
                                else ""))
            else:
                notes.append(f"{name}: did not converge")
        checks = record.get("checks") if isinstance(record.get("checks"), dict) else {}
        design = record.get("design") if isinstance(record.get("design"), dict) else {}
        if run == "safe_jump" and _number(design.get("D")) is not None:
            what = f"the designer's jump for {design['D']:g} m"
        rows.append({"run": run, "what": what, "travel": record.get("foot_horizontal_distance"),
                     "paper_travel": record.get("paper", {}).get("foot_horizontal_distance"),
                     "flight_time": record.get("flight_time"), "rise": _rise(record),
                     "peak_torque": _largest(record.get("peak_torque")),
                     "torques": _per_joint(record.get("peak_torque")) or _from_checks(checks, "peak_torque"),
                     "speeds": _from_checks(checks, "peak_speed"),
                     "powers": _per_joint(record.get("peak_power")) or _from_checks(checks, "peak_power"),
                     "force_mg": _force_mg(record),
                     "checks": checks.get("ok"), "stands": stands,
                     "campaign": (campaign["stand"], campaign["cases"]) if campaign else None, "notes": notes})
    return rows


def _number(value):
    return value if isinstance(value, (int, float)) and not isinstance(value, bool) else None


def _per_joint(value) -> tuple | None:
    """(ankle, knee, hip) of a per-joint record, None where a joint is missing; None without a record."""
    if not isinstance(value, dict):
        return None
    joints = tuple(_number(value.get(j)) for j in JOINTS)
    return joints if any(v is not None for v in joints) else None


def _from_checks(checks: dict, name: str) -> tuple | None:
    """(ankle, knee, hip) of the checks' ``<name>_<joint>`` entries (a record without its own per-joint entry)."""
    return _per_joint({j: checks.get(f"{name}_{j}") for j in JOINTS})


def _rise(record: dict) -> float | None:
    """How far the CoM rises over its takeoff height, m."""
    top, takeoff = _number(record.get("com_max_height")), record.get("takeoff")
    start = takeoff.get("com") if isinstance(takeoff, dict) else None
    if top is None or not isinstance(start, list) or len(start) != 2 or _number(start[1]) is None:
        return None
    return top - start[1]


def _force_mg(record: dict) -> float | None:
    """The largest vertical ground force averaged over the checks' window (5 ms under h1), in weights m g
    (the stance's for a jump without a landing phase)."""
    checks = record.get("checks") if isinstance(record.get("checks"), dict) else {}
    force, p = _number(checks.get("max_vertical_grf_averaged")), record.get("parameters", {})
    masses = [_number(p.get(f"m{i}")) for i in range(4)] if isinstance(p, dict) else [None]
    if force is None or None in masses or _number(p.get("g")) is None:
        return None
    return force / (sum(masses) * p["g"])


def _verdict_table(rows: list[dict]) -> str:
    """The verdict, narrow enough for the book's column: travel, checks, standing, the campaign; then what
    else is known of each jump, as a list."""
    body = []
    for r in rows:
        stands = {True: "<td class='ok'>yes</td>", False: "<td class='fail'>no</td>"}.get(r["stands"], "<td>–</td>")
        campaign = r.get("campaign")
        body.append(f"<tr id='verdict-{e(r['run'])}'><th scope='row' class='text'>{e(r['what'])} (<code>{e(r['run'])}"
                    f"</code>)</th><td>{_number_cell(r['travel'], '{:.3f}')}</td>"
                    f"<td>{_number_cell(r['paper_travel'], '{:.2f}')}</td><td>{_number_cell(r['flight_time'], '{:.3f}')}</td>"
                    + (_cell(r["checks"]) if r["checks"] is not None else "<td>–</td>") + stands
                    + (f"<td>{campaign[0]} of {campaign[1]}</td>" if campaign else "<td>–</td>") + "</tr>")
    notes = "".join(f"<li><code>{e(r['run'])}</code>: {e('; '.join(r['notes']))}</li>" for r in rows if r["notes"])
    return ("<table id='verdict'><thead><tr><th>jump</th><th>foot travel (m)</th><th>the paper (m)</th>"
            "<th>flight time (s)</th><th>physical checks</th><th>ends standing</th>"
            f"<th>perturbed MuJoCo trials standing</th></tr></thead><tbody>{''.join(body)}</tbody></table>"
            + (f"<ul id='verdict-notes'>{notes}</ul>" if notes else ""))


def _number_cell(value, fmt) -> str:
    return e(fmt.format(value)) if isinstance(value, (int, float)) and not isinstance(value, bool) else "–"


def _demands_table(rows: list[dict], limits: CheckLimits) -> str:
    """What each jump asks of the robot, peak by peak, under the limits of an H1-class leg (their last row)."""
    def joints(values, fmt, scale=1.0):
        if values is None:
            return "–"
        return " / ".join("–" if v is None else e(fmt.format(v * scale)) for v in values)

    body = "".join(
        f"<tr><th scope='row' class='text'><code>{e(r['run'])}</code></th><td>{_number_cell(r.get('rise'), '{:.2f}')}</td>"
        f"<td>{joints(r.get('torques'), '{:.0f}')}</td><td>{joints(r.get('speeds'), '{:.1f}')}</td>"
        f"<td>{joints(r.get('powers'), '{:.2f}', 1e-3)}</td><td>{_number_cell(r.get('force_mg'), '{:.2f}')}</td></tr>"
        for r in rows)
    torques = [getattr(limits, f"{j}_torque") for j in JOINTS]
    speeds = [getattr(limits, f"{j}_speed") for j in JOINTS]
    powers = [getattr(limits, f"{j}_power") for j in JOINTS]
    limit = (f"<tr class='limits'><th scope='row' class='text'>limits (<code>h1</code>)</th><td>–</td>"
             f"<td>{joints(torques, '{:.0f}')}</td><td>{joints(speeds, '{:.0f}')}</td>"
             f"<td>{joints(powers, '{:.2f}', 1e-3)}</td><td>{_number_cell(limits.max_grf, '{:.1f}')}</td></tr>")
    return ("<table id='demands'><thead><tr><th>jump</th><th>CoM rise (m)</th><th>peak torque ankle / knee / hip (N m)</th>"
            "<th>peak speed (rad/s)</th><th>peak power (kW)</th><th>largest 5 ms vertical force (m g)</th></tr></thead>"
            f"<tbody>{body}{limit}</tbody></table>")


def _headline(runs: dict) -> str:
    """The paper's numbers beside ours, for the paper's two jumps."""
    jumps = [n for n in PAPER_JUMPS if n in runs]
    if not jumps:
        return ""

    def paper(run, key):
        value = runs[run].get("paper", {}).get(key, "")
        return "–".join(f"{v:g}" for v in value) if isinstance(value, list) else e(str(value))

    rows = [("foot horizontal travel (m)", lambda r: _fmt(runs[r].get("foot_horizontal_distance"), "{:.3f}"),
             lambda r: paper(r, "foot_horizontal_distance")),
            ("peak foot height (m)", lambda r: _fmt(runs[r].get("foot_max_height"), "{:.3f}"),
             lambda r: paper(r, "foot_max_height")),
            ("flight time (s)", lambda r: _fmt(runs[r].get("flight_time"), "{:.3f}"), lambda r: ""),
            ("peak torque knee / hip (N m)", lambda r: " / ".join(
                _fmt(runs[r].get("peak_torque", {}).get(j), "{:.0f}") for j in ("knee", "hip")), lambda r: "")]
    head = "".join(f"<th>{e(r)}</th><th>{e(r)}: the paper</th>" for r in jumps)
    body = "".join(f"<tr><th scope='row' class='text'>{e(label)}</th>"
                   + "".join(f"<td>{e(ours(r))}</td><td class='paper'>{theirs(r)}</td>" for r in jumps) + "</tr>"
                   for label, ours, theirs in rows)
    return f"<table id='headline'><thead><tr><th></th>{head}</tr></thead><tbody>{body}</tbody></table>"


#: The front page's own style (the theme's tables are full width; these are compact, numbers right-aligned).
STYLE = """<style>
.front table { border-collapse: collapse; margin: 0.6em 0; font-size: 0.85em; display: block; overflow-x: auto; max-width: 100%; }
.front th, .front td { border: 1px solid #ccc; padding: 0.2em 0.5em; text-align: right; vertical-align: top; }
.front td.text, .front th.text { text-align: left; }
.front td.ok { color: #176b1d; } .front td.fail { color: #b00; font-weight: bold; } .front td.paper { color: #666; font-style: italic; }
.front .row { display: flex; gap: 1em; } .front figure { margin: 0; width: 50%; } .front figure img { width: 100%; border: 1px solid #ddd; }
.front figcaption { font-size: 0.85em; color: #444; }
.front ol.chapters li { margin-bottom: 0.15em; } .front .line { color: #555; font-size: 0.9em; }
</style>"""


def _demands_intro(rows: list[dict]) -> str:
    if not rows:
        return ""
    return ("**What each jump asks of the robot**, against the limits of an H1-class leg (the `h1` preset of "
            "`biped.analysis.limits`: two Unitree H1 legs' torques and powers, one joint's speeds; every check "
            "in full: [the results](results.md)):\n\n" + _demands_table(rows, preset("h1")))


def front_page(reports: Path, results: dict, chapters: list[dict], prefix: str = "") -> str:
    """The front page, as MyST markdown for the book: the question, the verdict, the paper's numbers and
    ours, two animations and the chapters, one line each. ``chapters``: dicts with title, line and href;
    ``prefix``: the path from the page to ``reports``."""
    runs = results.get("runs", {})
    shown = [n for n in (*PAPER_JUMPS, "config1_landing", "config2_landing") if (reports / "animations" / f"{n}.gif").exists()]
    shown = ([n for n in shown if n in PAPER_JUMPS][:1] + [n for n in shown if n.endswith("_landing")][:1]) or shown[:2]
    figures = "".join(
        f"<figure><img src='{e(prefix)}animations/{e(n)}.gif' alt='animation of the jump {e(n)}'>"
        f"<figcaption><code>{e(n)}</code>"
        + (f": the foot lands {runs[n]['foot_horizontal_distance']:.2f} m ahead" if "foot_horizontal_distance" in runs.get(n, {}) else "")
        + "</figcaption></figure>" for n in shown)
    items = "".join(f"<li><a href='{e(c['href'])}'>{e(c['title'])}</a> <span class='line'>{e(c['line'])}</span></li>"
                    for c in chapters)
    rows = verdict_rows(runs)
    return f"""# Forward jump of a 4-link biped

{STYLE}

<div class="front">

**The question.** V. Janardhan and R. P. Kumar, *Kinematic Analysis of Biped Robot Forward Jump for Safe
Locomotion*, plan a planar four-link robot's forward jump from kinematics alone: the zero-moment point (ZMP) at the foot's centre,
zero centroidal angular momentum, a prescribed rise of the centre of mass, then a ballistic flight with the foot
landing flat. Does their jump come out as they report, and could a robot do it and land?

**The verdict**, jump by jump: does it travel as planned, pass the physical checks, and end standing (in
MuJoCo where a replay exists, else by its own landing phase)?

{_verdict_table(rows) if rows else "<p>No jump has run yet.</p>"}

{_demands_intro(rows)}

**The paper's numbers and ours** (`make reports`, this project's defaults; every result in full:
[the results](results.md)):

{_headline(runs)}

<div class="row">{figures}</div>

**The chapters.** One per notebook, its runs as its pages; then the model and the project's docs.

<ol class="chapters">{items}</ol>

</div>
"""


def results_page(reports: Path, results: dict, prefix: str = "") -> str:
    """Every result in full, as MyST markdown for the book: the jumps against the paper, the checks, MuJoCo
    and the landing, the calibration, the map of jumps, the obstacle targets, the recordings and the data
    files (the figures are in their chapters). ``prefix``: the path from the page to ``reports``."""
    runs = _jumps(results.get("runs", {}))
    files = "".join(f"<li><a href='{e(prefix + p.relative_to(reports).as_posix())}'>{e(p.name)}</a></li>"
                    for p in _files(reports, "data", ".npz"))
    files += f"<li><a href='{e(prefix)}results.json'>results.json</a></li>"
    parts = ["# The results in full", STYLE, '<div class="front">',
             "## The jumps against the paper",
             "Each jump beside the paper's values (in italics); the invariants (constraints, |H<sub>cm</sub>|, |ZMP|) "
             "are numerical residuals, which the model requires to be zero.",
             _results_table(runs), _torso(runs),
             "## Physical checks", "What the paper did not ask: could a real robot do this jump?", _checks_table(runs)]
    for section in (_dynamics(results.get("runs", {})), _calibration(results), _jump_map(None, results),
                    _obstacle(None, results), _recordings(reports, prefix)):
        if section:
            heading = re.match(r"<h2 id='([^']+)'>(.*?)</h2>", section)
            if heading:
                parts.append(f"({heading.group(1)})=\n## {re.sub('<[^>]+>', '', heading.group(2))}")
                section = section[heading.end():]
            parts.append(section)
    parts += ["## Data", f"<ul id='files'>{files}</ul>", "</div>"]
    return "\n\n".join(p for p in parts if p) + "\n"


def build(reports: Path) -> None:
    """Write ``results.json`` (see the module docstring); tools/book.py makes the pages from it."""
    reports = Path(reports)
    text = json.dumps(collect(reports), indent=2) + "\n"
    write_set(reports, {"results.json": lambda p: p.write_text(text)})


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: python -m biped.reports.index REPORTS_DIR")
    build(Path(sys.argv[1]))
    print(f"[reports] wrote {sys.argv[1]}/results.json")
