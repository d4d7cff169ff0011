"""A MuJoCo model lumped into the paper's four planar links: :func:`lump`.

At the model's pose (:func:`biped.robots.tree.home_pose`: the keyframe ``home``, else ``qpos0``), after
``mj_kinematics``: each link's mass is the sum of its bodies' ``body_mass``; its CoM the mass-weighted mean
of their ``xipos``, in the link's sagittal frame (:mod:`biped.robots.body`); its inertia about the pitch
axis (the world's y) through that CoM the sum over its bodies of e' R diag(body_inertia) R' e (R the
body's ``ximat``, e = y) plus the body's mass times its squared distance from the axis (the parallel-axis
theorem). Lengths are the distances between the joints' anchors (``xanchor``) in the sagittal plane. The
sole is the foot bodies' contact geoms' lowest points along the foot's normal (within
:data:`SOLE_TOLERANCE` of the lowest), the torso's reach its contact geoms' farthest point along its axis.

Each link is rigid (its own joints held), so none of these depends on the leg joints' angles at the pose,
only on the held joints' (tests/test_robots.py lumps the H1 at ``home`` and at ``qpos0``). The joint map's
offsets are read at the pose: the hinge's angle minus sign times the measured relative angle (one within
:data:`RIGHT_ANGLE_TOLERANCE` of a multiple of pi/2 taken as that multiple).
"""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np

from ..sources import ROOT
from .body import ORIGIN_JOINT, LumpedBody
from .mapping import LINKS, JointMap, Mapping, RobotModelError, wrap
from .tree import FOOT, TORSO, Frames, check_legs_coincide, home_pose, load_model, planar, resolve, sagittal_frames

#: m: a contact geom's lowest point within this of the foot's lowest point is on the sole.
SOLE_TOLERANCE = 1e-6

#: rad: an offset of the joint map within this of a multiple of pi/2 is that multiple (the frames' rounding).
RIGHT_ANGLE_TOLERANCE = 1e-9

#: The world's y axis: the pitch axis of the sagittal x-z plane.
PITCH = np.array([0.0, 1.0, 0.0])


def lump(mjcf_path, mapping: Mapping) -> LumpedBody:
    """The robot of the MJCF file ``mjcf_path`` lumped through ``mapping`` (module docstring).

    Raises :class:`~biped.robots.mapping.RobotModelError` naming the file (missing, not loadable), the body
    or the joint (not in the model, not mapped, not a pitch hinge, legs apart) that stops it.
    """
    model = load_model(mjcf_path)
    resolved = resolve(model, mapping)
    qpos, pose = home_pose(model)
    data = mujoco.MjData(model)
    data.qpos[:] = qpos
    mujoco.mj_kinematics(model, data)
    frames = sagittal_frames(model, data, resolved)
    check_legs_coincide(model, resolved, frames)
    anchors, phi = frames.anchors[0], frames.phi[0]
    masses, centres, inertias = _links_mass_com_inertia(model, data, resolved.link)
    along_axes = np.stack([np.cos(phi), np.sin(phi)], axis=1)
    across_axes = np.stack([-np.sin(phi), np.cos(phi)], axis=1)
    offsets = centres - anchors[list(ORIGIN_JOINT)]
    heel, toe, ankle_height = _sole(model, data, resolved, anchors[0], along_axes[FOOT])
    reach = _reach(model, data, resolved.link, anchors[2], along_axes[TORSO])
    lengths = (heel + toe, float(np.linalg.norm(anchors[1] - anchors[0])),
               float(np.linalg.norm(anchors[2] - anchors[1])), reach)
    first = resolved.legs[0]
    return LumpedBody(
        source=_shown(mjcf_path), pose=pose,
        bodies=tuple(tuple(model.body(b).name for b in np.flatnonzero(resolved.link == i)) for i in range(4)),
        mass=tuple(float(m) for m in masses), length=lengths,
        com_along=tuple(float(v) for v in np.sum(offsets * along_axes, axis=1)),
        com_across=tuple(float(v) for v in np.sum(offsets * across_axes, axis=1)),
        inertia=tuple(float(v) for v in inertias),
        ankle_height=ankle_height, heel=heel, toe=toe,
        joint_map=_joint_map(model, qpos, resolved, frames),
        joint_names=tuple(model.joint(j).name for j in first),
        joint_range=tuple(_same_for_legs(model, resolved.legs[:, k], _joint_range) for k in range(3)),
        torque_limit=tuple(_same_for_legs(model, resolved.legs[:, k], _torque_limit) for k in range(3)))


