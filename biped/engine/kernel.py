"""The engine: one jump of the reduced formulation, RK4 with error control, compiled (Numba).

The reduced (joint-angle) formulation of MODEL.md: the stance state (theta, theta_d) with
M(theta) theta_dd = c from :func:`biped.model.generated.compact.stance_reduced` (eqs. 12-14) and the
projection of :func:`biped.engine.phases.project_rates` after each step; the flight state theta with
M(theta) theta_d = c from :func:`biped.model.generated.compact.flight_reduced` (eqs. 17-21) and the gap
polynomials of :mod:`biped.model.gap`. ``compact`` holds the systems SymPy derives (``scalar.py``) reduced
modulo sin^2 + cos^2 = 1, with the coefficients that depend only on the robot computed once per jump
(``reduced_constants``); the sines and cosines of a state are computed once (:func:`_trig`) and serve
its system, its sample and the projection. The generated functions, the profile (:mod:`biped.model.profiles`), the
3 x 3 solve (:func:`biped.engine.linear_systems.solve3`), the gap (:func:`biped.model.gap.coefficients`,
:func:`biped.model.gap.horner`), the RK4 stages and update (:func:`biped.engine.rk4.stage`, :func:`biped.engine.rk4.update`)
and the outcomes (:func:`biped.engine.outcomes.summarize`) are compiled here as they are written there; nothing of
the physics or of the method is restated.

:func:`integrate` runs one jump at one dt and writes its samples (body coordinates, rates and
accelerations, MODEL.md's order) into arrays; :func:`solve` is the error control on top: the jump at
dt and at dt/2, the estimate SAFETY x 16/15 |y_dt - y_dt/2| (RK4's error falls as dt^4; phases.SAFETY) of every outcome of
:data:`biped.engine.outcomes.ESTIMATED`, and dt halved again (down to dt / 2**(1 + REFINEMENTS)) while the
estimate exceeds the tolerance. :func:`solve_many` is :func:`solve` on N configurations, in parallel
threads (``numba.prange``). :func:`biped.engine.jump.simulate` and :func:`biped.analysis.batch.simulate_batch` are
thin wrappers.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ..jit import jit
from ..model import gap as _gap
from ..model import profiles, samples
from ..model.generated import compact
from . import linear_systems, phases, rk4
from . import outcomes as _summary
from .linear_systems import MAX_CONDITION

row_centre_of_mass = samples.row_centre_of_mass
stance_ankle = samples.stance_ankle
reduced_constants = jit(compact.reduced_constants)
stance_reduced = jit(compact.stance_reduced)
flight_reduced = jit(compact.flight_reduced)
flight_reduced_acceleration = jit(compact.flight_reduced_acceleration)
solve3 = jit(linear_systems.solve3)
acceleration = jit(profiles.acceleration)
vertical_velocity = jit(profiles.vertical_velocity)
stance_steps = jit(profiles.stance_steps)
stance_time = jit(profiles.stance_time)
gap_coefficients = jit(_gap.coefficients)
flight_time = jit(_gap.flight_time)
horner = jit(_gap.horner)
flight_steps = jit(phases.flight_steps)
project_rates = jit(phases.project_rates)
ballistic_com = jit(phases.ballistic_com)
step_doubling = jit(phases.step_doubling)
over_step_bound = jit(phases.over_step_bound)
out_of_reach = jit(phases.out_of_reach)
summarize = _summary.summarize
stage = jit(rk4.stage)
update = jit(rk4.update)

#: Status codes of :func:`integrate` and :func:`solve`: 0 a jump, else ``phases.FAILURES[code - 1]``.
(OK, SINGULAR_STANCE, NONFINITE_STANCE, NO_FLIGHT, SINGULAR_FLIGHT, NONFINITE_FLIGHT, UNREACHABLE_STANCE,
 UNRESOLVED, TOO_MANY_STEPS) = range(9)

#: Columns of :func:`solve`'s ``info`` row.
INFO = ("status", "failure_time", "condition", "dt", "integration_error", "error_outcome", "samples", "takeoff",
        "steps")


@jit
def _trig(th0, th1, th2):
    """The sines and cosines of the joint angles, computed once per state: every system and sample of
    that state uses them."""
    return (math.sin(th0), math.sin(th1), math.sin(th2)), (math.cos(th0), math.cos(th1), math.cos(th2))


@jit
def _fill(q, qd, qdd, k, th0, th1, th2, s, c, w0, w1, w2, a0, a1, a2, chain, body):
    """Sample k of the body coordinates (MODEL.md order) from the angles (with their sines ``s`` and
    cosines ``c``), their rates and accelerations, the ankle at rest at the origin (kinematics.py's
    body_coordinates / velocities / accelerations, one row, ``chain`` its chain and ``body`` its
    geometry: the CoMs' offsets across the links and the foot's CoM from the ankle; :func:`_shift` moves
    it with the ankle)."""
    w = (w0, w1, w2)
    a = (a0, a1, a2)
    q[k, 0], q[k, 1], q[k, 2] = body[0, 1], body[0, 2], 0.0
    qd[k, 0], qd[k, 1], qd[k, 2] = 0.0, 0.0, 0.0
    qdd[k, 0], qdd[k, 1], qdd[k, 2] = 0.0, 0.0, 0.0
    for i in range(3):
        x, y, xd, yd, xdd, ydd = 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
        for j in range(i + 1):
            L = chain[i, j]
            x += L * c[j]
            y += L * s[j]
            xd -= L * s[j] * w[j]
            yd += L * c[j] * w[j]
            xdd -= L * (s[j] * a[j] + c[j] * w[j] * w[j])
            ydd += L * (c[j] * a[j] - s[j] * w[j] * w[j])
        e = body[i + 1, 2]  # across the link: e (-sin, cos)
        x -= e * s[i]
        y += e * c[i]
        xd -= e * c[i] * w[i]
        yd -= e * s[i] * w[i]
        xdd += e * (s[i] * w[i] * w[i] - c[i] * a[i])
        ydd -= e * (c[i] * w[i] * w[i] + s[i] * a[i])
        r = 3 * (i + 1)
        q[k, r], q[k, r + 1], q[k, r + 2] = x, y, (th0, th1, th2)[i]
        qd[k, r], qd[k, r + 1], qd[k, r + 2] = xd, yd, w[i]
        qdd[k, r], qdd[k, r + 1], qdd[k, r + 2] = xdd, ydd, a[i]


@jit
def _shift(q, qd, qdd, k, ax, ay, vx, vy, gx, gy):
    """Move sample k (written with the ankle at rest at the origin) by the ankle's position (ax, ay),
    velocity (vx, vy) and acceleration (gx, gy)."""
    for i in range(4):
        q[k, 3 * i] += ax
        q[k, 3 * i + 1] += ay
        qd[k, 3 * i] += vx
        qd[k, 3 * i + 1] += vy
        qdd[k, 3 * i] += gx
        qdd[k, 3 * i + 1] += gy


@jit
def _stance_rates(s, co, w0, w1, w2, t, Ts, g, end, k):
    return solve3(stance_reduced(s, co, (w0, w1, w2), acceleration(t, Ts, g, end), k))


@jit
def _flight_rates(s, co, gx_d, gy_d, k):
    return solve3(flight_reduced(s, co, gx_d, gy_d, k))


@jit
def planned_steps(Ts, end, dt, g):
    """RK4 steps of a jump at dt: the stance's and the flight's at the planned takeoff velocity (eq. 12's
    integral; the integrated one agrees to 1e-6 or the jump fails as unreachable-stance)."""
    n1, n2 = stance_steps(Ts, dt)
    vy = vertical_velocity(Ts, Ts, g, end)
    nf = flight_steps(max(flight_time(vy, g), 0.0), dt) + 1  # + 1: the integrated Tf may round up
    return n1 + n2 + nf


@jit
def integrate(phi1, phi2, phi3, Ts, kappa_x, kappa_y, end, dt, c, chain, body, masses, t, q, qd, qdd):
    """One jump at step dt (MODEL.md's stepping rule), its samples written to t, q, qd, qdd.

    Returns ``(status, failure_time, condition, takeoff, samples)``: the status code (:data:`OK` or the
    cause), the time it failed (s; NaN for a jump), the condition number of the failing system (NaN
    otherwise), the index of the takeoff sample and the number of samples written. The arrays must
    hold :func:`planned_steps` + 1 samples. ``chain`` and ``body`` are
    :func:`biped.model.kinematics.chain` and :func:`biped.model.kinematics.geometry`: the stance has
    the ankle at :func:`biped.model.samples.stance_ankle`, the flight the CoM on its ballistic path.
    """
    g = c[12]
    kc = reduced_constants(c)
    ankle_x, ankle_y = stance_ankle(body)
    n1, n2 = stance_steps(Ts, dt)
    ns = n1 + n2
    th0, th1, th2, w0, w1, w2 = phi1, phi2, phi3, 0.0, 0.0, 0.0
    s, co = _trig(th0, th1, th2)
    nan = math.nan
    # -- stance -------------------------------------------------------------------------------
    for j in range(ns + 1):
        tj = stance_time(j, Ts, n1, n2)
        t[j] = tj
        a0, a1, a2, cond = _stance_rates(s, co, w0, w1, w2, tj, Ts, g, end, kc)
        if not cond < MAX_CONDITION:
            return SINGULAR_STANCE, tj, cond, j, j
        _fill(q, qd, qdd, j, th0, th1, th2, s, co, w0, w1, w2, a0, a1, a2, chain, body)
        _shift(q, qd, qdd, j, ankle_x, ankle_y, 0.0, 0.0, 0.0, 0.0)
        if j == ns:
            break
        t1 = stance_time(j + 1, Ts, n1, n2)
        h = t1 - tj
        half = 0.5 * h
        v0, v1, v2 = stage(w0, half, a0), stage(w1, half, a1), stage(w2, half, a2)
        sb, cb = _trig(stage(th0, half, w0), stage(th1, half, w1), stage(th2, half, w2))
        b0, b1, b2, cond = _stance_rates(sb, cb, v0, v1, v2, tj + half, Ts, g, end, kc)
        if not cond < MAX_CONDITION:
            return SINGULAR_STANCE, tj + half, cond, j, j + 1
        u0, u1, u2 = stage(w0, half, b0), stage(w1, half, b1), stage(w2, half, b2)
        sd, cd = _trig(stage(th0, half, v0), stage(th1, half, v1), stage(th2, half, v2))
        d0, d1, d2, cond = _stance_rates(sd, cd, u0, u1, u2, tj + half, Ts, g, end, kc)
        if not cond < MAX_CONDITION:
            return SINGULAR_STANCE, tj + half, cond, j, j + 1
        r0, r1, r2 = stage(w0, h, d0), stage(w1, h, d1), stage(w2, h, d2)
        se, ce = _trig(stage(th0, h, u0), stage(th1, h, u1), stage(th2, h, u2))
        e0, e1, e2, cond = _stance_rates(se, ce, r0, r1, r2, tj + h, Ts, g, end, kc)
        if not cond < MAX_CONDITION:
            return SINGULAR_STANCE, tj + h, cond, j, j + 1
        th0 = update(th0, h, w0, v0, u0, r0)
        th1 = update(th1, h, w1, v1, u1, r1)
        th2 = update(th2, h, w2, v2, u2, r2)
        w0 = update(w0, h, a0, b0, d0, e0)
        w1 = update(w1, h, a1, b1, d1, e1)
        w2 = update(w2, h, a2, b2, d2, e2)
        s, co = _trig(th0, th1, th2)
        rows = flight_reduced(s, co, 0.0, 0.0, kc)
        w0, w1, w2 = project_rates(w0, w1, w2, rows[3], rows[4], rows[5], rows[6], rows[7], rows[8],
                                   vertical_velocity(t1, Ts, g, end))
        if not (math.isfinite(th0 + th1 + th2) and math.isfinite(w0 + w1 + w2)):
            return NONFINITE_STANCE, t1, nan, j, j + 1
    # -- takeoff ------------------------------------------------------------------------------
    k = ns
    ox, oy = row_centre_of_mass(q, k, masses)  # the gap: the CoM seen from the ankle
    ox, oy = ox - ankle_x, oy - ankle_y
    vx0, vy0 = row_centre_of_mass(qd, k, masses)
    planned = vertical_velocity(Ts, Ts, g, end)
    if not abs(vy0 - planned) <= 1e-6 * max(abs(planned), 1.0):
        return UNREACHABLE_STANCE, Ts, nan, k, ns + 1
    if not vy0 > 0.0:
        return NO_FLIGHT, Ts, nan, k, ns + 1
    co_gap = gap_coefficients(ox, oy, vx0, vy0, g, kappa_x, kappa_y)
    Tf = co_gap[0]
    rx = (co_gap[2], 2.0 * co_gap[3], 3.0 * co_gap[4], 4.0 * co_gap[5])  # gap rates, ascending powers of tau
    ry = (co_gap[7], 2.0 * co_gap[8], 3.0 * co_gap[9], 4.0 * co_gap[10], 5.0 * co_gap[11])
    sx = (2.0 * co_gap[3], 6.0 * co_gap[4], 12.0 * co_gap[5])  # and their rates
    sy = (2.0 * co_gap[8], 6.0 * co_gap[9], 12.0 * co_gap[10], 20.0 * co_gap[11])
    nf = flight_steps(Tf, dt)
    if ns + nf + 1 > t.shape[0]:
        return TOO_MANY_STEPS, Ts, nan, k, ns + 1
    # -- flight -------------------------------------------------------------------------------
    for j in range(nf + 1):
        tau = Tf * j / nf
        gx_d, gy_d = horner(rx, tau), horner(ry, tau)
        w0, w1, w2, cond = _flight_rates(s, co, gx_d, gy_d, kc)
        if not cond < MAX_CONDITION:
            return SINGULAR_FLIGHT, Ts + tau, cond, k, ns + j
        if j > 0:  # sample 0 is the takeoff, the stance's last
            gx_dd, gy_dd = horner(sx, tau), horner(sy, tau)
            a0, a1, a2, cond = solve3(flight_reduced_acceleration(s, co, (w0, w1, w2), gx_dd, gy_dd, kc))
            if not cond < MAX_CONDITION:
                return SINGULAR_FLIGHT, Ts + tau, cond, k, ns + j
            row = ns + j
            t[row] = Ts + tau
            _fill(q, qd, qdd, row, th0, th1, th2, s, co, w0, w1, w2, a0, a1, a2, chain, body)
            bx, by = row_centre_of_mass(q, row, masses)
            cx, cy, cvx, cvy = ballistic_com(tau, ox, oy, vx0, vy0, g)  # from the stance's ankle
            _shift(q, qd, qdd, row, ankle_x + cx - bx, ankle_y + cy - by, cvx - gx_d, cvy - gy_d, -gx_dd, -g - gy_dd)
        if j == nf:
            break
        h = Tf * (j + 1) / nf - tau
        half = 0.5 * h
        mid_x, mid_y = horner(rx, tau + half), horner(ry, tau + half)
        sb, cb = _trig(stage(th0, half, w0), stage(th1, half, w1), stage(th2, half, w2))
        b0, b1, b2, cond = _flight_rates(sb, cb, mid_x, mid_y, kc)
        if not cond < MAX_CONDITION:
            return SINGULAR_FLIGHT, Ts + tau + half, cond, k, ns + j + 1
        sd, cd = _trig(stage(th0, half, b0), stage(th1, half, b1), stage(th2, half, b2))
        d0, d1, d2, cond = _flight_rates(sd, cd, mid_x, mid_y, kc)
        if not cond < MAX_CONDITION:
            return SINGULAR_FLIGHT, Ts + tau + half, cond, k, ns + j + 1
        se, ce = _trig(stage(th0, h, d0), stage(th1, h, d1), stage(th2, h, d2))
        e0, e1, e2, cond = _flight_rates(se, ce, horner(rx, tau + h), horner(ry, tau + h), kc)
        if not cond < MAX_CONDITION:
            return SINGULAR_FLIGHT, Ts + tau + h, cond, k, ns + j + 1
        th0 = update(th0, h, w0, b0, d0, e0)
        th1 = update(th1, h, w1, b1, d1, e1)
        th2 = update(th2, h, w2, b2, d2, e2)
        if not math.isfinite(th0 + th1 + th2):
            return NONFINITE_FLIGHT, Ts + Tf * (j + 1) / nf, nan, k, ns + j + 1
        s, co = _trig(th0, th1, th2)
    return OK, nan, nan, k, ns + nf + 1


@jit
def _run(phi, Ts, kappa_x, kappa_y, end, dt, c, chain, body, masses, inertias, estimated_only):
    """:func:`integrate` into fresh arrays, then :func:`summarize` (of the estimated outcomes only, if
    ``estimated_only``): (status, when, condition, outcomes, t, q, qd, qdd, takeoff, samples)."""
    n = planned_steps(Ts, end, dt, c[12]) + 1
    t, q, qd, qdd = np.empty(n), np.empty((n, 12)), np.empty((n, 12)), np.empty((n, 12))
    status, when, cond, takeoff, count = integrate(phi[0], phi[1], phi[2], Ts, kappa_x, kappa_y, end, dt, c,
                                                   chain, body, masses, t, q, qd, qdd)
    outcomes = np.full(len(_summary.OUTCOMES), np.nan)
    if status == OK:
        outcomes = summarize(t[:count], q[:count], qd[:count], qdd[:count], takeoff, body, masses,
                             inertias, c[12], estimated_only)
    return status, when, cond, outcomes, t[:count], q[:count], qd[:count], qdd[:count], takeoff, count


@jit
def _completed(run, body, masses, inertias, g):
    """A run of :func:`_run` with ``estimated_only`` that becomes the result: every outcome."""
    if run[0] != OK:
        return run
    outcomes = summarize(run[4], run[5], run[6], run[7], run[8], body, masses, inertias, g, False)
    return run[0], run[1], run[2], outcomes, run[4], run[5], run[6], run[7], run[8], run[9]


@jit
def solve(phi, Ts, kappa_x, kappa_y, end, dt, tol, c, chain, body, masses, inertias, estimated):
    """One jump with error control. Returns ``(info, outcomes, error, t, q, qd, qdd)``.

    ``info`` (:data:`INFO`): status, failure time (s), condition, the dt of the result (s), the scaled
    error estimate (below), the outcome it is largest for (index into OUTCOMES), samples, takeoff index
    and RK4 steps taken. ``outcomes`` and the samples are those at that dt (NaN outcomes if it failed);
    ``error`` (OUTCOMES,) is SAFETY x 16/15 |y_dt - y_dt/2| per outcome (NaN where not estimated). A jump passes
    when every estimated error is at most tol max(1, |y|) (absolute in m and rad below 1, relative
    above: speeds, forces); otherwise dt is halved, down to the floor, then it fails as unresolved.
    """
    info = np.full(len(INFO), np.nan)
    error = np.full(len(_summary.OUTCOMES), np.nan)
    g = c[12]
    steps = planned_steps(Ts, end, dt, g)
    info[8] = 0.0
    if over_step_bound(steps):
        info[0], info[1], info[3] = TOO_MANY_STEPS, 0.0, dt
        empty = np.empty((0, 12))
        return info, np.full(len(_summary.OUTCOMES), np.nan), error, np.empty(0), empty, empty.copy(), empty.copy()
    coarse = _run(phi, Ts, kappa_x, kappa_y, end, dt, c, chain, body, masses, inertias, False)
    done = steps
    h = dt
    worst, where, when = math.inf, -1, math.nan
    for level in range(phases.REFINEMENTS + 1):
        if coarse[0] != OK:
            break
        fine_steps = planned_steps(Ts, end, 0.5 * h, g)
        if done + fine_steps > phases.MAX_STEPS:
            break
        # the finer run is compared on the estimated outcomes; it has the rest only if it becomes the result
        fine = _run(phi, Ts, kappa_x, kappa_y, end, 0.5 * h, c, chain, body, masses, inertias, True)
        done += fine_steps
        if fine[0] != OK:  # the finer steps see a failure the coarse ones stepped over
            coarse = fine  # (failed: no outcomes)
            h *= 0.5
            break
        worst, where, takeoff_bad = step_doubling(coarse[3], fine[3], estimated, tol, error)
        if worst <= tol:
            info[0] = OK
            break
        when = Ts if takeoff_bad else Ts + coarse[3][11]
        coarse = _completed(fine, body, masses, inertias, g)
        h *= 0.5
        if out_of_reach(worst, tol, phases.REFINEMENTS - level):
            break
    status, fail_time, cond = coarse[0], coarse[1], coarse[2]
    if status == OK and not worst <= tol:
        status, fail_time = UNRESOLVED, when
    if status == OK and not coarse[3][15] <= phases.RESIDUAL_TOLERANCE:
        status, fail_time = UNRESOLVED, Ts + coarse[3][11]
    info[0], info[1], info[2], info[3] = status, fail_time, cond, h
    info[4], info[5], info[6], info[7], info[8] = worst, where, coarse[9], coarse[8], done
    outcomes = coarse[3] if status == OK else np.full(len(_summary.OUTCOMES), np.nan)
    return info, outcomes, error, coarse[4], coarse[5], coarse[6], coarse[7]


@numba.njit(cache=True, parallel=True, error_model="numpy")
def solve_many(phi, Ts, kappa_x, kappa_y, end, dt, tol, c, chain, body, masses, inertias, estimated):
    """:func:`solve` on N configurations (arrays (N, 3) and (N,)), in parallel threads: (info (N, 9),
    outcomes (N, n), error (N, n)). Samples are not kept."""
    n = Ts.shape[0]
    info = np.empty((n, len(INFO)))
    outcomes = np.empty((n, len(_summary.OUTCOMES)))
    error = np.empty((n, len(_summary.OUTCOMES)))
    for k in numba.prange(n):
        i, o, e, _, _, _, _ = solve(phi[k], Ts[k], kappa_x[k], kappa_y[k], end[k], dt, tol, c, chain, body,
                                    masses, inertias, estimated)
        info[k], outcomes[k], error[k] = i, o, e
    return info, outcomes, error
