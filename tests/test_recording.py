"""The Rerun recording of a jump, read back with Rerun's own reader and tools, and seen in its web viewer."""

import os
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pyarrow as pa
import pytest
from rerun.chunk import RrdReader

from biped.reports import recording
from biped.cli.main import main
from biped.analysis.checks import joint_flexion
from biped.analysis.inverse_dynamics import joint_loads
from biped.model.kinematics import PHI, X, Y, lowest_point_height
from biped.reports.recording import APPLICATION_ID, LINK_COLORS, LINKS, write_recording

from browser import chromium, keep_artifact, open_page, stop_group
from conftest import jump

RERUN = str(Path(sys.executable).with_name("rerun"))
CASES = ["config1-paper", "config2-zero-force"]  # zero-force: the ZMP is undefined at takeoff


@pytest.fixture(scope="module", params=CASES)
def recorded(request, tmp_path_factory):
    """(trajectory, path of its .rrd, reader)."""
    trajectory = jump(request.param)
    path = write_recording(trajectory, tmp_path_factory.mktemp("rrd") / f"{request.param}.rrd")
    return trajectory, path, RrdReader(path)


def temporal(reader, entity):
    """The temporal rows of ``entity``, sorted by step: {"step": (n,), "time": (n,) ns, component: list}."""
    chunks = reader.stream().filter(content=entity, is_static=False).to_chunks()
    assert chunks, f"{entity}: no temporal data"
    columns = {}
    for chunk in chunks:
        assert chunk.entity_path == entity
        batch = chunk.to_record_batch()
        for name in batch.schema.names:
            if name in ("step", "time"):
                values = batch.column(name).cast(pa.int64()).to_numpy()
            elif name != "rerun.controls.RowId":
                values = batch.column(name).to_pylist()
            else:
                continue
            columns.setdefault(name, []).extend(values)
    order = np.argsort(columns["step"], kind="stable")
    return {name: np.asarray(values)[order] if name in ("step", "time") else [values[i] for i in order]
            for name, values in columns.items()}


def static(reader, entity):
    """The static components of ``entity``: {component: value of its one row}."""
    chunks = reader.stream().filter(content=entity, is_static=True).to_chunks()
    values = {}
    for chunk in chunks:
        batch = chunk.to_record_batch()
        for name in batch.schema.names:
            if name != "rerun.controls.RowId":
                values[name] = batch.column(name).to_pylist()[-1]
    return values


def nanoseconds(t):
    return np.round(np.asarray(t) * 1e9).astype(np.int64)


# -- contents -------------------------------------------------------------------------------------------
def test_ids_are_fixed_and_meaningful(recorded):
    trajectory, path, reader = recorded
    (store,) = reader.recordings()
    assert store.application_id == APPLICATION_ID == "biped_jump"
    assert store.recording_id == path.stem


def test_each_link_has_one_row_per_step_on_both_timelines(recorded):
    trajectory, _, reader = recorded
    n = len(trajectory.t)
    for link in LINKS:
        rows = temporal(reader, f"/biped/{link}")
        assert np.array_equal(rows["step"], np.arange(n))
        assert np.abs(rows["time"] - nanoseconds(trajectory.t)).max() <= 1


def test_link_poses_equal_q_to_float32(recorded):
    trajectory, _, reader = recorded
    q = np.asarray(trajectory.q)
    for i, link in enumerate(LINKS):
        rows = temporal(reader, f"/biped/{link}")
        translation = np.array([r[0] for r in rows["Transform3D:translation"]])
        rotation = [r[0] for r in rows["Transform3D:rotation_axis_angle"]]
        np.testing.assert_array_equal(translation[:, 0], q[:, X[i]].astype(np.float32))
        np.testing.assert_array_equal(translation[:, 1], q[:, Y[i]].astype(np.float32))
        assert not translation[:, 2].any()
        assert all(r["axis"] == [0.0, 0.0, 1.0] for r in rotation)
        np.testing.assert_array_equal(np.array([r["angle"] for r in rotation], dtype=np.float32),
                                      q[:, PHI[i]].astype(np.float32))


