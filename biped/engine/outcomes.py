"""The outcomes of one jump: their names (:data:`OUTCOMES`) and the one function that computes them.

:func:`summarize` takes the samples of a jump (body coordinates, either formulation) and returns every
outcome; :meth:`biped.engine.trajectory.Trajectory.summary`, the batch (:mod:`biped.analysis.batch`, the sweep's
``.npz``), the bench and the tests all read them from here. Units: m, s, m/s, N, kg m^2/s, rad, rad/s.

Extremes over the jump are those of a Hermite interpolant through the samples, not of the samples
alone: a sample maximum misses the true one by O(dt^2) (the apex between two samples), which step
doubling would read as integration error. Heights and flexion use the quintic through values, rates and
second rates (error O(dt^6), below RK4's O(dt^4), so that halving dt measures the integration rather
than where the samples fell); joint speeds, whose rate of change (jerk) is not at hand, the cubic. ``required_friction`` (no rate of R at hand) uses the parabola through the three samples around
its largest; ``max_constraint_residual``, ``max_abs_angular_momentum`` and ``max_abs_zmp`` are checks
of quantities zero in exact arithmetic, taken over the samples.
"""

from __future__ import annotations

import math

import numpy as np

from ..jit import jit
from ..model import samples
from ..model.momentum import angular_momentum_samples
from ..model.zmp import grf_samples, zmp_abscissa, zmp_moment_samples

#: Outcome names, in the order of :func:`summarize`'s result (and of the batch's columns).
OUTCOMES = ("takeoff_t", "takeoff_com_x", "takeoff_com_y", "takeoff_com_velocity_x", "takeoff_com_velocity_y",
            "takeoff_phi1", "takeoff_phi2", "takeoff_phi3", "landing_phi1", "landing_phi2", "landing_phi3",
            "flight_time", "foot_horizontal_distance", "foot_max_height", "com_max_height",
            "max_constraint_residual", "max_abs_angular_momentum", "max_abs_zmp",
            "takeoff_vertical_grf", "min_vertical_grf", "required_friction", "min_point_height",
            "knee_min", "knee_max", "hip_min", "hip_max",
            "peak_joint_speed_ankle", "peak_joint_speed_knee", "peak_joint_speed_hip")

#: Outcomes that are checks of quantities zero in exact arithmetic (round-off, not integration error):
#: left out of the step-doubling estimate.
ROUND_OFF = ("max_constraint_residual", "max_abs_angular_momentum", "max_abs_zmp")

#: Outcomes the step-doubling estimate leaves out besides those: ``takeoff_t`` (Ts, exact) and
#: ``required_friction``, a maximum over the loaded samples that has no limit as dt -> 0 with the
#: ``zero-force`` profile (R_y falls to 0 at takeoff while R_x does not: the last loaded sample's ratio
#: grows as 1/dt), so that its change with dt says nothing about the integration.
NOT_ESTIMATED = ROUND_OFF + ("takeoff_t", "required_friction")

#: Outcomes the step-doubling estimate covers (:mod:`biped.engine.kernel`), as indices into :data:`OUTCOMES`.
ESTIMATED = np.array([k for k, name in enumerate(OUTCOMES) if name not in NOT_ESTIMATED])

JOINTS = ("ankle", "knee", "hip")

#: A stance sample counts as loaded when R_y exceeds this fraction of the weight m g: there the ZMP
#: (eq. 14's moment over R_y) and the friction ratio |R_x| / R_y are defined. The ``zero-force``
#: profile's takeoff sample (R_y = 0, 0/0) is not.
LOADED_FRACTION = 1e-6


@jit
def hermite_max(f0, f1, d0, d1, h):
    """Largest value on [0, h] of the cubic with values f0, f1 and slopes d0, d1 at its ends."""
    best = max(f0, f1)
    if not (d0 > 0.0 and d1 < 0.0):  # no interior maximum (h is small: at most one turn)
        return best
    # p(u) on u in [0, 1]: p'(u) / 1 = a u^2 + b u + c
    a = 6.0 * f0 + 3.0 * h * d0 - 6.0 * f1 + 3.0 * h * d1
    b = -6.0 * f0 - 4.0 * h * d0 + 6.0 * f1 - 2.0 * h * d1
    c = h * d0
    roots = (-c / b, -c / b)
    if abs(a) > 1e-300:
        disc = b * b - 4.0 * a * c
        if disc < 0.0:
            return best
        r = math.sqrt(disc)
        q = -0.5 * (b + math.copysign(r, b))
        roots = (q / a, c / q if q != 0.0 else q / a)
    for u in roots:
        if 0.0 < u < 1.0:
            h00, h10 = (1 + 2 * u) * (1 - u) ** 2, u * (1 - u) ** 2
            h01, h11 = u * u * (3 - 2 * u), u * u * (u - 1)
            best = max(best, h00 * f0 + h10 * h * d0 + h01 * f1 + h11 * h * d1)
    return best


