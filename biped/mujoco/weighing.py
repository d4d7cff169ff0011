"""The robot weighs itself before the jump: standing still on its foot, the floor force it reads over g.

:class:`Stand` is the controller of :func:`biped.mujoco.sim.run` that holds a posture with the position
servos and reads the foot's force sensor; :func:`weigh` runs it; :func:`estimated_parameters` is the model
the closed loop then plans with. Masses in kg, forces in N, times in s.
"""

from __future__ import annotations

import mujoco
import numpy as np

from .gains import HOLD, Gains
from .mjcf import build, set_servo_gains
from .sim import HOLD_STEP, Command, Observation, preload, run


class Stand:
    """Hold MuJoCo's posture ``qpos`` (6,) with the position servos (``hold``'s support gains) and the
    ``torque`` (3,) N m feed-forward for ``steps`` steps of :data:`biped.mujoco.sim.HOLD_STEP`, reading the
    vertical floor force over the last ``window`` of them (``readings``, N). A reading with the foot off
    the floor, or another link on it, raises ValueError: the robot did not stand still."""

    forward_at_new_step = True

    def __init__(self, qpos, torque, hold: Gains, steps: int, window: int):
        self.target, self.resting, self.hold = np.asarray(qpos)[3:], torque, hold
        self.steps, self.window, self.i, self.readings = steps, window, 0, []
        self.torso = float(np.sum(np.asarray(qpos)[2:6]))

    def __call__(self, t: float, seen: Observation) -> Command:
        i, self.i = self.i, self.i + 1
        if i > self.steps - self.window:  # the state after step i - 1 of the window
            if not seen.contacts.foot or seen.contacts.others:
                raise ValueError("weighing: the robot did not stand still on its foot in the posture given")
            self.readings.append(seen.contacts.grf[1])
        return Command(self.resting, HOLD_STEP, t + HOLD_STEP, self.torso, integrator="implicit",
                       servo=(self.hold.kp_support, self.hold.kd_support) if i == 0 else None,
                       servo_target=self.target, delayed=False, hold=True, last=i == self.steps)


def weigh(robot, qpos, feedforward, hold: Gains = HOLD, settle: float = 1.0, window: float = 0.2) -> float:
    """The robot's mass (kg) as its foot's force sensor reads it: standing still on the floor before the
    jump in posture ``qpos`` (6,; one with its CoM over the foot, such as the landing's final one), held
    by the posture servos with the ``feedforward`` torques (3,) N m of the controller's model, the mean
    vertical floor force over the last ``window`` s of ``settle`` s, over g. On a copy of the world
    (``robot``'s model compiled again), so the jump's own model and state are untouched."""
    scale = build(robot.params, mu=robot.mu)
    set_servo_gains(scale, hold.kp_support, hold.kd_support)
    scale.model.opt.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    scale.model.opt.timestep = HOLD_STEP
    d = scale.data()
    preload(scale, d, qpos, feedforward, 0.0)
    d.ctrl[3:] = qpos[3:]
    stand = Stand(qpos, feedforward, hold, int(round(settle / HOLD_STEP)), int(round(window / HOLD_STEP)))
    run(scale, d, stand)
    return float(np.mean(stand.readings)) / robot.params.g


def estimated_parameters(params, mass: float):
    """The controller's model of a robot that weighed ``mass`` (kg): the difference from ``params``'
    total mass put on the torso (the payload link), its inertia scaled with its mass (a uniform bar,
    I3 = m3 l3^2 / 12). Raises ValueError if the torso would weigh nothing."""
    torso = params.m3 + mass - params.total_mass
    if not (np.isfinite(torso) and torso > 0):
        raise ValueError(f"weighed mass: {mass!r} kg leaves the torso {torso!r} kg; the legs alone weigh "
                         f"{params.total_mass - params.m3:g} kg")
    return params.replace(m3=torso, I3=params.I3 * torso / params.m3)
