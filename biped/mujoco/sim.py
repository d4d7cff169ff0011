"""The one MuJoCo stepping loop: every replay, closed loop, weighing and campaign trial runs through :func:`run`.

A run is a world (the model of :mod:`biped.mujoco.mjcf`, built from Parameters and a
:class:`Perturbation`), a controller and the loop. At every sample the loop

1. computes MuJoCo's forward dynamics of the state, moves the floor if the perturbation's step between
   floors is due, and stops if the state has blown up (a joint rate beyond :data:`DIVERGED_RATE`);
2. hands the controller the time, the state in body coordinates and the floor's contacts
   (:class:`Observation`) and takes its :class:`Command`: motor torques, servo targets, the step to take;
3. passes the torques through the actuators: a delay line (the perturbation's ``delay``) and a
   saturation at the torque limit (and at the controller's own bound, if it sets one);
4. records the sample (:class:`Replay`) and steps: RK4 (``mj_RungeKutta``) along a plan, MuJoCo's
   implicit integrator (``mj_step``) while the position servos hold a posture.

A controller is any object with ``__call__(time, observation) -> Command`` and the attributes
``resting`` (the torques, (3,) N m, that the joints hold before a delayed first command arrives) and
``forward_at_new_step`` (whether a sample's forward dynamics after the command already use the coming
step's length; see :class:`Command`). The controllers: :class:`biped.mujoco.tracking.PlanReplay` (open
loop, PD tracking, the landing servo and the hold), :class:`biped.mujoco.closed_loop.ClosedLoop` (the
re-planning closed loop) and :class:`biped.mujoco.weighing.Stand` (standing still on the scale).

Times in s, lengths in m, angles in rad, forces in N, torques in N m.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import mujoco
import numpy as np

from ..model.kinematics import ANGLES, PHI, CentreOfMassSamples, X, Y
from . import contacts as floor
from .mjcf import Robot, body_state, build, generalized, set_servo_gains
from .plan import interpolate

#: A joint rate beyond this (rad/s or m/s) means the simulation has blown up (a controller made
#: unstable by a delay, say): the run stops there and says so.
DIVERGED_RATE = 1e3
#: The ankle this high over the floor, m, means the robot is in flight (takeoff and touchdown are the
#: contact changes around the first such sample).
LIFT_HEIGHT = 0.01
#: MuJoCo's step while the position servos hold a posture, s.
HOLD_STEP = 5e-4


@dataclass(frozen=True)
class Perturbation:
    """What the world does differently from the plan's model; the controller is not told.

    torso_mass_factor : the torso's mass m3 and inertia I3 times this (> 0).
    initial_angle_error : (3,) rad, added to the start posture's phi1, phi2, phi3 (the ankle stays on the floor).
    delay : s (>= 0), every delayed motor command reaches its joint this much later; before the first one
        arrives the joints hold the start posture against gravity (the controller's ``resting`` torques).
    mu : friction coefficient of foot and floor, or None for the model's default
        (:class:`biped.analysis.checks.CheckLimits`' mu).
    floor_shift : m (|floor_shift| < 0.5), the floor moves up by this much once the foot is half way to its
        planned landing place, in the air: a landing floor higher (> 0) or lower (< 0) than the takeoff
        floor, so the foot touches down early or late against the plan.
    joint_damping : (3,) N m s/rad (>= 0), viscous friction in the ankle, knee and hip (MuJoCo's
        ``dof_damping``; the model has none).
    armature : (3,) kg m^2 (>= 0), the rotors' reflected inertia at the ankle, knee and hip (MuJoCo's
        ``dof_armature``; the model has none).
    """

    torso_mass_factor: float = 1.0
    initial_angle_error: tuple = (0.0, 0.0, 0.0)
    delay: float = 0.0
    mu: float | None = None
    floor_shift: float = 0.0
    joint_damping: tuple = (0.0, 0.0, 0.0)
    armature: tuple = (0.0, 0.0, 0.0)

    def __post_init__(self):
        if not (np.isfinite(self.torso_mass_factor) and self.torso_mass_factor > 0):
            raise ValueError(f"torso_mass_factor: {self.torso_mass_factor!r} must be a positive number")
        if not (np.isfinite(self.delay) and self.delay >= 0):
            raise ValueError(f"delay: {self.delay!r} s must be a non-negative number")
        if not (np.isfinite(self.floor_shift) and abs(self.floor_shift) < 0.5):
            raise ValueError(f"floor_shift: {self.floor_shift!r} must be a finite number of m, below 0.5 in size")
        if self.mu is not None and not (np.isfinite(self.mu) and self.mu > 0):
            raise ValueError(f"mu: {self.mu!r} must be a positive friction coefficient")
        error = np.asarray(self.initial_angle_error, dtype=float)
        if error.shape != (3,) or not np.all(np.isfinite(error)):
            raise ValueError(f"initial_angle_error: {self.initial_angle_error!r} must be three finite angles, rad")
        for name, unit in (("joint_damping", "N m s/rad"), ("armature", "kg m^2")):
            value = np.asarray(getattr(self, name), dtype=float)
            if value.shape != (3,) or not np.all(np.isfinite(value) & (value >= 0)):
                raise ValueError(f"{name}: {getattr(self, name)!r} must be three non-negative numbers, {unit}")

    def model_params(self, params):
        """The world's Parameters: ``params`` with the torso's mass and inertia scaled."""
        f = self.torso_mass_factor
        return params.replace(m3=params.m3 * f, I3=params.I3 * f)

    def robot(self, params) -> Robot:
        """The world's MuJoCo model (:func:`biped.mujoco.mjcf.build`) of the plan's ``params``, with the
        joints' damping and armature."""
        robot = build(self.model_params(params), **({} if self.mu is None else {"mu": self.mu}))
        joints = slice(3, 6)  # the hinges' dofs after the root's x, z and pitch
        robot.model.dof_damping[joints] = np.asarray(self.joint_damping, dtype=float)
        robot.model.dof_armature[joints] = np.asarray(self.armature, dtype=float)
        return robot

    def start(self, q0) -> np.ndarray:
        """MuJoCo's start qpos (6,) from the plan's first body coordinates ``q0`` (12,), angle errors added."""
        start_q = np.array(q0, dtype=float)
        start_q[ANGLES] += np.asarray(self.initial_angle_error, dtype=float)
        return generalized(start_q)[0]


@dataclass(frozen=True, eq=False)
class Observation:
    """What a controller sees at one sample: ``q``, ``qd`` (12,), MODEL.md's body coordinates and rates of
    MuJoCo's state; ``data``, MuJoCo's MjData (``data.qpos``, ``data.qvel``: read, never written);
    ``contacts`` (:class:`biped.mujoco.contacts.Contacts`) before this sample's command; ``last_torque``
    (3,), the joint torques recorded at the previous sample (None at the first)."""

    q: np.ndarray
    qd: np.ndarray
    data: mujoco.MjData
    contacts: floor.Contacts
    last_torque: np.ndarray | None


@dataclass(frozen=True, eq=False)
class Command:
    """A controller's answer at one sample.

    torque : (3,) N m, the motor torques (ankle, knee, hip), before the delay line and the saturation.
    step : s, the step to take after this sample (None with ``last``).
    next_time : s, the controller's clock after that step (the controller keeps the clock: a replay's
        samples are its plan's times, not a sum of steps).
    torso : rad, the torso angle phi3 the controller is steering to (the fall check measures from it).
    integrator : "rk4" (``mj_RungeKutta``, order 4) or "implicit" (``mj_step``: the planar robot's servos
        switch the model to MuJoCo's implicitfast integrator, for their damping; the H1 keeps its file's).
    servo : (kp, kd), each (3,), to switch the position servos on with these gains (and the integrator to
        implicitfast) from this sample on; None: leave them.
    servo_target : (3,) rad, the position servos' target joint angles (None: leave them).
    delayed : the torques go through the actuators' delay line.
    bound : (3,) N m, a bound of the controller's own on |torque| besides the torque limit, or None.
    hold : the plan is over (the first such sample is the run's ``plan_end``).
    last : record this sample and stop.
    """

    torque: np.ndarray
    step: float | None
    next_time: float | None
    torso: float
    integrator: str = "rk4"
    servo: tuple | None = None
    servo_target: np.ndarray | None = None
    delayed: bool = True
    bound: np.ndarray | None = None
    hold: bool = False
    last: bool = False


@dataclass(frozen=True, eq=False)
class Replay(CentreOfMassSamples):
    """A MuJoCo run, sampled at the start of every MuJoCo step and at its end.

    t : (M,) s.  q, qd : (M, 12), MODEL.md's body coordinates and rates (m, rad; m/s, rad/s).
    torque : (M, 3), N m, the joint torques (motors and servos) at ``t`` (ankle, knee, hip).
    grf : (M, 2), N, the floor's total contact force on the robot (x, vertical).
    cop : (M,), m, x of the centre of pressure (:class:`biped.mujoco.contacts.Contacts`).
    foot_contact : (M,) bool, the foot touches the floor.  other_contact : (M,) bool, another link does.
    plan_end : int, index of the first sample of the hold (the plan over); the sample count if never.
    planned_torso : (M,) rad or None, the torso angle phi3 the controller was steering to at each sample.
        None: unknown, and the fall is measured from the torso's angle when the hold began.
    contact_links : the links other than the foot that touched the floor.
    diverged_at : s, the time the run blew up (a joint rate beyond :data:`DIVERGED_RATE`), where it
        stopped; None if it ran to the end.
    params : the Parameters of the model the run ran (a torso mass error changes them).
    qpos, qvel, ctrl : (M, 6), MuJoCo's generalized coordinates, their rates and the actuators' controls
        (motor torques, then servo targets) at ``t``; None where not recorded.
    held : the run reached its plan's end (``plan_end`` is a sample of it).
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    torque: np.ndarray
    grf: np.ndarray
    cop: np.ndarray
    foot_contact: np.ndarray
    other_contact: np.ndarray
    plan_end: int
    params: object
    contact_links: tuple = field(default=())
    diverged_at: float | None = None
    planned_torso: np.ndarray | None = None
    qpos: np.ndarray | None = None
    qvel: np.ndarray | None = None
    ctrl: np.ndarray | None = None
    held: bool = True

    # com, com_velocity: CentreOfMassSamples

    @property
    def lift_index(self) -> int | None:
        """First sample with the ankle higher than :data:`LIFT_HEIGHT` over the floor: in flight."""
        up = np.flatnonzero(self.q[:, 1] > LIFT_HEIGHT)
        return int(up[0]) if len(up) else None

    @property
    def takeoff_index(self) -> int | None:
        """First sample without foot contact of the flight (the contact chatter of a foot that lifts
        and touches again before it is :data:`LIFT_HEIGHT` up does not count), or None."""
        lift = self.lift_index
        if lift is None:
            free = np.flatnonzero(~self.foot_contact)
            return int(free[0]) if len(free) else None
        touching = np.flatnonzero(self.foot_contact[:lift])
        return int(touching[-1]) + 1 if len(touching) else 0

    @property
    def touchdown_index(self) -> int | None:
        """First sample with foot contact after the flight, or None."""
        start = self.lift_index if self.lift_index is not None else self.takeoff_index
        if start is None:
            return None
        down = np.flatnonzero(self.foot_contact[start:])
        return int(start + down[0]) if len(down) else None


def body_rates(robot: Robot, d: mujoco.MjData) -> np.ndarray:
    """MODEL.md's qd (12,) of MuJoCo's current state: each link's centre-of-mass velocity (m/s) and
    angular rate (rad/s)."""
    qd = np.zeros(12)
    velocity = np.zeros(6)
    for i, body in enumerate(robot.body_ids):
        mujoco.mj_objectVelocity(robot.model, d, mujoco.mjtObj.mjOBJ_BODY, int(body), velocity, 0)
        # velocity = (angular (3), linear (3)) at the body's centre of mass, world frame
        qd[X[i]], qd[Y[i]] = velocity[3], velocity[5]
    qd[PHI] = np.cumsum(d.qvel[2:6])
    return qd


def static_torques(robot: Robot, qpos) -> np.ndarray:
    """Joint torques (3,), N m, that hold posture ``qpos`` (6,) at rest against gravity (the links above
    each joint; the ground acts on the foot only): ``mj_inverse`` with contacts off."""
    model = robot.model
    saved = model.opt.disableflags
    model.opt.disableflags = saved | mujoco.mjtDisableBit.mjDSBL_CONTACT
    try:
        d = robot.data()
        d.qpos[:] = qpos
        mujoco.mj_inverse(model, d)
        return d.qfrc_inverse[3:].copy()
    finally:
        model.opt.disableflags = saved


def preload(robot: Robot, d: mujoco.MjData, qpos, ctrl, vertical_force: float) -> None:
    """Start at rest in posture ``qpos`` with the foot pressed into the floor just so far that the
    contact carries ``vertical_force`` (N) under the torques ``ctrl``: the plan's first ground force,
    not a soft contact catching the robot during the first steps (that costs an error of order dt).
    Bisection on the foot's height (at most 1 mm into the floor; 60 halvings, to rounding)."""
    d.qvel[:] = 0.0
    d.ctrl[:3] = ctrl
    low, high = -1e-3, 0.0
    for _ in range(60):
        d.qpos[:] = qpos
        d.qpos[1] = 0.5 * (low + high)
        mujoco.mj_forward(robot.model, d)
        if floor.read(robot, d).grf[1] > vertical_force:
            low = d.qpos[1]
        else:
            high = d.qpos[1]
    d.qpos[1] = 0.5 * (low + high)
    mujoco.mj_forward(robot.model, d)


def start_on_plan(robot: Robot, d: mujoco.MjData, trajectory, start, torque, resting, delay: float) -> None:
    """Put the world at rest in ``start`` (MuJoCo's qpos, (6,)) for the plan ``trajectory`` (its feed-forward
    torques ``torque``, (N, 3) N m): under the plan's first torques and pressed into the floor by its first
    ground force; under a ``delay`` (s), held by the ``resting`` torques and pressed by the weight."""
    params = trajectory.params
    if delay == 0:
        first = interpolate(np.asarray(trajectory.t), torque, np.asarray(trajectory.phase), [0.0])[0]
        preload(robot, d, start, first, trajectory.grf[0, 1])
    else:
        preload(robot, d, start, resting, params.total_mass * params.g)


def torque_bound(torque_limit):
    """``torque_limit`` as an array (3,) N m of positive torques, or None; a ValueError naming it otherwise."""
    limit = None if torque_limit is None else np.asarray(torque_limit, dtype=float)
    if limit is not None and not (limit.shape == (3,) and np.all(limit > 0)):
        raise ValueError(f"torque_limit: {torque_limit!r} must be three positive torques, N m")
    return limit


class DelayLine:
    """Actuators that apply each command ``delay`` s after it was issued; before the first arrives, the
    ``resting`` torques (3,) N m."""

    def __init__(self, delay: float, resting):
        self.delay, self.resting, self.issued = delay, resting, []

    def __call__(self, time: float, command):
        """Issue ``command`` at ``time``; the command that acts now (the last issued at or before
        time - delay)."""
        if self.delay <= 0:
            return command
        issued = self.issued
        issued.append((time, command))
        when = time - self.delay
        while len(issued) > 1 and issued[1][0] <= when + 1e-12:
            issued.pop(0)
        return issued[0][1] if issued and issued[0][0] <= when + 1e-12 else self.resting


def saturate(robot: Robot, d: mujoco.MjData, bound) -> None:
    """Hold every joint's total torque (motor and servo) within +-``bound`` (3,) N m, by the motors'
    controls; forward dynamics again where one was cut."""
    total = d.actuator_force[:3] + d.actuator_force[3:]
    if np.any(np.abs(total) > bound):
        d.ctrl[:3] = np.clip(total, -bound, bound) - d.actuator_force[3:]
        mujoco.mj_forward(robot.model, d)


_LOGGED = ("t", "q", "qd", "qpos", "qvel", "ctrl", "torque", "grf", "cop", "foot", "other", "torso")


class Planar:
    """The planar robot of :mod:`biped.mujoco.mjcf` as :func:`run`'s world: what the loop asks of a world
    (``model``, ``floor_geom``, ``LOGGED`` and ``TORQUE``, the logged keys and the key of the applied
    torques; :meth:`state`, :meth:`contacts`, :meth:`actuate`, :meth:`saturate`, :meth:`record`,
    :meth:`result`). :class:`biped.mujoco.h1_world.H1World` is the other world, the 3D Unitree H1."""

    LOGGED = _LOGGED
    TORQUE = "torque"

    def __init__(self, robot: Robot):
        self.robot, self.model, self.floor_geom = robot, robot.model, robot.floor_geom

    def state(self, d: mujoco.MjData):
        """MODEL.md's (q, qd), (12,) each, of the current state."""
        return body_state(self.robot, d), body_rates(self.robot, d)

    def contacts(self, d: mujoco.MjData):
        """The floor's :class:`biped.mujoco.contacts.Contacts` of the current forward dynamics."""
        return floor.read(self.robot, d)

    def actuate(self, d: mujoco.MjData, command: Command, torque, forward_at_new_step: bool) -> None:
        """Apply ``command`` with the motor torques ``torque`` (3,) N m, then the forward dynamics."""
        _actuate(self.robot, d, command, torque, forward_at_new_step)

    def saturate(self, d: mujoco.MjData, bound) -> None:
        """Every joint's total torque within +-``bound`` (3,) N m (:func:`saturate`)."""
        saturate(self.robot, d, bound)

    def record(self, t: float, q, qd, d: mujoco.MjData, after, command: Command) -> tuple:
        """One sample's values of :attr:`LOGGED`, copied."""
        return tuple(np.copy(value) for value in (
            t, q, qd, d.qpos, d.qvel, d.ctrl, d.actuator_force[:3] + d.actuator_force[3:], after.grf, after.cop,
            after.foot, bool(after.others), command.torso))

    def result(self, log: dict, plan_end, links, diverged) -> "Replay":
        """The run's :class:`Replay`."""
        return _replay(log, self.robot.params, plan_end, links, diverged)


def run(robot, d: mujoco.MjData, controller, *, start: float = 0.0, perturbation: Perturbation = Perturbation(),
        shift_at: float = np.inf, torque_limit=None, until: float | None = None):
    """Step ``robot`` (a :class:`biped.mujoco.mjcf.Robot`, run as a :class:`Planar` world, or another world
    such as :class:`biped.mujoco.h1_world.H1World`) from its state ``d`` under ``controller`` until the
    controller's ``last`` command, a blow-up, or the clock passing ``until`` (s); the module docstring says
    what each sample does. Returns the world's result (:class:`Replay` for the planar robot).

    ``start``: s, the clock of the first sample; ``perturbation``: its ``delay`` and ``floor_shift`` act
    here (the floor moves once the foot's x passes ``shift_at``, m); ``torque_limit``: (3,) N m, every
    joint's total torque saturates at +-this (None: unbounded).
    """
    world = Planar(robot) if isinstance(robot, Robot) else robot
    model = world.model
    limit = torque_bound(torque_limit)
    actuators = DelayLine(perturbation.delay, controller.resting)
    log = {key: [] for key in world.LOGGED}
    applied = log[world.TORQUE]
    links, diverged, shifted, plan_end, t = set(), None, False, None, start
    while True:
        # state first (positions and rates do not depend on the control), then the command, then the
        # forward dynamics with that command: mj_RungeKutta takes its first stage from d.qacc, which
        # must be this step's, not the previous command's (an error of order dt at every torque jump)
        mujoco.mj_forward(model, d)
        q_now, qd_now = world.state(d)
        if perturbation.floor_shift and not shifted and q_now[0] >= shift_at:  # the foot over the step, in the air
            model.geom_pos[world.floor_geom, 2] += perturbation.floor_shift
            shifted = True
            mujoco.mj_forward(model, d)
        if not (np.all(np.isfinite(d.qvel)) and np.max(np.abs(d.qvel)) < DIVERGED_RATE):
            diverged = float(t)
            break
        seen = Observation(q_now, qd_now, d, world.contacts(d), applied[-1] if applied else None)
        command = controller(t, seen)
        if command.hold and plan_end is None:
            plan_end = len(log["t"])
        world.actuate(d, command, actuators(t, command.torque) if command.delayed else command.torque,
                      controller.forward_at_new_step)
        bound = _bound(limit, command.bound)
        if bound is not None:
            world.saturate(d, bound)
        after = world.contacts(d)
        links.update(after.others)
        for key, value in zip(world.LOGGED, world.record(t, q_now, qd_now, d, after, command)):
            log[key].append(value)
        if command.last:
            break
        model.opt.timestep = command.step
        if command.integrator == "rk4":
            mujoco.mj_RungeKutta(model, d, 4)
        else:
            mujoco.mj_step(model, d)
        t = command.next_time
        if until is not None and t > until:
            break
    return world.result(log, plan_end, tuple(sorted(links)), diverged)


def _actuate(robot: Robot, d: mujoco.MjData, command: Command, torque, forward_at_new_step: bool) -> None:
    """Apply a command's servo switch, controls and (if the controller asks for it) step length, then the
    forward dynamics with them."""
    model = robot.model
    if command.servo is not None:
        set_servo_gains(robot, *command.servo)
        model.opt.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    if forward_at_new_step and command.step is not None:
        model.opt.timestep = command.step
    if command.servo_target is not None:
        d.ctrl[3:] = command.servo_target
    d.ctrl[:3] = torque
    mujoco.mj_forward(model, d)


def _bound(limit, own):
    if own is None:
        return limit
    return np.minimum(np.full(3, np.inf) if limit is None else limit, own)


def _replay(log: dict, params, plan_end, links, diverged) -> Replay:
    n = len(log["t"])
    if n == 0:  # blew up at the first sample
        return Replay(t=np.zeros(0), q=np.zeros((0, 12)), qd=np.zeros((0, 12)), torque=np.zeros((0, 3)),
                      grf=np.zeros((0, 2)), cop=np.zeros(0), foot_contact=np.zeros(0, bool),
                      other_contact=np.zeros(0, bool), plan_end=0, params=params, diverged_at=diverged, held=False)
    a = {key: np.array(values) for key, values in log.items()}
    return Replay(t=a["t"], q=a["q"], qd=a["qd"], torque=a["torque"], grf=a["grf"], cop=a["cop"],
                  foot_contact=a["foot"].astype(bool), other_contact=a["other"].astype(bool),
                  plan_end=plan_end if plan_end is not None else n, params=params, contact_links=links,
                  diverged_at=diverged, planned_torso=a["torso"], qpos=a["qpos"], qvel=a["qvel"], ctrl=a["ctrl"],
                  held=plan_end is not None)
