"""Figures of the derivation notebook (plotting only; the numbers come from the caller).

The eq. (12) profiles with the ground reaction they imply, and the stance system's condition number over
postures (:mod:`biped.analysis.conditioning`). Saved with :func:`biped.reports.figures.save_figure`.
"""

from __future__ import annotations

import numpy as np

from .figures import plt


def fig_profiles(s, accelerations: dict, title: str = "Eq. (12): the prescribed vertical CoM acceleration"):
    """``s`` (N,) time over Ts; ``accelerations`` profile name -> yddot_cm / g (N,)."""
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 3.6), constrained_layout=True)
    for n, (name, values) in enumerate(accelerations.items()):
        a.plot(s, values, color=f"C{n}", lw=2, label=name)
        b.plot(s, values + 1.0, color=f"C{n}", lw=2, label=name)
        a.annotate(f"{values[-1]:+.0f} g", (s[-1], values[-1]), xytext=(4, 0), textcoords="offset points",
                   va="center", color=f"C{n}")
        b.annotate(f"{values[-1] + 1:.0f} mg", (s[-1], values[-1] + 1), xytext=(4, 0), textcoords="offset points",
                   va="center", color=f"C{n}")
    for ax in (a, b):
        ax.axvline(0.9, color="0.6", ls=":", lw=1)
        ax.set_xlim(0.0, 1.12)
        ax.legend(fontsize=8, loc="lower left")
    a.axhline(-1.0, color="0.6", lw=0.8)
    a.set(xlabel="t / Ts", ylabel="yddot_cm / g", title="CoM vertical acceleration (y up)")
    b.axhline(0.0, color="0.6", lw=0.8)
    b.set(xlabel="t / Ts", ylabel="R_y / (m g)", title="Ground reaction R_y = m (yddot_cm + g), eq. (11)")
    fig.suptitle(title)
    return fig


def fig_conditioning(knee, curves: dict, knee_grid, offset_grid, condition_map, marks: dict, max_condition: float,
                     title: str = "Condition number of the stance system A(q)"):
    """Left: condition against knee flexion, one curve per label. Right: log10 of it over a grid.

    ``knee`` (N,) rad; ``curves`` label -> (N,); ``condition_map`` (len(offset_grid), len(knee_grid));
    ``marks`` label -> (knee, offset) drawn on the map.
    """
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.2), constrained_layout=True)
    for label, values in curves.items():
        a.semilogy(knee, values, lw=1.5, label=label)
    a.axhline(max_condition, color="C3", ls="--", lw=1, label=f"limit {max_condition:.0e} (SingularSystemError)")
    a.axvline(0.0, color="0.6", ls=":", lw=1)
    a.set(xlabel="knee flexion phi2 - phi1 (rad), 0 = straight leg", ylabel="condition number",
          title="Against knee flexion (phi1 of configuration 1)")
    a.legend(fontsize=7)
    extent = (knee_grid[0], knee_grid[-1], offset_grid[0], offset_grid[-1])
    image = b.imshow(np.log10(np.minimum(condition_map, 1e17)), origin="lower", extent=extent, aspect="auto",
                     cmap="magma_r", vmin=1, vmax=9)
    fig.colorbar(image, ax=b, label="log10 condition number")
    for label, (x, y) in marks.items():
        b.plot(x, y, "*", color="C0", ms=12, mec="w")
        b.annotate(label, (x, y), xytext=(6, 4), textcoords="offset points", color="C0", fontsize=8)
    b.set(xlabel="knee flexion phi2 - phi1 (rad)", ylabel="torso against shank phi3 - phi1 (rad)",
          title="Over knee flexion and torso angle")
    b.grid(False)
    fig.suptitle(title)
    return fig
