"""The reports' figures, drawn from trajectories that were computed elsewhere (plotting only).

Each ``fig_*`` function takes computed data and returns a matplotlib Figure; :func:`save_figure` writes
it as PNG and SVG with the repository's ``matplotlibrc`` and no metadata, so that two builds give the same
bytes. Names follow the paper's figures: Fig. 2 CoM trajectories, Fig. 3 support-phase stick figures,
Figs. 4-5 the whole jump.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

from ..sources import ROOT

matplotlib.use("Agg")
RC_FILE = ROOT / "matplotlibrc"  # the repository's, for deterministic bytes
if RC_FILE.exists():
    matplotlib.rc_file(RC_FILE)

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..io.files import write_atomically  # noqa: E402
from ..model.kinematics import X, foot_outline, joint_points, support_polygon  # noqa: E402

LINK_COLOURS = {"foot": "#4d4d4d", "shank": "#1f77b4", "thigh": "#2ca02c", "torso": "#d62728"}

#: One colour per outcome of a jump, the same in every map, legend and page (the batched engine's
#: failures, then the first physical check a jump fails, as notebook 5 names them).
CAUSE_COLOURS = {
    "feasible": "#ffffff",
    "singular-stance": "#7f7f7f",
    "non-finite-stance": "#17becf",
    "unreachable-stance": "#bcbd22",
    "unresolved": "#9467bd",
    "no-flight": "#8c564b",
    "singular-flight": "#393b79",
    "non-finite-flight": "#637939",
    "check: unilateral_contact": "#e377c2",
    "check: friction_ok": "#ff7f0e",
    "check: zmp_inside_support": "#843c39",
    "check: above_ground": "#1f77b4",
    "check: joint_limits_ok": "#d62728",
}

#: Area of Figs. 4 and 5, m (x_min, x_max, y_min, y_max): both jumps at one scale.
JUMP_EXTENT = (-0.8, 2.1, -0.25, 1.9)


def cause_colour(cause: str) -> str:
    """The colour of an outcome (:data:`CAUSE_COLOURS`); an unknown cause raises, so no map invents one."""
    try:
        return CAUSE_COLOURS[cause or "feasible"]
    except KeyError:
        raise ValueError(f"cause {cause!r} has no colour in biped.reports.figures.CAUSE_COLOURS") from None


def save_figure(fig, folder, stem: str) -> list[Path]:
    """Write ``folder/stem.png`` and ``folder/stem.svg`` (deterministic bytes), close the figure."""
    folder = Path(folder)
    paths = []
    for suffix, metadata in ((".png", {"Software": None}), (".svg", {"Date": None, "Creator": None})):
        path = folder / f"{stem}{suffix}"
        write_atomically(path, lambda p, s=suffix, m=metadata: fig.savefig(p, format=s[1:], metadata=m))
        paths.append(path)
    plt.close(fig)
    return paths


def draw_stick(ax, q, params, alpha: float = 1.0, lw: float = 2.0, colours=LINK_COLOURS) -> None:
    """One posture q (12,) as four bars: foot, shank, thigh, torso."""
    q = np.asarray(q).reshape(1, 12)
    p = {k: v[0] for k, v in joint_points(q, params).items()}
    segments = {"foot": foot_outline(q, params)[0], "shank": np.array([p["ankle"], p["knee"]]),
                "thigh": np.array([p["knee"], p["hip"]]), "torso": np.array([p["hip"], p["head"]])}
    for name, xy in segments.items():
        ax.plot(xy[:, 0], xy[:, 1], color=colours[name], alpha=alpha, lw=lw, solid_capstyle="round")
    ax.plot(*np.array([p["knee"], p["hip"]]).T, "o", color="k", ms=2.5 * lw / 2, alpha=alpha)


def draw_ground(ax, x0: float, x1: float) -> None:
    """The ground, y = 0, from x0 to x1 (m), with a band below it."""
    ax.axhline(0.0, color="#8c6d31", lw=1.5)
    ax.fill_between([x0, x1], [-0.05, -0.05], [0, 0], color="#8c6d31", alpha=0.2, lw=0)


def legend_links(ax) -> None:
    """A legend of the four links' colours in the upper left of ``ax``."""
    for name, colour in LINK_COLOURS.items():
        ax.plot([], [], color=colour, lw=2, label=name)
    ax.legend(loc="upper left", fontsize=8)


