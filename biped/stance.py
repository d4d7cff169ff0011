"""The support phase (paper Sec. III-A): foot on the ground, eqs. (1)-(14), integrated by RK4 from rest.

Two formulations of the same equations:

- ``"body"``: the paper's 12 body coordinates, A(q) qdd = b(q, qd, t) (12 x 12), state (q, qd);
- ``"reduced"``: the joint angles (phi1, phi2, phi3), eqs. (1)-(9) exact by construction, eqs. (12)-(14)
  as M(theta) theta_dd = c (3 x 3), state (theta, theta_d). The default: it is faster.

In the body formulation eq. (12) is linear in qdd, so RK4 keeps ydot_cm exactly on the integral of the
profile; in the reduced one it is not. So after each RK4 step the reduced formulation moves theta_d (least
change) back onto the two velocity-level invariants the stance has in closed form: ydot_cm(t) =
integral of eq. (12) and H_cm = 0 (eqs. 13-14 from rest). The correction is of the size of the step's
error (RK4 stays fourth order, tests/test_jump.py) and brings |H_cm| from 1e-9 to 1e-13 and the two
formulations together (MODEL.md asks both for 1e-9).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import JumpError, SingularSystemError, UnreachableMotionError
from .generated import batched, scalar
from .kinematics import body_accelerations, body_coordinates, body_velocities
from .linear_systems import MAX_CONDITION, solve3, solve3_batched, solve_dense
from .parameters import Parameters
from .profiles import com_acceleration, com_vertical_velocity, stance_times
from .rk4 import integrate

FORMULATIONS = ("reduced", "body")


@dataclass(frozen=True)
class PhaseMotion:
    """Samples of one phase: ``t`` (n,) s, ``q``, ``qd``, ``qdd`` (n, 12) in MODEL.md's order."""

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray


def check_formulation(formulation: str) -> None:
    if formulation not in FORMULATIONS:
        raise ValueError(f"formulation: unknown formulation {formulation!r}; expected one of {', '.join(FORMULATIONS)}")


def integrate_phase(rates, times, x0, phase: str, project=None, t_offset: float = 0.0, floats: bool = False):
    """:func:`biped.rk4.integrate`, stopping with a :class:`JumpError` when the motion diverges.

    A state that is not finite, or arithmetic that overflows in the scalar functions, names the phase
    and the time (s; ``t_offset`` is added to ``times`` for the message). ``floats``: see
    :func:`biped.rk4.integrate`.
    """
    reached = [float(times[0])]

    def check(t, x):
        reached[0] = float(t)
        if not (all(map(math.isfinite, x)) if floats else np.all(np.isfinite(x))):
            raise JumpError(f"{phase} phase: the state became non-finite at t = {t_offset + float(t):.6f} s",
                            phase, t_offset + float(t))

    try:
        return integrate(rates, times, x0, check, project, floats=floats)
    except (OverflowError, ZeroDivisionError) as error:
        t = t_offset + reached[0]
        raise JumpError(f"{phase} phase: the motion diverges after t = {t:.6f} s ({error})", phase, t) from None


def check_conditions(condition, times, phase: str, formulation: str) -> None:
    """Raise :class:`SingularSystemError` at the first sample whose system is ill-conditioned."""
    bad = ~(np.asarray(condition) < MAX_CONDITION)
    if np.any(bad):
        k = int(np.argmax(bad))
        raise SingularSystemError(phase, float(times[k]), float(np.asarray(condition)[k]), formulation)