@jit
def hermite5_max(f0, f1, d0, d1, a0, a1, h):
    """Largest value on [0, h] of the quintic with values f, slopes d and second derivatives a at its ends."""
    best = max(f0, f1)
    if not (d0 > 0.0 and d1 < 0.0):
        return best
    lo, hi = 0.0, 1.0  # p'(0) = h d0 > 0 > p'(1) = h d1: bisect p'
    for _ in range(60):
        u = 0.5 * (lo + hi)
        u2, u3, u4 = u * u, u * u * u, u * u * u * u
        slope = ((-30 * u2 + 60 * u3 - 30 * u4) * (f0 - f1) + h * d0 * (1 - 18 * u2 + 32 * u3 - 15 * u4)
                 + h * h * a0 * (2 * u - 9 * u2 + 12 * u3 - 5 * u4) / 2 + h * d1 * (-12 * u2 + 28 * u3 - 15 * u4)
                 + h * h * a1 * (3 * u2 - 8 * u3 + 5 * u4) / 2)
        if slope > 0.0:
            lo = u
        else:
            hi = u
    u = 0.5 * (lo + hi)
    u2, u3, u4, u5 = u * u, u ** 3, u ** 4, u ** 5
    value = (f0 * (1 - 10 * u3 + 15 * u4 - 6 * u5) + h * d0 * (u - 6 * u3 + 8 * u4 - 3 * u5)
             + h * h * a0 * (u2 - 3 * u3 + 3 * u4 - u5) / 2 + f1 * (10 * u3 - 15 * u4 + 6 * u5)
             + h * d1 * (-4 * u3 + 7 * u4 - 3 * u5) + h * h * a1 * (u3 - 2 * u4 + u5) / 2)
    return max(best, value)


@jit
def series_max(t, f, d, start, stop):
    """Largest value of the cubic Hermite interpolant of samples f (rates d) at times t[start:stop]."""
    best = f[start]
    for k in range(start, stop - 1):
        best = max(best, hermite_max(f[k], f[k + 1], d[k], d[k + 1], t[k + 1] - t[k]))
    return best


@jit
def series_min(t, f, d, start, stop):
    return -series_max(t, -f, -d, start, stop)


@jit
def smooth_max(t, f, d, a, takeoff):
    """Largest value of the quintic Hermite interpolant of samples f with rates d and second rates a
    (error O(dt^6), below RK4's own); the interval after the takeoff sample, where a jumps, by the cubic."""
    best = f[0]
    for k in range(len(f) - 1):
        h = t[k + 1] - t[k]
        if k == takeoff:
            best = max(best, hermite_max(f[k], f[k + 1], d[k], d[k + 1], h))
        else:
            best = max(best, hermite5_max(f[k], f[k + 1], d[k], d[k + 1], a[k], a[k + 1], h))
    return best


@jit
def smooth_min(t, f, d, a, takeoff):
    return -smooth_max(t, -f, -d, -a, takeoff)


@jit
def parabola_max(t, f, start, stop):
    """Largest sample of f[start:stop], refined by the parabola through it and its two neighbours."""
    k = start
    for j in range(start, stop):
        if f[j] > f[k]:
            k = j
    best = f[k]
    if start < k < stop - 1 and math.isfinite(f[k - 1]) and math.isfinite(f[k + 1]):
        x0, x1, x2 = t[k - 1] - t[k], 0.0, t[k + 1] - t[k]
        y0, y1, y2 = f[k - 1], f[k], f[k + 1]
        # Newton form: p(x) = y1 + s1 (x - x1) + s2 (x - x1)(x - x0)... use divided differences
        a01 = (y1 - y0) / (x1 - x0)
        a12 = (y2 - y1) / (x2 - x1)
        curvature = (a12 - a01) / (x2 - x0)
        if curvature < 0.0:
            slope = a01 + curvature * (x1 - x0)  # p'(x1) for p through the three points
            x = -slope / (2.0 * curvature)
            if x0 < x < x2:
                best = max(best, y1 + slope * x + curvature * x * x)
    return best


