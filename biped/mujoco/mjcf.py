"""The robot as a MuJoCo model: an MJCF document generated from :class:`~biped.model.parameters.Parameters`.

Every length, mass and inertia comes from the one ``Parameters`` object (MODEL.md's model); nothing is
read from a file. The sagittal plane is MuJoCo's x-z plane: our x (forward) is MuJoCo's x, our y (up) is
MuJoCo's z, gravity is (0, 0, -g).

Degrees of freedom, in ``qpos`` order (m, rad):

- the foot's floating base: ``root_x`` (slide along x), ``root_z`` (slide along z) and ``root_pitch``
  (hinge), so ``qpos[0:3] = (x0, y0, phi0)``;
- the joints ``ankle`` (foot -> shank), ``knee`` (shank -> thigh), ``hip`` (thigh -> torso):
  ``qpos[3:6] = (phi1 - phi0, phi2 - phi1, phi3 - phi2)``, the relative angles.

Every hinge turns about MuJoCo's -y axis. A rotation about +y turns +x towards -z; about -y it turns +x
towards +z, which is our counter-clockwise sense (x forward, y up). So each link's absolute angle phi_i is
the sum of the hinge angles from the root to it, one to one with MODEL.md's angles, and a positive
generalised force on a joint is a counter-clockwise torque of the link below on the link above: the
sign of :mod:`biped.analysis.inverse_dynamics`' ``tau``.

Each link body above the foot has its frame at its proximal joint with the link along its local +x axis;
its centre of mass sits at (com_i l_i, 0, perp_i) (local +z is the counter-clockwise normal of the link:
MODEL.md's general body; (l_i / 2, 0, 0) in the paper's) with the inertia I_i about the sagittal axis
given explicitly (``<inertial>``), so the collision geometry adds no mass. The foot's frame is its centre
of mass, the ankle at minus :func:`biped.model.kinematics.foot_offset` from it. The foot is a box of
thickness :data:`FOOT_THICKNESS` spanning the sole, ``heel`` behind to ``toe`` ahead of the ankle, its
mid-plane ``ankle_height`` below the ankle (in the paper's body: length l0, centred on the ankle), with
friction ``mu``; the floor is a plane at z = -FOOT_THICKNESS / 2, so the box touches it when the sole is
at height 0 (MODEL.md: the ground is y = 0 under the flat foot). Shank, thigh and torso carry capsules
(contact with the floor only, never with each other: the folded start posture overlaps them) so that a
link other than the foot touching the floor can be seen (:func:`non_foot_floor_contacts`).

Actuators: one ``motor`` per joint with gear 1 and no control limits (``ctrl[0:3]`` in N m), in the
order ankle, knee, hip; then one ``position`` servo per joint (``ctrl[3:6]``, the target angle in rad),
created with zero gains: :func:`set_servo_gains` turns them on, so that MuJoCo's implicit integrator
can take their damping implicitly (a stiff ankle on the light foot is unstable for explicit steps).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from functools import cached_property

import mujoco
import numpy as np

from ..analysis.checks import CheckLimits
from ..model.kinematics import PHI, X, Y, across, chain, foot_offset
from ..model.parameters import Parameters



def _log_warning(message: str) -> None:
    """MuJoCo's warnings (an unstable simulation, a singular inertia matrix) to the ``biped.mujoco`` logger.

    MuJoCo's own handler also appends each one to ``MUJOCO_LOG.TXT`` in the working directory, which
    left a stray file in the repository; MuJoCo still prints the warning on stderr and counts it in
    ``MjData.warning``, which the replays read.
    """
    logging.getLogger("biped.mujoco").debug("MuJoCo: %s", message)


mujoco.set_mju_user_warning(_log_warning)

LINKS = ("foot", "shank", "thigh", "torso")
JOINTS = ("ankle", "knee", "hip")
ROOT_JOINTS = ("root_x", "root_z", "root_pitch")

#: Foot box thickness, m (the model's foot is a flat bar: this only gives the contact a face).
FOOT_THICKNESS = 0.01
#: Foot box width across the sagittal plane, m (no dynamics across the plane: it places the corners).
FOOT_WIDTH = 0.1
#: Radius of the shank, thigh and torso capsules, m (floor-contact detection only).
LINK_RADIUS = 0.02
#: Fraction of the shank's length, from the ankle, left without a capsule: near the ankle the shank is
#: within LINK_RADIUS of the floor in every stance posture, which is no fall.
SHANK_BARE_FRACTION = 0.15
#: Smallest moment of inertia given about the link's own axis, kg m^2 (a bar has none; MuJoCo needs a
#: positive one, and with only sagittal hinges it never enters the dynamics).
AXIAL_INERTIA = 1e-6

#: Contact softness: ``solref`` (time constant s, damping ratio) and ``solimp`` (MuJoCo's impedance).
#: Stiff enough that the stance's 3 m g presses the foot 1.8 micrometres into the floor (configuration
#: 1: ``biped.mujoco.replay.replay(...).q[0, 1]``, checked in tests/test_mujoco_replay.py), soft enough
#: to be stable with steps of 1 ms (MuJoCo keeps the time constant at least 2 steps).
SOLREF = (0.002, 1.0)
SOLIMP = (0.99, 0.999, 0.001, 0.5, 2.0)

#: MuJoCo's default step for the replays, s (each replay sets its own steps; see biped.mujoco.replay).
TIMESTEP = 1e-3


def _vec(*values) -> str:
    return " ".join(repr(float(v)) for v in values)


def mjcf(params: Parameters, *, mu: float = CheckLimits.mu, timestep: float = TIMESTEP) -> str:
    """The MJCF document (XML text) of the robot with ``params``, foot friction ``mu`` (dimensionless).

    ``timestep`` (s) is MuJoCo's integration step; the integrator is RK4.
    """
    if not (isinstance(mu, (int, float)) and np.isfinite(mu) and mu > 0):
        raise ValueError(f"mu: {mu!r} must be a positive number")
    _, l1, l2, l3 = params.lengths
    m0, m1, m2, m3 = params.masses
    i0, i1, i2, i3 = params.inertias
    a1, a2, a3 = np.diag(chain(params))
    e1, e2, e3 = across(params)
    fx, fy = foot_offset(params)
    sole = (-fx + (params.toe - params.heel) / 2 + 0.0, -fy - params.ankle_height + 0.0)  # + 0.0: no -0.0
    h = FOOT_THICKNESS / 2
    solref, solimp = _vec(*SOLREF), _vec(*SOLIMP)

    def inertial(mass, inertia, x, z=0.0):
        # principal axes along the link: the link's axis (x) gets the tiny axial inertia, the sagittal
        # axis (y) the model's I_i, z the same (a bar); triangle inequality holds.
        diagonal = _vec(AXIAL_INERTIA, inertia, inertia)
        return f'<inertial pos="{_vec(x, 0, z)}" mass="{mass!r}" diaginertia="{diagonal}"/>'

    def capsule(name, start, end):
        return (f'<geom name="{name}" type="capsule" fromto="{_vec(start, 0, 0, end, 0, 0)}" size="{LINK_RADIUS!r}" '
                f'contype="1" conaffinity="0" condim="3" friction="{_vec(mu, 0.005, 0.0001)}" '
                f'solref="{solref}" solimp="{solimp}"/>')

    hinge = 'type="hinge" axis="0 -1 0" pos="0 0 0" limited="false" damping="0" armature="0"'
    return f"""<mujoco model="biped">
  <compiler angle="radian" inertiafromgeom="false" autolimits="false"/>
  <option timestep="{timestep!r}" gravity="{_vec(0, 0, -params.g)}" integrator="RK4" cone="elliptic"/>
  <worldbody>
    <geom name="floor" type="plane" pos="{_vec(0, 0, -h)}" size="0 0 1" contype="0" conaffinity="1" condim="3"
          friction="{_vec(mu, 0.005, 0.0001)}" solref="{solref}" solimp="{solimp}"/>
    <body name="foot" pos="0 0 0">
      <joint name="root_x" type="slide" axis="1 0 0" pos="0 0 0" limited="false"/>
      <joint name="root_z" type="slide" axis="0 0 1" pos="0 0 0" limited="false"/>
      <joint name="root_pitch" {hinge}/>
      {inertial(m0, i0, 0.0)}
      <geom name="foot" type="box" pos="{_vec(sole[0], 0, sole[1])}" size="{_vec((params.heel + params.toe) / 2, FOOT_WIDTH / 2, h)}"
            contype="1" conaffinity="0" condim="3" friction="{_vec(mu, 0.005, 0.0001)}" solref="{solref}" solimp="{solimp}"/>
      <body name="shank" pos="{_vec(-fx + 0.0, 0, -fy + 0.0)}">
        <joint name="ankle" {hinge}/>
        {inertial(m1, i1, a1, e1)}
        {capsule("shank", SHANK_BARE_FRACTION * l1, l1)}
        <body name="thigh" pos="{_vec(l1, 0, 0)}">
          <joint name="knee" {hinge}/>
          {inertial(m2, i2, a2, e2)}
          {capsule("thigh", 0.0, l2)}
          <body name="torso" pos="{_vec(l2, 0, 0)}">
            <joint name="hip" {hinge}/>
            {inertial(m3, i3, a3, e3)}
            {capsule("torso", 0.0, l3)}
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="ankle" joint="ankle" gear="1" ctrllimited="false"/>
    <motor name="knee" joint="knee" gear="1" ctrllimited="false"/>
    <motor name="hip" joint="hip" gear="1" ctrllimited="false"/>
    <position name="ankle_pd" joint="ankle" kp="0" kv="0" ctrllimited="false"/>
    <position name="knee_pd" joint="knee" kp="0" kv="0" ctrllimited="false"/>
    <position name="hip_pd" joint="hip" kp="0" kv="0" ctrllimited="false"/>
  </actuator>
