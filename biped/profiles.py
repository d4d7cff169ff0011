"""The prescribed vertical acceleration of the centre of mass in stance: eq. (12).

Two profiles (MODEL.md, support phase), both 2g up to 0.9 Ts and then linear in t up to Ts:

- ``paper``: from 2g to g, as eq. (12) is printed. Then R_y = m (yddot_cm + g) falls from 3mg to 2mg:
  the robot leaves the ground still pushing on it.
- ``zero-force``: from 2g to -g, so that R_y reaches 0 at takeoff and the CoM acceleration is continuous
  into the ballistic flight (-g).
"""

from __future__ import annotations

import numpy as np

CORNER = 0.9  # fraction of Ts where the profile bends (eq. 12)

END_VALUE = {"paper": 1.0, "zero-force": -1.0}  # yddot_cm(Ts) / g


def com_acceleration(t, Ts: float, g: float, profile: str = "paper"):
    """yddot_cm(t), m/s^2, for 0 <= t <= Ts; ``t`` a float or an array (s)."""
    try:
        end = END_VALUE[profile]
    except KeyError:
        raise ValueError(f"profile: unknown profile {profile!r}; expected one of {', '.join(END_VALUE)}") from None
    if np.ndim(t) == 0:  # the single-jump integrator calls this four times a step: stay in floats
        s = (float(t) - CORNER * Ts) / ((1.0 - CORNER) * Ts)
        return 2.0 * g if s <= 0.0 else end * g * s + 2.0 * g * (1.0 - s)
    s = (np.asarray(t, dtype=float) - CORNER * Ts) / ((1.0 - CORNER) * Ts)
    return np.where(s <= 0.0, 2.0 * g, end * g * s + 2.0 * g * (1.0 - s))


def com_vertical_velocity(t, Ts: float, g: float, profile: str = "paper") -> float:
    """ydot_cm(t), m/s: the integral of :func:`com_acceleration` from rest, for a float t (s)."""
    end = END_VALUE[profile]
    corner = CORNER * Ts
    if t <= corner:
        return 2.0 * g * t
    width = (1.0 - CORNER) * Ts
    s = (t - corner) / width
    return 2.0 * g * corner + width * g * (end * s * s / 2.0 + 2.0 * (s - s * s / 2.0))


def stance_times(Ts: float, dt: float) -> np.ndarray:
    """Sample times of the stance (MODEL.md's stepping rule), s.

    [0, 0.9 Ts] and [0.9 Ts, Ts] each in ceil(length / dt) equal steps, so that no RK4 step straddles
    the profile's corner.
    """
    corner = CORNER * Ts
    n1 = max(1, int(np.ceil(corner / dt - 1e-9)))
    n2 = max(1, int(np.ceil((Ts - corner) / dt - 1e-9)))
    first = corner * np.arange(n1 + 1) / n1
    second = corner + (Ts - corner) * np.arange(1, n2 + 1) / n2
    return np.concatenate([first, second])
