"""The Unitree H1 of MuJoCo Menagerie in 3D, untouched, as a world a controller of a planar plan can drive.

:class:`H1World` loads the vendored ``robots/unitree_h1/scene.xml`` exactly as it is (its floor, keyframe
``home``, joint damping 1 N m s/rad and armature 0.1 kg m^2, motors and their ``ctrlrange``); the only thing
it sets is a runtime option, the step ``model.opt.timestep`` = :data:`TIMESTEP` (the file leaves MuJoCo's
default 0.002 s and its Euler integrator, which is kept). It reads, from MuJoCo's 3D state:

- the planar body coordinates q, qd (12,) of MODEL.md (:meth:`H1World.planar_state`): the two legs' mean
  sagittal angles phi0..phi3 and ankle, and each link's CoM placed by the lumped body
  (:meth:`biped.robots.body.LumpedBody.body_coordinates`), which a controller of a planar plan compares
  with its plan;
- the floor's contacts by body name (:meth:`H1World.contacts`): which foot touches, the total force, and
  every other body touching the floor.

:func:`run` steps it through the one loop, :func:`biped.mujoco.sim.run`, under a controller of that loop's
protocol (``__call__(time, observation) -> Command``, ``resting``, ``forward_at_new_step``) with a command of
one torque per actuator: the world gives the loop its state, contacts, actuation, record and result
(the methods :class:`biped.mujoco.sim.Planar` has for the planar robot).

This layer may not import :mod:`biped.robots` (tests/test_layers.py): the world takes the robot's
``Mapping`` and ``LumpedBody`` from its caller (``H1World(h1.MJCF, h1.MAPPING, lump(h1.MJCF, h1.MAPPING))``).
Times in s, lengths in m, angles in rad, forces in N, torques in N m.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import mujoco
import numpy as np

from ..model.kinematics import PHI
from . import sim
from .sim import Command, Perturbation

#: The step, s: a runtime option (``model.opt.timestep``); the model file's own is MuJoCo's default 0.002.
TIMESTEP = 1e-3
#: Central difference step, s, of the CoMs' rates from the angles' and ankle's rates
#: (:meth:`H1World.planar_state`): the rates' error is of order 1e-10 m/s.
RATE_STEP = 1e-6
#: The keyframe the held joints' targets and the start pose come from.
HOME = "home"


class Contacts3D(NamedTuple):
    """The floor's contacts at one sample, read from MuJoCo's contact list by body name.

    grf : (3,) N, the floor's total force on the robot (world x, y, z).
    feet : (2,) bool, each foot (left, right: the mapping's legs' order) touches the floor.
    foot_force : (2,) N, each foot's vertical contact force.
    others : tuple of the names of the other bodies touching the floor, sorted.
    cop : (2,) m, (x, y) of the centre of pressure (the contact points weighted by their normal force); where
        nothing touches, (nan, nan).
    """

    grf: np.ndarray
    feet: np.ndarray
    foot_force: np.ndarray
    others: tuple
    cop: np.ndarray

    @property
    def foot(self) -> bool:
        """A foot touches the floor (the planar :class:`biped.mujoco.contacts.Contacts`' ``foot``)."""
        return bool(np.any(self.feet))


class H1World:
    """The untouched MJCF model ``mjcf_path`` with the joint names of ``mapping`` (a
    :class:`biped.robots.mapping.Mapping`) and the planar body ``body`` lumped from it
    (:class:`biped.robots.body.LumpedBody`); the module docstring says what it reads.

    Assumes the robot's tree hangs from the torso with each leg joint's child below it (the H1): the foot,
    shank and thigh of a leg are the bodies of its ankle, knee and hip joints.
    """

    def __init__(self, mjcf_path, mapping, body, *, timestep: float = TIMESTEP):
        if not (np.isfinite(timestep) and timestep > 0):
            raise ValueError(f"timestep: {timestep!r} s must be a positive number")
        model = mujoco.MjModel.from_xml_path(str(mjcf_path))
        model.opt.timestep = timestep
        self.model, self.mapping, self.body, self.params = model, mapping, body, body.parameters()
        joint = lambda name: model.joint(name).id  # noqa: E731  (a KeyError names a missing joint)
        self.leg_joints = np.array([[joint(n) for n in leg.joints] for leg in mapping.legs])  # (legs, 3)
        self.link_bodies = model.jnt_bodyid[self.leg_joints]  # (legs, 3): foot, shank, thigh
        self.torso_body = model.body(mapping.torso).id
        self.feet = self.link_bodies[:, 0]
        self._foot_index = {int(b): k for k, b in enumerate(self.feet)}
        self.free = int(model.jnt_qposadr[model.body_jntadr[self.torso_body]])
        self.floor_geom = model.geom("floor").id
        self.home = model.key(HOME).qpos.copy()
        self.actuator_of = {int(model.actuator_trnid[a, 0]): a for a in range(model.nu)}
        self.leg_actuators = np.array([[self.actuator_of[int(j)] for j in leg] for leg in self.leg_joints])
        self.held_joints = np.array([joint(n) for n in mapping.held])
        self.held_actuators = np.array([self.actuator_of[int(j)] for j in self.held_joints])
        self.ctrlrange = model.actuator_ctrlrange.copy()
        self.mass = float(model.body_subtreemass[model.body_rootid[self.torso_body]])
        self.weight = self.mass * float(np.linalg.norm(model.opt.gravity))

    def data(self) -> mujoco.MjData:
        return mujoco.MjData(self.model)

    def qpos_of(self, joints) -> np.ndarray:
        """The qpos addresses of hinge ``joints`` (ids)."""
        return self.model.jnt_qposadr[joints]

    def qvel_of(self, joints) -> np.ndarray:
        """The qvel addresses of hinge ``joints`` (ids)."""
        return self.model.jnt_dofadr[joints]

    # -- the planar view of the 3D state ---------------------------------------------------------------
    def planar_angles(self, d: mujoco.MjData):
        """(phi0..phi3 (4,), rad; the ankle (x, z) (2,), m): the legs' mean sagittal angles (the foot's
        forward axis, ankle to knee, knee to hip, the torso's axis projected on the x-z plane) and mean ankle
        position, after ``mj_kinematics``."""
        anchors = d.xanchor[self.leg_joints][..., [0, 2]]  # (legs, 3, 2)
        foot = d.xmat[self.feet].reshape(-1, 3, 3) @ np.asarray(self.mapping.foot_axis, dtype=float)
        torso = d.xmat[self.torso_body].reshape(3, 3) @ np.asarray(self.mapping.torso_axis, dtype=float)
        phi = np.column_stack([np.arctan2(foot[:, 2], foot[:, 0]),
                               _angle(anchors[:, 1] - anchors[:, 0]), _angle(anchors[:, 2] - anchors[:, 1])])
        phi = np.append(np.mean(phi, axis=0), np.arctan2(torso[2], torso[0]))
        return phi, np.mean(anchors[:, 0], axis=0)

    def planar_state(self, d: mujoco.MjData):
        """MODEL.md's q, qd (12,) of the current state (after ``mj_forward``): the angles and ankle of
        :meth:`planar_angles`, the links' CoMs by the lumped body; angular rates minus the links' bodies'
        world y rates (legs' mean), the CoMs' rates by a central difference of :data:`RATE_STEP` s."""
        phi, ankle = self.planar_angles(d)
        velocity, omega, ankle_rate = np.zeros(6), np.zeros(4), np.zeros(2)
        model, body = self.model, mujoco.mjtObj.mjOBJ_BODY
        for k, bodies in enumerate((*self.link_bodies.T, [self.torso_body])):
            for b in bodies:
                mujoco.mj_objectVelocity(model, d, body, int(b), velocity, 0)
                omega[k] -= velocity[1] / len(bodies)  # a turn about +y lowers the planar angle
        for j, shank in zip(self.leg_joints[:, 0], self.link_bodies[:, 1]):
            # the ankle's anchor is fixed in the shank's body: its velocity at the CoM plus omega x arm
            mujoco.mj_objectVelocity(model, d, body, int(shank), velocity, 0)
            w, v, arm = velocity[:3], velocity[3:], d.xanchor[j] - d.xipos[shank]
            ankle_rate += np.array([v[0] + w[1] * arm[2] - w[2] * arm[1],
                                    v[2] + w[0] * arm[1] - w[1] * arm[0]]) / len(self.leg_joints)
        h = RATE_STEP
        q = self.body.body_coordinates(np.stack([phi, phi + h * omega, phi - h * omega]),
                                       np.stack([ankle, ankle + h * ankle_rate, ankle - h * ankle_rate]))
        qd = (q[1] - q[2]) / (2 * h)
        qd[PHI] = omega
        return q[0], qd

    def pelvis(self, qpos) -> np.ndarray:
        """(x, y, z, roll, pitch, yaw) of the torso body's free joint at ``qpos``: position, m, and Z-Y-X
        Euler angles, rad (pitch > 0: the x axis turned down)."""
        q = np.asarray(qpos, dtype=float)[self.free:self.free + 7]
        rot = np.zeros(9)
        mujoco.mju_quat2Mat(rot, q[3:7])
        r = rot.reshape(3, 3)
        return np.array([*q[:3], np.arctan2(r[2, 1], r[2, 2]), np.arcsin(np.clip(-r[2, 0], -1, 1)),
                         np.arctan2(r[1, 0], r[0, 0])])

    # -- what sim.run asks of a world (biped.mujoco.sim.Planar has the same) ----------------------------
    #: The logged keys, and the key of the applied torques (the observation's last torques).
    LOGGED = ("t", "qpos", "qvel", "q", "qd", "request", "ctrl", "grf", "feet", "foot_force", "others", "torso")
    TORQUE = "ctrl"

    def state(self, d: mujoco.MjData):
        """(q, qd) of :meth:`planar_state`."""
        return self.planar_state(d)

    def actuate(self, d: mujoco.MjData, command: Command, torque, forward_at_new_step: bool = False) -> None:
        """The actuators' controls: ``torque`` (nu,) N m clipped to their ``ctrlrange``; then the forward
        dynamics. The H1 has no position servos: a command that switches them on is refused."""
        if command.servo is not None or command.servo_target is not None:
            raise ValueError("H1World: the Menagerie H1 has motors only; a command cannot switch servos on")
        d.ctrl[:] = np.clip(torque, self.ctrlrange[:, 0], self.ctrlrange[:, 1])
        mujoco.mj_forward(self.model, d)

    def saturate(self, d: mujoco.MjData, bound) -> None:
        """Every actuator's control within +-``bound`` (nu,) N m besides its ``ctrlrange``."""
        d.ctrl[:] = np.clip(d.ctrl, -bound, bound)
        mujoco.mj_forward(self.model, d)

    def joint_torque(self, d: mujoco.MjData) -> np.ndarray:
        """The actuators' forces (nu,), N m, of the current ``mj_forward``."""
        return d.actuator_force.copy()

    def record(self, t: float, q, qd, d: mujoco.MjData, after, command: Command) -> tuple:
        """One sample's values of :attr:`LOGGED`, copied (``request``: the command's torques before the
        delay line and the clip)."""
        values = (t, d.qpos, d.qvel, q, qd, np.asarray(command.torque, dtype=float), d.ctrl, after.grf, after.feet,
                  after.foot_force)
        return tuple(np.copy(v) for v in values) + (after.others, np.copy(command.torso))

    def result(self, log: dict, plan_end, links, diverged) -> "Replay3D":
        """The run's :class:`Replay3D` (``links``, the other bodies that touched, are in its ``others``)."""
        a = {key: np.array(v) for key, v in log.items() if key != "others"}
        return Replay3D(t=a["t"], qpos=a["qpos"], qvel=a["qvel"], q=a["q"], qd=a["qd"], request=a["request"],
                        ctrl=a["ctrl"], grf=a["grf"], feet=a["feet"].astype(bool), foot_force=a["foot_force"],
                        others=tuple(log["others"]), planned_torso=a["torso"],
                        plan_end=plan_end if plan_end is not None else len(log["t"]), diverged_at=diverged)

    # -- contacts -------------------------------------------------------------------------------------
    def contacts(self, d: mujoco.MjData) -> Contacts3D:
        """The :class:`Contacts3D` of the current ``mj_forward``: every contact of the floor geom at
        distance <= 0, its other geom's body named."""
        force6, grf, moment, normal = np.zeros(6), np.zeros(3), np.zeros(2), 0.0
        feet, foot_force, others = np.zeros(len(self.feet), bool), np.zeros(len(self.feet)), set()
        c, n, floor = d.contact, d.ncon, self.floor_geom
        geom1, geom2, frames = c.geom1[:n], c.geom2[:n], c.frame[:n]
        for i in np.flatnonzero(((geom1 == floor) | (geom2 == floor)) & (c.dist[:n] <= 0)).tolist():
            mujoco.mj_contactForce(self.model, d, i, force6)
            world = frames[i].reshape(3, 3).T @ force6[:3]
            on_first = int(geom1[i]) == floor
            world = world if on_first else -world  # the force on geom2 from geom1: on the robot
            grf += world
            moment += c.pos[i, :2] * force6[0]
            normal += force6[0]
            body = int(self.model.geom_bodyid[geom2[i] if on_first else geom1[i]])
            k = self._foot_index.get(body)
            if k is None:
                others.add(self.model.body(body).name)
            else:
                feet[k] = True
                foot_force[k] += world[2]
        cop = moment / normal if normal > 0 else np.full(2, np.nan)
        return Contacts3D(grf, feet, foot_force, tuple(sorted(others)), cop)

    # -- the start ------------------------------------------------------------------------------------
    def pose(self, phi, x: float = 0.0) -> np.ndarray:
        """qpos at rest: the keyframe ``home`` with every leg's hinges at planar angles ``phi`` (phi0..phi3)
        through the lumped body's joint map, the torso body turned about y so that its angle is phi3, its x
        at ``x`` and its height such that the feet's lowest contact point is on the floor (z = 0)."""
        phi = np.asarray(phi, dtype=float)
        if phi.shape != (4,) or not np.all(np.isfinite(phi)):
            raise ValueError(f"phi: {phi!r} must be four finite planar angles, rad")
        qpos = self.home.copy()
        for leg in self.leg_joints:
            qpos[self.qpos_of(leg)] = self.body.joint_map.robot_angles(phi)
        d = self.data()
        d.qpos[:] = qpos
        mujoco.mj_kinematics(self.model, d)
        base_phi3 = self.planar_angles(d)[0][3]
        turn, quat = np.empty(4), np.empty(4)
        mujoco.mju_axisAngle2Quat(turn, np.array([0.0, 1.0, 0.0]), base_phi3 - phi[3])
        mujoco.mju_mulQuat(quat, turn, qpos[self.free + 3:self.free + 7])
        qpos[self.free + 3:self.free + 7] = quat
        qpos[self.free] = x
        d.qpos[:] = qpos
        mujoco.mj_kinematics(self.model, d)
        qpos[self.free + 2] -= self.lowest_foot_point(d)
        return qpos

    def lowest_foot_point(self, d: mujoco.MjData) -> float:
        """The lowest z, m, of the feet's contact geoms (spheres and capsules) after ``mj_kinematics``."""
        model, lowest = self.model, np.inf
        colliding = (model.geom_contype | model.geom_conaffinity) > 0
        for g in np.flatnonzero(np.isin(model.geom_bodyid, self.feet) & colliding):
            kind, size = model.geom_type[g], model.geom_size[g]
            if kind == mujoco.mjtGeom.mjGEOM_SPHERE:
                low = d.geom_xpos[g, 2] - size[0]
            elif kind == mujoco.mjtGeom.mjGEOM_CAPSULE:
                low = d.geom_xpos[g, 2] - abs(d.geom_xmat[g, 8]) * size[1] - size[0]
            else:
                raise ValueError(f"foot geom {g}: only spheres and capsules are placed on the floor")
            lowest = min(lowest, low)
        return float(lowest)


def _angle(direction) -> np.ndarray:
    return np.arctan2(direction[..., 1], direction[..., 0])


@dataclass(frozen=True, eq=False)
class Replay3D:
    """A run of :func:`run`, one row per sample (M samples).

    t : (M,) s.  qpos, qvel : MuJoCo's state at ``t``.  q, qd : (M, 12), the planar view
    (:meth:`H1World.planar_state`).  request, ctrl : (M, nu), the controller's torques and the ones applied
    (after the delay line, clipped to ``ctrlrange``).  grf : (M, 3) N.  feet : (M, 2) bool.
    foot_force : (M, 2) N.  others : per sample, the other bodies touching the floor.
    planned_torso : (M,) rad, the commands' ``torso``.  plan_end : index of the first ``hold`` sample (M if
    none).  diverged_at : s, where a blow-up stopped the run, or None.
    """

    t: np.ndarray
    qpos: np.ndarray
    qvel: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    request: np.ndarray
    ctrl: np.ndarray
    grf: np.ndarray
    feet: np.ndarray
    foot_force: np.ndarray
    others: tuple
    planned_torso: np.ndarray
    plan_end: int
    diverged_at: float | None


def run(world: H1World, d: mujoco.MjData, controller, *, start: float = 0.0, delay: float = 0.0,
        until: float | None = None) -> Replay3D:
    """Step ``world`` from ``d`` under ``controller`` through :func:`biped.mujoco.sim.run` until its ``last``
    command, a blow-up (a rate beyond :data:`biped.mujoco.sim.DIVERGED_RATE`) or the clock passing ``until``,
    s; every command's torques reach the actuators ``delay`` s late (the delay line) and are clipped to
    their ``ctrlrange``; ``sim.run`` takes each step, with the model's own integrator (the commands ask
    for "implicit"): nothing here steps MuJoCo."""
    return sim.run(world, d, controller, start=start, perturbation=Perturbation(delay=delay), until=until)