def test_each_link_has_static_geometry_of_its_length(recorded):
    trajectory, _, reader = recorded
    for link, length in zip(LINKS, trajectory.params.lengths):
        box = static(reader, f"/biped/{link}")
        (half,) = box["Boxes3D:half_sizes"]
        assert half[0] == pytest.approx(length / 2)
        assert box["Boxes3D:colors"] is not None


def test_joints_com_and_planned_foot_path(recorded):
    trajectory, _, reader = recorded
    joints = temporal(reader, "/biped/joints")
    got = np.array(joints["Points3D:positions"])  # (N, 4, 3)
    for k, name in enumerate(recording.JOINTS):
        np.testing.assert_allclose(got[:, k, :2], trajectory.joints[name], rtol=0, atol=1e-6)
    com = np.array([r[0] for r in temporal(reader, "/biped/com")["Points3D:positions"]])
    np.testing.assert_allclose(com[:, :2], trajectory.com, rtol=0, atol=1e-6)
    plan = temporal(reader, "/biped/planned_foot_path")
    assert list(plan["step"]) == [trajectory.takeoff_index]
    (strip,) = plan["LineStrips3D:strips"][0]
    # the plan is the foot's own flight path (eqs. 15-20 hold to 1e-9 in the simulation)
    np.testing.assert_allclose(np.array(strip)[:, :2], trajectory.foot[trajectory.takeoff_index:], atol=1e-6)


def test_zmp_and_support_polygon_only_in_stance(recorded):
    trajectory, _, reader = recorded
    zmp_steps = np.flatnonzero(trajectory.zmp_mask)
    end = zmp_steps[-1] + 1
    zmp = temporal(reader, "/biped/zmp")
    assert np.array_equal(zmp["step"], np.append(zmp_steps, end))
    assert all(len(points) == 1 for points in zmp["Points3D:positions"][:-1])
    assert zmp["Points3D:positions"][-1] == []  # cleared after the stance
    polygon = temporal(reader, "/biped/support_polygon")
    assert list(polygon["step"]) == [0, end]
    (strip,) = polygon["LineStrips3D:strips"][0]
    assert {x for x, _, _ in strip} == {np.float32(-trajectory.params.l0 / 2), np.float32(trajectory.params.l0 / 2)}
    assert polygon["LineStrips3D:strips"][1] == []


def test_time_series_equal_the_derived_quantities(recorded):
    trajectory, _, reader = recorded
    every = np.arange(len(trajectory.t))
    q = np.asarray(trajectory.q)
    expected = {
        "/plots/com/x": (every, trajectory.com[:, 0]),
        "/plots/com/y": (every, trajectory.com[:, 1]),
        "/plots/zmp/x": (np.flatnonzero(trajectory.zmp_mask), trajectory.zmp),
        "/plots/angular_momentum": (every, trajectory.angular_momentum),
        "/plots/grf/x": (every, trajectory.grf[:, 0]),
        "/plots/grf/y": (every, trajectory.grf[:, 1]),
        "/plots/joint_angles/phi1": (every, q[:, PHI[1]]),
        "/plots/joint_angles/phi2": (every, q[:, PHI[2]]),
        "/plots/joint_angles/phi3": (every, q[:, PHI[3]]),
        "/plots/phase": (every, trajectory.phase),
        "/plots/checks/knee_flexion": (every, joint_flexion(q)[:, 0]),
        "/plots/checks/hip_flexion": (every, joint_flexion(q)[:, 1]),
        "/plots/checks/lowest_point": (every, lowest_point_height(q, trajectory.params)),
        "/plots/torque/ankle": (every, joint_loads(trajectory).torque[:, 0]),
        "/plots/torque/knee": (every, joint_loads(trajectory).torque[:, 1]),
        "/plots/torque/hip": (every, joint_loads(trajectory).torque[:, 2]),
    }
    loaded = np.flatnonzero(trajectory.stance & (trajectory.grf[:, 1] > 1e-6 * trajectory.params.total_mass
                                                 * trajectory.params.g))
    expected["/plots/checks/required_friction"] = (loaded, np.abs(trajectory.grf[loaded, 0]) / trajectory.grf[loaded, 1])
    assert set(expected) == set(recording.SERIES)
    for entity, (steps, values) in expected.items():
        rows = temporal(reader, entity)
        assert np.array_equal(rows["step"], steps), entity
        assert np.abs(rows["time"] - nanoseconds(trajectory.t[steps])).max() <= 1
        np.testing.assert_array_equal(np.array([r[0] for r in rows["Scalars:scalars"]]), values, err_msg=entity)
        style = static(reader, entity)  # styled once, statically
        assert style["SeriesLines:names"] == [recording.SERIES[entity][0]]


