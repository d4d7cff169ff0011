"""biped.robots: the Unitree H1 of MuJoCo Menagerie lumped into the four planar links, held against MuJoCo's
own numbers (subtree_com, body_mass, the joint-space inertia matrix) at several poses; the joint and torque
maps both ways; the refusals; the ``robot`` command; the data of an honest ``h1`` preset."""

import json
import math
import subprocess
import sys
from dataclasses import replace
from functools import lru_cache

import mujoco
import numpy as np
import pytest

from biped.analysis.limits import PRESETS
from biped.cli.main import main
from biped.model import kinematics
from biped.model.parameters import Parameters
from biped.mujoco import mjcf
from biped.robots import h1, presets
from biped.robots.lump import lump
from biped.robots.mapping import JointMap, Leg, Mapping, RobotModelError
from biped.robots.tree import home_pose, load_model, pose_qpos, resolve, sagittal_frames

H1_XML = h1.MJCF.parent / "h1.xml"


@lru_cache(maxsize=None)
def body():
    return lump(h1.MJCF, h1.MAPPING)


@lru_cache(maxsize=None)
def model():
    return load_model(h1.MJCF)


def measured(phi=None):
    """MuJoCo's data at the H1's home pose, or with the legs and the root set to the planar angles ``phi``."""
    m = model()
    qpos, _ = home_pose(m)
    resolved = resolve(m, h1.MAPPING)
    if phi is not None:
        qpos = pose_qpos(m, resolved, body().joint_map, phi, qpos)
    data = mujoco.MjData(m)
    data.qpos[:] = qpos
    mujoco.mj_forward(m, data)
    return data, sagittal_frames(m, data, resolved)


#: Planar angles phi0..phi3 (rad) of symmetric poses, each within the H1's ranges: a crouch on a flat foot, a
#: torso leaning forward, a foot tilted toe-down (in the air), a stretched leg leaning back.
POSES = {
    "crouch": (0.0, math.pi / 2 - 0.6, math.pi / 2 + 0.9, math.pi / 2 - 0.3),
    "lean": (0.0, math.pi / 2 - 0.2, math.pi / 2 + 0.2, math.pi / 2 - 0.9),
    "toe-down": (-0.4, math.pi / 2 - 0.1, math.pi / 2 + 1.2, math.pi / 2 + 0.4),
    "back": (0.1, math.pi / 2 + 0.3, math.pi / 2 + 0.25, math.pi / 2 + 0.6),
}


def test_the_h1_lumps_to_the_numbers_of_its_file():
    b = body()
    np.testing.assert_allclose(b.mass, (0.892, 3.442, 8.304, 38.799), atol=1e-12)
    assert b.total_mass == pytest.approx(51.437, abs=1e-12)
    np.testing.assert_allclose(b.length[1:3], (0.4, 0.4), atol=1e-12)
    np.testing.assert_allclose(b.com_fraction, (0.2616 / 0.4, 0.31807 / 0.4), atol=1e-12)  # 0.654, 0.795
    assert (b.ankle_height, b.heel, b.toe) == pytest.approx((0.070, 0.035, 0.14), abs=1e-12)
    assert b.length[0] == pytest.approx(0.175, abs=1e-12)
    assert b.length[3] == pytest.approx(0.1742 + 0.68 + 0.073, abs=1e-12)  # hip to the helmet's top
    assert b.joint_range == ((-0.87, 0.52), (-0.26, 2.05), (-1.57, 1.57))
    assert b.torque_limit == ((-40.0, 40.0), (-300.0, 300.0), (-200.0, 200.0))
    assert b.joint_names == ("left_ankle", "left_knee", "left_hip_pitch")
    assert b.pose == "keyframe 'home'" and b.source == "robots/unitree_h1/scene.xml"
    assert len(b.bodies[3]) == 14 and "pelvis" in b.bodies[3] and "left_elbow_link" in b.bodies[3]


def test_the_mass_is_mujocos():
    m = model()
    root = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "pelvis")
    assert abs(body().total_mass - m.body_subtreemass[root]) < 1e-9
    assert abs(body().total_mass - m.body_mass.sum()) < 1e-9
    assert sum(len(b) for b in body().bodies) == m.nbody - 1  # every body but the world, once


