"""What the book's front page and results page share (:mod:`biped.reports.front_page`,
:mod:`biped.reports.results_page`): how a record's value is shown in their HTML tables, their compact
style, the paper's jumps and whether a jump ends standing.
"""

from __future__ import annotations

import html
import math
from dataclasses import asdict

from ..analysis.limits import CheckLimits, preset_name

e = html.escape


#: The paper's two jumps, shown first wherever jumps are listed.
PAPER_JUMPS = ("config1", "config2")


#: The joints of the per-joint checks, in the order they are shown.
JOINTS = ("ankle", "knee", "hip")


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


def format_value(value, fmt="{}") -> str:
    """A record's value as text: ``fmt`` for a float (a dash where not finite), pass / FAILED for a flag,
    a range "a–b" for a list, a dash for None (a value the record has not got)."""
    if value is None:
        return "–"
    if isinstance(value, bool):
        return "pass" if value else "FAILED"
    if isinstance(value, float):
        return fmt.format(value) if math.isfinite(value) else "–"
    if isinstance(value, list):
        return "–".join(format_value(v, fmt) for v in value)
    return str(value)


def value_cell(value, fmt="{}") -> str:
    """A table cell of :func:`format_value`, escaped; a flag's cell classed ``ok`` or ``fail``."""
    if isinstance(value, bool):
        return "<td class='ok'>pass</td>" if value else "<td class='fail'>FAILED</td>"
    return f"<td>{e(format_value(value, fmt))}</td>"


def as_number(value):
    """``value`` if it is a number (not a flag), else None."""
    return value if isinstance(value, (int, float)) and not isinstance(value, bool) else None


def number_cell(value, fmt) -> str:
    """A number formatted by ``fmt`` and escaped, a dash for anything else."""
    return e(fmt.format(value)) if isinstance(value, (int, float)) and not isinstance(value, bool) else "–"


def jump_stands(record: dict):
    """Whether the jump ends standing: the engine's verdict where there is one, else the landing phase's."""
    dynamics = record.get("dynamics") if isinstance(record.get("dynamics"), dict) else {}
    if isinstance(dynamics.get("landing"), dict) and "stands" in dynamics["landing"]:
        return dynamics["landing"]["stands"], dynamics["landing"].get("fall_time")
    landing = record.get("landing") if isinstance(record.get("landing"), dict) else {}
    return landing.get("stands", landing.get("ends_standing")), None


def robot_and_preset(record: dict) -> tuple[str, str]:
    """Which robot a record's numbers belong to (its ``robot``; ``paper``, this project's body, when it names
    none) and which limits judged them (its ``preset``, else the preset whose thresholds its checks used,
    :func:`biped.analysis.limits.preset_name`; ``custom`` for limits of no preset, ``none`` for no checks)."""
    robot = record.get("robot") if isinstance(record.get("robot"), str) else "paper"
    if isinstance(record.get("preset"), str):
        return robot, record["preset"]
    checks = record.get("checks") if isinstance(record.get("checks"), dict) else {}
    limits = checks.get("limits", record.get("limits"))
    if not isinstance(limits, dict):
        return robot, "none"
    return robot, preset_name({**asdict(CheckLimits()), **limits}) or "custom"
