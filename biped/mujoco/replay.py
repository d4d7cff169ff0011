"""Every jump checked by a physics engine nobody here wrote: MuJoCo (the model of :mod:`biped.mujoco.mjcf`).

Four checks, each a pure function of a :class:`~biped.engine.trajectory.Trajectory`:

- :func:`inverse_dynamics`: MuJoCo's ``mj_inverse`` on our exact samples (q, qd, qdd of the
  Trajectory; no finite differences) against our Newton-Euler torques and ground force
  (:mod:`biped.analysis.inverse_dynamics`). Contacts are switched off for it: the foot is a floating base, so the
  generalised force MuJoCo needs on the root's three coordinates *is* the ground's wrench at the ankle
  (R_x, R_y and the moment of R about the ankle, zero with the ZMP at the ankle, eq. 14), and in flight
  it must be zero. This is the continuous-time inverse (``mjENBL_INVDISCRETE`` off): independent of the
  time step and of the soft-contact model, whose forces depend on penetration, not on our accelerations;
  it agrees with ours to rounding (notebook 07 prints the largest difference). With contacts on, the
  root's force would be the soft contact's answer to the penetration instead of the ground's reaction,
  and accelerations differenced from positions would bring their own error.
- :func:`replay`: the jump run forward in MuJoCo (:func:`biped.mujoco.sim.run` with the
  :class:`biped.mujoco.tracking.PlanReplay` controller: RK4, one MuJoCo step per plan step, so every plan
  sample is a MuJoCo sample) with our torques only (open loop) or with feed-forward plus joint PD
  feedback on the planned angles (:data:`TRACKING`); optionally a heavier torso, an initial angle error or
  an actuation delay (the robustness table, a :class:`biped.mujoco.sim.Perturbation`); then, if asked,
  the final posture held.
- :func:`compare`: a replay against the plan: CoM, foot and torso errors, takeoff and touchdown times,
  foot travel, friction used, centre of pressure.
- :func:`landing`: the replay with tracking to the Trajectory's end (the touchdown for the paper's jump,
  the end of a landing phase for a landing-aware one), then the final posture held for
  :data:`HOLD_TIME`; whether the robot stands is read from MuJoCo's state
  (:func:`biped.mujoco.verdict.judge`), not from any flag.

Times in s, lengths in m, angles in rad, forces in N, torques in N m.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from ..analysis.inverse_dynamics import joint_loads
from ..engine.trajectory import Trajectory
from ..model.kinematics import PHI
from .gains import HOLD, SOFT_TRACKING, TRACKING, Gains
from .mjcf import Robot, build, generalized
from .sim import Perturbation, Replay, run, start_on_plan, static_torques
from .tracking import PlanReplay, ReplayOptions, planned_touchdown_index
from .verdict import Landing, judge

ENGINE = {"name": "MuJoCo", "version": mujoco.__version__}

#: How long the final posture is held after the plan's end, s.
HOLD_TIME = 1.5
#: The comparison replays go on this long after the plan's end (posture held), s: the planned foot
#: lands at rest, so MuJoCo's touchdown may come a step or two after the plan's.
SETTLE_TIME = 0.3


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


# -- forward replay -----------------------------------------------------------------------------------
def replay(trajectory: Trajectory, *, feedback: Gains | None = None, torso_mass_factor: float = 1.0,
           initial_angle_error=(0.0, 0.0, 0.0), delay: float = 0.0, hold_time: float = 0.0,
           hold: Gains = HOLD, mu: float | None = None, floor_shift: float = 0.0,
           torque_limit=None, retime: bool = False) -> Replay:
    """Run ``trajectory`` forward in MuJoCo and return the :class:`biped.mujoco.sim.Replay`.

    ``feedback``, ``hold_time``, ``hold`` and ``retime``: the controller's options
    (:class:`biped.mujoco.tracking.ReplayOptions`); ``torso_mass_factor``, ``initial_angle_error``, ``delay``,
    ``mu`` and ``floor_shift``: the world's :class:`biped.mujoco.sim.Perturbation`; ``torque_limit``: (3,)
    N m, every joint torque (motor and servo together) saturates at +-this (ankle, knee, hip): a preset's
    ``*_torque`` (:mod:`biped.analysis.limits`). With a delay the joints start holding the start posture
    against gravity, pressed into the floor by the robot's weight; without one, under the plan's first
    torques and ground force.
    """
    world = Perturbation(torso_mass_factor=torso_mass_factor, initial_angle_error=initial_angle_error, delay=delay,
                         mu=mu, floor_shift=floor_shift)
    if not (np.isfinite(hold_time) and hold_time >= 0):
        raise ValueError(f"hold_time: {hold_time!r} s must be a non-negative number")
    robot = world.robot(trajectory.params)
    d = robot.data()
    tau_plan = joint_loads(trajectory).torque
    start = world.start(trajectory.q[0])
    resting = static_torques(robot, start)
    start_on_plan(robot, d, trajectory, start, tau_plan, resting, delay)
    options = ReplayOptions(feedback=feedback, hold_time=hold_time, hold=hold, retime=retime)
    controller = PlanReplay(trajectory, robot, generalized(trajectory.q), generalized(trajectory.qd), tau_plan,
                            options, resting)
    shift_at = 0.5 * float(trajectory.q[controller.touchdown, 0]) if floor_shift else 0.0  # m
    return run(robot, d, controller, start=controller.time(), perturbation=world, shift_at=shift_at,
               torque_limit=torque_limit)


# -- comparison with the plan -------------------------------------------------------------------------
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
def landing(trajectory: Trajectory, *, hold_time: float = HOLD_TIME, hold: Gains = HOLD,
            feedback: Gains | None = TRACKING, **perturbation) -> Landing:
    """Replay any jump (stance, flight and a landing phase if it has one) with tracking to its end, then
    hold its final posture for ``hold_time`` s, and judge from MuJoCo's state whether it stands
    (:func:`biped.mujoco.verdict.judge`, from MuJoCo's touchdown; from the start for a motion that never
    leaves the floor). ``perturbation``: more arguments of :func:`replay` (a model error, a delay,
    another friction or floor height, a torque limit, ``retime``).
    """
    run_ = replay(trajectory, feedback=feedback, hold_time=hold_time, hold=hold, **perturbation)
    return judge(run_, run_.touchdown_index if run_.takeoff_index is not None else 0)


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