def _shown(path) -> str:
    """``path`` relative to the repository if it lies in it (the same on every machine), else absolute."""
    path = Path(path).resolve()
    try:
        return path.relative_to(ROOT).as_posix()
    except ValueError:
        return str(path)


def _links_mass_com_inertia(model, data, link: np.ndarray):
    """Per link: mass (kg), CoM (x, z) in the world (m), inertia about the pitch axis through it (kg m^2)."""
    masses, centres, inertias = np.zeros(4), np.zeros((4, 2)), np.zeros(4)
    for i in range(4):
        bodies = np.flatnonzero(link == i)
        mass = model.body_mass[bodies]
        if not mass.sum() > 0:
            raise RobotModelError(f"mapping: the planar {LINKS[i]} has no mass")
        position = planar(data.xipos[bodies])
        centre = np.average(position, axis=0, weights=mass)
        rotation = data.ximat[bodies].reshape(-1, 3, 3)
        axis_in_body = rotation.transpose(0, 2, 1) @ PITCH  # e in each body's principal frame
        own = np.einsum("bi,bi->b", axis_in_body ** 2, model.body_inertia[bodies])
        squared = np.sum((position - centre) ** 2, axis=1)  # distance from the axis: the x-z offset
        masses[i], centres[i], inertias[i] = mass.sum(), centre, float(np.sum(own + mass * squared))
    return masses, centres, inertias


def _support(model, data, geoms, direction: np.ndarray) -> np.ndarray:
    """The points (n, 3) of the geoms farthest along the world ``direction`` (3,) (each geom's candidates:
    a sphere's one, a capsule's or a cylinder's at each end, a box's corners: exact but for a cylinder's
    cap facing ``direction``, four points of its rim); :class:`RobotModelError`
    naming a geom of another type."""
    points = []
    for g in geoms:
        centre, rotation, size = data.geom_xpos[g], data.geom_xmat[g].reshape(3, 3), model.geom_size[g]
        kind = mujoco.mjtGeom(int(model.geom_type[g]))
        if kind == mujoco.mjtGeom.mjGEOM_SPHERE:
            points.append(centre + size[0] * direction)
        elif kind in (mujoco.mjtGeom.mjGEOM_CAPSULE, mujoco.mjtGeom.mjGEOM_CYLINDER):
            axis = rotation[:, 2]
            radial = direction - (direction @ axis) * axis
            norm = np.linalg.norm(radial)
            if kind == mujoco.mjtGeom.mjGEOM_CAPSULE:
                rims = [direction]
            elif norm > 1e-12:
                rims = [radial / norm]
            else:  # a flat cap facing ``direction``: its rim's four points on the geom's own x and y axes
                rims = [sign * rotation[:, i] for sign in (-1.0, 1.0) for i in (0, 1)]
            for end in (-1.0, 1.0):
                points.extend(centre + end * size[1] * axis + size[0] * rim for rim in rims)
        elif kind == mujoco.mjtGeom.mjGEOM_BOX:
            corners = np.array(np.meshgrid([-1, 1], [-1, 1], [-1, 1])).reshape(3, -1).T * size
            points.extend(centre + corners @ rotation.T)
        else:
            name = model.geom(g).name or f"#{g}"
            raise RobotModelError(f"geom {name!r}: a contact geom of type {kind.name}; the "
                                  "lumping reads spheres, capsules, cylinders and boxes")
    return np.array(points).reshape(-1, 3)


def _contact_geoms(model, bodies) -> np.ndarray:
    geoms = np.flatnonzero(np.isin(model.geom_bodyid, bodies))
    return geoms[(model.geom_contype[geoms] != 0) | (model.geom_conaffinity[geoms] != 0)]


