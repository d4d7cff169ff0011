"""A labelled schematic of the robot (the paper's Fig. 1, redrawn from :class:`Parameters`).

:func:`schematic` computes what the drawing shows: link positions from :mod:`biped.model.kinematics`,
lengths and masses from the parameters, angle arcs and label texts. :func:`fig_schematic` only plots
it. The posture is an illustrative crouch in which every angle phi_i is visible (the paper's starting
postures fold the torso flat onto the thigh, phi2 = pi, phi3 = 0, where the drawing would hide a link).

    python -m biped.reports.schematic DIR   # writes DIR/schematic.png and DIR/schematic.svg (`make schematic`: docs/)
"""

from __future__ import annotations

import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..model.kinematics import PHI, X, Y, body_coordinates, centre_of_mass, joint_points
from ..model.parameters import Parameters
from .figures import LINK_COLOURS, plt, save_figure

#: rad, (phi1, phi2, phi3) of the drawing: shank leaning forward, thigh back, torso nearly upright.
ILLUSTRATIVE_ANGLES = (1.15, 2.2, 1.35)

LINK_NAMES = ("foot", "shank", "thigh", "torso")


@dataclass(frozen=True)
class Label:
    """A text at ``xy`` (m), drawn centred on ``text_xy`` (m) with a leader line when they differ."""

    text: str
    xy: tuple[float, float]
    text_xy: tuple[float, float]


@dataclass(frozen=True)
class Schematic:
    """What the schematic shows, in metres and radians.

    ``q`` (12,) body coordinates; ``segments`` link index -> (2, 2) end points; ``centres`` (4, 2) the
    links' centres of mass; ``com`` (2,) the robot's; ``arcs`` (centre, radius, angle) for phi_1..phi_3
    measured from +x; ``foot`` (4, 2) the foot's outline; ``support`` the support polygon's x range.
    """

    q: np.ndarray
    segments: dict
    centres: np.ndarray
    com: np.ndarray
    joints: dict
    arcs: tuple
    foot: np.ndarray
    support: tuple[float, float]
    labels: tuple[Label, ...]


def schematic(params: Parameters = Parameters(), angles=ILLUSTRATIVE_ANGLES) -> Schematic:
    """The schematic of the robot with ``params``' lengths and masses in the posture ``angles`` (rad)."""
    q = body_coordinates(np.asarray(angles, dtype=float), (0.0, 0.0), params)
    points = {k: v[0] for k, v in joint_points(q, params).items()}
    q = q[0]
    half = params.l0 / 2
    segments = {0: np.array([[-half, 0.0], [half, 0.0]]), 1: np.array([points["ankle"], points["knee"]]),
                2: np.array([points["knee"], points["hip"]]), 3: np.array([points["hip"], points["head"]])}
    centres = np.stack([q[X], q[Y]], axis=1)
    com = centre_of_mass(q, params)[0]
    scale = params.l1 + params.l2 + params.l3
    radius = 0.12 * scale
    arcs = tuple((segments[i][0], radius * (0.8 if i == 1 else 1.0), float(q[PHI[i]])) for i in (1, 2, 3))
    thickness = 0.025 * scale
    foot = np.array([[-half, -thickness / 2], [half, -thickness / 2], [half, thickness / 2], [-half, thickness / 2]])

    labels = [Label(f"link 0, {LINK_NAMES[0]}\n$l_0$ = {params.l0:.2f} m, $m_0$ = {params.m0:g} kg",
                    (half * 0.6, 0.0), (half + 0.25 * scale, -0.09 * scale)),
              Label("$(x_0, y_0)$ = ankle", (0.0, 0.0), (-0.30 * scale, -0.09 * scale))]
    for i in (1, 2, 3):
        start, end = segments[i]
        direction = (end - start) / np.linalg.norm(end - start)
        left = np.array([-direction[1], direction[0]])  # the side away from the link's own angle arc
        side = -left if i == 1 else left  # the shank's name below right, clear of the thigh's
        length, mass = params.lengths[i], params.masses[i]
        labels.append(Label(f"link {i}, {LINK_NAMES[i]}\n$l_{i}$ = {length:.2f} m, $m_{i}$ = {mass:g} kg",
                            tuple(centres[i]), tuple(centres[i] + 0.26 * scale * side)))
        labels.append(Label(f"$(x_{i}, y_{i})$", tuple(centres[i]), tuple(centres[i] - 0.09 * scale * side)))
        centre, r, phi = arcs[i - 1]
        mid = centre + 1.25 * r * np.array([np.cos(phi / 2), np.sin(phi / 2)])
        labels.append(Label(rf"$\phi_{i}$", tuple(centre), tuple(mid)))
    for name, offset in (("ankle", (-0.07, 0.05)), ("knee", (0.10, -0.06)), ("hip", (-0.09, 0.0))):
        labels.append(Label(name, tuple(points[name]), tuple(points[name] + scale * np.array(offset))))
    labels.append(Label("$(x_{cm}, y_{cm})$, whole robot", tuple(com), tuple(com + scale * np.array([0.33, 0.02]))))
    labels.append(Label(f"support polygon $|x| \\leq l_0/2$ = {half:.2f} m", (-half, 0.0),
                        (-0.30 * scale, -0.17 * scale)))
    return Schematic(q=q, segments=segments, centres=centres, com=com, joints=points, arcs=arcs, foot=foot,
                     support=(-half, half), labels=tuple(labels))


