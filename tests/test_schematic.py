"""The robot's schematic (biped.reports.schematic): drawn from Parameters, and docs/ holds what it draws."""

import numpy as np
import pytest

from biped.reports import schematic as sc
from biped.model.kinematics import body_coordinates
from biped.model.parameters import Parameters

from conftest import ROOT


def _texts(s):
    return [label.text for label in s.labels]


def test_labels_come_from_the_parameters():
    default, longer = sc.schematic(), sc.schematic(Parameters(l1=0.62, m3=18.0))
    assert any("$l_1$ = 0.50 m" in t for t in _texts(default))
    assert any("$l_1$ = 0.62 m" in t for t in _texts(longer)) and not any("0.50 m, $m_1$" in t for t in _texts(longer))
    assert any("$m_3$ = 18 kg" in t for t in _texts(longer))
    assert set(_texts(default)) != set(_texts(longer))


@pytest.mark.parametrize("params", [Parameters(), Parameters(l1=0.62, l3=0.4, l0=0.3)])
def test_geometry_is_the_kinematics(params):
    s = sc.schematic(params)
    for i in (1, 2, 3):
        assert np.linalg.norm(np.diff(s.segments[i], axis=0)) == pytest.approx(params.lengths[i])
        assert np.allclose(s.centres[i], s.segments[i].mean(axis=0))  # a uniform bar
    assert np.linalg.norm(np.diff(s.segments[0], axis=0)) == pytest.approx(params.l0)
    assert np.allclose(s.q, body_coordinates(sc.ILLUSTRATIVE_ANGLES, (0.0, 0.0), params)[0])
    assert [phi for _, _, phi in s.arcs] == pytest.approx(list(sc.ILLUSTRATIVE_ANGLES))
    assert s.support == pytest.approx((-params.l0 / 2, params.l0 / 2))
    assert np.allclose(s.com, (s.centres.T @ params.masses) / params.total_mass)


def test_docs_schematic_is_what_make_schematic_draws(tmp_path):
    """docs/schematic.png and .svg are up to date (`make schematic` after changing the drawing)."""
    for path in sc.save_schematic(tmp_path):
        assert path.read_bytes() == (ROOT / "docs" / path.name).read_bytes(), f"docs/{path.name} is stale"


def test_command_line(tmp_path, capsys):
    assert sc.main([]) == 2 and "usage" in capsys.readouterr().err
    assert sc.main([str(tmp_path / "out")]) == 0
    assert (tmp_path / "out" / "schematic.png").stat().st_size > 10_000
