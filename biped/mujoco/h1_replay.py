"""A planar plan played on the 3D Unitree H1 (:class:`biped.mujoco.h1_world.H1World`), both legs alike.

A plan is MODEL.md's body coordinates q (N, 12) at times t (N,) and the planar joint torques (N, 3)
(ankle, knee, hip; the link below on the link above, counter-clockwise). :class:`H1Replay` maps it onto
the robot through the lumped body's joint map (:class:`biped.robots.mapping.JointMap`: hip pitch =
phi3 - phi2, knee = phi2 - phi1, ankle = phi1 - phi0 - pi/2 for the H1) and commands, per leg and both legs
alike,

    u = sign tau / 2 (feed-forward: half the planar torque) + kp (q_plan - q) + kd (qd_plan - qd),

and holds every other joint (hip yaw and roll, the waist, the arms) at the keyframe ``home`` by PD
(:class:`H1Gains`); the world's run clips every actuator to its ``ctrlrange``. Its clock starts
``settle`` s before the plan: the robot stands in the plan's first posture under its first torques until
the plan's t[0], then follows it; after the plan's end it holds the last posture under the last torques.

:func:`static_torques`, :func:`standing_plan` and :func:`crouch_plan` make simple plans of the lumped body
(quasi-static: their torques hold each posture against gravity, the accelerations' torques left to the PD),
standing with the CoM over the sole's centre (:func:`balanced`): at ``home`` itself the CoM is 0.011 m behind
the ankle, over the heel's capsule, and the H1 rolls back on its heels under this controller
(docs/h1-replay.md).
Times in s, angles in rad, torques in N m.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from ..model.kinematics import PHI, X
from .sim import Command

#: s, how long the robot stands in the plan's first posture before the plan starts.
SETTLE = 1.0


@dataclass(frozen=True)
class H1Gains:
    """The PD gains of the 3D replay, N m/rad and N m s/rad.

    leg_kp, leg_kd : (ankle, knee, hip pitch) of each leg, tracking the plan.
    hip_kp, hip_kd : the hips' yaw and roll, held at ``home``.
    waist_kp, waist_kd : the torso joint, held at ``home``.
    arm_kp, arm_kd : the shoulders and elbows, held at ``home``.
    feed_forward : add half the planar torque per leg (False: PD alone).
    """

    leg_kp: tuple = (800.0, 600.0, 600.0)
    leg_kd: tuple = (20.0, 15.0, 15.0)
    hip_kp: float = 300.0
    hip_kd: float = 8.0
    waist_kp: float = 300.0
    waist_kd: float = 8.0
    arm_kp: float = 40.0
    arm_kd: float = 1.0
    feed_forward: bool = True

    def __post_init__(self):
        for name in ("leg_kp", "leg_kd"):
            value = np.asarray(getattr(self, name), dtype=float)
            if value.shape != (3,) or not np.all(np.isfinite(value) & (value >= 0)):
                raise ValueError(f"{name}: {getattr(self, name)!r} must be three non-negative gains")
        for name in ("hip_kp", "hip_kd", "waist_kp", "waist_kd", "arm_kp", "arm_kd"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value >= 0):
                raise ValueError(f"{name}: {value!r} must be a non-negative gain")

    def held(self, joint_name: str) -> tuple[float, float]:
        """(kp, kd) of a held joint by its name: the hips' yaw and roll, the waist (``torso``), else an arm's."""
        if "hip" in joint_name:
            return self.hip_kp, self.hip_kd
        if joint_name == "torso":
            return self.waist_kp, self.waist_kd
        return self.arm_kp, self.arm_kd


#: Gains with nothing on: the robot's joints left to themselves (a plan that must fall).
LIMP = H1Gains(leg_kp=(0.0, 0.0, 0.0), leg_kd=(0.0, 0.0, 0.0), hip_kp=0.0, hip_kd=0.0, waist_kp=0.0,
               waist_kd=0.0, arm_kp=0.0, arm_kd=0.0, feed_forward=False)


class H1Replay:
    """The controller of the module docstring for ``world`` (an :class:`~biped.mujoco.h1_world.H1World`)
    and the plan ``t`` (N,) s, ``q`` (N, 12), ``torque`` (N, 3) N m; its clock runs from t[0] - ``settle``
    and its last command is at ``until`` (s, default 2 s after the plan's end)."""

    forward_at_new_step = False

    def __init__(self, world, t, q, torque, gains: H1Gains = H1Gains(), settle: float = SETTLE,
                 until: float | None = None):
        t, q, torque = (np.asarray(a, dtype=float) for a in (t, q, torque))
        if t.ndim != 1 or len(t) < 2 or not np.all(np.diff(t) > 0):
            raise ValueError("plan: t must be two or more increasing times, s")
        if q.shape != (len(t), 12) or torque.shape != (len(t), 3):
            raise ValueError(f"plan: q {q.shape} and torque {torque.shape} must be (N, 12) and (N, 3), N = {len(t)}")
        if not (np.all(np.isfinite(q)) and np.all(np.isfinite(torque))):
            raise ValueError("plan: q and torque must be finite")
        if not (np.isfinite(settle) and settle >= 0):
            raise ValueError(f"settle: {settle!r} s must be a non-negative number")
        self.world, self.gains, self.t, self.torso = world, gains, t, q[:, PHI[3]]
        joint_map = world.body.joint_map
        self.angles = joint_map.robot_angles(q[:, PHI])  # (N, 3): each leg's ankle, knee, hip pitch
        self.rates = np.gradient(self.angles, t, axis=0)
        self.leg_torque = joint_map.robot_torques(torque) if gains.feed_forward else np.zeros_like(torque)
        self.start = t[0] - settle
        self.until = t[-1] + 2.0 if until is None else float(until)
        self.step = world.model.opt.timestep
        names = [world.model.joint(int(j)).name for j in world.held_joints]
        self.held_gains = np.array([gains.held(n) for n in names]).reshape(-1, 2)
        self.held_target = world.home[world.qpos_of(world.held_joints)]
        self.resting = self.torques(t[0], world.pose(q[0, PHI]), np.zeros(world.model.nv))

    def plan_at(self, time: float):
        """Each leg's (angles, rates, torques) (3,) of the plan at ``time`` (held at its ends)."""
        s = min(max(time, self.t[0]), self.t[-1])
        column = lambda a: np.array([np.interp(s, self.t, a[:, k]) for k in range(3)])  # noqa: E731
        rates = column(self.rates) if self.t[0] <= time <= self.t[-1] else np.zeros(3)
        return column(self.angles), rates, column(self.leg_torque)

    def torques(self, time: float, qpos, qvel) -> np.ndarray:
        """The actuators' torques (nu,), N m, at ``time`` in the state ``qpos``, ``qvel`` (before clipping)."""
        world, g = self.world, self.gains
        angle, rate, leg_torque = self.plan_at(time)
        u = np.zeros(world.model.nu)
        kp, kd = np.asarray(g.leg_kp, dtype=float), np.asarray(g.leg_kd, dtype=float)
        for joints, actuators in zip(world.leg_joints, world.leg_actuators):
            u[actuators] = (leg_torque + kp * (angle - qpos[world.qpos_of(joints)])
                            + kd * (rate - qvel[world.qvel_of(joints)]))
        held = world.held_joints
        u[world.held_actuators] = (self.held_gains[:, 0] * (self.held_target - qpos[world.qpos_of(held)])
                                   - self.held_gains[:, 1] * qvel[world.qvel_of(held)])
        return u

    def __call__(self, time: float, seen) -> Command:
        """The command at ``time`` (s) from the observation ``seen`` (its ``data``: MuJoCo's state)."""
        last = time + 0.5 * self.step > self.until
        torso = float(np.interp(time, self.t, self.torso))
        following = self.start + (round((time - self.start) / self.step) + 1) * self.step  # a clock of samples
        return Command(torque=self.torques(time, seen.data.qpos, seen.data.qvel), step=None if last else self.step,
                       next_time=None if last else following, torso=torso, integrator="implicit",
                       hold=time >= self.t[-1], last=last)


# -- simple plans of the lumped body -------------------------------------------------------------------
def static_torques(body, phi, g: float = 9.81) -> np.ndarray:
    """The planar joint torques (..., 3), N m, that hold the lumped ``body`` at rest at the angles ``phi``
    (..., 4) with the foot on the floor: at each joint, g times the moment of the links above it,
    sum_i m_i (x_i - x_joint) (the link below on the link above, counter-clockwise)."""
    phi = np.atleast_2d(np.asarray(phi, dtype=float))
    q = body.body_coordinates(phi)
    along = np.stack([np.cos(phi), np.sin(phi)], axis=-1)
    knee_x = body.length[1] * along[:, 1, 0]
    joints_x = np.column_stack([np.zeros(len(phi)), knee_x, knee_x + body.length[2] * along[:, 2, 0]])
    mass = np.asarray(body.mass)
    tau = np.column_stack([g * sum(mass[i] * (q[:, X[i]] - joints_x[:, j]) for i in range(j + 1, 4))
                           for j in range(3)])
    return tau


def home_angles(world) -> np.ndarray:
    """The planar angles phi0..phi3 (4,), rad, of the world's keyframe ``home``."""
    d = world.data()
    d.qpos[:] = world.home
    mujoco.mj_kinematics(world.model, d)
    return world.planar_angles(d)[0]


def balanced(body, phi) -> np.ndarray:
    """``phi`` (4,) with the shank, thigh and torso turned together about the ankle (the foot as it is) so
    that the lumped ``body``'s CoM lies over the sole's centre, ``(toe - heel) / 2`` m ahead of the ankle:
    bisection on the turn within +-0.5 rad (60 halvings, to rounding)."""
    phi = np.asarray(phi, dtype=float)
    target, turn = (body.toe - body.heel) / 2, np.array([0.0, 1.0, 1.0, 1.0])
    low, high = -0.5, 0.5  # a turn > 0 (counter-clockwise) moves the CoM back
    for _ in range(60):
        middle = 0.5 * (low + high)
        if body.com((phi + middle * turn)[None])[0, 0] > target:
            low = middle
        else:
            high = middle
    return phi + 0.5 * (low + high) * turn


def standing_plan(world, duration: float = 0.5, samples: int = 11):
    """(t, q, torque): standing still for ``duration`` s at ``home`` turned about the ankle so that the CoM
    is over the sole's centre (:func:`balanced`), quasi-static torques."""
    phi = np.tile(balanced(world.body, home_angles(world)), (samples, 1))
    t = np.linspace(0.0, duration, samples)
    return t, world.body.body_coordinates(phi), static_torques(world.body, phi, _g(world))


def crouch_plan(world, depth: float = 0.3, duration: float = 2.0, samples: int = 201):
    """(t, q, torque): from the standing posture of :func:`standing_plan` down and up again in ``duration``
    s, the knee bent ``depth`` rad more at the bottom (a cosine in time), the hip and the ankle by half that
    each (the torso's angle kept), then each sample :func:`balanced`; quasi-static torques."""
    t = np.linspace(0.0, duration, samples)
    s = 0.5 * (1 - np.cos(2 * np.pi * t / duration))  # 0 -> 1 -> 0
    home = home_angles(world)
    phi = np.array([balanced(world.body, home + depth * k * np.array([0.0, -0.5, 0.5, 0.0])) for k in s])
    return t, world.body.body_coordinates(phi), static_torques(world.body, phi, _g(world))


def _g(world) -> float:
    return float(np.linalg.norm(world.model.opt.gravity))

