"""The book's front page (:func:`front_page`): the question, the verdict jump by jump (:func:`verdict_rows`),
what each jump asks of the robot, the paper's numbers beside ours, two animations and the chapters.

MyST markdown with HTML tables, computed from ``results.json``'s records (:mod:`biped.reports.index`);
tools/book.py writes it as the book's ``index.md``.
"""

from __future__ import annotations

import html
from pathlib import Path

from ..analysis.checks import CheckLimits
from ..analysis.limits import preset
from .book_html import (JOINTS, PAPER_JUMPS, STYLE, as_number, format_value, jump_stands, number_cell, robot_and_preset,
                        value_cell)

e = html.escape


#: The jumps of the front page's verdict after the paper's, each where its run exists: (run, what it is).
#: A designer's run that says its distance (``design.D``) is named by it.
VERDICT_RUNS = (("config1_landing", "the landing-aware jump"), ("safe_jump", "the designer's jump for 1 m"),
                ("safe_jump_far", "the designer's farthest jump that passes every check"), ("optimal_jump", "the optimal jump (collocation)"),
                ("h1_jump", "the Unitree H1's bound (collocation), replayed in the 3D Menagerie H1"))


def _largest(value):
    """The largest of a per-joint record (``{"ankle": .., "knee": .., "hip": ..}``) or a number."""
    if isinstance(value, dict):
        numbers = [v for v in value.values() if isinstance(v, (int, float)) and not isinstance(v, bool)]
        return max(numbers) if numbers else None
    return value if isinstance(value, (int, float)) and not isinstance(value, bool) else None