def test_text_at_takeoff_and_landing(recorded):
    trajectory, _, reader = recorded
    events = temporal(reader, "/events")
    assert list(events["step"]) == [trajectory.takeoff_index, len(trajectory.t) - 1]
    takeoff, landing = (text[0] for text in events["TextLog:text"])
    assert takeoff.startswith("takeoff") and landing.startswith("landing")


def test_stroboscopic_figures_include_takeoff_and_landing(recorded):
    trajectory, _, reader = recorded
    strobe = temporal(reader, "/strobe")
    assert {trajectory.takeoff_index, len(trajectory.t) - 1} <= set(strobe["step"])
    assert all(len(figure) == 4 for figure in strobe["LineStrips3D:strips"])


def test_no_wall_clock_data(recorded):
    _, _, reader = recorded
    for chunk in reader.stream().to_chunks():
        assert set(chunk.timeline_names) <= {"step", "time"}, chunk.entity_path
    properties = static(reader, "/__properties")
    assert not any("start_time" in name for name in properties)


def test_blueprint_is_embedded(recorded):
    _, _, reader = recorded
    (blueprint,) = reader.blueprints()
    assert blueprint.application_id == APPLICATION_ID
    classes, names = [], []
    for chunk in reader.stream(store=blueprint).to_chunks():
        batch = chunk.to_record_batch()
        if "ViewBlueprint:class_identifier" in batch.schema.names:
            classes += [v[0] for v in batch.column("ViewBlueprint:class_identifier").to_pylist()]
            names += [v[0] for v in batch.column("ViewBlueprint:display_name").to_pylist()]
    assert classes.count("3D") == 2 and classes.count("TimeSeries") >= 4
    assert {"robot", "stick figures (Figs. 3-5)"} <= set(names)


# -- the file -------------------------------------------------------------------------------------------
def test_rerun_verifies_the_file(recorded, rerun_env):
    _, path, _ = recorded
    result = subprocess.run([RERUN, "rrd", "verify", str(path)], env=rerun_env, capture_output=True, text=True,
                            timeout=120)
    assert result.returncode == 0, result.stderr


