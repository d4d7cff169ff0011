"""Notebook 10's figures: the lumped H1 against its MJCF, and the 3D replay's planar view against the plan.

Plotting only: every number comes from the caller (the lumped body's postures, MuJoCo's bodies and CoMs, a
replay's planar view), in m and rad.
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from ..model.kinematics import X, Y, centre_of_mass
from .figures import LINK_COLOURS, draw_ground, draw_stick, legend_links

#: The links in MODEL.md's order, as :data:`biped.reports.figures.LINK_COLOURS` names them.
LINKS = ("foot", "shank", "thigh", "torso")


def fig_lumped_body(postures: dict, params, bodies: dict, mujoco_com: dict, title: str):
    """One panel per posture: the four lumped links (``postures``: name -> q (12,), body coordinates with
    each link's true CoM), each link's CoM as a disc of area in proportion to its mass, the whole-body CoM
    of the lumped model (white disc) and MuJoCo's ``subtree_com`` (``mujoco_com``: name -> (x, z), a black
    cross), and MuJoCo's bodies' origins projected on the sagittal plane (``bodies``: name -> (n, 2), grey
    dots)."""
    fig, axes = plt.subplots(1, len(postures), figsize=(4.2 * len(postures), 5.2), constrained_layout=True,
                             squeeze=False)
    masses = np.array([params.m0, params.m1, params.m2, params.m3])
    for ax, (name, q) in zip(axes[0], postures.items()):
        q = np.asarray(q, dtype=float)
        draw_stick(ax, q, params, lw=3.0)
        ax.plot(*np.asarray(bodies[name]).T, ".", color="0.55", ms=4, label="MJCF bodies' origins")
        for i, link in enumerate(LINKS):
            ax.scatter(q[X[i]], q[Y[i]], s=12 * masses[i], color=LINK_COLOURS[link], edgecolor="k", lw=0.6,
                       zorder=3)
        com = centre_of_mass(q, params)[0]
        ax.scatter(*com, s=120, color="white", edgecolor="k", lw=1.5, zorder=4, label="lumped CoM")
        ax.plot(*mujoco_com[name], "x", color="k", ms=10, mew=2, zorder=5, label="MuJoCo's subtree_com")
        low = min(float(np.min(np.asarray(bodies[name])[:, 0])), com[0]) - 0.25
        draw_ground(ax, low, low + 1.0)
        ax.set_xlim(low, low + 1.0)
        ax.set_ylim(-0.08, 1.9)
        ax.set_aspect("equal")
        ax.set(xlabel="x (m)", title=name)
    axes[0, 0].set_ylabel("height (m)")
    legend_links(axes[0, 0])
    axes[0, -1].legend(loc="upper right", fontsize=8)
    fig.suptitle(title)
    return fig


def fig_replay_3d(plan, replay_t, replay_q, params, times, title: str, pelvis=None):
    """Left: the plan's postures (``plan``: a Trajectory; faint) and the 3D robot's planar view (``replay_q``
    (M, 12) at ``replay_t`` (M,) s, from MuJoCo) at ``times`` (s, on the plan's clock). Right, when
    ``pelvis`` (M, 6: x, y, z, roll, pitch, yaw) is given: the pelvis's height (m), its pitch and its tilt
    (rad, its z axis from the vertical, arccos(cos roll cos pitch): it does not wrap as roll and yaw do once
    the pitch passes pi/2) over time, the plan's takeoff and touchdown dotted."""
    panels = 2 if pelvis is not None else 1
    fig, axes = plt.subplots(1, panels, figsize=(6.5 * panels, 4.6), constrained_layout=True, squeeze=False)
    ax = axes[0, 0]
    for k, time in enumerate(times):
        i = int(np.clip(np.searchsorted(plan.t, time), 0, len(plan.t) - 1))
        j = int(np.clip(np.searchsorted(replay_t, time), 0, len(replay_t) - 1))
        draw_stick(ax, plan.q[i], params, alpha=0.25, lw=2.0)
        draw_stick(ax, replay_q[j], params, alpha=0.4 + 0.6 * k / max(len(times) - 1, 1), lw=2.0)
    xs = np.concatenate([plan.q[:, X].ravel(), replay_q[:, X].ravel()])
    draw_ground(ax, float(xs.min()) - 0.4, float(xs.max()) + 0.4)
    ax.set_aspect("equal")
    ax.set(xlabel="x (m)", ylabel="height (m)", title="the plan (faint) and the 3D H1's planar view")
    legend_links(ax)
    if pelvis is not None:
        b = axes[0, 1]
        b.plot(replay_t, pelvis[:, 2], color="k", label="pelvis height (m)")
        tilt = np.arccos(np.clip(np.cos(pelvis[:, 3]) * np.cos(pelvis[:, 4]), -1.0, 1.0))  # its z from vertical
        b.plot(replay_t, pelvis[:, 4], color="C1", lw=1.2, label="pelvis pitch (rad)")
        b.plot(replay_t, tilt, color="C0", lw=1.2, label="pelvis tilt from upright (rad)")
        for k in (plan.takeoff_index, plan.touchdown_index):
            b.axvline(plan.t[k], color="0.6", lw=0.8, ls=":")
        b.set(xlabel="t (s, the plan's clock)", title="the pelvis in MuJoCo")
        b.legend(fontsize=8)
    fig.suptitle(title)
    return fig