@pytest.mark.parametrize("pose", [None, *POSES])
def test_the_whole_body_com_is_mujocos_subtree_com(pose):
    """At home and at each pose set through the joint map: the planar angles measured from MuJoCo's frames
    are the requested ones, and the lumped body's CoM there is MuJoCo's subtree_com of the root (x, z)."""
    data, frames = measured(None if pose is None else POSES[pose])
    phi = frames.phi[0]
    if pose is not None:
        np.testing.assert_allclose(frames.phi, np.broadcast_to(POSES[pose], (2, 4)), atol=1e-9)
    else:
        np.testing.assert_allclose(phi, (0.0, math.pi / 2 - 0.4, math.pi / 2 + 0.4, math.pi / 2), atol=1e-12)
    root = mujoco.mj_name2id(model(), mujoco.mjtObj.mjOBJ_BODY, "pelvis")
    com = body().com(phi, frames.anchors[0, 0])[0]
    assert np.abs(com - data.subtree_com[root][[0, 2]]).max() < 1e-9


def _about(point, q, b):
    """The lumped links' inertia about a pitch axis through ``point`` (2,), kg m^2, per link, at q (1, 12)."""
    centres = q[0].reshape(4, 3)[:, :2]
    return np.asarray(b.inertia) + np.asarray(b.mass) * np.sum((centres - point) ** 2, axis=1)


@pytest.mark.parametrize("pose", [None, *POSES])
def test_the_inertias_are_mujocos_joint_space_inertia(pose):
    """MuJoCo's joint-space inertia matrix, less the armature, on each leg hinge's diagonal is the inertia of
    the links below it about its axis; on the free joint's pitch, the whole body's about the pelvis."""
    m, b = model(), body()
    data, frames = measured(None if pose is None else POSES[pose])
    full = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, data, full)
    q = b.body_coordinates(frames.phi[0], frames.anchors[0, 0])
    legs = resolve(m, h1.MAPPING).legs
    for k in range(3):  # ankle: the foot; knee: foot and shank; hip: foot, shank and thigh
        dofs = m.jnt_dofadr[legs[:, k]]
        mujoco_side = sum(full[d, d] - m.dof_armature[d] for d in dofs)
        assert abs(mujoco_side - _about(frames.anchors[0, k], q, b)[:k + 1].sum()) < 1e-9
    pitch = 4  # the free joint's rotation about the pelvis's local y, the world's y for these poses
    pelvis = data.xpos[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "pelvis")][[0, 2]]
    assert abs(full[pitch, pitch] - m.dof_armature[pitch] - _about(pelvis, q, b).sum()) < 1e-9


#: The project's own MJCF (biped.mujoco.mjcf): one leg, the tree hanging from the foot, hinges about -y.
OWN_MAPPING = Mapping(torso="torso", legs=(Leg("ankle", "knee", "hip"),), held=mjcf.ROOT_JOINTS,
                      torso_axis=(1.0, 0.0, 0.0))


def test_the_projects_own_mjcf_lumps_back_to_its_parameters(tmp_path):
    """Parameters -> the project's MuJoCo model -> lump: the same masses, lengths and inertias, every CoM at
    mid-link, the ankle at the sole's centre, the identity joint map; and the same body coordinates."""
    params = Parameters(l0=0.23, l1=0.47, l2=0.52, l3=0.61, m0=1.3, m1=2.9, m2=5.4, m3=21.0, I1=0.07, I3=0.9)
    path = tmp_path / "biped.xml"
    path.write_text(mjcf.mjcf(params))
    b = lump(path, OWN_MAPPING)
    np.testing.assert_allclose(b.mass, params.masses, rtol=1e-15)
    np.testing.assert_allclose(b.inertia, params.inertias, rtol=1e-12)
    np.testing.assert_allclose(b.length, params.lengths[:3] + (params.l3 + mjcf.LINK_RADIUS,), atol=1e-12)
    np.testing.assert_allclose(b.com_along, (0.0, params.l1 / 2, params.l2 / 2, params.l3 / 2), atol=1e-12)
    np.testing.assert_allclose(b.com_across, 0.0, atol=1e-12)
    assert (b.heel, b.toe, b.ankle_height) == pytest.approx((params.l0 / 2, params.l0 / 2, mjcf.FOOT_THICKNESS / 2))
    assert b.joint_map == JointMap(sign=(1.0, 1.0, 1.0), offset=(0.0, 0.0, 0.0), legs=1)
    assert b.joint_range == (None, None, None) and b.torque_limit == (None, None, None)
    assert b.pose.startswith("qpos0")
    theta = np.random.default_rng(3).uniform(0, 3, size=(20, 3))
    phi = np.concatenate([np.zeros((20, 1)), theta], axis=1)
    ankle = (0.1, 0.2)
    np.testing.assert_allclose(b.body_coordinates(phi, ankle), kinematics.body_coordinates(theta, ankle, params),
                               atol=1e-12)
    near = b.parameters(l3=params.l3)
    assert near.masses == b.mass and near.inertias == b.inertia


