"""A robot lumped into the paper's four planar links: :class:`LumpedBody`, what :func:`biped.robots.lump.lump`
returns.

Each link has a frame in the sagittal plane (MODEL.md's x forward, y up): its origin at its lower joint
(the foot's and the shank's at the ankle, the thigh's at the knee, the torso's at the hip) and its "along"
axis at the link's angle phi_i (the foot's forward direction, ankle to knee, knee to hip, the torso's axis
upwards); "across" is the along axis turned by +90 degrees (counter-clockwise: for an upright shank,
backwards; for a flat foot, up). A link's CoM is at ``com_along`` along and ``com_across`` across from its
origin. The paper's model is the special case of CoMs at mid-link (along l_i / 2, across 0; the foot's at
the ankle) and an ankle at the sole's centre with no height.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from ..model.kinematics import PHI, X, Y, centre_of_mass
from ..model.parameters import Parameters
from .mapping import FLEXION_NAMES, JOINTS, LINKS, JointMap

#: The joint each link's frame starts at (foot, shank: ankle 0; thigh: knee 1; torso: hip 2).
ORIGIN_JOINT = (0, 0, 1, 2)


@dataclass(frozen=True)
class LumpedBody:
    """A robot's four planar links (foot, shank, thigh, torso), both legs summed, everything above the hips
    (arms, head, waist, hip yaw and roll links) in the torso, at the pose named by ``pose``.

    source : the MJCF file lumped (relative to the repository if in it). pose : which pose (the keyframe
        ``home`` or ``qpos0``, :func:`biped.robots.tree.home_pose`).
    bodies : per link, the MuJoCo bodies in it.
    mass : per link, kg.
    length : per link, m: the foot's sole (``heel + toe``), the shank's ankle-knee and the thigh's knee-hip
        distance, the torso's reach from the hip to the farthest point of its contact geoms along its axis.
    com_along, com_across : per link, m: the CoM in the link's frame (module docstring).
    inertia : per link, kg m^2: about the pitch axis through the link's CoM (each body's inertia tensor
        turned to the world, plus its mass times its squared distance from that axis).
    ankle_height : m, the ankle above the sole (the foot's lowest contact points) along the foot's normal.
    heel, toe : m, how far the sole reaches behind and ahead of the ankle along the foot.
    joint_map : the robot's hinge angles and torques against the planar ones (:class:`JointMap`).
    joint_names : per planar joint (ankle, knee, hip), the first leg's MuJoCo joint.
    joint_range : per planar joint, the robot's hinge range (lo, hi), rad, in the robot's convention; None
        if the joint has no range.
    torque_limit : per planar joint, one leg's hinge torque range (lo, hi), N m: the sum over its actuators
        of each one's control range times gain and gear (a motor), within its force range, and all within the
        joint's actuator force range; (0, 0) for a joint no actuator drives, None if nothing bounds it.
    """

    source: str
    pose: str
    bodies: tuple[tuple[str, ...], ...]
    mass: tuple[float, float, float, float]
    length: tuple[float, float, float, float]
    com_along: tuple[float, float, float, float]
    com_across: tuple[float, float, float, float]
    inertia: tuple[float, float, float, float]
    ankle_height: float
    heel: float
    toe: float
    joint_map: JointMap
    joint_names: tuple[str, str, str]
    joint_range: tuple
    torque_limit: tuple

    @property
    def total_mass(self) -> float:
        """kg, the four links together (the robot's whole mass)."""
        return float(sum(self.mass))

    @property
    def com_fraction(self) -> tuple[float, float]:
        """The shank's and thigh's CoM as a fraction of the way from their lower joint to their upper one."""
        return (self.com_along[1] / self.length[1], self.com_along[2] / self.length[2])

    def flexion_ranges(self) -> dict[str, tuple[float, float] | None]:
        """The robot's ranges as the checks' angles (``ankle``: phi1 - phi0, ``knee``: phi2 - phi1, ``hip``:
        phi2 - phi3), rad, keyed by joint."""
        return {j: None if r is None else self.joint_map.flexion_range(k, r)
                for k, (j, r) in enumerate(zip(JOINTS, self.joint_range))}

    def body_coordinates(self, phi, ankle=(0.0, 0.0)) -> np.ndarray:
        """q (N, 12) in MODEL.md's order with each link's true CoM, from the angles phi0..phi3 (N, 4), rad,
        and the ankle's position (N, 2), m."""
        phi = np.atleast_2d(np.asarray(phi, dtype=float))
        ankle = np.broadcast_to(np.asarray(ankle, dtype=float), (phi.shape[0], 2))
        along = np.stack([np.cos(phi), np.sin(phi)], axis=-1)  # (N, 4, 2)
        across = np.stack([-np.sin(phi), np.cos(phi)], axis=-1)
        knee = ankle + self.length[1] * along[:, 1]
        joints = (ankle, knee, knee + self.length[2] * along[:, 2])
        q = np.zeros((phi.shape[0], 12))
        for i in range(4):
            com = joints[ORIGIN_JOINT[i]] + self.com_along[i] * along[:, i] + self.com_across[i] * across[:, i]
            q[:, X[i]], q[:, Y[i]], q[:, PHI[i]] = com[:, 0], com[:, 1], phi[:, i]
        return q

    def com(self, phi, ankle=(0.0, 0.0)) -> np.ndarray:
        """The whole-body CoM (x, y), m, (N, 2), at the angles phi0..phi3 (N, 4), rad, with the ankle at
        ``ankle`` (N, 2), m: MODEL.md's mass-weighted sum (:func:`biped.model.kinematics.centre_of_mass`)
        over the links' true CoMs."""
        return centre_of_mass(self.body_coordinates(phi, ankle), self.parameters())

    def parameters(self, **changes) -> Parameters:
        """This robot's general planar body (MODEL.md, "The general body") as
        :class:`~biped.model.parameters.Parameters`, the rest its defaults or ``changes``.

        Exact: the lengths (l0 the sole's ``heel + toe``, l3 the torso's reach), the masses, the inertias
        about each link's CoM, the CoMs (``com1``..``com3`` = ``com_along / length``, ``perp1``..``perp3`` =
        ``com_across``, both in the link frames of this module, which are the model's: along from the lower
        joint, across counter-clockwise of the link's direction; the foot's ``com0`` = (``heel`` +
        ``com_along``) / l0 of the sole from the heel, ``perp0`` = ``com_across`` above the ankle), the
        ankle's height and the sole's ``heel`` and ``toe``. The held joints (arms, waist, hip yaw and roll)
        stay at the pose, and the robot's small lateral asymmetry is not in a planar model.
        """
        values = {f"l{i}": self.length[i] for i in range(4)}
        values.update({f"m{i}": self.mass[i] for i in range(4)})
        values.update({f"I{i}": self.inertia[i] for i in range(4)})
        values["com0"] = (self.heel + self.com_along[0]) / self.length[0]
        values.update({f"com{i}": self.com_along[i] / self.length[i] for i in range(1, 4)})
        values.update({f"perp{i}": self.com_across[i] for i in range(4)})
        values.update(ankle_height=self.ankle_height, heel=self.heel, toe=self.toe)
        values.update(changes)
        return Parameters(**values)

    def as_dict(self) -> dict:
        """Every field as plain Python values (for JSON), with ``total_mass``, ``com_fraction`` and
        ``flexion_ranges``; lists per link follow :data:`~biped.robots.mapping.LINKS`."""
        out = asdict(self)
        out["bodies"] = {link: list(b) for link, b in zip(LINKS, self.bodies)}
        out["joint_map"] = {"sign": list(self.joint_map.sign), "offset": list(self.joint_map.offset),
                            "legs": self.joint_map.legs}
        for name in ("joint_range", "torque_limit"):
            out[name] = {j: None if r is None else list(r) for j, r in zip(JOINTS, getattr(self, name))}
        out["joint_names"] = dict(zip(JOINTS, self.joint_names))
        out["total_mass"] = self.total_mass
        out["com_fraction"] = {"shank": self.com_fraction[0], "thigh": self.com_fraction[1]}
        out["flexion_ranges"] = {f"{j} ({n})": None if r is None else list(r)
                                 for (j, r), n in zip(self.flexion_ranges().items(), FLEXION_NAMES)}
        for name in ("mass", "length", "com_along", "com_across", "inertia"):
            out[name] = dict(zip(LINKS, getattr(self, name)))
        return out
