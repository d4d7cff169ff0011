"""The plan-following controller: open loop, PD tracking, the landing servo, and the posture hold.

:class:`PlanReplay` plays a Trajectory's feed-forward torques on the plan's own clock, one MuJoCo step per
plan step (RK4), with PD feedback on the planned joint angles if given; optionally it starts the planned
landing at an early touchdown (the landing servo of the tracking campaigns); after the plan's end it holds
the final posture with MuJoCo's position servos. It is a controller of :func:`biped.mujoco.sim.run`.
Times in s, angles in rad, torques in N m.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..engine.trajectory import FLIGHT, Trajectory
from ..model.kinematics import PHI
from .gains import HOLD, Gains
from .plan import interpolate
from .sim import HOLD_STEP, LIFT_HEIGHT, Command, Observation, static_torques


def planned_touchdown_index(trajectory: Trajectory) -> int:
    """The plan's touchdown sample: its last flight sample (the Trajectory's end for the paper's jump)."""
    return int(np.flatnonzero(np.asarray(trajectory.phase) == FLIGHT)[-1])


@dataclass(frozen=True)
class ReplayOptions:
    """The plan-following controller's options.

    feedback : Gains or None
        None: open loop, the planned torques only. Otherwise feed-forward plus joint PD on the planned
        relative joint angles and rates; support gains while MuJoCo's foot is flat on the floor (heel
        and toe touching), flight gains otherwise (a light foot that tips or flies needs a soft ankle).
    hold_time : s, after the plan's end, hold its final joint angles (PD ``hold`` plus gravity
        compensation of that posture) for this long, at :data:`biped.mujoco.sim.HOLD_STEP` steps.
    retime : a touchdown that comes early starts the landing, as a robot's contact sensor would: when
        MuJoCo's foot touches the floor (after it lifted :data:`biped.mujoco.sim.LIFT_HEIGHT`) before the
        plan's touchdown sample, the plan jumps to that sample and goes on from there, its clock shifted.
        A late floor is met on the plan's clock: the planned landing begins in the air, the leg already
        absorbing, so that the foot meets the floor at the small speed of the planned deceleration, not
        at the body's speed. The samples after an early touchdown are not on the plan's times.
    hold : the hold's gains (its support gains, taken by MuJoCo's position servos).
    """

    feedback: Gains | None = None
    hold_time: float = 0.0
    hold: Gains = HOLD
    retime: bool = False


class PlanReplay:
    """Follow ``trajectory`` (its torques ``torque``, (N, 3) N m, its qpos and qvel (N, 6)) in ``robot``
    with ``options`` (:class:`ReplayOptions`); ``resting``: (3,) N m, the torques that hold the start
    posture (what a delayed actuator applies first).

    The plan's torque over each step is its value at the step's midpoint (interpolated within the
    phase, :func:`biped.mujoco.plan.interpolate`): RK4 holds a control constant over a step.
    """

    #: a sample's forward dynamics use the coming step's length (MuJoCo keeps the soft contact's time
    #: constant at least two steps, so contact forces depend on it)
    forward_at_new_step = True

    def __init__(self, trajectory: Trajectory, robot, qpos, qvel, torque, options: ReplayOptions, resting=None):
        self.t_plan = np.asarray(trajectory.t)
        self.torso = trajectory.q[:, PHI[3]]
        self.qpos, self.qvel, self.feedback, self.hold = qpos, qvel, options.feedback, options.hold
        hold_time, retime = options.hold_time, options.retime
        phase = np.asarray(trajectory.phase)
        self.feedforward = interpolate(self.t_plan, torque, phase, 0.5 * (self.t_plan[:-1] + self.t_plan[1:]))
        self.final = qpos[-1].copy()
        self.hold_ff = static_torques(robot, self.final)
        self.n_plan = len(self.t_plan) - 1
        self.n_hold = int(np.ceil(hold_time / HOLD_STEP - 1e-9)) if hold_time > 0 else 0
        self.touchdown = planned_touchdown_index(trajectory) if np.any(phase == FLIGHT) else self.n_plan
        # no flight, or nothing planned after the touchdown: the hold starts at the plan's end
        self.retime = retime and self.touchdown < self.n_plan
        self.resting = resting
        self.j, self.offset, self.held = 0, 0.0, 0  # the plan's sample, its clock against MuJoCo's (s), hold steps
        self.lifted = self.landed = False

    def time(self) -> float:
        """The clock of the current sample, s."""
        return self.t_plan[self.j] + self.offset + HOLD_STEP * self.held

    def __call__(self, t: float, seen: Observation) -> Command:
        if self.retime and self.j < self.touchdown and not self.landed:
            self.lifted = self.lifted or seen.q[1] > LIFT_HEIGHT
            if self.lifted and seen.contacts.foot:  # MuJoCo's touchdown came early: the landing from its first sample, now
                self.landed = True
                self.j, self.offset = self.touchdown, t - self.t_plan[self.touchdown]
        j = self.j
        torso = float(self.torso[j])
        if j == self.n_plan and self.held == self.n_hold:
            return Command(seen.last_torque, None, None, torso, delayed=False, hold=True, last=True)
        if j < self.n_plan:
            step = self.t_plan[j + 1] - self.t_plan[j]
            command = self.feedforward[j].copy()
            if self.feedback is not None:
                d = seen.data
                command += self.feedback.torques(self.qpos[j], self.qvel[j], d.qpos, d.qvel, flight=not seen.contacts.flat)
            self.j += 1
            return Command(command, step, self.time(), torso)
        # the hold: servos on the final angles, implicit in their damping
        servo = (self.hold.kp_support, self.hold.kd_support) if self.held == 0 else None
        self.held += 1
        return Command(self.hold_ff, HOLD_STEP, self.time(), torso, integrator="implicit", servo=servo,
                       servo_target=self.final[3:], delayed=False, hold=True)
