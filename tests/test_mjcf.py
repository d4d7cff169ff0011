"""The MuJoCo model: generated from Parameters, its kinematics and sign conventions equal ours."""

import mujoco
import numpy as np
import pytest

from biped.mujoco.mjcf import absolute_angles, body_state, build, generalized, mjcf
from biped.model.parameters import Parameters

from conftest import jump


@pytest.mark.parametrize("case", ["config1-paper", "config2-zero-force"])
def test_forward_kinematics_equals_ours(case):
    """Every sample: MuJoCo's link centres (xipos) and frame orientations (xmat) equal q to 1e-12."""
    trajectory = jump(case)
    robot = build(trajectory.params)
    d = robot.data()
    qpos = generalized(trajectory.q)
    worst = 0.0
    for k in range(len(trajectory.t)):
        d.qpos[:] = qpos[k]
        mujoco.mj_kinematics(robot.model, d)
        q = body_state(robot, d)
        worst = max(worst, np.max(np.abs(q - trajectory.q[k])))
        xmat = d.xmat[robot.body_ids].reshape(-1, 3, 3)
        phi = trajectory.q[k, 2::3]
        # each body's x axis is (cos phi, 0, sin phi) in MuJoCo's x-z plane: counter-clockwise phi
        worst = max(worst, np.max(np.abs(xmat[:, 0, 0] - np.cos(phi))), np.max(np.abs(xmat[:, 2, 0] - np.sin(phi))))
    assert worst <= 1e-12


def test_masses_inertias_and_lengths_come_from_parameters():
    params = Parameters(l1=0.45, m3=18.0, I2=0.2)
    robot = build(params)
    m = robot.model
    ids = robot.body_ids
    np.testing.assert_array_equal(m.body_mass[ids], params.masses)
    np.testing.assert_array_equal(m.body_inertia[ids, 1], params.inertias)  # about the sagittal axis
    assert m.body_pos[ids[2], 0] == params.l1 and m.body_pos[ids[3], 0] == params.l2
    assert m.opt.gravity[2] == -params.g
    foot = m.geom_size[robot.foot_geom]
    assert foot[0] == params.l0 / 2 and m.geom_friction[robot.foot_geom, 0] == 1.0


def test_positive_joint_torque_turns_the_link_above_counter_clockwise():
    """The sign of biped.analysis.inverse_dynamics' tau: a positive knee torque speeds phi2 up, slows phi1."""
    robot = build(Parameters())
    m, d = robot.model, robot.data()
    m.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_GRAVITY | mujoco.mjtDisableBit.mjDSBL_CONTACT
    d.qpos[:] = generalized(jump("config1-paper").q[0])[0]
    d.ctrl[1] = 10.0
    mujoco.mj_forward(m, d)
    rates = absolute_angles(d.qacc)[0]
    assert rates[2] > 0 > rates[1]


def test_bad_friction_is_refused():
    with pytest.raises(ValueError, match="mu"):
        mjcf(Parameters(), mu=0.0)


def test_generalized_coordinates_round_trip():
    """qpos holds the relative hinge angles; summing them gives MODEL.md's absolute angles back."""
    q = jump("config1-paper").q
    np.testing.assert_allclose(absolute_angles(generalized(q)), q[:, 2::3], atol=1e-15)


def test_a_mujoco_warning_leaves_no_log_file(tmp_path, monkeypatch):
    """MuJoCo's default handler appends each warning to MUJOCO_LOG.TXT in the working directory; importing
    biped.mujoco.mjcf routes them to a logger instead, and MuJoCo still counts them."""
    monkeypatch.chdir(tmp_path)
    robot = build(Parameters())
    data = robot.data()
    data.ctrl[:] = np.nan  # an unstable simulation: MuJoCo warns
    mujoco.mj_step(robot.model, data)
    assert data.warning[mujoco.mjtWarning.mjWARN_BADCTRL].number >= 1
    assert list(tmp_path.iterdir()) == []
