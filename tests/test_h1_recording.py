"""The 3D replay on the Menagerie H1 as a Rerun recording: its meshes posed where MuJoCo draws them, read back
with Rerun's own reader."""

import subprocess
import sys
from pathlib import Path

import mujoco
import numpy as np
import pytest
from rerun.chunk import RrdReader
from scipy.spatial.transform import Rotation

from biped.model.kinematics import PHI
from biped.mujoco import h1_replay as hr
from biped.mujoco.h1_meshes import meshes, poses
from biped.mujoco.h1_world import H1World, run
from biped.reports.h1_recording import GHOST_SIDE, frame_indices, ghost_strips, write_h1_recording
from biped.robots import h1
from biped.robots.lump import lump


@pytest.fixture(scope="module")
def world():
    return H1World(h1.MJCF, h1.MAPPING, lump(h1.MJCF, h1.MAPPING))


@pytest.fixture(scope="module")
def standing(world):
    t, q, tau = hr.standing_plan(world)
    controller = hr.H1Replay(world, t, q, tau, settle=0.2, until=t[-1] + 0.1)
    d = world.data()
    d.qpos[:] = world.pose(q[0, PHI])
    return (t, q), run(world, d, controller, start=controller.start)


def test_the_meshes_are_posed_where_mujoco_draws_them(world):
    """Every mesh of the H1 (21), carried by its (x, y, z, w) quaternion and position, lands on MuJoCo's own
    geom frame to float32 rounding; at home the drawn robot stands on the floor and is about 1.8 m tall."""
    drawn = meshes(world.model)
    assert len(drawn.geoms) == 21 and "pelvis" in drawn.bodies and "left_ankle_link" in drawn.bodies
    qpos = world.pose(hr.home_angles(world))
    positions, quaternions = poses(world.model, qpos, drawn.geoms)
    d = world.data()
    d.qpos[:] = qpos
    mujoco.mj_kinematics(world.model, d)
    lowest, highest = np.inf, -np.inf
    for k, g in enumerate(drawn.geoms):
        v = drawn.vertices[k].astype(float)
        ours = Rotation.from_quat(quaternions[0, k]).apply(v) + positions[0, k]
        theirs = v @ d.geom_xmat[g].reshape(3, 3).T + d.geom_xpos[g]
        assert np.abs(ours - theirs).max() < 1e-9
        lowest, highest = min(lowest, ours[:, 2].min()), max(highest, ours[:, 2].max())
    assert abs(lowest) < 0.02 and 1.6 < highest < 2.0


def test_the_recording_has_every_mesh_a_pose_per_frame_and_the_plans_ghost(world, standing, tmp_path, rerun_env):
    (t, q), replay = standing
    path = write_h1_recording(tmp_path / "h1.rrd", world.model, replay, plan=(t, q, world.params))
    frames = frame_indices(replay.t)
    assert frames[0] == 0 and frames[-1] == len(replay.t) - 1 and np.all(np.diff(replay.t[frames]) > 0.019)
    reader = RrdReader(path)
    chunks = reader.stream().to_chunks()
    paths = {str(c.entity_path) for c in chunks}
    assert sum(p.startswith("/h1/") for p in paths) == 21 and "/plan" in paths and "/floor" in paths
    moving = [c for c in chunks if str(c.entity_path).startswith("/h1/") and not c.is_static]
    assert moving and sum(c.num_rows for c in moving) == 21 * len(frames)
    strips = ghost_strips(t, q, world.params, replay.t[frames])
    assert strips.shape == (len(frames), 6, 3) and np.all(strips[..., 1] == GHOST_SIDE)
    assert [p.name for p in tmp_path.iterdir()] == ["h1.rrd"]  # no staged file left
    verified = subprocess.run([str(Path(sys.executable).with_name("rerun")), "rrd", "verify", str(path)],
                              capture_output=True, text=True, timeout=120, env=rerun_env)
    assert verified.returncode == 0, verified.stderr
