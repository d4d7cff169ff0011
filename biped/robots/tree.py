"""A MuJoCo model read through a :class:`~biped.robots.mapping.Mapping`: the file loaded, every joint
accounted for, each body given to its planar link, and the links' sagittal frames at a pose.

The sagittal plane is the world's x-z plane (MuJoCo's x forward and z up are MODEL.md's x and y) and the
pitch axis is the world's y axis: at the pose every leg joint's axis must lie along it. A planar point or
direction is a world vector's (x, z); its angle is atan2(z, x), counter-clockwise from +x as in MODEL.md.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from ..errors import shorten, shorten_path
from .mapping import JOINTS, Mapping, RobotModelError

#: Largest |y| of a leg joint's unit axis off +-y, and largest gap between the legs' joints in the sagittal
#: plane (m) or their angles (rad), at the pose: beyond, the mapping does not describe a planar leg.
PLANAR_TOLERANCE = 1e-9

#: Index of a link per body: foot, shank, thigh, torso (MODEL.md's 0-3); -1 for a body not in the robot.
FOOT, SHANK, THIGH, TORSO = range(4)

#: The world vector's components that are the sagittal plane's (x, y).
SAGITTAL = [0, 2]


def load_model(path) -> mujoco.MjModel:
    """The compiled model of the MJCF file ``path``; :class:`RobotModelError` naming the file otherwise."""
    path = Path(path)
    if not path.is_file():
        raise RobotModelError(f"{shorten_path(path)}: no such file")
    try:
        return mujoco.MjModel.from_xml_path(str(path))
    except Exception as error:  # MuJoCo's ValueError carries the XML error over several lines
        text = " ".join(str(error).split()) or type(error).__name__
        raise RobotModelError(f"{shorten_path(path)}: MuJoCo cannot load it: {shorten(text, 200)}") from None


def home_pose(model: mujoco.MjModel) -> tuple[np.ndarray, str]:
    """The pose the lumping reads: the keyframe named ``home`` if the model has one (its authors' standing
    pose, with the held joints where they meant them), else ``qpos0``; with a phrase saying which."""
    key = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, "home")
    if key >= 0:
        return model.key_qpos[key].copy(), "keyframe 'home'"
    return model.qpos0.copy(), "qpos0 (no keyframe 'home')"


@dataclass(frozen=True, eq=False)
class Resolved:
    """A mapping's names as the model's indices.

    torso : the torso body's id (it carries ``torso_axis``). top : the robot's topmost body (the world's
    child it hangs from: the H1's pelvis, a foot-rooted model's foot). free : the qpos address of the top
    body's free joint, or -1.
    legs : joint ids, (legs, 3): ankle, knee, hip per leg. foot_bodies : each leg's foot body next to its
    ankle (legs,), which carries ``foot_axis``.
    child_above : (legs, 3), whether each leg joint's child body is on the torso's side of it.
    link : per body, its planar link (:data:`FOOT` ... :data:`TORSO`), -1 for a body not the robot's.
    """

    mapping: Mapping
    torso: int
    top: int
    free: int
    legs: np.ndarray
    foot_bodies: np.ndarray
    child_above: np.ndarray
    link: np.ndarray


def _joint_id(model, name: str) -> int:
    index = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
    if index < 0:
        raise RobotModelError(f"mapping: the model has no joint {name!r}")
    return index


def _joint_label(model, j: int) -> str:
    name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, j)
    body = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, model.jnt_bodyid[j]) or f"#{model.jnt_bodyid[j]}"
    return repr(name) if name else f"#{j} (unnamed, of body {body!r})"


def _ancestors(model, body: int) -> list[int]:
    """``body`` and its parents up to the world (excluded)."""
    chain = []
    while body > 0:
        chain.append(body)
        body = int(model.body_parentid[body])
    return chain


def resolve(model: mujoco.MjModel, mapping: Mapping) -> Resolved:
    """The mapping's names as indices, every joint of the robot accounted for; :class:`RobotModelError`
    naming the body or joint otherwise (a name the model lacks, a joint the mapping does not name, a leg
    whose joints are not one chain foot - ankle - knee - hip - torso). The tree may hang from the torso (the
    H1) or from a foot (the project's own MJCF, :mod:`biped.mujoco.mjcf`); bodies not in the torso's tree
    (other objects of a scene) and their joints are not the robot's and are left alone."""
    torso = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, mapping.torso)
    if torso <= 0:
        raise RobotModelError(f"mapping: the model has no body {mapping.torso!r} (the torso)")
    legs = np.array([[_joint_id(model, n) for n in leg.joints] for leg in mapping.legs], dtype=int)
    held = {_joint_id(model, n) for n in mapping.held}
    for j, name in zip(legs.ravel(), mapping.leg_joints):
        if model.jnt_type[j] != mujoco.mjtJoint.mjJNT_HINGE:
            raise RobotModelError(f"joint {name!r}: a leg joint must be a hinge")
    top = _ancestors(model, torso)[-1]
    robot = np.array([top in _ancestors(model, b) for b in range(model.nbody)])
    link, child_above = _links(model, mapping, robot, torso, legs)
    free = -1
    for j in range(model.njnt):
        if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE and model.jnt_bodyid[j] == top:
            free = int(model.jnt_qposadr[j])
        elif robot[model.jnt_bodyid[j]] and j not in held and j not in legs:
            raise RobotModelError(f"joint {_joint_label(model, j)} is not mapped: neither a leg's ankle, knee "
                                  "or hip nor held (Mapping.held)")
    ankle_child = model.jnt_bodyid[legs[:, 0]]
    foot_bodies = np.where(child_above[:, 0], model.body_parentid[ankle_child], ankle_child)
    return Resolved(mapping, int(torso), int(top), free, legs, foot_bodies, child_above, link)