@jit
def summarize(t, q, qd, qdd, takeoff, body, masses, inertias, g, estimated_only=False):
    """Every outcome of :data:`OUTCOMES` of one jump, an array in that order (with ``estimated_only``
    those of :data:`ESTIMATED` only, the rest NaN: what the error control compares at dt/2).

    Parameters
    ----------
    t : ndarray, shape (N,)
        Sample times, s; samples 0..takeoff are the stance, takeoff+1.. the flight.
    q, qd, qdd : ndarray, shape (N, 12)
        Body coordinates and their rates (MODEL.md order).
    takeoff : int
        Index of the takeoff sample t = Ts.
    body : ndarray, shape (5, 3)
        The body's geometry, m (:func:`biped.model.kinematics.geometry`).
    masses, inertias : ndarray, shape (4,)
        m0..m3 (kg), I0..I3 (kg m^2).
    g : float
        m/s^2.
    estimated_only : bool
        Leave out the outcomes of :data:`NOT_ESTIMATED` (NaN).
    """
    n = q.shape[0]
    m = masses[0] + masses[1] + masses[2] + masses[3]
    out = np.full(len(OUTCOMES), np.nan)
    com, com_d = samples.centre_of_mass(q, masses), samples.centre_of_mass(qd, masses)
    k = takeoff
    out[0], out[1], out[2], out[3], out[4] = t[k], com[k, 0], com[k, 1], com_d[k, 0], com_d[k, 1]
    out[5], out[6], out[7] = q[k, 5], q[k, 8], q[k, 11]
    out[8], out[9], out[10] = q[n - 1, 5], q[n - 1, 8], q[n - 1, 11]
    out[11] = t[n - 1] - t[k]
    out[12] = q[n - 1, 0] - q[k, 0]
    com_dd = samples.centre_of_mass(qdd, masses)
    out[13] = smooth_max(t, q[:, 1].copy(), qd[:, 1].copy(), qdd[:, 1].copy(), k)
    out[14] = smooth_max(t, com[:, 1].copy(), com_d[:, 1].copy(), com_dd[:, 1].copy(), k)
    force = grf_samples(qdd[: k + 1], masses, g)
    if not estimated_only:
        stance = np.zeros(n, dtype=np.bool_)
        stance[: k + 1] = True
        out[15] = np.max(np.abs(samples.constraint_residuals(q, body, stance)))
        out[16] = np.max(np.abs(angular_momentum_samples(q, qd, masses, inertias)))
        moment = zmp_moment_samples(q[: k + 1], qdd[: k + 1], masses, inertias, g)
        zmp, friction = 0.0, np.full(k + 1, -np.inf)
        for j in range(k + 1):
            if force[j, 1] > LOADED_FRACTION * m * g:
                zmp = max(zmp, abs(zmp_abscissa(moment[j], force[j, 1])))
                friction[j] = abs(force[j, 0]) / force[j, 1]
        out[17] = zmp
        out[20] = parabola_max(t, friction, 0, k + 1)
    out[18] = force[k, 1]
    out[19] = np.min(force[:, 1])
    heights, rates, second = samples.point_heights(q, qd, qdd, body)
    lowest = np.inf
    for j in range(heights.shape[1]):
        lowest = min(lowest, smooth_min(t, heights[:, j].copy(), rates[:, j].copy(), second[:, j].copy(), k))
    out[21] = lowest
    angles = samples.flexion(q)
    speeds, accelerations = samples.joint_rates(qd), samples.joint_rates(qdd)
    knee = (angles[:, 0].copy(), speeds[:, 1].copy(), accelerations[:, 1].copy())  # d(phi2 - phi1)/dt
    hip = (angles[:, 1].copy(), -speeds[:, 2], -accelerations[:, 2])  # d(phi2 - phi3)/dt
    out[22], out[23] = smooth_min(t, *knee, k), smooth_max(t, *knee, k)
    out[24], out[25] = smooth_min(t, *hip, k), smooth_max(t, *hip, k)
    for j in range(3):  # the joint accelerations jump at takeoff: no interpolant across it
        w, a = speeds[:, j].copy(), accelerations[:, j].copy()
        out[26 + j] = max(series_max(t, w, a, 0, k + 1), -series_min(t, w, a, 0, k + 1),
                          series_max(t, w, a, k + 1, n), -series_min(t, w, a, k + 1, n))
    return out


def as_dict(values) -> dict[str, float]:
    """:func:`summarize`'s array as a name -> float mapping."""
    return {name: float(v) for name, v in zip(OUTCOMES, values)}