def _campaign(dynamics: dict) -> dict | None:
    """How many of the perturbed MuJoCo replays stand and how many are safe (None: records without the
    safety verdict, :func:`biped.mujoco.verdict.safety`), neither counting a marginal trial (its verdict
    flips on the plan perturbed by 1e-6), and the largest force and torque among them."""
    cases = dynamics.get("campaign") if isinstance(dynamics, dict) else None
    if not isinstance(cases, list) or not cases:
        return None
    grf = [c["peak_vertical_grf_mg"] for c in cases if isinstance(c.get("peak_vertical_grf_mg"), (int, float))]
    torque = [t for t in (_largest(c.get("peak_torque")) for c in cases) if t is not None]
    counted = [c for c in cases if c.get("marginal") is not True]
    judged = any("safe" in c for c in cases)
    return {"cases": len(cases), "stand": sum(1 for c in counted if c.get("stands") is True),
            "safe": sum(1 for c in counted if c.get("safe") is True) if judged else None,
            "marginal": len(cases) - len(counted),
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
        stands, fall_time = jump_stands(record)
        notes = []
        if stands is False and isinstance(fall_time, (int, float)):
            notes.append(f"falls {fall_time:.2f} s after touchdown in MuJoCo")
        elif stands is False:
            notes.append("cannot stop at touchdown")
        landing = dynamics.get("landing") if isinstance(dynamics.get("landing"), dict) else {}
        if as_number(landing.get("peak_vertical_grf_mg")) is not None:  # the run's own window, as its checks'
            window = as_number(landing.get("grf_window"))
            notes.append(f"MuJoCo's unperturbed landing peaks at {landing['peak_vertical_grf_mg']:.2f} m g"
                         + (f" ({window * 1000:g} ms mean)" if window else ""))
        campaign = _campaign(dynamics)
        if campaign:
            if campaign["safe"] is not None:
                notes.append(f"safe in {campaign['safe']} of {campaign['cases']} perturbed MuJoCo replays (they stand, "
                             "land within the preset's force and saturate no joint for long)")
            notes.append(f"stands in {campaign['stand']} of {campaign['cases']} perturbed MuJoCo replays")
            if campaign["marginal"]:
                notes.append(f"{campaign['marginal']} of them marginal (the verdict flips on the plan perturbed by 1e-6)")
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
        if run == "safe_jump" and as_number(design.get("D")) is not None:
            what = f"the designer's jump for {design['D']:g} m"
        robot, limits = robot_and_preset(record)
        rows.append({"run": run, "what": what, "robot": robot, "limits": limits, "travel": record.get("foot_horizontal_distance"),
                     "paper_travel": record.get("paper", {}).get("foot_horizontal_distance"),
                     "flight_time": record.get("flight_time"), "rise": _rise(record),
                     "peak_torque": _largest(record.get("peak_torque")),
                     "torques": _per_joint(record.get("peak_torque")) or _from_checks(checks, "peak_torque"),
                     "speeds": _from_checks(checks, "peak_speed"),
                     "powers": _per_joint(record.get("peak_power")) or _from_checks(checks, "peak_power"),
                     "force_mg": _force_mg(record),
                     "checks": checks.get("ok"), "stands": stands,
                     "campaign": (campaign["stand"], campaign["cases"]) if campaign else None,
                     "campaign_safe": campaign["safe"] if campaign else None, "notes": notes})
    return rows


def _per_joint(value) -> tuple | None:
    """(ankle, knee, hip) of a per-joint record, None where a joint is missing; None without a record."""
    if not isinstance(value, dict):
        return None
    joints = tuple(as_number(value.get(j)) for j in JOINTS)
    return joints if any(v is not None for v in joints) else None


def _from_checks(checks: dict, name: str) -> tuple | None:
    """(ankle, knee, hip) of the checks' ``<name>_<joint>`` entries (a record without its own per-joint entry)."""
    return _per_joint({j: checks.get(f"{name}_{j}") for j in JOINTS})


def _rise(record: dict) -> float | None:
    """How far the CoM rises over its takeoff height, m."""
    top, takeoff = as_number(record.get("com_max_height")), record.get("takeoff")
    start = takeoff.get("com") if isinstance(takeoff, dict) else None
    if top is None or not isinstance(start, list) or len(start) != 2 or as_number(start[1]) is None:
        return None
    return top - start[1]


def _force_mg(record: dict) -> float | None:
    """The largest vertical ground force averaged over the checks' window (5 ms under paper_scale), in weights m g
    (the stance's for a jump without a landing phase)."""
    checks = record.get("checks") if isinstance(record.get("checks"), dict) else {}
    force, p = as_number(checks.get("max_vertical_grf_averaged")), record.get("parameters", {})
    masses = [as_number(p.get(f"m{i}")) for i in range(4)] if isinstance(p, dict) else [None]
    if force is None or None in masses or as_number(p.get("g")) is None:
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
                    f"</code>)</th><td class='text'>{e(r['robot'])}, {e(r['limits'])}</td><td>{number_cell(r['travel'], '{:.3f}')}</td>"
                    f"<td>{number_cell(r['paper_travel'], '{:.2f}')}</td><td>{number_cell(r['flight_time'], '{:.3f}')}</td>"
                    + (value_cell(r["checks"]) if r["checks"] is not None else "<td>–</td>") + stands
                    + _campaign_cell(campaign, r.get("campaign_safe")) + "</tr>")
    notes = "".join(f"<li><code>{e(r['run'])}</code>: {e('; '.join(r['notes']))}</li>" for r in rows if r["notes"])
    return ("<table id='verdict'><thead><tr><th>jump</th><th>robot, limits</th><th>foot travel (m)</th><th>the paper (m)</th>"
            "<th>flight time (s)</th><th>physical checks</th><th>ends standing</th>"
            f"<th>perturbed MuJoCo trials safe (standing)</th></tr></thead><tbody>{''.join(body)}</tbody></table>"
            + (f"<ul id='verdict-notes'>{notes}</ul>" if notes else ""))


def _campaign_cell(campaign, safe) -> str:
    """The campaign's cell: the safe count first (the headline), the standing count after it; the standing
    count alone for records without the safety verdict."""
    if not campaign:
        return "<td>–</td>"
    if safe is None:
        return f"<td>{campaign[0]} of {campaign[1]}</td>"
    return f"<td>{safe} of {campaign[1]} safe ({campaign[0]} stand)</td>"


