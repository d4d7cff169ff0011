"""Notebook 8's figures: the envelope of safe jumps (:func:`biped.analysis.design.envelope`)."""

from __future__ import annotations

from .figures import plt


def fig_envelope(env: dict, title: str):
    """Two panels: the farthest safe foot travel (m) against the height of a wall half way (m), and
    against the actuator budget (torques and powers times a factor of the
    preset's, ``paper_scale`` by default); 0 where none is safe."""
    fig, (a, b) = plt.subplots(1, 2, figsize=(9, 3.6), sharey=True)
    a.plot(env["heights"], env["travel_by_height"], "o-")
    a.set_xlabel("wall height half way (m)")
    a.set_ylabel("farthest safe foot travel (m)")
    b.plot(env["factors"], env["travel_by_factor"], "s-", color="C1")
    b.set_xlabel("actuator budget (x the preset's torques and powers)")
    for ax in (a, b):
        ax.axhline(1.0, color="0.6", lw=0.8, ls="--")
        ax.grid(True, alpha=0.3)
    fig.suptitle(title)
    fig.tight_layout()
    return fig
