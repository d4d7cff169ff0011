"""Figures of the MuJoCo validation (notebook 07): plotting only, from :mod:`biped.mujoco.replay` results."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from ..analysis.inverse_dynamics import JOINTS
from ..model.kinematics import foot_outline, joint_points
from .figures import LINK_COLOURS


def draw_posture(ax, q, params, alpha: float = 1.0, lw: float = 1.5) -> None:
    """One posture q (12,) as four bars, the foot at its own angle phi0 (it tips in a fall)."""
    p = {k: v[0] for k, v in joint_points(np.asarray(q).reshape(1, 12), params).items()}
    segments = {"foot": foot_outline(q, params)[0], "shank": np.array([p["ankle"], p["knee"]]),
                "thigh": np.array([p["knee"], p["hip"]]), "torso": np.array([p["hip"], p["head"]])}
    for name, xy in segments.items():
        ax.plot(xy[:, 0], xy[:, 1], color=LINK_COLOURS[name], alpha=alpha, lw=lw, solid_capstyle="round")


def fig_inverse_dynamics(trajectory, ident, title: str):
    """MuJoCo's ``mj_inverse`` minus our Newton-Euler torques (N m) and ground force (N) over the jump."""
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 3.4), constrained_layout=True)
    for k, joint in enumerate(JOINTS):
        a.plot(trajectory.t, ident.torque_error[:, k], label=joint)
    a.set(xlabel="t (s)", ylabel="torque difference (N m)", title="joint torques: MuJoCo - ours")
    b.plot(trajectory.t, ident.grf_error[:, 0], label="R_x")
    b.plot(trajectory.t, ident.grf_error[:, 1], label="R_y")
    b.plot(trajectory.t, ident.ankle_moment, label="moment about the ankle (N m)")
    b.set(xlabel="t (s)", ylabel="difference (N)", title="ground wrench: MuJoCo - ours")
    for ax in (a, b):
        ax.legend(fontsize=8)
        ax.ticklabel_format(axis="y", style="sci", scilimits=(0, 0))
    fig.suptitle(title)
    return fig


def fig_replays(trajectory, runs: dict, title: str):
    """CoM distance from the plan (m, log scale) and the vertical ground force (N) of each replay in
    ``runs`` (label -> Replay) beside the plan's, over the plan's time."""
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 3.6), constrained_layout=True)
    n = len(trajectory.t)
    for label, run in runs.items():
        m = min(n, len(run.t))
        a.semilogy(run.t[:m], np.maximum(np.linalg.norm(run.com[:m] - trajectory.com[:m], axis=1), 1e-9), label=label)
        b.plot(run.t[:m], run.grf[:m, 1], label=f"{label} (MuJoCo)")
    b.plot(trajectory.t, trajectory.grf[:, 1], "k--", lw=1, label="plan (eq. 11)")
    a.axvline(trajectory.t[trajectory.takeoff_index], color="0.6", ls=":")
    b.axvline(trajectory.t[trajectory.takeoff_index], color="0.6", ls=":")
    a.set(xlabel="t (s)", ylabel="|CoM - planned CoM| (m)", title="distance from the plan")
    top = 1.3 * float(np.max(trajectory.grf[:, 1]))  # the touchdown's impact goes off this scale
    b.set(xlabel="t (s)", ylabel="vertical ground force (N)", title="ground force (touchdown impact off scale)",
          xlim=(0, trajectory.t[-1]), ylim=(-0.05 * top, top))
    a.legend(fontsize=8)
    b.legend(fontsize=8)
    fig.suptitle(title)
    return fig


def fig_landing(landing, title: str, interval: float = 0.05):
    """The landing in MuJoCo: stick figures every ``interval`` s from touchdown to the fall (or the end),
    then the vertical ground force (N) and the joint torques (N m) against time since touchdown."""
    run = landing.run
    w = landing.window
    t0 = run.t[w.start]
    fig = plt.figure(figsize=(11, 6.5), constrained_layout=True)
    grid = fig.add_gridspec(2, 2)
    ax = fig.add_subplot(grid[0, :])
    picks = np.unique(np.searchsorted(run.t, np.arange(t0, run.t[w.stop - 1] + 1e-9, interval)))
    picks = picks[picks < w.stop]
    for i, k in enumerate(picks):
        draw_posture(ax, run.q[k], run.params, alpha=0.25 + 0.75 * i / max(len(picks) - 1, 1))
    lo = min(run.q[w, 0].min(), run.com[w, 0].min()) - 0.5
    hi = max(run.q[w, 0].max(), run.com[w, 0].max()) + 0.9
    ax.axhline(0, color="0.3", lw=1)
    ax.set(xlim=(lo, hi), aspect="equal", xlabel="x (m)", ylabel="y (m)",
           title=("falls after {:.2f} s ({})".format(landing.fall_time, landing.record()["fallen_by"])
                  if landing.fall is not None else ("stands" if landing.stands else "does not come to rest")))
    g = fig.add_subplot(grid[1, 0])
    weight = run.params.total_mass * run.params.g
    g.plot(run.t[w] - t0, run.grf[w, 1] / weight)
    g.set(xlabel="time since touchdown (s)", ylabel="vertical ground force / (m g)")
    tq = fig.add_subplot(grid[1, 1])
    for k, joint in enumerate(JOINTS):
        tq.plot(run.t[w] - t0, run.torque[w, k], label=joint)
    tq.set(xlabel="time since touchdown (s)", ylabel="joint torque (N m)")
    tq.legend(fontsize=8)
    fig.suptitle(title)
    return fig
