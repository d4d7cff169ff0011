"""tools/compare_reports.py: two report builds compared, products by bytes and recordings by content."""

import sys

import numpy as np
import rerun as rr

from conftest import ROOT

sys.path.insert(0, str(ROOT / "tools"))
import compare_reports  # noqa: E402


def build(folder, value=1.0, points=(0.0, 1.0)):
    """A tiny report build: results.json, one figure, one .npz and one recording."""
    (folder / "figures").mkdir(parents=True)
    (folder / "data").mkdir()
    (folder / "recordings").mkdir()
    (folder / "results.json").write_text('{"runs": {}}\n')
    (folder / "figures" / "a.svg").write_text(f"<svg>{value}</svg>")
    np.save(folder / "data" / "a.npy", np.array([value]))
    recording = rr.RecordingStream("compare-test", recording_id="r", send_properties=False)  # as biped's
    recording.save(str(folder / "recordings" / "a.rrd"))
    recording.send_columns("/points", [rr.TimeColumn("step", sequence=[0, 1])],
                           rr.Points3D.columns(positions=[[p, 0.0, 0.0] for p in points]))
    recording.flush()
    recording.disconnect()


def test_the_same_builds_compare_equal_though_recordings_differ_in_bytes(tmp_path):
    build(tmp_path / "a")
    build(tmp_path / "b")
    assert (tmp_path / "a/recordings/a.rrd").read_bytes() != (tmp_path / "b/recordings/a.rrd").read_bytes()
    assert compare_reports.compare(tmp_path / "a", tmp_path / "b") == []
    assert compare_reports.main([str(tmp_path / "a"), str(tmp_path / "b")]) == 0


def test_a_changed_figure_recording_or_missing_file_is_named(tmp_path):
    build(tmp_path / "a")
    build(tmp_path / "b", value=2.0, points=(0.0, 1.5))
    (tmp_path / "b/figures/extra.png").write_bytes(b"png")
    problems = compare_reports.compare(tmp_path / "a", tmp_path / "b")
    assert {"differs: figures/a.svg", "differs: data/a.npy", "differs: recordings/a.rrd"} <= set(problems)
    assert any(p.endswith("figures/extra.png") and p.startswith("only in") for p in problems)
    assert compare_reports.main([str(tmp_path / "a"), str(tmp_path / "b")]) == 1


def test_a_folder_that_is_not_a_build_is_refused(tmp_path):
    assert compare_reports.main([str(tmp_path), str(tmp_path)]) == 2