def test_two_recordings_of_the_same_jump_compare_equal(tmp_path, rerun_env):
    trajectory = jump("config1-paper")
    first = write_recording(trajectory, tmp_path / "a" / "config1.rrd")
    second = write_recording(trajectory, tmp_path / "b" / "config1.rrd")
    result = subprocess.run([RERUN, "rrd", "compare", str(first), str(second)], env=rerun_env,
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stdout + result.stderr


def test_a_failed_write_leaves_the_old_file_and_no_partial_one(tmp_path, monkeypatch):
    trajectory = jump("config1-paper")
    path = write_recording(trajectory, tmp_path / "config1.rrd")
    before = path.read_bytes()

    def fail(*args, **kwargs):
        raise RuntimeError("disk full")

    monkeypatch.setattr(recording, "log_jump", fail)
    with pytest.raises(RuntimeError, match="disk full"):
        write_recording(trajectory, path)
    assert path.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["config1.rrd"]


def test_cli_output_includes_the_recording(tmp_path, capsys):
    assert main(["jump", "--config", "2", "--output", str(tmp_path)]) == 0
    assert ".rrd" in capsys.readouterr().out
    reader = RrdReader(tmp_path / "config2.rrd")
    assert reader.recordings()[0].recording_id == "config2"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["config2.json", "config2.npz", "config2.rrd"]


def test_show_returns_at_once_without_a_notebook_frontend():
    # Headless (papermill, or plain Python as here) the inline viewer must neither block nor need a kernel.
    start = time.monotonic()
    shown = recording.show(jump("config1-paper"), "config1")
    assert time.monotonic() - start < 30
    if shown is not None:  # the self-contained HTML viewer (rerun-notebook not installed)
        html = shown.data if hasattr(shown, "data") else shown
        assert "<iframe" in html


# -- the real client ------------------------------------------------------------------------------------
def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_for_port(port: int, process, timeout: float) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        assert process.poll() is None, f"rerun exited with status {process.returncode}"
        with socket.socket() as s:
            if s.connect_ex(("127.0.0.1", port)) == 0:
                return
        time.sleep(0.1)
    raise TimeoutError(f"nothing listens on 127.0.0.1:{port} after {timeout} s")


def link_pixels(png: Path) -> dict[str, np.ndarray]:
    """Row and column (k, 2) of the pixels in the robot view (top left of the blueprint) that have
    each link's colour."""
    from PIL import Image

    image = np.asarray(Image.open(png).convert("RGB")).astype(int)
    h, w, _ = image.shape
    view = image[int(0.04 * h):int(0.58 * h), :int(0.58 * w)]
    return {link: np.argwhere(np.abs(view - np.array(color)).max(axis=2) <= 10)
            for link, color in LINK_COLORS.items()}


def drawn_upright(found) -> bool:
    """Every link visible, and foot, shank, thigh, torso stacked upwards by their mean image row."""
    if not all(len(p) >= 50 for p in found.values()):
        return False
    rows = {link: p[:, 0].mean() for link, p in found.items()}
    return rows["foot"] > rows["shank"] > rows["torso"] and rows["foot"] > rows["thigh"]


@pytest.mark.skipif(chromium() is None,
                    reason="chromium is not installed at /usr/bin/chromium (apt-get install -y chromium)")
def test_web_viewer_draws_the_robot(tmp_path, rerun_env):
    path = write_recording(jump("config1-paper"), tmp_path / "config1.rrd")
    grpc, web = free_port(), free_port()
    with open(tmp_path / "rerun.log", "wb") as log:
        server = subprocess.Popen([RERUN, "--serve-web", "--bind", "127.0.0.1", "--port", str(grpc),
                                   "--web-viewer-port", str(web), str(path)],
                                  env=rerun_env, stdin=subprocess.DEVNULL, stdout=log, stderr=subprocess.STDOUT,
                                  start_new_session=True)
    try:
        wait_for_port(web, server, 60)
        wait_for_port(grpc, server, 60)
        url = f"http://127.0.0.1:{web}/?url=rerun%2Bhttp%3A%2F%2F127.0.0.1%3A{grpc}%2Fproxy"
        shot = tmp_path / "viewer.png"
        with open_page(url, log=tmp_path / "chromium.log") as page:
            page.wait_for("document.querySelector('canvas') !== null", timeout=60)
            # the wasm viewer takes 15-25 s to load and draw in software; poll its pixels, bounded
            deadline = time.monotonic() + 120
            while True:
                time.sleep(3)
                page.screenshot(shot)
                found = link_pixels(shot)
                # wait for every link and for their transforms: while chunks still stream in, a link
                # without its transform yet is drawn at the origin
                if drawn_upright(found) or time.monotonic() > deadline:
                    break
    finally:
        stop_group(server, grace=10)
    keep_artifact(shot, tmp_path, shot.name)
    counts = {link: len(p) for link, p in found.items()}
    assert all(n >= 50 for n in counts.values()), f"link colours in the robot view: {counts}; see {shot}"
    # y up, ground at the bottom: the foot is drawn below the torso (image rows grow downwards)
    assert drawn_upright(found), f"the links are not drawn as a standing robot; see {shot}"