def _sole(model, data, resolved, ankle, forward) -> tuple[float, float, float]:
    """heel, toe (m, behind and ahead of the ankle along the foot) and the ankle's height above the sole (m)."""
    geoms = _contact_geoms(model, np.flatnonzero(resolved.link == FOOT))
    if geoms.size == 0:
        raise RobotModelError("mapping: the feet have no contact geom (contype or conaffinity non-zero)")
    up = np.array([-forward[1], forward[0]])
    down3 = -np.array([up[0], 0.0, up[1]])
    relative = planar(_support(model, data, geoms, down3)) - ankle
    height = relative @ up
    on_sole = relative[height <= height.min() + SOLE_TOLERANCE] @ forward
    return float(-on_sole.min()), float(on_sole.max()), float(-height.min())


def _reach(model, data, link, hip, axis) -> float:
    """The torso's reach, m: its contact geoms' farthest point from the hip along its axis."""
    geoms = _contact_geoms(model, np.flatnonzero(link == TORSO))
    if geoms.size == 0:
        raise RobotModelError("mapping: the torso has no contact geom (contype or conaffinity non-zero)")
    return float(np.max((planar(_support(model, data, geoms, np.array([axis[0], 0.0, axis[1]]))) - hip) @ axis))


def _joint_map(model, qpos, resolved, frames: Frames) -> JointMap:
    """sign and offset per planar joint, read at the pose (module docstring), the same for every leg."""
    relative = np.diff(frames.phi, axis=1)  # (legs, 3): above minus below
    hinge = qpos[model.jnt_qposadr[resolved.legs]]
    offsets = np.vectorize(wrap)(hinge - frames.sign * relative)
    if np.ptp(offsets, axis=0).max() > RIGHT_ANGLE_TOLERANCE:
        raise RobotModelError("mapping: the legs' hinges differ at the pose (the legs must move as one)")
    quarter = np.round(offsets / (np.pi / 2)) * (np.pi / 2)
    offsets = np.where(np.abs(offsets - quarter) <= RIGHT_ANGLE_TOLERANCE, quarter, offsets)
    return JointMap(sign=tuple(float(s) for s in frames.sign[0]), offset=tuple(float(o) for o in offsets[0]),
                    legs=len(resolved.legs))


def _joint_range(model, j: int):
    return (float(model.jnt_range[j, 0]), float(model.jnt_range[j, 1])) if model.jnt_limited[j] else None


def _torque_limit(model, j: int):
    """One hinge's torque range (lo, hi), N m: the sum over its actuators of each one's (a motor's control
    range times its gain and gear, within its force range times its gear), within the joint's actuator
    force range; (0, 0) if no actuator drives it, None if nothing bounds it."""
    total = np.zeros(2)
    for a in np.flatnonzero((model.actuator_trntype == mujoco.mjtTrn.mjTRN_JOINT) & (model.actuator_trnid[:, 0] == j)):
        gear, bounds = model.actuator_gear[a, 0], [np.array([-np.inf, np.inf])]
        motor = (model.actuator_gaintype[a] == mujoco.mjtGain.mjGAIN_FIXED
                 and model.actuator_biastype[a] == mujoco.mjtBias.mjBIAS_NONE
                 and model.actuator_dyntype[a] == mujoco.mjtDyn.mjDYN_NONE)
        if motor and model.actuator_ctrllimited[a]:
            bounds.append(model.actuator_gainprm[a, 0] * model.actuator_ctrlrange[a])
        if model.actuator_forcelimited[a]:
            bounds.append(model.actuator_forcerange[a])
        force = (max(min(b) for b in bounds), min(max(b) for b in bounds))
        total += np.sort(gear * np.array(force)) if np.all(np.isfinite(force)) else (-np.inf, np.inf)
    if model.jnt_actfrclimited[j]:
        total = np.array([max(total[0], model.jnt_actfrcrange[j, 0]), min(total[1], model.jnt_actfrcrange[j, 1])])
    return (float(total[0]), float(total[1])) if np.all(np.isfinite(total)) else None


def _same_for_legs(model, joints, read):
    values = [read(model, int(j)) for j in joints]
    for j, value in zip(joints[1:], values[1:]):
        if value != values[0]:
            raise RobotModelError(f"joint {model.joint(int(j)).name!r}: its range or torque {value} differs from "
                                  f"{model.joint(int(joints[0])).name!r}'s {values[0]} (the legs must be alike)")
    return values[0]
