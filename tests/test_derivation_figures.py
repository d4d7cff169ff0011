"""Notebook 1's figures (biped.reports.derivation_figures): drawn from the numbers they are given."""

import numpy as np

from biped.reports.derivation_figures import fig_conditioning, fig_profiles
from biped.reports.figures import plt, save_figure


def test_profiles_figure_shows_acceleration_and_reaction(tmp_path):
    s = np.linspace(0.0, 1.0, 11)
    fig = fig_profiles(s, {"paper": np.where(s <= 0.9, 2.0, 1.0)})
    a, b = fig.axes
    assert np.allclose(a.lines[0].get_ydata(), np.where(s <= 0.9, 2.0, 1.0))
    assert np.allclose(b.lines[0].get_ydata(), np.where(s <= 0.9, 3.0, 2.0))  # R_y / mg = yddot/g + 1
    png, svg = save_figure(fig, tmp_path, "profiles")
    assert png.stat().st_size > 1000 and svg.stat().st_size > 1000


def test_conditioning_figure_clips_infinite_conditions():
    knee = np.linspace(-1.0, 1.0, 5)
    grid = np.full((3, 4), 1e3)
    grid[1, 2] = np.inf
    fig = fig_conditioning(knee, {"a": np.full(5, 10.0)}, np.arange(4.0), np.arange(3.0), grid, {"p": (1.0, 1.0)}, 1e8)
    image = fig.axes[1].images[0].get_array()
    assert np.isfinite(image).all() and image.max() == 17.0
    plt.close(fig)
