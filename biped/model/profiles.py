"""The prescribed vertical acceleration of the centre of mass in stance: eq. (12).

Two profiles (MODEL.md, support phase), both 2g up to 0.9 Ts and then linear in t up to Ts:

- ``paper``: from 2g to g, as eq. (12) is printed. Then R_y = m (yddot_cm + g) falls from 3mg to 2mg:
  the robot leaves the ground still pushing on it.
- ``zero-force``: from 2g to -g, so that R_y reaches 0 at takeoff and the CoM acceleration is continuous
  into the ballistic flight (-g).

:func:`acceleration`, :func:`vertical_velocity` and :func:`stance_steps` are the one definition (plain
float arithmetic, so that :mod:`biped.engine.kernel` compiles them); the other functions are conveniences
around them for a profile given by name and for arrays of times.
"""

from __future__ import annotations

import math

import numpy as np

CORNER = 0.9  # fraction of Ts where the profile bends (eq. 12)

END_VALUE = {"paper": 1.0, "zero-force": -1.0}  # yddot_cm(Ts) / g


def acceleration(t, Ts, g, end):
    """yddot_cm(t), m/s^2, eq. (12): 2g up to 0.9 Ts, then linear to ``end`` g at Ts (floats)."""
    s = (t - CORNER * Ts) / ((1.0 - CORNER) * Ts)
    if s <= 0.0:
        return 2.0 * g
    return end * g * s + 2.0 * g * (1.0 - s)


def vertical_velocity(t, Ts, g, end):
    """ydot_cm(t), m/s: the integral of :func:`acceleration` from rest (floats)."""
    corner = CORNER * Ts
    if t <= corner:
        return 2.0 * g * t
    width = (1.0 - CORNER) * Ts
    s = (t - corner) / width
    return 2.0 * g * corner + width * g * (end * s * s / 2.0 + 2.0 * (s - s * s / 2.0))


def stance_steps(Ts, dt):
    """(n1, n2): RK4 steps of [0, 0.9 Ts] and of [0.9 Ts, Ts] (MODEL.md's stepping rule), each ceil(length / dt)."""
    corner = CORNER * Ts
    return max(1, int(math.ceil(corner / dt - 1e-9))), max(1, int(math.ceil((Ts - corner) / dt - 1e-9)))


def stance_time(j, Ts, n1, n2):
    """Time of stance sample j, s: [0, 0.9 Ts] in n1 equal steps, then [0.9 Ts, Ts] in n2."""
    corner = CORNER * Ts
    if j <= n1:
        return corner * j / n1
    return corner + (Ts - corner) * (j - n1) / n2


def end_value(profile: str) -> float:
    """yddot_cm(Ts) / g of the profile named ``profile``."""
    try:
        return END_VALUE[profile]
    except KeyError:
        raise ValueError(f"profile: unknown profile {profile!r}; expected one of {', '.join(END_VALUE)}") from None


def com_acceleration(t, Ts: float, g: float, profile: str = "paper"):
    """:func:`acceleration` for a profile by name; ``t`` a float or an array (s)."""
    end = end_value(profile)
    if np.ndim(t) == 0:
        return acceleration(float(t), Ts, g, end)
    return np.array([acceleration(float(x), Ts, g, end) for x in np.ravel(t)]).reshape(np.shape(t))


def com_vertical_velocity(t, Ts: float, g: float, profile: str = "paper") -> float:
    """:func:`vertical_velocity` for a profile by name, a float t (s)."""
    return vertical_velocity(float(t), Ts, g, end_value(profile))


def stance_times(Ts: float, dt: float) -> np.ndarray:
    """Sample times of the stance (MODEL.md's stepping rule), s: no RK4 step straddles the corner."""
    n1, n2 = stance_steps(Ts, dt)
    return np.array([stance_time(j, Ts, n1, n2) for j in range(n1 + n2 + 1)])