def fig_com_trajectory(trajectory, title: str):
    """Fig. 2: the CoM in the support phase, its path in the sagittal plane and x, y against time."""
    r, s = trajectory, trajectory.stance
    fig, (a, b) = plt.subplots(1, 2, figsize=(9, 3.6), constrained_layout=True)
    a.plot(r.com[s, 0], r.com[s, 1], color="k")
    a.plot(*r.com[0], "o", color="C0", label="start (rest)")
    a.plot(*r.com[r.takeoff_index], "s", color="C3", label="takeoff")
    a.set(xlabel="x_cm (m)", ylabel="y_cm (m)", title="CoM path, support phase")
    a.set_aspect("equal", adjustable="datalim")
    a.legend(fontsize=8)
    b.plot(r.t[s], r.com[s, 0], label="x_cm")
    b.plot(r.t[s], r.com[s, 1], label="y_cm")
    b.axvline(0.9 * r.params.Ts, color="0.6", ls=":", lw=1)
    b.set(xlabel="t (s)", ylabel="m", title="CoM against time")
    b.legend(fontsize=8)
    fig.suptitle(title)
    return fig


def fig_support_sticks(trajectory, title: str, count: int = 8):
    """Fig. 3: stick figures of the support phase, evenly spaced in time, darker as time goes on."""
    r = trajectory
    idx = np.linspace(0, r.takeoff_index, count).round().astype(int)
    fig, ax = plt.subplots(figsize=(5, 5), constrained_layout=True)
    for n, k in enumerate(idx):
        draw_stick(ax, r.q[k], r.params, alpha=0.25 + 0.75 * n / (count - 1))
    ax.plot(r.com[: r.takeoff_index + 1, 0], r.com[: r.takeoff_index + 1, 1], "k--", lw=1, label="CoM path")
    draw_ground(ax, -0.6, 0.8)
    legend_links(ax)
    ax.set(xlabel="x (m)", ylabel="y (m)", title=title)
    ax.set_aspect("equal")
    return fig


def fig_stance_quantities(trajectory, title: str):
    """ZMP (eq. 14), centroidal angular momentum (eq. 13) and ground reaction force (eq. 11) in stance."""
    r, s = trajectory, trajectory.stance
    mg = r.params.total_mass * r.params.g
    fig, (a, b, c) = plt.subplots(1, 3, figsize=(12, 3.4), constrained_layout=True)
    a.plot(r.t[r.zmp_mask], r.zmp * 1e3)
    back, front = support_polygon(r.params)  # the sole's ends about its centre
    a.axhspan(back * 1e3, front * 1e3, color="C2", alpha=0.1, label="support polygon")
    a.set(xlabel="t (s)", ylabel="ZMP x (mm)", title="ZMP (eq. 14)")
    a.set_ylim(back * 1.2e3, front * 1.2e3)
    a.legend(fontsize=8)
    b.plot(r.t[s], r.angular_momentum[s])
    b.set(xlabel="t (s)", ylabel="H_cm (kg m^2/s)", title="Centroidal angular momentum")
    b.ticklabel_format(axis="y", style="sci", scilimits=(0, 0))
    c.plot(r.t[s], r.grf[s, 0] / mg, label="R_x / mg")
    c.plot(r.t[s], r.grf[s, 1] / mg, label="R_y / mg")
    c.set(xlabel="t (s)", ylabel="force / weight", title="Ground reaction force (eq. 11)")
    c.legend(fontsize=8)
    fig.suptitle(title)
    return fig


