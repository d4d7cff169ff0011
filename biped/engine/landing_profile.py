"""The landing's vertical CoM profile and the capture of the CoM over the foot (:mod:`biped.engine.landing`).

Coordinates relative to the landing foot (x, y = CoM minus foot centre, m), s = time since touchdown.
With the ZMP at the foot centre and H_cm = 0 (eqs. 13-14) the CoM obeys xddot = x (yddot + g) / y, and
eq. (12)'s landing profile a(s) sets yddot (:func:`com_rates`).

**The vertical profile** (:class:`VerticalProfile`): a quintic y(s) from the touchdown height and
velocity with yddot = -g (R_y = 0: the force rises from zero, no impact) down to rest at y0 - ``drop``
(ydot = yddot = 0), its duration T1 solved in closed form so that the jerk is zero at the end too
(y''' (T1) = 0: T1 = 2 (sqrt(4 v^2 + 5 g drop) - 2 v) / g, v the touchdown's downward speed); then,
optionally, a rest-to-rest rise by ``rise`` over ``rise_time`` (to stand taller); then constant.

**The capture.** With the vertical profile fixed, x obeys a linear equation; the one touchdown offset
whose solution does not grow once the CoM height is constant is found in closed form from two
fundamental solutions (:func:`capture_gap`, :func:`divergent_component`), on the RK4 steps the landing
itself takes (:func:`landing_times`), so that the plan and the integrated robot agree to rounding.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..errors import UnreachableMotionError
from .rk4 import integrate


@dataclass(frozen=True)
class VerticalProfile:
    """The landing's vertical CoM motion relative to the foot: down to rest, optionally back up, at rest.

    On [0, T1] a quintic with ``coefficients`` (6,) in ascending powers of s (time since touchdown),
    m/s^k: y(0) = y0 (m), ydot(0) = v0 (m/s, < 0), yddot(0) = -g; y(T1) = y0 - drop,
    ydot(T1) = yddot(T1) = 0 and zero jerk y'''(T1) = 0. On [T1, T1 + T2] a rest-to-rest quintic up by
    ``rise`` (m): y = y0 - drop + rise (10 u^3 - 15 u^4 + 6 u^5), u = (s - T1) / T2. Then at rest.
    """

    coefficients: tuple
    T1: float
    drop: float
    g: float
    rise: float = 0.0
    T2: float = 0.0

    @classmethod
    def solve(cls, y0: float, v0: float, g: float, drop: float, rise: float = 0.0,
              T2: float = 0.0) -> "VerticalProfile":
        """The profile from touchdown height y0 (m), vertical velocity v0 < 0 (m/s), g, ``drop`` (m) and
        the optional ``rise`` (m) over ``T2`` (s)."""
        if not v0 < 0:
            raise UnreachableMotionError(f"landing phase: the CoM touches down with vertical velocity {v0:.6g} "
                                         "m/s; a landing needs it falling", "landing", 0.0)
        if not 0 < drop < y0:
            raise ValueError(f"landing drop: {drop!r} m must be between 0 and the touchdown CoM height {y0:.4g} m")
        v = -v0
        T = 2.0 * (math.sqrt(4.0 * v * v + 5.0 * g * drop) - 2.0 * v) / g
        a0 = -g
        # y = y0 + v0 s + a0 s^2 / 2 + c3 s^3 + c4 s^4 + c5 s^5: rest at y0 - drop at s = T
        A = np.array([[T**3, T**4, T**5], [3 * T**2, 4 * T**3, 5 * T**4], [6 * T, 12 * T**2, 20 * T**3]])
        b = np.array([-drop - v0 * T - a0 * T**2 / 2, -v0 - a0 * T, -a0])
        c3, c4, c5 = np.linalg.solve(A, b)
        return cls(coefficients=(y0, v0, a0 / 2, float(c3), float(c4), float(c5)), T1=T, drop=drop, g=g,
                   rise=float(rise), T2=float(T2) if rise else 0.0)

    @property
    def end(self) -> float:
        """When the CoM comes to rest for good, s: T1 + T2."""
        return self.T1 + self.T2

    @cached_property
    def _derivatives(self) -> tuple:
        """The quintic's coefficients and those of its derivatives of order 1-3 (ascending powers), and the
        rise's h(u) and its derivatives, as lists of floats: computed once, read by :meth:`derivative`."""
        P = np.polynomial.polynomial
        c, h = np.asarray(self.coefficients), np.array([0.0, 0.0, 0.0, 10.0, -15.0, 6.0])
        return (tuple((P.polyder(c, k) if k else c).tolist() for k in range(4)),
                tuple((P.polyder(h, k) if k else h).tolist() for k in range(4)))

    def derivative(self, s, order: int = 0):
        """y (m), ydot (m/s), yddot (m/s^2) or the jerk (m/s^3), order 0-3, at s (s, float or array); a
        float s is evaluated on floats with the same operations as an array (Horner), to the same bits."""
        quintic, rise = self._derivatives
        if isinstance(s, float):
            return self._derivative_at(s, order, quintic[order], rise[order])
        P = np.polynomial.polynomial
        s_arr = np.asarray(s, dtype=float)
        value = P.polyval(np.minimum(s_arr, self.T1), np.asarray(quintic[order]))
        if order > 0:
            value = np.where(s_arr <= self.T1, value, 0.0)
        if self.T2 > 0:  # the rise: rest-to-rest quintic h(u) = 10 u^3 - 15 u^4 + 6 u^5
            u = np.clip((s_arr - self.T1) / self.T2, 0.0, 1.0)
            up = self.rise * P.polyval(u, np.asarray(rise[order])) / self.T2**order
            if order > 0:
                up = np.where((s_arr > self.T1) & (s_arr <= self.end), up, 0.0)
            value = value + up
        return float(value) if np.ndim(s) == 0 else value

    def _derivative_at(self, s: float, order: int, quintic, rise) -> float:
        """:meth:`derivative` at a float s: numpy's polyval (Horner from the highest power) on floats."""
        value = horner(quintic, min(s, self.T1))
        if order > 0 and not s <= self.T1:
            value = 0.0
        if self.T2 > 0:
            u = min(max((s - self.T1) / self.T2, 0.0), 1.0)
            up = self.rise * horner(rise, u) / self.T2**order
            if order > 0 and not (s > self.T1 and s <= self.end):
                up = 0.0
            value = value + up
        return float(value)

    def acceleration(self, s):
        """yddot (m/s^2): the landing's a(s) of eq. (12); :meth:`derivative` of order 2, with a fast path
        for a float s (the RK4 stages call it four times a step)."""
        if not isinstance(s, float) and np.ndim(s):  # RK4's stages pass floats: np.ndim costs more than the rest
            return self.derivative(s, 2)
        s = float(s)
        if s <= self.T1:
            c = self.coefficients
            return 2.0 * c[2] + s * (6.0 * c[3] + s * (12.0 * c[4] + s * 20.0 * c[5]))
        if s <= self.end:  # rise * h''(u) / T2^2, h'' = 60 u - 180 u^2 + 120 u^3
            u = (s - self.T1) / self.T2
            return self.rise / self.T2**2 * u * (60.0 + u * (-180.0 + 120.0 * u))
        return 0.0


def horner(coefficients, x: float) -> float:
    """The polynomial with ``coefficients`` (ascending powers) at x, by Horner's rule in the order of
    numpy's ``polyval``, so that a float gives the bits an array does."""
    value = coefficients[-1] + x * 0.0
    for a in reversed(coefficients[:-1]):
        value = a + value * x
    return value


def landing_times(profile: VerticalProfile, duration: float, dt: float) -> np.ndarray:
    """Sample times since touchdown, s, up to ``duration``: [0, T1], [T1, T1 + T2] and the rest, each in
    ceil(length / dt) equal steps, so that no RK4 step straddles a corner of the profile (MODEL.md's
    stepping rule, as at the stance's corner)."""
    corners = [0.0, profile.T1] + ([profile.end] if profile.T2 > 0 else [])
    duration = max(duration, corners[-1])
    return corner_times(corners + ([duration] if duration > corners[-1] else []), dt)


def corner_times(corners, dt: float) -> np.ndarray:
    """Sample times, s, from ``corners[0]`` = 0 through the increasing ``corners``: each interval in
    ceil(length / dt) equal steps, so that no RK4 step straddles a corner."""
    pieces = [np.zeros(1)]
    for a, b in zip(corners[:-1], corners[1:]):
        n = max(1, int(np.ceil((b - a) / dt - 1e-9)))
        pieces.append(a + (b - a) * np.arange(1, n + 1) / n)
    return np.concatenate(pieces)


def com_rates(profile: VerticalProfile):
    """Rates of the landing's CoM equations for RK4, state (x, xdot, y, ydot) relative to the foot centre.

    xddot = x (a + g) / y (eqs. 13-14), yddot = a(s) (eq. 12). Extra pairs (x, xdot) after the first four
    entries are advanced with the same y: fundamental solutions of the (linear) x equation.
    """
    g = profile.g

    def rates(s, z):
        a = profile.acceleration(s)
        w2 = (a + g) / z[2]
        if isinstance(z, list):  # integrate(..., floats=True): the same operations on Python floats
            out = [z[1], w2 * z[0], z[3], a]
            for x, xd in zip(z[4::2], z[5::2]):
                out += [xd, w2 * x]
            return out
        out = np.empty_like(z)
        out[0], out[1], out[2], out[3] = z[1], w2 * z[0], z[3], a
        out[4::2], out[5::2] = z[5::2], w2 * z[4::2]
        return out

    return rates


def profile_transfer(profile: VerticalProfile, y0: float, v0: float, dt: float):
    """The transfer of (x, xdot) over [0, end] by RK4 (2x2, columns the unit starts) and w after (1/s)."""
    times = landing_times(profile, profile.end, dt)
    z = integrate(com_rates(profile), times, np.array([1.0, 0.0, y0, v0, 0.0, 1.0]), floats=True)[-1]
    return np.array([[z[0], z[4]], [z[1], z[5]]]), math.sqrt(profile.g / z[2])


def divergent_component(profile: VerticalProfile, x0: float, vx0: float, y0: float, v0: float, dt: float) -> float:
    """x + xdot / w when the profile comes to rest (m), from touchdown offset x0 (m) and velocities
    (m/s): zero when captured.

    After that the height is constant and x'' = w^2 x; its RK4 steps keep the eigenvectors (1, -w) and
    (1, w) of the exact equation, so x + xdot / w = 0 then means x decays from then on.
    """
    transfer, w = profile_transfer(profile, y0, v0, dt)
    x, xd = transfer @ np.array([x0, vx0])
    return float(x + xd / w)


def capture_gap(y0: float, vx: float, vy: float, g: float, plan, dt: float) -> float:
    """The touchdown gap d_x(Tf) = CoM - foot (m) from which the landing comes to rest (closed form).

    ``y0`` the touchdown CoM height over the foot (m), ``vx``, ``vy`` the touchdown CoM velocity (m/s,
    vy < 0). The divergent component at T1 is linear in the offset X: X = -vx (T01 + T11 / w) /
    (T00 + T10 / w), T the RK4 transfer of (x, xdot) over the profile.
    """
    profile = VerticalProfile.solve(y0, vy, g, plan.drop, plan.rise, plan.rise_time)
    T, w = profile_transfer(profile, y0, vy, dt)
    return float(-vx * (T[0, 1] + T[1, 1] / w) / (T[0, 0] + T[1, 0] / w))


def force_line_point(x: float, y: float, vx: float, vy: float) -> float:
    """Where the line through the CoM along its velocity meets the ground, m from the foot centre.

    A force that stops the CoM along its path without pitching the body acts along that line. At
    touchdown relative to the foot: x, y (m) and velocity vx, vy < 0 (m/s).
    """
    return float(x - y * vx / vy)
