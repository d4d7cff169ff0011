"""What the floor does to the robot, read from MuJoCo's contacts after ``mj_forward`` (or a step).

:func:`read` gives one :class:`Contacts` per sample: the floor's total force on the robot, the centre of
pressure, whether the foot touches, whether it lies flat, and which other links touch. The simulation
loop (:mod:`biped.mujoco.sim`) calls it before and after each command; nothing else reads MuJoCo's
contact list. Lengths in m, forces in N.
"""

from __future__ import annotations

from typing import NamedTuple

import mujoco
import numpy as np

from ..model.kinematics import foot_offset, sole_length
from .mjcf import Robot, non_foot_floor_contacts

#: A contact point within this fraction of the foot's half length from the heel (toe) counts as the
#: heel (toe) on the floor.
FLAT_FRACTION = 0.05


class Contacts(NamedTuple):
    """The floor's contacts at one sample.

    grf : (2,) N, the floor's total contact force on the robot (x, vertical).
    cop : m, x of the centre of pressure (the contact points weighted by their normal force); where
        nothing touches, the foot centre's x (and ``grf`` is 0).
    foot : bool, the foot touches the floor.
    others : list of the names of the other links touching the floor.
    flat : bool, the foot touches near both its heel and its toe (:func:`foot_flat`).
    """

    grf: np.ndarray
    cop: float
    foot: bool
    others: list
    flat: bool


def floor_contacts(robot: Robot, d: mujoco.MjData) -> list[tuple[int, int, int]]:
    """(contact index, geom 1, geom 2) of each contact of the current kinematics between the floor and
    another geom, touching (distance <= 0)."""
    n = d.ncon
    if n == 0:
        return []
    c, floor = d.contact, robot.floor_geom
    return [(i, a, b) for i, (a, b, dist) in enumerate(zip(c.geom1[:n].tolist(), c.geom2[:n].tolist(), c.dist[:n].tolist()))
            if floor in (a, b) and dist <= 0]


def along_foot(robot: Robot, d: mujoco.MjData, touching=None) -> list[float]:
    """Where the foot's floor contacts of the current kinematics lie along the foot, m from its centre
    (``touching``: :func:`floor_contacts`, if already known)."""
    touching = floor_contacts(robot, d) if touching is None else touching
    foot = robot.foot_geom
    on_foot = [i for i, a, b in touching if foot in (a, b)]
    if not on_foot:
        return []
    x0, y0, cos, sin = d.qpos[0], d.qpos[1], np.cos(d.qpos[2]), np.sin(d.qpos[2])
    pos = d.contact.pos
    return [(pos[i, 0] - x0) * cos + (pos[i, 2] - y0) * sin for i in on_foot]


def foot_flat(robot: Robot, along: list[float]) -> bool:
    """The foot is flat when it touches the floor near both its heel and its toe (contact points within
    :data:`FLAT_FRACTION` of the sole's half length from each end); ``along`` from :func:`along_foot`
    (from the foot's CoM, whose sole's centre is ``(toe - heel) / 2 - foot_offset`` from it along the foot)."""
    p = robot.params
    end = (1.0 - FLAT_FRACTION) * sole_length(p) / 2
    centre = (p.toe - p.heel) / 2 - foot_offset(p)[0]
    return bool(along) and min(along) - centre <= -end and max(along) - centre >= end


def read(robot: Robot, d: mujoco.MjData) -> Contacts:
    """The :class:`Contacts` of the current ``mj_forward`` (other links:
    :func:`biped.mujoco.mjcf.non_foot_floor_contacts`)."""
    force6 = np.zeros(6)
    total = np.zeros(3)
    moment_x, normal_sum = 0.0, 0.0
    floor = robot.floor_geom
    touching = floor_contacts(robot, d)
    frames, pos = d.contact.frame, d.contact.pos
    for i, a, _ in touching:
        mujoco.mj_contactForce(robot.model, d, i, force6)
        frame = frames[i].reshape(3, 3)  # rows: normal, tangent 1, tangent 2 (world)
        world = frame.T @ force6[:3]
        if a != floor:  # the force is on geom2 from geom1: point it at the robot
            world = -world
        total += world
        moment_x += pos[i, 0] * force6[0]
        normal_sum += force6[0]
    along = along_foot(robot, d, touching)
    others = non_foot_floor_contacts(robot, d) if len(touching) > len(along) else []
    cop = moment_x / normal_sum if normal_sum > 0 else float(d.qpos[0])
    return Contacts(np.array([total[0], total[2]]), cop, bool(along), others, foot_flat(robot, along))