def _links(model, mapping, robot: np.ndarray, torso: int, legs: np.ndarray):
    """Each body's planar link (foot if it lies below a leg's ankle, away from the torso; else shank if
    below a knee; else thigh if below a hip; else torso) and whether each leg joint's child is above it."""
    subtree = {j: np.array([int(model.jnt_bodyid[j]) in _ancestors(model, b) for b in range(model.nbody)])
               for j in legs.ravel()}
    child_above = np.array([[subtree[j][torso] for j in leg] for leg in legs])
    below = {j: robot & (~subtree[j] if subtree[j][torso] else subtree[j]) for j in legs.ravel()}
    depth = np.zeros(model.nbody, dtype=int)  # 3 below a leg's ankle, 2 its knee, 1 its hip
    for leg, names in zip(legs, (leg.joints for leg in mapping.legs)):
        ankle, knee, hip = (below[j] for j in leg)
        nested = not (ankle & ~knee).any() and not (knee & ~hip).any() and (knee & ~ankle).any() \
            and (hip & ~knee).any() and ankle.any()
        if not nested or (depth[hip] > 0).any():
            raise RobotModelError(f"joints {', '.join(map(repr, names))}: not one chain from a foot through the "
                                  f"ankle, the knee and the hip to the torso {mapping.torso!r}, apart from the "
                                  "other legs")
        depth += ankle.astype(int) + knee + hip
    link = np.where(robot, TORSO - depth, -1)
    link[0] = -1
    return link, child_above


def planar(vectors) -> np.ndarray:
    """World vectors' sagittal components (x, z), (..., 2)."""
    return np.asarray(vectors)[..., SAGITTAL]


def angle(direction) -> np.ndarray:
    """Planar angles of sagittal directions (..., 2), rad, counter-clockwise from +x."""
    direction = np.asarray(direction)
    return np.arctan2(direction[..., 1], direction[..., 0])


@dataclass(frozen=True, eq=False)
class Frames:
    """The links' sagittal frames of every leg at one pose.

    anchors : (legs, 3, 2), m: the ankle, knee and hip joints' positions (x, z).
    phi : (legs, 4), rad: phi0 (foot axis), phi1 (ankle to knee), phi2 (knee to hip), phi3 (torso axis).
    sign : (legs, 3): each leg joint's sign of :class:`~biped.robots.mapping.JointMap`, +1 or -1: the axis
        along +y or -y of the world, and reversed when the joint's child is on the torso's side of it.
    """

    anchors: np.ndarray
    phi: np.ndarray
    sign: np.ndarray


