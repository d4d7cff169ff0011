"""Which joints of a MuJoCo model are the planar model's joints, and the maps of angles and torques.

A :class:`Mapping` names, per leg, the MuJoCo hinge joints that are the planar ankle, knee and hip (pitch),
the body that carries the torso's axis, and every other joint of the robot, which the lumping holds at the
pose (:data:`Mapping.held`: hip yaw and roll, the waist, the arms). The bodies of each planar link follow
from the tree (:func:`biped.robots.tree.resolve`): a body belongs to the foot if it lies beyond an ankle
joint, away from the torso, else to the shank if beyond a knee, else to the thigh if beyond a hip, else to
the torso. The tree may hang from the torso (the H1's pelvis) or from a foot.

Planar angles are MODEL.md's: phi_i counter-clockwise from +x in the sagittal plane (x forward, y up),
phi0 the foot's forward direction, phi1 the shank's (ankle to knee), phi2 the thigh's (knee to hip), phi3
the torso's (hip upwards). Each planar joint's relative angle is the link above minus the link below:
ankle phi1 - phi0, knee phi2 - phi1, hip phi3 - phi2, and the planar joint torque tau_j
(:mod:`biped.analysis.inverse_dynamics`, the link below on the link above, counter-clockwise) does work
tau_j (omega_above - omega_below). The checks' conventions (:mod:`biped.analysis.checks`) are the ankle
angle phi1 - phi0 (pi/2 with the shank upright on a flat foot), knee flexion phi2 - phi1 and hip flexion
phi2 - phi3: the relative angles times :data:`FLEXION_SIGN`.

A robot's hinge angle is affine in the relative angle (:class:`JointMap`): q_j = sign_j rel_j + offset_j,
sign_j = +1 or -1 (a turn q of the hinge's child about the world's +y, whose x-z plane is the sagittal
plane, turns the child's planar angle by -q: the sign is minus the axis's y component if the child is on
the torso's side, plus it if not), offset_j read from the model at its pose (:func:`biped.robots.lump.lump`).
For the Unitree H1 (axes +y, children below) this is hip pitch = phi3 - phi2 = -(hip flexion), knee =
phi2 - phi1 = knee flexion, ankle = (phi1 - phi0) - pi/2; with both legs moving together each leg's joint
carries half the planar torque: tau_leg = sign_j tau_j / legs. tests/test_robots.py checks all of it against
MuJoCo.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: The planar links and joints, in MODEL.md's order (foot 0 ... torso 3; ankle, knee, hip).
LINKS = ("foot", "shank", "thigh", "torso")
JOINTS = ("ankle", "knee", "hip")

#: The checks' angle per joint over the relative angle (above minus below): ankle angle phi1 - phi0,
#: knee flexion phi2 - phi1, hip flexion phi2 - phi3.
FLEXION_SIGN = (1.0, 1.0, -1.0)
FLEXION_NAMES = ("ankle angle phi1 - phi0", "knee flexion phi2 - phi1", "hip flexion phi2 - phi3")


class RobotModelError(ValueError):
    """A robot file or a mapping that cannot be lumped; the message names the file, body or joint."""


@dataclass(frozen=True)
class Leg:
    """The names of one leg's pitch joints in the MuJoCo model (hinges)."""

    ankle: str
    knee: str
    hip: str

    @property
    def joints(self) -> tuple[str, str, str]:
        """(ankle, knee, hip), the order of :data:`JOINTS`."""
        return (self.ankle, self.knee, self.hip)