def fig_schematic(s: Schematic, title: str = "The robot: links, coordinates and angles (paper's Fig. 1)"):
    """Plot a :func:`schematic`: links, CoMs, joints, angle arcs from +x, foot, ground and axes."""
    from matplotlib.patches import Arc, FancyArrowPatch, Polygon

    colours = [LINK_COLOURS[n] for n in LINK_NAMES]
    fig, ax = plt.subplots(figsize=(7.5, 7.0), constrained_layout=True)
    everything = np.concatenate([np.concatenate(list(s.segments.values())), s.foot])
    scale = float(np.ptp(everything[:, 1])) or 1.0
    left, right = float(everything[:, 0].min()) - 0.55 * scale, float(everything[:, 0].max()) + 0.55 * scale
    ax.axhline(0.0, color="#8c6d31", lw=1.2, zorder=0)
    ax.fill_between([left, right], [-0.04 * scale] * 2, [0.0, 0.0], color="#8c6d31", alpha=0.15, lw=0, zorder=0)
    ax.plot(s.support, [0.0, 0.0], color="C2", lw=6, alpha=0.35, solid_capstyle="butt", zorder=1)
    ax.add_patch(Polygon(s.foot, closed=True, color=colours[0], zorder=2))
    for i in (1, 2, 3):
        ax.plot(*s.segments[i].T, color=colours[i], lw=5, solid_capstyle="round", zorder=2)
    for centre, radius, phi in s.arcs:
        ax.plot([centre[0], centre[0] + 1.3 * radius], [centre[1]] * 2, color="0.45", lw=0.8, ls="--", zorder=1)
        ax.add_patch(Arc(centre, 2 * radius, 2 * radius, theta1=0.0, theta2=np.degrees(phi), color="0.25", lw=1.0))
        tip = centre + radius * np.array([np.cos(phi), np.sin(phi)])
        ax.annotate("", tip, tip + 0.02 * radius * np.array([np.sin(phi), -np.cos(phi)]),
                    arrowprops=dict(arrowstyle="-|>", color="0.25", lw=1.0))
    ax.plot(*np.array([s.joints[n] for n in ("ankle", "knee", "hip")]).T, "o", color="k", ms=7, zorder=3)
    ax.plot(*s.centres[1:].T, "o", ms=8, mfc="w", mec="k", mew=1.5, zorder=4)
    ax.plot(*s.centres[0], "o", ms=8, mfc="w", mec="k", mew=1.5, zorder=4)
    ax.plot(*s.com, "X", ms=11, color="C1", mec="k", zorder=5)
    for label in s.labels:
        arrow = dict(arrowstyle="-", color="0.5", lw=0.6) if label.text.startswith(("link", "support", "(x_{cm}")) \
            or "whole" in label.text else None
        ax.annotate(label.text, label.xy, label.text_xy, ha="center", va="center", fontsize=9,
                    arrowprops=arrow, zorder=6)
    length = 0.22 * scale
    for dx, dy, name in ((1, 0, "$x$"), (0, 1, "$y$")):
        ax.add_patch(FancyArrowPatch((left + 0.05 * scale, 0.0), (left + 0.05 * scale + dx * length, dy * length),
                                     arrowstyle="-|>", mutation_scale=12, color="k", lw=1.2, zorder=3))
        ax.annotate(name, (left + 0.05 * scale + dx * length, dy * length), xytext=(4 * dx + 2, 4 * dy),
                    textcoords="offset points", fontsize=11)
    ax.annotate("ground $y = 0$", (right, -0.02 * scale), ha="right", va="top", fontsize=9, color="#8c6d31")
    ax.set_xlim(left, right)
    ax.set_ylim(-0.25 * scale, 1.1 * scale)
    ax.set_aspect("equal")
    ax.grid(False)
    ax.set(xlabel="x (m)", ylabel="y (m)", title=title)
    return fig


def save_schematic(folder, params: Parameters = Parameters()) -> list[Path]:
    """Write ``folder/schematic.png`` and ``.svg`` (deterministic bytes, :func:`biped.reports.figures.save_figure`)."""
    return save_figure(fig_schematic(schematic(params)), folder, "schematic")


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 1:
        print("usage: python -m biped.reports.schematic DIR", file=sys.stderr)
        return 2
    folder = Path(argv[0])
    folder.mkdir(parents=True, exist_ok=True)
    for path in save_schematic(folder):
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
