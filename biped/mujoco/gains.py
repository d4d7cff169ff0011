"""Joint PD gains of the MuJoCo controllers, and the named sets they use.

Torques in N m, angles in rad, gains kp in N m/rad and kd in N m s/rad, joints in the order ankle, knee,
hip.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np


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
#: The landing controller of the tracking campaigns (:mod:`biped.mujoco.campaign`): :data:`TRACKING`'s
#: gains with the foot levelled in flight (:attr:`Gains.level_foot`); those campaigns also start the
#: landing at an early touchdown (``retime`` of :func:`biped.mujoco.replay.replay`).
LANDING_TRACKING = Gains(level_foot=True)
#: Softer tracking (stiffness / 16, damping / 5): worse against a model error, but it tolerates an
#: actuation delay of a few ms that makes :data:`TRACKING` oscillate (notebook 07's table).
SOFT_TRACKING = Gains(kp_support=(125.0, 125.0, 60.0), kd_support=(20.0, 20.0, 10.0),
                      kp_flight=(2.0, 125.0, 60.0), kd_flight=(0.05, 20.0, 10.0))
#: The posture hold after the plan's end: its support gains, taken by MuJoCo's position servos (their
#: damping implicit, so stable on the light foot whether it is flat, tipping or in the air).
HOLD = Gains()
#: The closed loop's joint gains (:mod:`biped.mujoco.closed_loop`): :data:`LANDING_TRACKING`'s with the
#: flight ankle five times stiffer, kp 100 N m/rad and kd 1 N m s/rad (natural frequency
#: sqrt(kp / I0) = 173 rad/s on the 0.0033 kg m^2 foot, damping ratio 0.87; RK4 at 1 ms: kd dt / I0 = 0.3),
#: so that the light foot stays level under the leg's swing and meets the floor flat. Much stiffer
#: (hundreds of rad/s) and an actuation delay of 2 ms lags the foot's loop by a radian
#: (docs/optimal.md measures both).
CLOSED_LOOP_TRACKING = replace(LANDING_TRACKING, kp_flight=(100.0, *LANDING_TRACKING.kp_flight[1:]),
                               kd_flight=(1.0, *LANDING_TRACKING.kd_flight[1:]))
#: :data:`CLOSED_LOOP_TRACKING` with the support's stiffness a quarter and its damping a tenth (kp 500 /
#: 500 / 250 N m/rad, kd 10 / 10 / 5 N m s/rad), the flight's as they are. At the stiff support gains an
#: actuation delay of 1.4-2 ms (the campaign draws up to 2 ms) makes the knee's loop chatter with the foot's
#: contact: the knee torque swings between its limits every few ms, the foot leaves the floor in the
#: countermovement and the robot falls (docs/mujoco.md); the damping is what the delay destabilises.
CLOSED_LOOP_COMPLIANT = replace(CLOSED_LOOP_TRACKING,
                                kp_support=tuple(0.25 * k for k in CLOSED_LOOP_TRACKING.kp_support),
                                kd_support=tuple(0.1 * k for k in CLOSED_LOOP_TRACKING.kd_support))
