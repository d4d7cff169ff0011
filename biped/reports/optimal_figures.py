"""Notebook 9's figures: the optimal jump's joint loads against their limits."""

from __future__ import annotations

import matplotlib.pyplot as plt

from ..analysis.checks import joint_speeds
from ..analysis.inverse_dynamics import JOINTS


def fig_limits(trajectory, loads, limits, title: str):
    """Torque (N m), speed (rad/s) and power (W) of each joint over the jump, each over its limit
    (``limits``: a :class:`biped.analysis.checks.CheckLimits`), as fractions: 1 is the limit."""
    r = trajectory
    speed = joint_speeds(r.qd)
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.4), constrained_layout=True, sharey=True)
    for ax, kind, values in zip(axes, ("torque", "speed", "power"), (loads.torque, speed, loads.power)):
        for k, j in enumerate(JOINTS):
            ax.plot(r.t, values[:, k] / getattr(limits, f"{j}_{kind}"), lw=1.2, label=j)
        for y in (-1.0, 1.0):
            ax.axhline(y, color="0.3", lw=0.8, ls="--")
        for k in (r.takeoff_index, r.touchdown_index):
            ax.axvline(r.t[k], color="0.6", lw=0.8, ls=":")
        ax.set_xlabel("t (s)")
        ax.set_title(f"{kind} / limit")
    axes[0].set_ylabel("fraction of the limit")
    axes[0].legend(loc="lower left", fontsize=8)
    fig.suptitle(title)
    return fig


def fig_ground_force(trajectory, weight: float, landing_limit: float, title: str):
    """The ground force (R_x, R_y) in weights m g over the jump, the limit on R_y (``max_grf``, judged
    on its 5 ms mean) dashed."""
    r = trajectory
    fig, ax = plt.subplots(figsize=(8, 3.2), constrained_layout=True)
    ax.plot(r.t, r.grf[:, 1] / weight, label="R_y / m g")
    ax.plot(r.t, r.grf[:, 0] / weight, label="R_x / m g")
    ax.axhline(landing_limit, color="0.3", lw=0.8, ls="--", label="limit on R_y (5 ms mean)")
    for k in (r.takeoff_index, r.touchdown_index):
        ax.axvline(r.t[k], color="0.6", lw=0.8, ls=":")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("force (m g)")
    ax.legend(fontsize=8)
    ax.set_title(title)
    return fig

