"""The closed loop's landing against the measured floor: the joints' impedance scheduled at contact, the
measured ground force limited by an admittance, and the plan's landing started at the measured contact.

Each is an option of :class:`biped.mujoco.closed_loop.ClosedLoopOptions` (``contact_stiffness``,
``force_limit``, ``touchdown_from_contact``); docs/mujoco.md measures what each gives. Times in s, lengths
in m, forces in N, gains as :class:`biped.mujoco.gains.Gains`.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..engine.trajectory import FLIGHT
from .gains import Gains
from .placement import lowered_reference


def contact_gains(feedback: Gains, factor: float, elapsed: float, duration: float) -> Gains:
    """The joint gains ``elapsed`` s after the measured touchdown: the support gains (and the knee's and
    hip's flight gains, which act while the foot is not yet flat) with kp times s and kd times sqrt(s), s
    rising linearly from ``factor`` at touchdown to 1 after ``duration`` s (the damping ratio kept). A
    softer leg at contact meets the floor with less of the body's mass behind the impact."""
    s = factor + (1.0 - factor) * min(max(elapsed / duration, 0.0), 1.0) if duration > 0 else 1.0
    if s == 1.0:
        return feedback
    r = np.sqrt(s)
    scale = lambda gains, by, first: tuple(g * by if (j > 0 or first) else g for j, g in enumerate(gains))  # noqa: E731
    return replace(feedback, kp_support=scale(feedback.kp_support, s, True), kd_support=scale(feedback.kd_support, r, True),
                   kp_flight=scale(feedback.kp_flight, s, False), kd_flight=scale(feedback.kd_flight, r, False))


class Admittance:
    """The landing's force limit as an admittance: the CoM's reference over the ankle is lowered by
    ``drop`` (m), driven by the measured vertical floor force beyond ``limit`` (N) over the robot's
    ``mass`` (kg) and pulled back to the plan by a critically damped spring of natural frequency
    ``frequency`` (rad/s): drop'' = max(F - limit, 0) / mass - w^2 drop - 2 w drop'. The legs then give way
    by what the force above the limit would have decelerated the CoM (F = m (g + y'')), and the plan's
    landing is recovered once the force is below it. Semi-implicit Euler over the loop's steps."""

    def __init__(self, limit: float, mass: float, frequency: float):
        if not (np.isfinite(limit) and limit > 0):
            raise ValueError(f"force_limit: {limit!r} N must be a positive force")
        if not (np.isfinite(frequency) and frequency > 0):
            raise ValueError(f"admittance_frequency: {frequency!r} rad/s must be positive")
        self.limit, self.mass, self.w = float(limit), float(mass), float(frequency)
        self.drop, self.rate = 0.0, 0.0

    def __call__(self, force: float, step: float) -> tuple[float, float]:
        """Advance by ``step`` s under the measured vertical ``force`` (N); the new (drop m, its rate m/s)."""
        w = self.w
        acceleration = max(float(force) - self.limit, 0.0) / self.mass - w * w * self.drop - 2 * w * self.rate
        self.rate += acceleration * step
        self.drop += self.rate * step
        return self.drop, self.rate


def touchdown_height(arrays, t: float) -> float:
    """The plan's foot height (m) at ``t`` s, from the arrays being followed
    (:func:`biped.mujoco.plan.plan_arrays`): where a foot that touches the floor at ``t`` would have been in
    the plan; 0 from the plan's touchdown (its last flight sample) on."""
    times, qpos, phase = arrays[0], arrays[1], arrays[4]
    end = times[int(np.flatnonzero(phase == FLIGHT)[-1])]
    return float(np.interp(t, times, qpos[:, 1])) if t < end else 0.0


def touched_drop(arrays, touched: float, t: float, frequency: float) -> tuple[float, float]:
    """How far (m) the CoM's reference over the ankle is lowered at ``t`` s, and its rate (m/s), for a foot
    that touched the floor where the plan has it ``touched`` m high: before the plan's touchdown ``touched``
    less the plan's foot height now (the CoM goes on as planned in the world, the foot stays down); from
    it, the drop reached then returned to 0 critically damped at ``frequency`` rad/s,
    d (1 + w s) exp(-w s) after s seconds."""
    times, qpos, phase = arrays[0], arrays[1], arrays[4]
    k = int(np.flatnonzero(phase == FLIGHT)[-1])
    end = float(times[k])
    if t < end:
        height = float(np.interp(t, times, qpos[:, 1]))
        j = min(max(int(np.searchsorted(times, t, side="right")) - 1, 0), k - 1)
        slope = (qpos[j + 1, 1] - qpos[j, 1]) / (times[j + 1] - times[j])
        return touched - height, -float(slope)
    base = touched - float(qpos[k, 1])
    w, s = frequency, t - end
    decay = np.exp(-w * s)
    return float(base * (1 + w * s) * decay), float(-base * w * w * s * decay)


class LandingOffset:
    """The landing re-planned from the measured touchdown: the plan's landing with its CoM height over the
    ankle offset by the measured error at touchdown, ``error`` (m, measured less planned) and its rate
    ``rate`` (m/s), the offset returned to 0 critically damped at ``frequency`` rad/s:
    e(s) = (e0 + (e0' + w e0) s) exp(-w s) after s seconds. ``drop(s)`` is what
    :func:`biped.mujoco.placement.lowered_reference` takes (-e) and its rate."""

    def __init__(self, error: float, rate: float, frequency: float):
        self.a, self.b, self.w = float(error), float(rate) + frequency * float(error), float(frequency)

    def drop(self, s: float) -> tuple[float, float]:
        """The CoM's drop under the plan's (m) ``s`` s after touchdown, and its rate (m/s)."""
        decay = np.exp(-self.w * s)
        e = (self.a + self.b * s) * decay
        e_rate = (self.b - self.w * (self.a + self.b * s)) * decay
        return float(-e), float(-e_rate)


def approach_lift(arrays, t: float, speed: float) -> tuple[float, float]:
    """How far (m) the foot is held over the plan's in the flight's last approach, and its rate (m/s), so
    that it comes down to the plan's touchdown no faster than ``speed`` m/s: max(h, speed (T - t)) - h with
    h the plan's foot height at ``t`` and T the plan's touchdown (0 before and after). A floor higher than
    planned is then met at ``speed``, not at the foot's planned speed at that height."""
    times, qpos, phase = arrays[0], arrays[1], arrays[4]
    k = int(np.flatnonzero(phase == FLIGHT)[-1])
    end = float(times[k])
    if t >= end:
        return 0.0, 0.0
    height = float(np.interp(t, times, qpos[:, 1]))
    floor = speed * (end - t)
    if floor <= height:
        return 0.0, 0.0
    j = min(max(int(np.searchsorted(times, t, side="right")) - 1, 0), k - 1)
    slope = (qpos[j + 1, 1] - qpos[j, 1]) / (times[j + 1] - times[j])
    return floor - height, float(-speed - slope)


def lowered(reference, rate, drop: float, speed: float, params):
    """A joint reference and its rate with the CoM over the ankle ``drop`` m lower, moving down at ``speed``
    m/s (:func:`biped.mujoco.placement.lowered_reference`; the rate by a 1 ms difference)."""
    h = 1e-3
    low = lowered_reference(reference, drop, params)
    return low, rate + (lowered_reference(reference, drop + speed * h, params) - low) / h


def landing_from(arrays, t: float):
    """The plan's arrays (:func:`biped.mujoco.plan.plan_arrays`) with its landing (from the flight's last
    sample) starting at ``t`` s: the samples before ``t`` kept, the flight's later ones dropped."""
    times, phase = arrays[0], arrays[4]
    first = int(np.flatnonzero(phase == FLIGHT)[-1])
    keep = (np.arange(len(times)) >= first) | (times < t - 1e-12)
    keep[:first] &= times[:first] < t - 1e-12
    shifted = times + np.where(np.arange(len(times)) >= first, t - times[first], 0.0)
    return (shifted[keep], *(a[keep] for a in arrays[1:]))