</mujoco>
"""


@dataclass(frozen=True, eq=False)
class Robot:
    """A compiled MuJoCo model of the biped and the ids the validation needs.

    model : mujoco.MjModel
    params : Parameters
    mu : float
        Friction coefficient of foot and floor.
    """

    model: mujoco.MjModel
    params: Parameters
    mu: float

    # ids looked up once per Robot (a replay asks for them several times a step)
    @cached_property
    def body_ids(self) -> np.ndarray:
        """MuJoCo body ids of foot, shank, thigh, torso, (4,)."""
        return np.array([mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_BODY, b) for b in LINKS])

    @cached_property
    def floor_geom(self) -> int:
        return mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_GEOM, "floor")

    @cached_property
    def foot_geom(self) -> int:
        return mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_GEOM, "foot")

    def data(self) -> mujoco.MjData:
        return mujoco.MjData(self.model)


def build(params: Parameters, *, mu: float = CheckLimits.mu, timestep: float = TIMESTEP) -> Robot:
    """Compile :func:`mjcf` into a :class:`Robot`."""
    return Robot(model=mujoco.MjModel.from_xml_string(mjcf(params, mu=mu, timestep=timestep)), params=params, mu=mu)


def set_servo_gains(robot: Robot, kp, kd) -> None:
    """Gains of the position servos: ``kp`` (3,) N m/rad and ``kd`` (3,) N m s/rad (ankle, knee, hip);
    the servo torque is kp (ctrl - angle) - kd rate."""
    kp, kd = np.broadcast_to(np.asarray(kp, float), (3,)), np.broadcast_to(np.asarray(kd, float), (3,))
    servos = slice(3, 6)
    robot.model.actuator_gainprm[servos, 0] = kp
    robot.model.actuator_biasprm[servos, 1] = -kp
    robot.model.actuator_biasprm[servos, 2] = -kd


# -- coordinates: MODEL.md's q <-> MuJoCo's qpos ------------------------------------------------------
def generalized(q) -> np.ndarray:
    """MuJoCo's (qpos, or qvel, qacc from qd, qdd) (N, 6) from body coordinates q (N, 12), m and rad.

    (x0, y0, phi0, phi1 - phi0, phi2 - phi1, phi3 - phi2): linear, so rates map the same way.
    """
    q = np.atleast_2d(q)
    phi = q[:, PHI]
    return np.column_stack([q[:, 0], q[:, 1], phi[:, 0], np.diff(phi, axis=1)])


def absolute_angles(qpos) -> np.ndarray:
    """(phi0, phi1, phi2, phi3), rad, (N, 4), from MuJoCo's qpos (N, 6) (or rates from qvel)."""
    qpos = np.atleast_2d(qpos)
    return np.cumsum(qpos[:, 2:6], axis=1)


