"""The figures' style: the repository's matplotlibrc is the one in force (deterministic SVG ids)."""

import matplotlib

from biped.reports import figures
from biped.sources import ROOT


def test_the_repository_matplotlibrc_is_loaded():
    """A wrong path to matplotlibrc (as after a move of biped/reports/figures.py) would silently leave
    svg.hashsalt unset: random ids in every SVG, different bytes at every build."""
    assert figures.RC_FILE == ROOT / "matplotlibrc" and figures.RC_FILE.is_file()
    salt = [line.split(":", 1)[1].strip() for line in figures.RC_FILE.read_text().splitlines()
            if line.startswith("svg.hashsalt")]
    assert salt and matplotlib.rcParams["svg.hashsalt"] == salt[0]