def sagittal_frames(model, data, resolved: Resolved) -> Frames:
    """The frames at the pose of ``data`` (after ``mj_kinematics``); :class:`RobotModelError` naming the
    joint whose axis is not the pitch axis."""
    mapping = resolved.mapping
    axes = data.xaxis[resolved.legs]
    for j, axis in zip(resolved.legs.ravel(), axes.reshape(-1, 3)):
        if abs(abs(axis[1]) - 1.0) > PLANAR_TOLERANCE:
            raise RobotModelError(f"joint {_joint_label(model, j)}: its axis {np.round(axis, 6).tolist()} at "
                                  "the pose is not the pitch axis (the world's y)")
    anchors = planar(data.xanchor[resolved.legs])
    foot = data.xmat[resolved.foot_bodies].reshape(-1, 3, 3) @ np.asarray(mapping.foot_axis, dtype=float)
    torso = data.xmat[resolved.torso].reshape(3, 3) @ np.asarray(mapping.torso_axis, dtype=float)
    for name, vector in (("foot_axis", foot[0]), ("torso_axis", torso)):
        if abs(vector[1]) > PLANAR_TOLERANCE * np.linalg.norm(vector):
            raise RobotModelError(f"mapping: {name} is not in the sagittal plane at the pose "
                                  f"(world direction {np.round(vector, 6).tolist()})")
    phi = np.stack([angle(planar(foot)), angle(anchors[:, 1] - anchors[:, 0]), angle(anchors[:, 2] - anchors[:, 1]),
                    np.full(len(anchors), angle(planar(torso)))], axis=1)
    # a turn q of the child about +y turns its planar angle by -q: rel grows by q if the child is below
    return Frames(anchors, phi, np.sign(axes[..., 1]) * np.where(resolved.child_above, -1.0, 1.0))


def check_legs_coincide(model, resolved: Resolved, frames: Frames) -> None:
    """:class:`RobotModelError` naming the joint if the legs' joints differ in the sagittal plane."""
    gap = np.abs(frames.anchors - frames.anchors[0]).max(axis=2)
    turn = np.abs(frames.phi - frames.phi[0])
    for leg in range(1, len(gap)):
        for k in range(3):
            if gap[leg, k] > PLANAR_TOLERANCE or turn[leg, k + 1] > PLANAR_TOLERANCE or frames.sign[leg, k] != \
                    frames.sign[0, k]:
                raise RobotModelError(f"joint {_joint_label(model, resolved.legs[leg, k])}: not where the first "
                                      f"leg's {JOINTS[k]} is in the sagittal plane at the pose (the legs must move "
                                      "as one)")
        if turn[leg, 0] > PLANAR_TOLERANCE:
            raise RobotModelError("mapping: the feet of the legs point differently at the pose (foot_axis)")


def pose_qpos(model, resolved: Resolved, joint_map, phi, base_qpos) -> np.ndarray:
    """``base_qpos`` with every leg's hinges at the planar angles ``phi`` (phi0..phi3, rad) through
    ``joint_map`` (:class:`~biped.robots.mapping.JointMap`), and the top body (free joint) turned about the
    world's y axis so that the torso's angle is phi3; the held joints and the top body's position as given."""
    phi = np.asarray(phi, dtype=float)
    qpos = np.array(base_qpos, dtype=float)
    qpos[model.jnt_qposadr[resolved.legs]] = joint_map.robot_angles(phi)
    if resolved.free < 0:
        raise RobotModelError("mapping: the robot's top body has no free joint to turn")
    data = mujoco.MjData(model)
    data.qpos[:] = qpos
    mujoco.mj_kinematics(model, data)
    base_phi3 = sagittal_frames(model, data, resolved).phi[0, 3]
    turn, quat = np.empty(4), np.empty(4)
    # a turn by +a about the world's +y takes every planar angle to angle - a
    mujoco.mju_axisAngle2Quat(turn, np.array([0.0, 1.0, 0.0]), base_phi3 - phi[3])
    mujoco.mju_mulQuat(quat, turn, qpos[resolved.free + 3:resolved.free + 7])
    qpos[resolved.free + 3:resolved.free + 7] = quat
    return qpos
