"""A MuJoCo campaign's trials as a markdown table (notebooks 7, 8 and 9): :func:`campaign_table`."""

from __future__ import annotations

HEAD = ("| seed | torso mass | delay (ms) | mu | floor (cm) | stands | safe | marginal | landing force (m g) "
        "| force margin (m g) | support margin (mm) | tilt margin (rad) | longest saturation (ms) |\n"
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n")


def _yes(flag) -> str:
    return "yes" if flag else "no"


def _number(value, fmt: str, scale: float = 1.0) -> str:
    return "–" if value is None else fmt.format(scale * value)  # None: a run that blew up at once


def campaign_table(records) -> str:
    """One row per trial record of :func:`biped.mujoco.campaign.campaign`: its perturbation (torso mass
    factor, delay in ms, friction, floor step in cm), the verdicts of :func:`biped.mujoco.verdict.safety`
    (stands, safe, marginal: flipped on the plan perturbed by 1e-6) and their margins (landing force, m g,
    and its margin to the preset's ``max_grf``; the CoM's support margin, mm; the tilt margin, rad; the
    longest saturation of a joint, ms)."""
    rows = []
    for c in records:
        p, m = c["perturbation"], c["margins"]
        rows.append(f"| {c['seed']} | {p['torso_mass_factor']:.3f} | {1e3 * p['delay']:.2f} | {p['mu']:.2f} | "
                    f"{100 * p['floor_shift']:+.1f} | {_yes(c['stands'])} | {_yes(c['safe'])} | "
                    f"{_yes(c.get('marginal', False))} | {_number(c['landing_force_mg'], '{:.2f}')} | "
                    f"{_number(m['force'], '{:+.2f}')} | {_number(m['support'], '{:+.1f}', 1e3)} | "
                    f"{_number(m['tilt'], '{:+.3f}')} | {1e3 * c['longest_saturation']:.0f} |")
    return HEAD + "\n".join(rows)