def _demands_table(rows: list[dict], limits: CheckLimits) -> str:
    """What each jump asks of the robot, peak by peak, under the ``paper_scale`` limits (their last row)."""
    def joints(values, fmt, scale=1.0):
        if values is None:
            return "–"
        return " / ".join("–" if v is None else e(fmt.format(v * scale)) for v in values)

    body = "".join(
        f"<tr><th scope='row' class='text'><code>{e(r['run'])}</code></th><td>{number_cell(r.get('rise'), '{:.2f}')}</td>"
        f"<td>{joints(r.get('torques'), '{:.0f}')}</td><td>{joints(r.get('speeds'), '{:.1f}')}</td>"
        f"<td>{joints(r.get('powers'), '{:.2f}', 1e-3)}</td><td>{number_cell(r.get('force_mg'), '{:.2f}')}</td></tr>"
        for r in rows)
    torques = [getattr(limits, f"{j}_torque") for j in JOINTS]
    speeds = [getattr(limits, f"{j}_speed") for j in JOINTS]
    powers = [getattr(limits, f"{j}_power") for j in JOINTS]
    limit = (f"<tr class='limits'><th scope='row' class='text'>limits (<code>paper_scale</code>)</th><td>–</td>"
             f"<td>{joints(torques, '{:.0f}')}</td><td>{joints(speeds, '{:.0f}')}</td>"
             f"<td>{joints(powers, '{:.2f}', 1e-3)}</td><td>{number_cell(limits.max_grf, '{:.1f}')}</td></tr>")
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

    rows = [("foot horizontal travel (m)", lambda r: format_value(runs[r].get("foot_horizontal_distance"), "{:.3f}"),
             lambda r: paper(r, "foot_horizontal_distance")),
            ("peak foot height (m)", lambda r: format_value(runs[r].get("foot_max_height"), "{:.3f}"),
             lambda r: paper(r, "foot_max_height")),
            ("flight time (s)", lambda r: format_value(runs[r].get("flight_time"), "{:.3f}"), lambda r: ""),
            ("peak torque knee / hip (N m)", lambda r: " / ".join(
                format_value(runs[r].get("peak_torque", {}).get(j), "{:.0f}") for j in ("knee", "hip")), lambda r: "")]
    head = "".join(f"<th>{e(r)}</th><th>{e(r)}: the paper</th>" for r in jumps)
    body = "".join(f"<tr><th scope='row' class='text'>{e(label)}</th>"
                   + "".join(f"<td>{e(ours(r))}</td><td class='paper'>{theirs(r)}</td>" for r in jumps) + "</tr>"
                   for label, ours, theirs in rows)
    return f"<table id='headline'><thead><tr><th></th>{head}</tr></thead><tbody>{body}</tbody></table>"


def _demands_intro(rows: list[dict]) -> str:
    rows = [r for r in rows if r["robot"] == "paper"]
    if not rows:
        return ""
    return ("**What each jump of this project's body asks of it**, against the `paper_scale` limits of "
            "`biped.analysis.limits` (two Unitree H1 legs' torques and powers, one joint's speeds; the H1's "
            "own body against its own `h1` limits: chapter 10; every check "
            "in full: [the results](results.md)):\n\n" + _demands_table(rows, preset("paper_scale")))


def _h1_summary(runs: dict) -> str:
    """The Unitree H1's paragraph (notebook 10's record ``h1_jump``): its bound, the paper's method on it and
    the bound in the 3D model; nothing without the record."""
    record = runs.get("h1_jump")
    if not isinstance(record, dict):
        return ""
    robot, limits = robot_and_preset(record)
    parts = [f"**On a robot modelled by others: the Unitree H1** (MuJoCo Menagerie's model lumped into the four "
             f"links; robot `{e(robot)}`, judged by its own `{e(limits)}` limits, chapter 10)."]
    travel, checks = as_number(record.get("foot_horizontal_distance")), record.get("checks")
    if travel is not None and isinstance(checks, dict):
        parts.append(f"Its bound by collocation travels **{travel:.3f} m** and "
                     + ("passes every check" if checks.get("ok") else "fails the checks") + ".")
    else:
        parts.append("Its bound did not converge.")
    designed = record.get("designed") if isinstance(record.get("designed"), dict) else {}
    if designed.get("feasible") and as_number(record.get("designed_share_of_bound")) is not None:
        parts.append(f"The paper's method finds {designed['travel']:.3f} m, "
                     f"{100 * record['designed_share_of_bound']:.0f} % of it.")
    elif designed:
        parts.append(f"The paper's method finds no jump of {designed.get('D', 0):g} m that passes every check "
                     f"(the best misses by {-designed.get('margin', float('nan')):.2f} of a limit, "
                     f"{e(str(designed.get('binding')))}).")
    dynamics = record.get("dynamics") if isinstance(record.get("dynamics"), dict) else {}
    replay = dynamics.get("replay_3d") if isinstance(dynamics.get("replay_3d"), dict) else None
    if replay:
        parts.append("In the untouched 3D model it " + ("**stands**." if replay.get("stood") else
                     f"**falls** ({e(str(replay.get('why')))})."))
    return " ".join(parts)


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

{_h1_summary(runs)}

{_demands_intro(rows)}

**The paper's numbers and ours** (`make reports`, this project's defaults; every result in full:
[the results](results.md)):

{_headline(runs)}

<div class="row">{figures}</div>

**The chapters.** One per notebook, its runs as its pages; then the model and the project's docs.

<ol class="chapters">{items}</ol>

</div>
"""