def check_takeoff_velocity(motion: PhaseMotion, params: Parameters, formulation: str) -> PhaseMotion:
    """Raise :class:`UnreachableMotionError` unless ydot_cm at takeoff is the integral of eq. (12).

    Both formulations keep it so (to rounding) whenever the RK4 steps resolve the motion; a mismatch
    means a stance so close to singular that the result cannot be trusted (it would give a flight of
    any length).
    """
    vy = float(np.asarray(params.masses) @ motion.qd[-1, [1, 4, 7, 10]] / params.total_mass)
    planned = com_vertical_velocity(params.Ts, params.Ts, params.g, params.profile)
    if not abs(vy - planned) <= 1e-6 * max(abs(planned), 1.0):
        raise UnreachableMotionError(
            f"stance phase: the CoM leaves with vertical velocity {vy:.6g} m/s where eq. (12) prescribes "
            f"{planned:.6g} m/s; the {formulation} system is too close to singular for the RK4 steps",
            "stance", float(motion.t[-1]))
    return motion


def simulate_stance(params: Parameters, formulation: str = "reduced") -> PhaseMotion:
    """The support phase from rest in the initial angles of ``params`` until Ts."""
    check_formulation(formulation)
    times = stance_times(params.Ts, params.dt)
    c = params.model_constants
    Ts, g, profile = params.Ts, params.g, params.profile
    theta0 = np.array(params.initial_angles)

    if formulation == "reduced":
        def rates(t, x):  # x: a list of 6 floats (integrate's floats=True)
            th, thd = x[:3], x[3:]
            a0, a1, a2, condition = solve3(scalar.stance_reduced(th, thd, com_acceleration(t, Ts, g, profile), c))
            if not condition < MAX_CONDITION:
                raise SingularSystemError("stance", t, condition, formulation)
            return [thd[0], thd[1], thd[2], a0, a1, a2]

        def project(t, x):
            # rows 2-3 of the reduced flight matrix: d(y_cm - y0)/d theta and eq. (21)'s H_cm row
            th, w = x[:3], x[3:]
            j = scalar.flight_reduced(th, 0.0, 0.0, c)
            u, v = j[3:6], j[6:9]
            miss_u = com_vertical_velocity(float(t), Ts, g, profile) - (u[0] * w[0] + u[1] * w[1] + u[2] * w[2])
            miss_v = -(v[0] * w[0] + v[1] * w[1] + v[2] * w[2])
            uu, uv, vv = u[0] * u[0] + u[1] * u[1] + u[2] * u[2], u[0] * v[0] + u[1] * v[1] + u[2] * v[2], \
                v[0] * v[0] + v[1] * v[1] + v[2] * v[2]
            det = uu * vv - uv * uv
            a, b = (vv * miss_u - uv * miss_v) / det, (uu * miss_v - uv * miss_u) / det
            return th + [w[k] + a * u[k] + b * v[k] for k in range(3)]

        states = integrate_phase(rates, times, np.concatenate([theta0, np.zeros(3)]), "stance", project, floats=True)
        theta, theta_d = states[:, :3], states[:, 3:]
        theta_dd, condition = solve3_batched(
            batched.stance_reduced(theta.T, theta_d.T, com_acceleration(times, Ts, g, profile), c))
        check_conditions(condition, times, "stance", formulation)
        origin = np.zeros(2)
        return check_takeoff_velocity(PhaseMotion(times, body_coordinates(theta, origin, params),
                                                  body_velocities(theta, theta_d, origin, params),
                                                  body_accelerations(theta, theta_d, theta_dd, origin, params)),
                                      params, formulation)

    def rates(t, x):
        acc, condition = solve_dense(scalar.stance_body(x[:12].tolist(), x[12:].tolist(),
                                                        com_acceleration(t, Ts, g, profile), c), 12)
        if not condition < MAX_CONDITION:
            raise SingularSystemError("stance", t, condition, formulation)
        return np.concatenate([x[12:], acc])

    q0 = body_coordinates(theta0, np.zeros(2), params)[0]
    states = integrate_phase(rates, times, np.concatenate([q0, np.zeros(12)]), "stance")
    q, qd = states[:, :12], states[:, 12:]
    qdd, condition = solve_dense(batched.stance_body(q.T, qd.T, com_acceleration(times, Ts, g, profile), c), 12)
    check_conditions(condition, times, "stance", formulation)
    return check_takeoff_velocity(PhaseMotion(times, q, qd, qdd), params, formulation)
