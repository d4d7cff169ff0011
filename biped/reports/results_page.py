"""The book's results page (:func:`results_page`): every result in full, from ``results.json``'s records.

The jumps against the paper and the physical checks (:data:`TABLE`, :data:`CHECKS`), MuJoCo and the
landing, the calibration, the map of jumps, the obstacle targets, the recordings and the data files, as
MyST markdown with HTML tables; tools/book.py writes it as the book's ``results.md``.
"""

from __future__ import annotations

import html
import re
from dataclasses import asdict
from pathlib import Path

from ..analysis.checks import CheckLimits
from .book_html import JOINTS, PAPER_JUMPS, STYLE, format_value, jump_stands, robot_and_preset, value_cell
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
    ("zmp_inside_support", "–", "ZMP within the sole, at most half the sole from its centre (l<sub>0</sub>/2 in the paper's body; eq. 14 puts it "
     "at the centre)",
     "zmp_inside_support", None),
    ("min_point_height", "m", "lowest point of the robot over the jump: nothing below the ground", "above_ground",
     "{:.3f}"),
    ("knee_min_flexion", "rad", "knee flexion range over the jump, allowed [{knee_min:.3f}, {knee_max:.3f}]",
     "joint_limits_ok", "{:.3f}"),
    ("hip_max_flexion", "rad", "hip flexion range over the jump, allowed [{hip_min:.3f}, {hip_max:.3f}]: the paper's "
     "postures start at π, on the limit", "joint_limits_ok", "{:.3f}"),
    ("ankle_min_angle", "rad", "ankle angle φ<sub>1</sub> − φ<sub>0</sub> range over the jump, allowed "
     "[{ankle_min:.3f}, {ankle_max:.3f}]", "ankle_range_ok", "{:.3f}"),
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
        robot, limits = robot_and_preset(record)
        rows.append(f"<tr><th scope='row'>{e(name)}</th><td class='text'>{e(profile)}</td>"
                    f"<td class='text'>{e(robot)}, {e(limits)}</td>"
                    + "".join(value_cell(value(k), f) for k, _, f in columns)
                    + (value_cell(ok) if ok is not None else "<td></td>") + "</tr>")
        if paper and profile == "paper":
            paper_row = {**paper, "torso_pitch_at_apex": "almost horizontal"}
            rows.append(f"<tr class='paper'><th scope='row'>{e(name)}: the paper</th><td></td><td></td>"
                        + "".join(value_cell(paper_row.get(k, "")) for k, _, _ in columns) + "<td></td></tr>")
    return (f"<table id='results'><thead><tr><th>run</th><th>profile</th><th>robot, limits</th>{head}"
            "<th>physical checks (ok)</th></tr>"
            f"</thead><tbody>{''.join(rows)}</tbody></table>")


def _checks_table(runs: dict) -> str:
    """One table of the physical checks per robot and preset (:func:`robot_and_preset`), each saying which
    robot and limits its columns belong to, the paper's body's first; the note on the checks after them."""
    groups = {}
    for name, record in runs.items():
        if "checks" in record:
            groups.setdefault(robot_and_preset(record), {})[name] = record
    if not groups:
        return ""
    tables = []
    for k, ((robot, preset), with_checks) in enumerate(sorted(groups.items(), key=lambda g: (g[0][0] != "paper", g[0]))):
        table_id = "checks" if k == 0 else f"checks-{robot}-{preset}"
        tables.append(f"<p class='note' id='{e(table_id)}-label'><b>Robot <code>{e(robot)}</code>, judged by the "
                      f"<code>{e(preset)}</code> limits</b>:</p>" + _checks_of(with_checks, table_id))
    return "\n".join(tables) + _CHECKS_NOTE


def _checks_of(with_checks: dict, table_id: str) -> str:
    """The checks table of ``with_checks`` (records judged by one set of limits, the first's)."""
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
            elif key == "ankle_min_angle":  # records made without the ankle's check (the collocation's) say so
                shown = (f"{c['ankle_min_angle']:.3f} to {c['ankle_max_angle']:.3f}" if "ankle_min_angle" in c
                         else "not checked")
            elif fmt is None:
                shown = ""
            elif key in ("peak_torque", "peak_speed", "peak_power"):
                shown = " / ".join(format_value(c.get(f"{key}_{joint}"), fmt) for joint in JOINTS)
            else:
                shown = format_value(c.get(key), fmt)
            verdict = "" if passed is None else ("pass" if passed else "FAILED")
            cells.append(f"<td class='{'ok' if passed else 'fail' if passed is not None else ''}'>"
                         f"{e(shown)} {verdict}</td>")
        label = flag + {"knee_min_flexion": " (knee)", "hip_max_flexion": " (hip)"}.get(key, "")
        rows.append(f"<tr><th scope='row' class='text'><code>{e(label)}</code></th><td class='text'>{meaning.format(**limits)}</td>"
                    f"<td>{e(unit)}</td>{''.join(cells)}</tr>")
    ok_cells = "".join(value_cell(r["checks"].get("ok")) for r in with_checks.values())
    rows.append(f"<tr class='total'><th scope='row' class='text'><code>ok</code></th><td class='text'>all of the rows above but the "
                f"last</td><td></td>{ok_cells}</tr>")
    return f"""<table id='{e(table_id)}'><thead><tr><th>check</th><th>what it asks</th><th>unit</th>{head}</tr></thead>
<tbody>{''.join(rows)}</tbody></table>"""


#: What the checks tables' rows mean, after them.
_CHECKS_NOTE = """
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
        + (value_cell(bool(r.get("feasible"))).replace("pass", "found").replace("FAILED", "none found"))
        + "".join(f"<td>{format_value(r.get(k), '{:.3f}')}</td>" for k in ("landing_distance", "clearance"))
        + "".join(f"<td>{format_value(r.get('parameters', {}).get(v), '{:.3f}')}</td>" for v in variables)
        + f"<td>{format_value(r.get('peak_torque'), '{:.0f}')}</td></tr>" for r in rows if r)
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
                   + "".join(value_cell(rows.get(k, ""), "{:.3g}") for rows in flat.values()) + "</tr>" for k in keys)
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


def _verdict(runs: dict) -> str:
    """'executable to touchdown, falls after it; the landing-aware jump stands', from the records."""
    falls = {n: jump_stands(runs[n])[1] for n in PAPER_JUMPS if n in runs and jump_stands(runs[n])[0] is False}
    stands = [n for n, r in runs.items() if n.endswith("_landing") and jump_stands(r)[0] is True]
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