@dataclass(frozen=True)
class Mapping:
    """Which MuJoCo joints and bodies form the planar links and joints.

    torso : the body that carries the torso's axis (the H1's pelvis).
    legs : the legs that move together as the planar leg (two for a two-footed jump); their joints in the
        sagittal plane must coincide at the pose.
    held : every other joint of the robot (besides its top body's free joint): held at the pose, its bodies
        lumped into the link that carries them. A joint neither here nor in ``legs`` is refused by name.
    torso_axis : the torso's direction (hip upwards, phi3) in the torso body's frame, 1.
    foot_axis : the foot's forward direction (phi0) in the foot body's frame, 1.
    """

    torso: str
    legs: tuple[Leg, ...]
    held: tuple[str, ...] = ()
    torso_axis: tuple[float, float, float] = (0.0, 0.0, 1.0)
    foot_axis: tuple[float, float, float] = (1.0, 0.0, 0.0)

    def __post_init__(self):
        if not isinstance(self.torso, str) or not self.torso:
            raise RobotModelError(f"mapping: torso {self.torso!r} must be a body's name")
        if not self.legs or not all(isinstance(leg, Leg) for leg in self.legs):
            raise RobotModelError("mapping: legs must be one or more Leg(ankle, knee, hip)")
        names = [n for leg in self.legs for n in leg.joints] + list(self.held)
        for name in names:
            if not isinstance(name, str) or not name:
                raise RobotModelError(f"mapping: joint {name!r} must be a joint's name")
        twice = sorted({n for n in names if names.count(n) > 1})
        if twice:
            raise RobotModelError(f"mapping: joint {twice[0]!r} is named more than once")
        for name in ("torso_axis", "foot_axis"):
            axis = np.asarray(getattr(self, name), dtype=float)
            if axis.shape != (3,) or not np.all(np.isfinite(axis)) or np.linalg.norm(axis) == 0:
                raise RobotModelError(f"mapping: {name} {getattr(self, name)!r} must be a non-zero 3-vector")

    @property
    def leg_joints(self) -> tuple[str, ...]:
        return tuple(n for leg in self.legs for n in leg.joints)


@dataclass(frozen=True)
class JointMap:
    """The robot's hinge angles and torques against the planar model's, per joint (ankle, knee, hip).

    sign : +1 or -1 per joint: d q_robot / d (phi_above - phi_below).
    offset : rad per joint: q_robot at phi_above - phi_below = 0.
    legs : how many robot legs the planar leg stands for (their torques add up to the planar one).
    """

    sign: tuple[float, float, float]
    offset: tuple[float, float, float]
    legs: int

    def robot_angles(self, phi) -> np.ndarray:
        """The robot's hinge angles (ankle, knee, hip), rad, (..., 3), from planar angles phi0..phi3 (..., 4)."""
        phi = np.asarray(phi, dtype=float)
        relative = np.diff(phi, axis=-1)
        return np.asarray(self.sign) * relative + np.asarray(self.offset)

    def body_angles(self, joints, phi0=0.0) -> np.ndarray:
        """Planar angles phi0..phi3, rad, (..., 4), from the robot's hinge angles (ankle, knee, hip) (..., 3)
        and the foot's angle ``phi0`` (0: flat)."""
        joints = np.asarray(joints, dtype=float)
        relative = (joints - np.asarray(self.offset)) * np.asarray(self.sign)
        start = np.broadcast_to(np.asarray(phi0, dtype=float), joints.shape[:-1])[..., None]
        return np.concatenate([start, start + np.cumsum(relative, axis=-1)], axis=-1)

    def robot_torques(self, tau) -> np.ndarray:
        """Each robot leg's hinge torques (ankle, knee, hip), N m, (..., 3), from the planar joint torques."""
        return np.asarray(self.sign) * np.asarray(tau, dtype=float) / self.legs

    def planar_torques(self, tau_leg) -> np.ndarray:
        """The planar joint torques, N m, (..., 3), from each leg's equal hinge torques (ankle, knee, hip)."""
        return np.asarray(self.sign) * np.asarray(tau_leg, dtype=float) * self.legs

    def flexion_range(self, joint: int, robot_range) -> tuple[float, float]:
        """A robot hinge's range (lo, hi), rad, as the checks' angle of ``joint`` (0 ankle, 1 knee, 2 hip;
        :data:`FLEXION_NAMES`), (lo, hi) rad."""
        ends = [FLEXION_SIGN[joint] * self.sign[joint] * (q - self.offset[joint]) for q in robot_range]
        return (min(ends), max(ends))


def wrap(angle: float) -> float:
    """``angle`` brought into (-pi, pi], rad."""
    return angle - 2 * math.pi * math.ceil((angle - math.pi) / (2 * math.pi))