def body_state(robot: Robot, d: mujoco.MjData) -> np.ndarray:
    """MODEL.md's q (12,) of MuJoCo's current kinematics (after ``mj_kinematics`` or a step): each
    link's centre of mass (``xipos``, x and z), m, and its angle (rad) summed from the hinges (continuous,
    not wrapped; the body frames' orientations ``xmat`` agree, tests/test_mjcf.py)."""
    q = np.zeros(12)
    ids = robot.body_ids
    q[X] = d.xipos[ids, 0]
    q[Y] = d.xipos[ids, 2]
    q[PHI] = absolute_angles(d.qpos)[0]
    return q


def non_foot_floor_contacts(robot: Robot, d: mujoco.MjData) -> list[str]:
    """Names of the links other than the foot touching the floor now (after a step or ``mj_forward``)."""
    n = d.ncon
    pairs = np.column_stack([d.contact.geom1[:n], d.contact.geom2[:n]])
    touching = pairs[(d.contact.dist[:n] <= 0) & np.any(pairs == robot.floor_geom, axis=1)]
    others = set(touching.ravel().tolist()) - {robot.floor_geom, robot.foot_geom}
    return sorted(mujoco.mj_id2name(robot.model, mujoco.mjtObj.mjOBJ_GEOM, g) for g in others)