def test_the_projects_own_mjcf_has_mujocos_com_at_random_poses(tmp_path):
    """The foot-rooted tree: hinge angles set in MuJoCo, the planar angles measured back, the CoM MuJoCo's."""
    params = Parameters()
    path = tmp_path / "biped.xml"
    path.write_text(mjcf.mjcf(params))
    b, m = lump(path, OWN_MAPPING), mujoco.MjModel.from_xml_path(str(path))
    data, resolved = mujoco.MjData(m), resolve(m, OWN_MAPPING)
    for qpos in np.random.default_rng(5).uniform(-2, 2, size=(5, m.nq)):
        data.qpos[:] = qpos
        mujoco.mj_forward(m, data)
        frames = sagittal_frames(m, data, resolved)
        turn = b.joint_map.robot_angles(frames.phi[0]) - qpos[3:6]  # measured angles: modulo 2 pi
        np.testing.assert_allclose(np.angle(np.exp(1j * turn)), 0.0, atol=1e-12)
        com = b.com(frames.phi[0], frames.anchors[0, 0])[0]
        assert np.abs(com - data.subtree_com[resolved.top][[0, 2]]).max() < 1e-9


def test_the_lumped_body_does_not_depend_on_the_leg_angles_of_its_pose():
    """h1.xml alone has no keyframe: lumped at qpos0 (straight legs), the same body as at home."""
    at_zero = lump(H1_XML, h1.MAPPING)
    assert at_zero.pose.startswith("qpos0")
    home = body()
    for name in ("mass", "length", "com_along", "com_across", "inertia"):
        np.testing.assert_allclose(getattr(at_zero, name), getattr(home, name), rtol=0, atol=1e-12, err_msg=name)
    assert at_zero.joint_map == home.joint_map


def test_the_joint_map_is_the_issues_and_goes_both_ways():
    """hip pitch = -(hip flexion), knee = knee flexion, ankle = (phi1 - phi0) - pi/2, read from the model; and
    planar -> robot -> planar and robot -> planar -> robot are the identity."""
    jm = body().joint_map
    assert jm == JointMap(sign=(1.0, 1.0, 1.0), offset=(-math.pi / 2, 0.0, 0.0), legs=2)
    rng = np.random.default_rng(27)
    phi = rng.uniform(-3, 3, size=(50, 4))
    ankle, knee, hip = jm.robot_angles(phi).T
    np.testing.assert_allclose(hip, -(phi[:, 2] - phi[:, 3]), atol=1e-15)
    np.testing.assert_allclose(knee, phi[:, 2] - phi[:, 1], atol=1e-15)
    np.testing.assert_allclose(ankle, phi[:, 1] - phi[:, 0] - math.pi / 2, atol=1e-15)
    np.testing.assert_allclose(jm.body_angles(jm.robot_angles(phi), phi[:, 0]), phi, atol=1e-14)
    joints = rng.uniform(-2, 2, size=(50, 3))
    np.testing.assert_allclose(jm.robot_angles(jm.body_angles(joints, rng.uniform(-1, 1, 50))), joints, atol=1e-14)


def test_the_torque_map_halves_the_planar_torque_and_keeps_the_power():
    jm = body().joint_map
    rng = np.random.default_rng(7)
    tau, rates = rng.normal(size=(20, 3)) * 100, rng.normal(size=(20, 4))
    per_leg = jm.robot_torques(tau)
    np.testing.assert_allclose(per_leg, tau / 2, rtol=1e-15)
    np.testing.assert_allclose(jm.planar_torques(per_leg), tau, rtol=1e-15)
    hinge_rates = jm.robot_angles(rates) - jm.robot_angles(np.zeros(4))  # the map is affine: rates map linearly
    np.testing.assert_allclose(2 * np.sum(per_leg * hinge_rates, axis=1), np.sum(tau * np.diff(rates), axis=1),
                               rtol=1e-12)