def fig_jump_sticks(trajectory, title: str, count: int = 9, extent=JUMP_EXTENT):
    """Figs. 4-5: stick figures of the whole jump, the CoM and foot paths, the foot's travel marked.

    ``extent`` (x_min, x_max, y_min, y_max), m, fixes the axes so that jumps compare at one scale
    (None: fitted to this jump).
    """
    r = trajectory
    idx = np.unique(np.concatenate([np.linspace(0, r.takeoff_index, 4), np.linspace(r.takeoff_index, len(r.t) - 1, count)]).round().astype(int))
    fig, ax = plt.subplots(figsize=(9, 4.6), constrained_layout=True)
    for n, k in enumerate(idx):
        draw_stick(ax, r.q[k], r.params, alpha=0.3 + 0.7 * n / (len(idx) - 1), lw=1.6)
    ax.plot(r.com[:, 0], r.com[:, 1], "k--", lw=1, label="CoM path")
    ax.plot(r.foot[:, 0], r.foot[:, 1], ":", color="0.3", lw=1, label="foot path")
    if extent is None:
        xmin, xmax = float(np.min(r.q[:, X])) - 0.5, float(np.max(r.q[:, X])) + 0.5
    else:
        xmin, xmax = extent[:2]
    draw_ground(ax, xmin, xmax)
    start, end = float(r.foot[0, 0]), float(r.foot[-1, 0])
    y = -0.15
    ax.annotate("", (end, y), (start, y), arrowprops={"arrowstyle": "<->", "color": "C1", "lw": 1.5})
    ax.plot([start, start], [y, 0], color="C1", lw=0.8)
    ax.plot([end, end], [y, 0], color="C1", lw=0.8)
    ax.text((start + end) / 2, y - 0.02, f"foot travel {end - start:.3f} m", color="C1", ha="center", va="top",
            fontsize=9)
    legend_links(ax)
    ax.set(xlabel="x (m)", ylabel="y (m)", title=title)
    ax.set_aspect("equal")
    if extent is not None:
        ax.set_xlim(*extent[:2])
        ax.set_ylim(*extent[2:])
    return fig


def fig_paths(trajectory, title: str):
    """Foot and CoM paths of the whole jump, and their heights against time."""
    r = trajectory
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 3.6), constrained_layout=True)
    a.plot(r.com[:, 0], r.com[:, 1], label="CoM")
    a.plot(r.foot[:, 0], r.foot[:, 1], label="foot")
    a.plot(*r.foot[-1], "v", color="C1", label="landing")
    a.set(xlabel="x (m)", ylabel="y (m)", title="Paths")
    a.legend(fontsize=8)
    b.plot(r.t, r.com[:, 1], label="y_cm")
    b.plot(r.t, r.foot[:, 1], label="y_foot")
    b.axvline(r.t[r.takeoff_index], color="0.6", ls=":", lw=1)
    b.set(xlabel="t (s)", ylabel="height (m)", title="Heights (takeoff dotted)")
    b.legend(fontsize=8)
    fig.suptitle(title)
    return fig


def fig_gap(trajectory, title: str):
    """The flight's CoM-to-ankle gap: the planned polynomials (eqs. 19-20) and the simulated gap."""
    r = trajectory
    k, tau = r.takeoff_index, r.tau
    measured = r.com[k:k + len(tau)] - r.foot[k:k + len(tau)]  # the flight samples (a landing phase follows)
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 3.4), constrained_layout=True)
    for ax, column, poly, label in ((a, 0, r.gap.x, "d_x (quartic)"), (b, 1, r.gap.y, "d_y (quintic)")):
        ax.plot(tau, poly(tau), color="0.7", lw=4, label="planned")
        ax.plot(tau, measured[:, column], color="C3", lw=1.2, label="simulated")
        ax.axvline(r.flight_time / 2, color="0.6", ls=":", lw=1)
        ax.set(xlabel="tau = t - Ts (s)", ylabel="m", title=label)
        ax.legend(fontsize=8)
    fig.suptitle(title)
    return fig


def fig_jacobian_sparsity(matrix, row_labels, column_labels, title: str):
    """Which coordinates each constraint row involves (a filled square: a non-zero entry)."""
    nonzero = np.array([[0.0 if e == 0 else 1.0 for e in row] for row in matrix.tolist()])
    fig, ax = plt.subplots(figsize=(6, 0.35 * len(row_labels) + 1.2), constrained_layout=True)
    ax.imshow(nonzero, cmap="Greys", vmin=0, vmax=1.3, aspect="equal")
    ax.set_xticks(range(len(column_labels)), column_labels, rotation=90, fontsize=8)
    ax.set_yticks(range(len(row_labels)), row_labels, fontsize=8)
    ax.grid(False)
    ax.set_title(title)
    return fig


def fig_sensitivity(names, elasticities: dict, title: str):
    """Bar chart: relative change of each outcome per relative change of each parameter."""
    outcomes = list(elasticities)
    fig, ax = plt.subplots(figsize=(9, 3.6), constrained_layout=True)
    width = 0.8 / len(outcomes)
    x = np.arange(len(names))
    for n, outcome in enumerate(outcomes):
        ax.bar(x + (n - (len(outcomes) - 1) / 2) * width, elasticities[outcome], width, label=outcome)
    ax.axhline(0, color="k", lw=0.8)
    ax.set_xticks(x, names)
    ax.set(ylabel="d ln(outcome) / d ln(parameter)", title=title)
    ax.legend(fontsize=8)
    return fig


