"""Every jump checked by a physics engine nobody here wrote: MuJoCo (the model of :mod:`biped.mujoco.mjcf`).

Four checks, each a pure function of a :class:`~biped.engine.trajectory.Trajectory`:

- :func:`inverse_dynamics`: MuJoCo's ``mj_inverse`` on our exact samples (q, qd, qdd of the
  Trajectory; no finite differences) against our Newton-Euler torques and ground force
  (:mod:`biped.analysis.inverse_dynamics`). Contacts are switched off for it: the foot is a floating base, so the
  generalised force MuJoCo needs on the root's three coordinates *is* the ground's wrench at the ankle
  (R_x, R_y and the moment of R about the ankle, zero with the ZMP at the ankle, eq. 14), and in flight
  it must be zero. This is the continuous-time inverse (``mjENBL_INVDISCRETE`` off): independent of the
  time step and of the soft-contact model, whose forces depend on penetration, not on our accelerations.
  Measured for both paper jumps: 1.7e-12 N m and 1.6e-12 N (notebook 07). With contacts on, the root's
  force would be the soft contact's answer to the penetration instead of the ground's reaction, and
  accelerations differenced from positions would bring their own error.
- :func:`replay`: the jump run forward in MuJoCo (RK4, one MuJoCo step per plan step, so every plan
  sample is a MuJoCo sample) with our torques only (open loop) or with feed-forward plus joint PD
  feedback on the planned angles (:data:`TRACKING`); optionally a heavier torso, an initial angle error or
  an actuation delay (the robustness table); then, if asked, the final posture held.
- :func:`compare`: a replay against the plan: CoM, foot and torso errors, takeoff and touchdown times,
  foot travel, friction used, centre of pressure.
- :func:`landing`: the replay with tracking to the Trajectory's end (the touchdown for the paper's jump,
  the end of a landing phase for a landing-aware one), then the final posture held for
  :data:`HOLD_TIME`; whether the robot stands is read from MuJoCo's state (:func:`fallen`), not from
  any flag.

Times in s, lengths in m, angles in rad, forces in N, torques in N m.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import mujoco
import numpy as np

from ..analysis.checks import averaged_peak
from ..analysis.inverse_dynamics import JOINTS, joint_loads
from ..engine.trajectory import FLIGHT, Trajectory
from ..model.kinematics import PHI, CentreOfMassSamples, X, Y
from .mjcf import (
    Robot,
    body_state,
    build,
    generalized,
    non_foot_floor_contacts,
    set_servo_gains,
)

ENGINE = {"name": "MuJoCo", "version": mujoco.__version__}


@dataclass(frozen=True)
class Gains:
    """Joint PD gains: ``kp`` (N m/rad) and ``kd`` (N m s/rad) per joint (ankle, knee, hip), with the foot
    flat on the floor (``*_support``) and otherwise (``*_flight``: in flight, or a foot that tips).

    The foot is a light body (I0 = m0 l0^2 / 12 = 0.0033 kg m^2 by default): an ankle PD acting on it in
    flight must stay soft for explicit RK4 at 1 ms (kd dt / I0 well below 1).
    """

    kp_support: tuple[float, float, float] = (2000.0, 2000.0, 1000.0)
    kd_support: tuple[float, float, float] = (100.0, 100.0, 50.0)
    kp_flight: tuple[float, float, float] = (20.0, 2000.0, 1000.0)
    kd_flight: tuple[float, float, float] = (0.2, 100.0, 50.0)
    #: In flight, the ankle's PD acts on the foot's own pitch phi0 (an IMU on the foot, or the shank's IMU
    #: plus the ankle encoder) towards the plan's, instead of on the ankle angle phi1 - phi0: the foot
    #: then arrives flat even when the leg above it is off the plan (a perturbed takeoff turns the whole
    #: body in flight). False: the ankle angle, as every replay of notebook 07.
    level_foot: bool = False

    def of(self, flight: bool) -> tuple[np.ndarray, np.ndarray]:
        if flight:
            return np.asarray(self.kp_flight), np.asarray(self.kd_flight)
        return np.asarray(self.kp_support), np.asarray(self.kd_support)

    def torques(self, plan_qpos, plan_qvel, qpos, qvel, flight: bool) -> np.ndarray:
        """The PD torques (ankle, knee, hip), N m, towards the plan's sample (MuJoCo's qpos and qvel, (6,)).

        The joint errors are the plan's relative angles minus MuJoCo's. With :attr:`level_foot`, in flight,
        the ankle's error is the foot's pitch against the plan's: the torque that turns the foot back
        (a positive ankle torque turns the foot backwards, phi0 down, against the shank)."""
        kp, kd = self.of(flight)
        error, rate = plan_qpos[3:] - qpos[3:], plan_qvel[3:] - qvel[3:]
        if flight and self.level_foot:
            error, rate = error.copy(), rate.copy()
            error[0], rate[0] = qpos[2] - plan_qpos[2], qvel[2] - plan_qvel[2]
        return kp * error + kd * rate


#: Feed-forward plus PD on the planned joint angles (the "tracking" replay).
TRACKING = Gains()
#: The landing controller of the campaigns (:mod:`biped.mujoco.campaign`): :data:`TRACKING`'s gains with
#: the foot levelled in flight (:attr:`Gains.level_foot`); the campaigns also start the landing at an
#: early touchdown (``retime`` of :func:`replay`).
LANDING_TRACKING = Gains(level_foot=True)
#: Softer tracking (stiffness / 16, damping / 5): worse against a model error, but it tolerates an
#: actuation delay of a few ms that makes :data:`TRACKING` oscillate (notebook 07's table).
SOFT_TRACKING = Gains(kp_support=(125.0, 125.0, 60.0), kd_support=(20.0, 20.0, 10.0),
                      kp_flight=(2.0, 125.0, 60.0), kd_flight=(0.05, 20.0, 10.0))
#: The posture hold after the plan's end: its support gains, taken by MuJoCo's position servos (their
#: damping implicit, so stable on the light foot whether it is flat, tipping or in the air).
HOLD = Gains()
#: How long the final posture is held after the plan's end, s.
HOLD_TIME = 1.5
#: The comparison replays go on this long after the plan's end (posture held), s: the planned foot
#: lands at rest, so MuJoCo's touchdown may come a step or two after the plan's.
SETTLE_TIME = 0.3
#: MuJoCo's step during the hold, s.
HOLD_STEP = 5e-4

#: The robot has fallen once its torso has pitched this far from the held posture's torso angle, rad
#: (whole-body rotation about the toe or heel: with stiff joints the foot turns with it).
FALL_PITCH = 0.5
#: A contact point within this fraction of the foot's half length from the heel (toe) counts as the
#: heel (toe) on the floor.
FLAT_FRACTION = 0.05
#: The ankle this high over the floor, m, means the robot is in flight (takeoff and touchdown are the
#: contact changes around the first such sample).
LIFT_HEIGHT = 0.01
#: A joint rate beyond this (rad/s or m/s) means the simulation has blown up (a controller made
#: unstable by a delay, say): the run stops there and says so.
DIVERGED_RATE = 1e3
#: Standing at the end: CoM speed below this, m/s, with the CoM over the foot.
REST_SPEED = 0.05


# -- inverse dynamics ---------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class InverseDynamics:
    """MuJoCo's ``mj_inverse`` against ours at every sample.

    generalized_force : ndarray, shape (N, 6)
        ``qfrc_inverse``: root x, root z forces (N), root moment about the ankle (N m), then the ankle,
        knee, hip torques (N m).
    torque_error : ndarray, shape (N, 3)
        MuJoCo's joint torques minus :func:`biped.analysis.inverse_dynamics.joint_loads` ones, N m.
    grf_error : ndarray, shape (N, 2)
        MuJoCo's root force minus our ground reaction (eq. 11 in stance, 0 in flight), N.
    ankle_moment : ndarray, shape (N,)
        The ground's moment about the ankle MuJoCo needs, N m (0: the ZMP at the ankle, eq. 14).
    """

    generalized_force: np.ndarray
    torque_error: np.ndarray
    grf_error: np.ndarray
    ankle_moment: np.ndarray

    @property
    def max_torque_error(self) -> float:
        """Largest |torque error| over joints and samples, N m."""
        return float(np.max(np.abs(self.torque_error)))

    @property
    def max_grf_error(self) -> float:
        """Largest |ground force error|, N."""
        return float(np.max(np.abs(self.grf_error)))


def inverse_dynamics(trajectory: Trajectory, robot: Robot | None = None) -> InverseDynamics:
    """``mj_inverse`` with contacts off on the exact samples of ``trajectory`` (see the module's text)."""
    robot = build(trajectory.params) if robot is None else robot
    model = robot.model
    saved = model.opt.disableflags
    model.opt.disableflags = saved | mujoco.mjtDisableBit.mjDSBL_CONTACT
    try:
        d = robot.data()
        qpos, qvel, qacc = generalized(trajectory.q), generalized(trajectory.qd), generalized(trajectory.qdd)
        force = np.zeros((len(trajectory.t), 6))
        for k in range(len(trajectory.t)):
            d.qpos[:], d.qvel[:], d.qacc[:] = qpos[k], qvel[k], qacc[k]
            mujoco.mj_inverse(model, d)
            force[k] = d.qfrc_inverse
    finally:
        model.opt.disableflags = saved
    ours = joint_loads(trajectory)
    return InverseDynamics(generalized_force=force, torque_error=force[:, 3:] - ours.torque,
                           grf_error=force[:, :2] - ours.grf, ankle_moment=force[:, 2])


def static_torques(robot: Robot, qpos) -> np.ndarray:
    """Joint torques (3,), N m, that hold posture ``qpos`` (6,) at rest against gravity (the links above
    each joint; the ground acts on the foot only)."""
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


# -- forward replay -----------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class Replay(CentreOfMassSamples):
    """A MuJoCo run of a jump, sampled at the start of every MuJoCo step and at its end.

    t : (M,) s.  q, qd : (M, 12), MODEL.md's body coordinates and rates (m, rad; m/s, rad/s).
    torque : (M, 3), N m, the joint torques (motors and servos) at ``t`` (ankle, knee, hip).
    grf : (M, 2), N, the floor's total contact force on the robot (x, vertical).
    cop : (M,), m, x of the centre of pressure (the contact points weighted by their normal force);
        where nothing touches, the foot centre's x (and ``grf`` is 0).
    foot_contact : (M,) bool, the foot touches the floor.  other_contact : (M,) bool, another link does.
    plan_end : int, index of the sample at the Trajectory's last time (where a hold begins).
    planned_torso : (M,) rad or None, the torso angle phi3 the controller was steering to at each sample:
        the plan's at the sample it tracked, then the held posture's (:func:`fallen` measures the fall
        from it). None: unknown, and the fall is measured from the torso's angle when the hold began.
    contact_links : the links other than the foot that touched the floor.
    diverged_at : s, the time the run blew up (a joint rate beyond :data:`DIVERGED_RATE`), where it
        stopped; None if it ran to the end.
    params : the Parameters of the model the replay ran (a torso mass error changes them).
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


def _phase_aware_interpolation(t, values, phase, query):
    """Values (N, m) sampled at times t (N,) with a phase per sample, at times ``query`` (n,).

    Inside a phase, linear between its samples; between the last sample of one phase and the first of
    the next (where accelerations and torques jump, e.g. at takeoff), the next phase's first two samples
    extrapolated back: the value just after the change, not a blend of the two phases. Beyond the last
    sample, the last value.
    """
    query = np.atleast_1d(query)
    out = np.empty((len(query), values.shape[1]))
    k = np.clip(np.searchsorted(t, query, side="right") - 1, 0, len(t) - 1)  # t[k] <= query < t[k+1]
    for i, (tq, j) in enumerate(zip(query, k)):
        if j >= len(t) - 1:
            out[i] = values[-1]
            continue
        a, b = j, j + 1
        if phase[a] != phase[b] and b + 1 < len(t) and phase[b + 1] == phase[b]:
            a, b = b, b + 1  # extrapolate the new phase back to its start
        w = (tq - t[a]) / (t[b] - t[a])
        out[i] = (1 - w) * values[a] + w * values[b]
    return out


def _floor_contacts(robot: Robot, d: mujoco.MjData) -> list[tuple[int, int, int]]:
    """(contact index, geom 1, geom 2) of each contact of the current kinematics between the floor and
    another geom, touching (distance <= 0)."""
    n = d.ncon
    if n == 0:
        return []
    c, floor = d.contact, robot.floor_geom
    return [(i, a, b) for i, (a, b, dist) in enumerate(zip(c.geom1[:n].tolist(), c.geom2[:n].tolist(), c.dist[:n].tolist()))
            if floor in (a, b) and dist <= 0]


def _flat_contacts(robot: Robot, d: mujoco.MjData, touching=None) -> list[float]:
    """Where the foot's floor contacts of the current kinematics lie along the foot, m from its centre
    (``touching``: :func:`_floor_contacts`, if already known)."""
    touching = _floor_contacts(robot, d) if touching is None else touching
    foot = robot.foot_geom
    on_foot = [i for i, a, b in touching if foot in (a, b)]
    if not on_foot:
        return []
    x0, y0, cos, sin = d.qpos[0], d.qpos[1], np.cos(d.qpos[2]), np.sin(d.qpos[2])
    pos = d.contact.pos
    return [(pos[i, 0] - x0) * cos + (pos[i, 2] - y0) * sin for i in on_foot]


def _foot_flat(robot: Robot, along: list[float]) -> bool:
    """The foot is flat when it touches the floor near both its heel and its toe (contact points within
    :data:`FLAT_FRACTION` of the foot's half length from each end); ``along`` from :func:`_flat_contacts`."""
    end = (1.0 - FLAT_FRACTION) * robot.params.l0 / 2
    return bool(along) and min(along) <= -end and max(along) >= end


def _contact_state(robot: Robot, d: mujoco.MjData):
    """(grf (2,), cop x, foot touching, other links touching, foot flat) of the current ``mj_forward``
    (flat: :func:`_foot_flat`; other links: :func:`biped.mujoco.mjcf.non_foot_floor_contacts`)."""
    force6 = np.zeros(6)
    total = np.zeros(3)
    moment_x, normal_sum = 0.0, 0.0
    floor = robot.floor_geom
    touching = _floor_contacts(robot, d)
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
    along = _flat_contacts(robot, d, touching)
    others = non_foot_floor_contacts(robot, d) if len(touching) > len(along) else []
    cop = moment_x / normal_sum if normal_sum > 0 else float(d.qpos[0])
    return np.array([total[0], total[2]]), cop, bool(along), others, _foot_flat(robot, along)


def replay(trajectory: Trajectory, *, feedback: Gains | None = None, torso_mass_factor: float = 1.0,
           initial_angle_error=(0.0, 0.0, 0.0), delay: float = 0.0, hold_time: float = 0.0,
           hold: Gains = HOLD, mu: float | None = None, floor_shift: float = 0.0,
           torque_limit=None, retime: bool = False) -> Replay:
    """Run ``trajectory`` forward in MuJoCo and return the :class:`Replay`.

    Parameters
    ----------
    feedback : Gains, optional
        None: open loop, the planned torques only. Otherwise feed-forward plus joint PD on the planned
        relative joint angles and rates; support gains while MuJoCo's foot is flat on the floor (heel
        and toe touching), flight gains otherwise (a light foot that tips or flies needs a soft ankle).
    torso_mass_factor : float
        The model's torso mass m3 times this (the plan is not changed): a model error.
    initial_angle_error : (3,) rad
        Added to the start posture's phi1, phi2, phi3 (the ankle stays on the floor).
    delay : float, s
        Every motor command reaches the joint ``delay`` later; before, the joints hold the start posture
        against gravity (:func:`static_torques`).
    hold_time : float, s
        After the plan's end, hold its final joint angles (PD ``hold`` plus gravity compensation of
        that posture) for this long, at :data:`HOLD_STEP` steps.
    mu : float, optional
        Friction coefficient of foot and floor (default :class:`biped.analysis.checks.CheckLimits`' mu).
    floor_shift : float, m
        The floor moves up by this much once the foot is half way to its planned landing place, in the air
        (a landing floor higher, > 0, or lower, < 0, than the takeoff floor: a step between the two): the
        foot touches down early or late against the plan.
    torque_limit : (3,) N m, optional
        Every joint torque (motor and servo together) saturates at +-this (ankle, knee, hip): a preset's
        ``*_torque`` (:mod:`biped.analysis.limits`).
    retime : bool
        A touchdown that comes early starts the landing, as a robot's contact sensor would: when MuJoCo's
        foot touches the floor (after it lifted :data:`LIFT_HEIGHT`) before the plan's touchdown sample,
        the plan jumps to that sample and goes on from there, its clock shifted. A late floor is met on
        the plan's clock: the planned landing begins in the air, the leg already absorbing, so that the
        foot meets the floor at the small speed of the planned deceleration, not at the body's speed
        (holding the touchdown posture to wait for the floor lands the foot at the body's 2-3 m/s: it
        was tried, and the impacts doubled). The samples after an early touchdown are not on the plan's
        times. False: the plan's clock throughout (every replay of notebook 07).

    The plan's torque over each step is its value at the step's midpoint (interpolated within the
    phase, :func:`_phase_aware_interpolation`): RK4 holds a control constant over a step.
    """
    if torso_mass_factor <= 0 or delay < 0 or hold_time < 0:
        raise ValueError("torso_mass_factor must be positive, delay and hold_time non-negative")
    if not (np.isfinite(floor_shift) and abs(floor_shift) < 0.5):
        raise ValueError(f"floor_shift: {floor_shift!r} must be a finite number of m, below 0.5 in size")
    limit = None if torque_limit is None else np.asarray(torque_limit, dtype=float)
    if limit is not None and not (limit.shape == (3,) and np.all(limit > 0)):
        raise ValueError(f"torque_limit: {torque_limit!r} must be three positive torques, N m")
    params = trajectory.params
    model_params = params.replace(m3=params.m3 * torso_mass_factor, I3=params.I3 * torso_mass_factor)
    kwargs = {} if mu is None else {"mu": mu}
    robot = build(model_params, **kwargs)
    model, d = robot.model, robot.data()

    t_plan = np.asarray(trajectory.t)
    plan_qpos, plan_qvel = generalized(trajectory.q), generalized(trajectory.qd)
    tau_plan = joint_loads(trajectory).torque
    phase = np.asarray(trajectory.phase)

    start_q = trajectory.q[0].copy()
    start_q[PHI[1:]] += np.asarray(initial_angle_error, dtype=float)
    start = generalized(start_q)[0]
    resting = static_torques(robot, start)
    first = _phase_aware_interpolation(t_plan, tau_plan, phase, [0.0])[0] if delay == 0 else resting
    _preload(robot, d, start, first, trajectory.grf[0, 1] if delay == 0 else params.total_mass * params.g)

    final = plan_qpos[-1].copy()
    hold_ff = static_torques(robot, final)
    n_plan = len(t_plan) - 1
    n_hold = int(np.ceil(hold_time / HOLD_STEP - 1e-9)) if hold_time > 0 else 0
    feedforward = _phase_aware_interpolation(t_plan, tau_plan, phase, 0.5 * (t_plan[:-1] + t_plan[1:]))
    issued = []  # (time issued, command): what a delayed actuator has yet to apply
    has_flight = bool(np.any(phase == FLIGHT))
    touchdown = planned_touchdown_index(trajectory) if has_flight else n_plan
    if retime and touchdown >= n_plan:
        retime = False  # no flight, or nothing planned after the touchdown: the hold starts at the plan's end

    rows = []  # per sample: t, q, qd, torque, grf, cop, foot contact, other contact
    links = set()
    diverged = None
    half_way = 0.5 * float(trajectory.q[touchdown, 0]) if floor_shift else 0.0  # m
    shifted = False
    j, offset, held = 0, 0.0, 0  # the plan's sample, the plan's clock against MuJoCo's (s), hold steps
    lifted, landed, plan_end = False, False, None
    while True:
        t_now = t_plan[j] + offset + HOLD_STEP * held
        # state first (positions and rates do not depend on the control), then the command, then the
        # forward dynamics with that command: mj_RungeKutta takes its first stage from d.qacc, which
        # must be this step's, not the previous command's (an error of order dt at every torque jump)
        mujoco.mj_forward(model, d)
        q_now, qd_now = body_state(robot, d), _body_rates(robot, d)
        if floor_shift and not shifted and q_now[0] >= half_way:  # the foot over the step, in the air
            model.geom_pos[robot.floor_geom, 2] += floor_shift
            shifted = True
            mujoco.mj_forward(model, d)
        along = _flat_contacts(robot, d)  # positions only: no forces needed here
        flat = _foot_flat(robot, along)
        if not (np.all(np.isfinite(d.qvel)) and np.max(np.abs(d.qvel)) < DIVERGED_RATE):
            diverged = float(t_now)
            break
        if retime and j < touchdown and not landed:
            lifted = lifted or q_now[1] > LIFT_HEIGHT
            if lifted and along:  # MuJoCo's touchdown came early: the plan's landing from its first sample, now
                landed = True
                j, offset = touchdown, t_now - t_plan[touchdown]
        if j == n_plan and plan_end is None:
            plan_end = len(rows)
        last = j == n_plan and held == n_hold
        if last:
            command = rows[-1][3]
        elif j < n_plan:
            step = t_plan[j + 1] - t_plan[j]
            command = feedforward[j].copy()
            if feedback is not None:
                command += feedback.torques(plan_qpos[j], plan_qvel[j], d.qpos, d.qvel, flight=not flat)
            if delay > 0:
                issued.append((t_now, command))
                command = _delayed(issued, t_now - delay, resting)
            model.opt.timestep = step
        else:
            if held == 0:  # the hold: servos on the final angles, implicit in their damping
                set_servo_gains(robot, hold.kp_support, hold.kd_support)
                model.opt.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
                model.opt.timestep = HOLD_STEP
                d.ctrl[3:] = final[3:]
            command = hold_ff
        d.ctrl[:3] = command
        mujoco.mj_forward(model, d)
        if limit is not None:  # motors and servos together saturate at the limit
            total = d.actuator_force[:3] + d.actuator_force[3:]
            if np.any(np.abs(total) > limit):
                d.ctrl[:3] = np.clip(total, -limit, limit) - d.actuator_force[3:]
                mujoco.mj_forward(model, d)
        grf, cop, foot, others, _ = _contact_state(robot, d)
        rows.append((t_now, q_now, qd_now, d.actuator_force[:3] + d.actuator_force[3:], grf, cop, foot, bool(others),
                     float(trajectory.q[j, PHI[3]])))
        links.update(others)
        if last:
            break
        if j < n_plan:
            mujoco.mj_RungeKutta(model, d, 4)
            j += 1
        else:
            mujoco.mj_step(model, d)
            held += 1
    if not rows:  # blew up at the first sample
        return Replay(t=np.zeros(0), q=np.zeros((0, 12)), qd=np.zeros((0, 12)), torque=np.zeros((0, 3)),
                      grf=np.zeros((0, 2)), cop=np.zeros(0), foot_contact=np.zeros(0, bool),
                      other_contact=np.zeros(0, bool), plan_end=0, params=model_params, diverged_at=diverged)
    t, q, qd, torque, grf, cop, foot_contact, other_contact, torso = (np.array(c) for c in zip(*rows))
    return Replay(t=t, q=q, qd=qd, torque=torque, grf=grf, cop=cop, foot_contact=foot_contact.astype(bool),
                  other_contact=other_contact.astype(bool), plan_end=plan_end if plan_end is not None else len(rows),
                  params=model_params, contact_links=tuple(sorted(links)), diverged_at=diverged, planned_torso=torso)


def _preload(robot: Robot, d: mujoco.MjData, qpos, ctrl, vertical_force: float) -> None:
    """Start at rest in posture ``qpos`` with the foot pressed into the floor just so far that the
    contact carries ``vertical_force`` (N) under the torques ``ctrl``: the plan's first ground force,
    not a soft contact catching the robot during the first steps (that costs an error of order dt).
    Bisection on the foot's height (at most 1 mm into the floor)."""
    d.qvel[:] = 0.0
    d.ctrl[:3] = ctrl
    low, high = -1e-3, 0.0
    for _ in range(60):
        d.qpos[:] = qpos
        d.qpos[1] = 0.5 * (low + high)
        mujoco.mj_forward(robot.model, d)
        if _contact_state(robot, d)[0][1] > vertical_force:
            low = d.qpos[1]
        else:
            high = d.qpos[1]
    d.qpos[1] = 0.5 * (low + high)
    mujoco.mj_forward(robot.model, d)


def _delayed(issued, when, resting):
    """The command issued last at or before ``when`` (s); before the first one, ``resting`` (the
    torques that held the start posture)."""
    while len(issued) > 1 and issued[1][0] <= when + 1e-12:
        issued.pop(0)
    return issued[0][1] if issued and issued[0][0] <= when + 1e-12 else resting


def _body_rates(robot: Robot, d: mujoco.MjData) -> np.ndarray:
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


# -- comparison with the plan -------------------------------------------------------------------------
def planned_touchdown_index(trajectory: Trajectory) -> int:
    """The plan's touchdown sample: its last flight sample (the Trajectory's end for the paper's jump)."""
    return int(np.flatnonzero(np.asarray(trajectory.phase) == FLIGHT)[-1])


def compare(run: Replay, trajectory: Trajectory) -> dict:
    """A replay against its plan, up to the earlier of the two touchdowns (plain floats).

    ``max_com_error``, ``max_foot_error`` (m, Euclidean), ``max_torso_error`` (rad, phi3),
    ``max_posture_error`` (rad, the largest joint angle error: ankle, knee, hip), ``takeoff_time``
    (s, the last sample with the foot on the floor before the flight) beside ``planned_takeoff_time``,
    ``touchdown_time`` (s, the first sample with the foot on the floor after it; None if the run never
    lands) beside ``planned_touchdown_time``, ``foot_horizontal_distance`` (m, foot x at touchdown minus
    at takeoff) beside the plan's, ``max_friction_used`` (max |R_x| / R_y over the loaded stance) beside
    the plan's ``required_friction``, ``max_cop_offset`` (m, largest |centre of pressure - ankle x| in
    the stance) and ``diverged_at`` (s or None).
    """
    plan_td = planned_touchdown_index(trajectory)
    k_off, k_td = run.takeoff_index, run.touchdown_index
    last = min(plan_td, len(run.t) - 1, k_td if k_td is not None else plan_td)
    span = slice(0, last + 1)
    error = lambda a, b: float(np.max(np.linalg.norm(a[span] - b[span], axis=1)))  # noqa: E731
    weight = trajectory.params.total_mass * trajectory.params.g
    stance = np.arange(len(run.t)) < (k_off if k_off is not None else len(run.t))
    loaded = stance & (run.grf[:, 1] > 1e-6 * weight)
    plan_loaded = trajectory.loaded
    touchdown_time = float(run.t[k_td]) if k_td is not None else None
    return {
        "max_com_error": error(run.com, trajectory.com),
        "max_foot_error": error(run.q[:, :2], trajectory.q[:, :2]),
        "max_torso_error": float(np.max(np.abs(run.q[span, 11] - trajectory.q[span, 11]))),
        "max_posture_error": float(np.max(np.abs(np.diff(run.q[span][:, PHI], axis=1)
                                                 - np.diff(trajectory.q[span][:, PHI], axis=1)))),
        "takeoff_time": float(run.t[k_off - 1]) if k_off else None,
        "planned_takeoff_time": float(trajectory.t[trajectory.takeoff_index]),
        "touchdown_time": touchdown_time,
        "planned_touchdown_time": float(trajectory.t[plan_td]),
        "foot_horizontal_distance": (float(run.q[k_td, 0] - run.q[k_off - 1, 0]) if k_td is not None else None),
        "planned_foot_horizontal_distance": float(trajectory.q[plan_td, 0] - trajectory.q[trajectory.takeoff_index, 0]),
        "max_friction_used": float(np.max(np.abs(run.grf[loaded, 0]) / run.grf[loaded, 1])) if loaded.any() else 0.0,
        "required_friction": float(np.max(np.abs(trajectory.grf[plan_loaded, 0]) / trajectory.grf[plan_loaded, 1])),
        "max_cop_offset": float(np.max(np.abs(run.cop[loaded] - run.q[loaded, 0]))) if loaded.any() else 0.0,
        "diverged_at": run.diverged_at,
    }


# -- the landing --------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class Landing:
    """The replay of a jump to its end and the final posture held; the verdict read from MuJoCo.

    run : Replay.  touchdown : int or None, MuJoCo's touchdown sample.
    fall : int or None, the first sample after touchdown at which the robot has fallen (:func:`fallen`).
    stands : bool, never fallen, and at the end the foot on the floor, the CoM over the foot and at rest.
    """

    run: Replay
    touchdown: int | None
    fall: int | None
    stands: bool

    @property
    def fall_time(self) -> float | None:
        """Time from MuJoCo's touchdown to the fall, s; None if it does not fall."""
        if self.fall is None or self.touchdown is None:
            return None
        return float(self.run.t[self.fall] - self.run.t[self.touchdown])

    @property
    def window(self) -> slice:
        """Samples from touchdown to the fall (or the end)."""
        start = self.touchdown if self.touchdown is not None else len(self.run.t) - 1
        return slice(start, (self.fall + 1) if self.fall is not None else len(self.run.t))

    def peak_vertical_grf_mg(self, averaging: float) -> float:
        """The largest mean over ``averaging`` s (:func:`biped.analysis.checks.averaged_peak`) of MuJoCo's
        vertical floor force over :attr:`window`, in weights m g of the robot replayed (perturbed as it
        was); the one sample's force where the window holds one (a fall on touching down)."""
        w, run = self.window, self.run
        force = (averaged_peak(run.t[w], run.grf[w, 1], averaging) if w.stop - w.start > 1
                 else float(run.grf[w.start, 1]))
        return float(force) / (run.params.total_mass * run.params.g)

    def record(self) -> dict:
        """``stands``, ``fall_time`` (s or None), ``peak_vertical_grf`` (N) and ``peak_torque`` (N m, keyed
        ankle, knee, hip), from touchdown to the fall or the end; ``fallen_by`` says what MuJoCo showed."""
        w = self.window
        run = self.run
        return {
            "stands": bool(self.stands),
            "fall_time": self.fall_time,
            "peak_vertical_grf": float(np.max(run.grf[w, 1])),
            "peak_torque": {j: float(np.max(np.abs(run.torque[w, i]))) for i, j in enumerate(JOINTS)},
            "fallen_by": fall_reason(run, self.fall) if self.fall is not None else None,
            "touchdown_time": float(run.t[self.touchdown]) if self.touchdown is not None else None,
            "hold_time": float(run.t[-1] - run.t[run.plan_end]) if run.plan_end < len(run.t) else 0.0,  # 0: diverged before the hold
        }


def fallen(run: Replay) -> np.ndarray:
    """Samples (M,) at which the robot lies fallen: a link other than the foot touches the floor, or
    the torso has pitched more than :data:`FALL_PITCH` from the angle the controller was steering it to
    (``planned_torso``: the plan's at that sample, the held posture's in the hold; a landing that turns
    the torso by design is not a fall). A Replay without it: from the torso's angle when the hold began."""
    if run.planned_torso is not None:
        reference = run.planned_torso
    else:
        reference = run.q[min(run.plan_end, len(run.q) - 1), 11]
    return run.other_contact | (np.abs(run.q[:, 11] - reference) > FALL_PITCH)


def fall_reason(run: Replay, k: int) -> str:
    """What MuJoCo shows at sample ``k``: the link on the floor, or the torso pitch."""
    if run.other_contact[k]:
        return "link on the floor"
    return "torso pitched beyond {:.2f} rad".format(FALL_PITCH)


def landing(trajectory: Trajectory, *, hold_time: float = HOLD_TIME, hold: Gains = HOLD,
            feedback: Gains | None = TRACKING, **perturbation) -> Landing:
    """Replay any jump (stance, flight and a landing phase if it has one) with tracking to its end, then
    hold its final posture for ``hold_time`` s, and judge from MuJoCo's state whether it stands.

    Standing: never :func:`fallen` after touchdown (after the start, for a motion that never leaves the
    floor); at the end the foot touches the floor, the CoM's x
    lies over the foot (within l0 / 2 of the ankle) and the CoM moves slower than :data:`REST_SPEED`.
    A run that blew up (``diverged_at``) does not stand. ``perturbation``: more arguments of
    :func:`replay` (a model error, a delay, another friction or floor height, a torque limit).
    """
    run = replay(trajectory, feedback=feedback, hold_time=hold_time, hold=hold, **perturbation)
    td = run.touchdown_index if run.takeoff_index is not None else 0  # never left the floor: from the start
    down = fallen(run)
    after = np.flatnonzero(down[td:]) if td is not None else np.array([], int)
    fall = int(td + after[0]) if len(after) else None
    end = len(run.t) - 1
    over_foot = abs(run.com[end, 0] - run.q[end, 0]) <= run.params.l0 / 2
    at_rest = float(np.linalg.norm(run.com_velocity[end])) < REST_SPEED
    stands = (td is not None and fall is None and run.diverged_at is None and bool(run.foot_contact[end])
              and over_foot and at_rest)
    return Landing(run=run, touchdown=td, fall=fall, stands=bool(stands))


# -- the record ---------------------------------------------------------------------------------------
def robustness(trajectory: Trajectory, cases=None, modes=None) -> list[dict]:
    """The robustness table: each model error run in each mode (rows of plain values).

    ``cases``: (label, keyword arguments of :func:`replay`); default :data:`ROBUSTNESS`: a 5 % heavier
    torso, +0.01 rad on phi1 (the shank, hence the knee), a 2 ms and a 5 ms actuation delay.
    ``modes``: (label, Gains or None for open loop); default open loop, :data:`TRACKING` and
    :data:`SOFT_TRACKING`. Lengths in m, angles in rad, times in s.
    """
    cases = ROBUSTNESS if cases is None else cases
    if modes is None:
        modes = (("open loop", None), ("tracking", TRACKING), ("soft tracking", SOFT_TRACKING))
    rows = []
    for label, changes in cases:
        for mode, gains in modes:
            c = compare(replay(trajectory, feedback=gains, hold_time=SETTLE_TIME, **changes), trajectory)
            plan = c["planned_foot_horizontal_distance"]
            travel = c["foot_horizontal_distance"]
            rows.append({"case": label, "mode": mode, "max_com_error": c["max_com_error"],
                         "max_posture_error": c["max_posture_error"], "takeoff_time": c["takeoff_time"],
                         "touchdown_time": c["touchdown_time"], "foot_horizontal_distance": travel,
                         "landing_shift": None if travel is None else travel - plan,
                         "diverged_at": c["diverged_at"]})
    return rows


#: The robustness table's model errors: (label, arguments of :func:`replay`).
ROBUSTNESS = (
    ("torso mass +5 %", {"torso_mass_factor": 1.05}),
    ("phi1 +0.01 rad", {"initial_angle_error": (0.01, 0.0, 0.0)}),
    ("actuation delay 2 ms", {"delay": 0.002}),
    ("actuation delay 5 ms", {"delay": 0.005}),
)

#: Keys of :func:`compare` that go into ``results.json`` for each replay.
RECORDED = ("max_com_error", "touchdown_time", "foot_horizontal_distance", "takeoff_time", "max_foot_error",
            "max_torso_error", "max_posture_error", "max_friction_used", "max_cop_offset", "diverged_at")


def dynamics_record(trajectory: Trajectory, *, open_loop: Replay | None = None, tracking: Replay | None = None,
                    landed: Landing | None = None, table: list[dict] | None = None) -> dict:
    """The ``"dynamics"`` record of a jump for ``results.json`` (plain numbers; what is not given is
    computed): ``engine``, ``inverse_dynamics_error`` (N m), ``ground_force_error`` (N), ``open_loop`` and
    ``tracking`` (:data:`RECORDED` keys of :func:`compare`), ``landing`` (:meth:`Landing.record`) and,
    when given, the ``robustness`` rows."""
    ident = inverse_dynamics(trajectory)
    open_loop = replay(trajectory, hold_time=SETTLE_TIME) if open_loop is None else open_loop
    tracking = replay(trajectory, feedback=TRACKING, hold_time=SETTLE_TIME) if tracking is None else tracking
    landed = landing(trajectory) if landed is None else landed
    pick = lambda c: {k: c[k] for k in RECORDED}  # noqa: E731
    record = {"engine": dict(ENGINE), "inverse_dynamics_error": ident.max_torque_error,
              "ground_force_error": ident.max_grf_error,
              "open_loop": pick(compare(open_loop, trajectory)), "tracking": pick(compare(tracking, trajectory)),
              "landing": landed.record()}
    if table is not None:
        record["robustness"] = table
    return record