def test_the_flexion_ranges_and_the_preset_data():
    b = body()
    ranges = b.flexion_ranges()
    assert ranges["ankle"] == pytest.approx((math.pi / 2 - 0.87, math.pi / 2 + 0.52), abs=1e-15)
    assert ranges["knee"] == (-0.26, 2.05) and ranges["hip"] == (-1.57, 1.57)
    values = presets.limit_values(b)
    assert (values["ankle_torque"], values["knee_torque"], values["hip_torque"]) == (80.0, 600.0, 400.0)
    assert (values["knee_min"], values["knee_max"], values["hip_min"], values["hip_max"]) == (-0.26, 2.05, -1.57, 1.57)
    assert (values["ankle_min"], values["ankle_max"]) == ranges["ankle"]
    limits = presets.check_limits(b)
    assert limits.hip_power == 400.0 * 23.0 / 4 and (limits.ankle_min, limits.ankle_max) == ranges["ankle"]
    with pytest.raises(RobotModelError, match="'left_knee': the file gives no torque limit"):
        presets.limit_values(replace(b, torque_limit=(b.torque_limit[0], None, b.torque_limit[2])))


def test_the_h1_preset_is_the_lumped_h1s_own_limits():
    """biped.analysis.limits' ``h1`` literals are what the vendored MJCF gives: its hinge ranges as the checks'
    angles (the ankle's included), twice one leg's motor torques, and ``paper_scale``'s speeds (the H1 URDF's),
    landing force and friction, with powers torque x speed / 4."""
    from_file = presets.check_limits(body())
    assert PRESETS["h1"] == from_file
    paper = PRESETS["paper_scale"]
    assert (from_file.ankle_speed, from_file.knee_speed, from_file.hip_speed) == (9.0, 14.0, 23.0)
    assert (from_file.max_grf, from_file.grf_window, from_file.mu) == (paper.max_grf, paper.grf_window, paper.mu)
    # the H1's and the paper_scale preset differ only in the joint ranges (both bend the knee to 2.05 rad)
    differ = {k for k, v in from_file.as_dict().items() if v != paper.as_dict()[k]}
    assert differ == {"ankle_min", "ankle_max", "knee_min", "hip_min", "hip_max"}


def test_the_parameters_are_the_h1s_general_body():
    """The lengths, masses and inertias, and each CoM in the model's convention: along the link from its lower
    joint as a fraction, across it counter-clockwise (the foot's from the heel along the sole, above the ankle)."""
    b = body()
    p = b.parameters(Ts=0.3)
    assert p.lengths == b.length and p.masses == b.mass and p.inertias == b.inertia and p.Ts == 0.3
    assert p.total_mass == pytest.approx(51.437, abs=1e-12)
    assert (p.heel, p.toe, p.ankle_height) == (b.heel, b.toe, b.ankle_height)
    assert kinematics.sole_length(p) == pytest.approx(p.l0, abs=1e-15)
    assert kinematics.foot_offset(p) == pytest.approx((b.com_along[0], b.com_across[0]), abs=1e-15)
    np.testing.assert_allclose(np.diag(kinematics.chain(p)), b.com_along[1:], atol=1e-15)
    np.testing.assert_allclose(kinematics.across(p), b.com_across[1:], atol=0)
    assert (p.com1, p.com2) == pytest.approx(b.com_fraction, abs=1e-15)
    assert p.perp0 == pytest.approx(-0.045, abs=1e-4) and p.com0 == pytest.approx((0.035 + 0.0672) / 0.175, abs=1e-3)


def _planar_com(robot, q):
    """The project's MuJoCo model posed at q (12,): the whole-body CoM from the ankle's anchor (x, z), m,
    and the whole mass, kg."""
    data = robot.data()
    data.qpos[:] = mjcf.generalized(q)[0]
    mujoco.mj_forward(robot.model, data)
    root, ankle = robot.body_ids[0], robot.model.joint("ankle").id
    return data.subtree_com[root][[0, 2]] - data.xanchor[ankle][[0, 2]], robot.model.body_subtreemass[root]