def fig_joint_loads(trajectory, loads, title: str):
    """Joint torques and powers (inverse dynamics) over the jump; takeoff dotted."""
    r = trajectory
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 3.6), constrained_layout=True)
    for k, name in enumerate(("ankle", "knee", "hip")):
        a.plot(r.t, loads.torque[:, k], label=name)
        b.plot(r.t, loads.power[:, k] / 1e3, label=name)
    for ax in (a, b):
        ax.axvline(r.t[r.takeoff_index], color="0.6", ls=":", lw=1)
        ax.legend(fontsize=8)
    a.set(xlabel="t (s)", ylabel="torque (N m)", title="Joint torques (link below on link above)")
    b.set(xlabel="t (s)", ylabel="power (kW)", title="Joint power")
    fig.suptitle(title)
    return fig


def fig_jump_maps(x, y, maps: dict, feasible, marks: dict, xlabel: str, ylabel: str, title: str, causes=None):
    """Heat maps of outcomes over a grid; infeasible cells in their cause's colour (or grey), the paper's
    points marked.

    ``x`` (nx,), ``y`` (ny,) grid axes; ``maps`` name -> (ny, nx) values; ``feasible`` (ny, nx) bool;
    ``marks`` label -> (x, y); ``causes`` (ny, nx) str, optional: why each cell fails
    (:data:`CAUSE_COLOURS`).
    """
    from matplotlib.colors import to_rgba

    fig, axes = plt.subplots(1, len(maps), figsize=(5.2 * len(maps), 4.2), constrained_layout=True, squeeze=False)
    extent = (x[0], x[-1], y[0], y[-1])
    if causes is None:
        background = np.where(feasible[..., None], 0.0, np.array(to_rgba("0.75")))
    else:
        background = np.array([[to_rgba(cause_colour(c)) for c in row] for row in np.asarray(causes)])
    for ax, (name, values) in zip(axes[0], maps.items()):
        ax.imshow(background, origin="lower", extent=extent, aspect="auto", interpolation="nearest")
        image = ax.imshow(np.where(feasible, values, np.nan), origin="lower", extent=extent, aspect="auto",
                          cmap="viridis", interpolation="nearest")
        fig.colorbar(image, ax=ax, label=name)
        for label, (px, py) in marks.items():
            ax.plot(px, py, "r*", ms=12, mec="w")
            ax.annotate(label, (px, py), xytext=(5, 5), textcoords="offset points", color="r", fontsize=8)
        ax.set(xlabel=xlabel, ylabel=ylabel, title=name)
        ax.grid(False)
    fig.suptitle(title + (" (infeasible: coloured by cause, as in the map of causes)" if causes is not None
                          else " (grey: infeasible)"))
    return fig


def fig_failure_causes(x, y, cause_index, causes, xlabel: str, ylabel: str, title: str):
    """Which cause makes each grid cell infeasible (0 = feasible), as a categorical map.

    ``causes`` names the values of ``cause_index`` in order (``causes[0]`` is "feasible"); each is drawn
    in its colour of :data:`CAUSE_COLOURS`.
    """
    from matplotlib.colors import ListedColormap

    colours = [cause_colour(c) for c in causes]
    fig, ax = plt.subplots(figsize=(6.5, 4.2), constrained_layout=True)
    ax.imshow(cause_index, origin="lower", extent=(x[0], x[-1], y[0], y[-1]), aspect="auto",
              cmap=ListedColormap(colours), vmin=-0.5, vmax=len(causes) - 0.5, interpolation="nearest")
    for k, cause in enumerate(causes):
        ax.plot([], [], "s", color=colours[k], mec="0.5", label=cause)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax.set(xlabel=xlabel, ylabel=ylabel, title=title)
    ax.grid(False)
    return fig


def fig_obstacle_jump(trajectory, D: float, H: float, title: str, count: int = 9):
    """The solved jump over a wall of height H at x = D/2, landing at D."""
    fig = fig_jump_sticks(trajectory, title, count, extent=None)
    ax = fig.axes[0]
    ax.add_patch(plt.Rectangle((D / 2 - 0.02, 0.0), 0.04, H, color="#8c6d31", alpha=0.8, label="obstacle"))
    ax.axvline(D, color="C1", ls="--", lw=1, label="target D")
    ax.legend(loc="upper left", fontsize=8)
    return fig