@pytest.mark.parametrize("pose", [None, *POSES])
def test_the_parameters_have_the_h1s_com_in_the_planar_mujoco_model_and_the_kinematics(pose):
    """At home and at each pose set through the joint map: the H1's own model (subtree_com of the pelvis), the
    planar MuJoCo model written from ``parameters()`` (biped.mujoco.mjcf) and biped.model.kinematics on the
    body coordinates of the same angles give one whole-body CoM from the ankle, and one mass."""
    b, m = body(), model()
    p = b.parameters()
    data, frames = measured(None if pose is None else POSES[pose])
    phi, ankle = frames.phi[0], frames.anchors[0, 0]
    root = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "pelvis")
    h1_com = data.subtree_com[root][[0, 2]] - ankle
    planar_com, planar_mass = _planar_com(mjcf.build(p), b.body_coordinates(phi))
    assert np.abs(planar_com - h1_com).max() < 1e-9
    assert abs(planar_mass - m.body_subtreemass[root]) < 1e-9 and abs(p.total_mass - m.body_mass.sum()) < 1e-9
    # kinematics.body_coordinates has the foot flat: the pose turned by -phi0 about the ankle, and turned back
    flat = kinematics.centre_of_mass(kinematics.body_coordinates(phi[1:] - phi[0], (0.0, 0.0), p), p)[0]
    c, s = math.cos(phi[0]), math.sin(phi[0])
    assert np.abs(np.array([c * flat[0] - s * flat[1], s * flat[0] + c * flat[1]]) - h1_com).max() < 1e-9


def _without(name):
    return replace(h1.MAPPING, held=tuple(j for j in h1.MAPPING.held if j != name))


@pytest.mark.parametrize("path, mapping, message", [
    ("missing.xml", h1.MAPPING, "missing.xml: no such file"),
    (None, _without("left_elbow"), "joint 'left_elbow' is not mapped"),
    (None, replace(h1.MAPPING, held=h1.MAPPING.held + ("left_wrist",)), "the model has no joint 'left_wrist'"),
    (None, replace(h1.MAPPING, torso="base"), "the model has no body 'base'"),
    (None, replace(h1.MAPPING, legs=(Leg("left_ankle", "left_knee", "left_hip_roll"),),
                   held=_without("left_hip_roll").held + ("left_hip_pitch", "right_ankle", "right_knee",
                                                          "right_hip_pitch")),
     "joint 'left_hip_roll': its axis"),
    (None, replace(h1.MAPPING, legs=(Leg("left_knee", "left_ankle", "left_hip_pitch"), h1.MAPPING.legs[1])),
     "not one chain from a foot"),
])
def test_a_bad_file_or_mapping_is_refused_by_name(tmp_path, path, mapping, message):
    with pytest.raises(RobotModelError, match=message):
        lump(h1.MJCF if path is None else tmp_path / path, mapping)


def test_a_file_mujoco_cannot_load_is_refused_by_name(tmp_path):
    bad = tmp_path / "broken.xml"
    bad.write_text("<mujoco><worldbody><body")
    with pytest.raises(RobotModelError, match=r"broken\.xml: MuJoCo cannot load it: XML parse error"):
        lump(bad, h1.MAPPING)


def _h1_with_a_wrist(folder):
    """A copy of h1.xml with one more joint, ``left_wrist``, next to the vendored meshes."""
    (folder / "assets").symlink_to(H1_XML.parent / "assets")
    text = H1_XML.read_text().replace('<joint name="left_elbow"', '<joint name="left_wrist" axis="1 0 0"/>\n'
                                      '                <joint name="left_elbow"')
    (folder / "h1.xml").write_text(text)
    return folder / "h1.xml"


def test_the_robot_command_prints_the_table_and_json(capsys):
    assert main(["robot"]) == 0
    out = capsys.readouterr().out
    for text in ("keyframe 'home'", "total 51.4370 kg", "0.0700 m above the sole", "0.0350 m behind",
                 "0.1400 m ahead", "left_hip_pitch", "-200.0..200.0", "0.7008..2.0908"):
        assert text in out, text
    assert main(["robot", "--json", "--mjcf", str(H1_XML)]) == 0
    values = json.loads(capsys.readouterr().out)
    assert values["mass"]["thigh"] == pytest.approx(8.304) and values["pose"].startswith("qpos0")


@pytest.mark.parametrize("case, message", [
    ("missing", "robot: {path}: no such file"),
    ("wrist", "robot: joint 'left_wrist' is not mapped"),
])
def test_the_robot_command_refuses_with_exit_2_and_one_line(tmp_path, capsys, case, message):
    path = tmp_path / "missing.xml" if case == "missing" else _h1_with_a_wrist(tmp_path)
    assert main(["robot", "--mjcf", str(path)]) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err.count("\n") == 1
    assert message.format(path=path) in captured.err


def test_the_robot_command_runs_as_a_program():
    result = subprocess.run([sys.executable, "-m", "biped", "robot", "--json"], capture_output=True, text=True,
                            timeout=120)
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout)["total_mass"] == pytest.approx(51.437)
