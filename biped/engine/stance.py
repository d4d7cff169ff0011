"""The support phase (paper Sec. III-A): foot on the ground, eqs. (1)-(14), integrated by RK4 from rest.

Two formulations of the same equations:

- ``"body"``: the paper's 12 body coordinates, A(q) qdd = b(q, qd, t) (12 x 12), state (q, qd);
- ``"reduced"``: the joint angles (phi1, phi2, phi3), eqs. (1)-(9) exact by construction, eqs. (12)-(14)
  as M(theta) theta_dd = c (3 x 3), state (theta, theta_d). The default: it is faster.

In the body formulation eq. (12) is linear in qdd, so RK4 keeps ydot_cm exactly on the integral of the
profile; in the reduced one it is not, and the reduced formulation projects theta_d after each step
(:func:`biped.engine.phases.project_rates`). The reduced formulation is integrated by the compiled kernel
(:mod:`biped.engine.kernel`); this module holds the body formulation (Python, :mod:`biped.engine.rk4`) and what both
phases' Python code shares.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import JumpError, SingularSystemError, UnreachableMotionError
from ..model.generated import batched, scalar
from ..model.kinematics import body_coordinates, centre_of_mass, stance_ankle
from ..model.parameters import Parameters
from ..model.profiles import (
    com_acceleration,
    com_vertical_velocity,
    end_value,
    stance_times,
)
from . import kernel
from .kernel_api import kernel_constants, raise_failure
from .linear_systems import MAX_CONDITION, solve_dense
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
    """:func:`biped.engine.rk4.integrate`, stopping with a :class:`JumpError` when the motion diverges.

    A state that is not finite, or arithmetic that overflows in the scalar functions, names the phase
    and the time (s; ``t_offset`` is added to ``times`` for the message). ``floats``: see
    :func:`biped.engine.rk4.integrate`.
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
    vy = float(centre_of_mass(motion.qd[-1], params)[0, 1])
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

    if formulation == "reduced":  # the compiled kernel, without error control, cut at takeoff
        n = kernel.planned_steps(Ts, end_value(profile), params.dt, g) + 1
        t, q, qd, qdd = np.empty(n), np.empty((n, 12)), np.empty((n, 12)), np.empty((n, 12))
        tol, c_tuple, chain, body, masses, _, _ = kernel_constants(params)
        status, when, condition, takeoff, _ = kernel.integrate(*params.initial_angles, Ts, params.kappa_x,
                                                               params.kappa_y, end_value(profile), params.dt,
                                                               c_tuple, chain, body, masses, t, q, qd, qdd)
        if status in (kernel.SINGULAR_STANCE, kernel.NONFINITE_STANCE, kernel.UNREACHABLE_STANCE):
            raise_failure([status, when, condition, params.dt, np.nan, -1], params)
        k = takeoff + 1
        return PhaseMotion(t[:k].copy(), q[:k].copy(), qd[:k].copy(), qdd[:k].copy())

    def rates(t, x):
        acc, condition = solve_dense(scalar.stance_body(x[:12].tolist(), x[12:].tolist(),
                                                        com_acceleration(t, Ts, g, profile), c), 12)
        if not condition < MAX_CONDITION:
            raise SingularSystemError("stance", t, condition, formulation)
        return np.concatenate([x[12:], acc])

    q0 = body_coordinates(theta0, stance_ankle(params), params)[0]
    states = integrate_phase(rates, times, np.concatenate([q0, np.zeros(12)]), "stance")
    q, qd = states[:, :12], states[:, 12:]
    qdd, condition = solve_dense(batched.stance_body(q.T, qd.T, com_acceleration(times, Ts, g, profile), c), 12)
    check_conditions(condition, times, "stance", formulation)
    return check_takeoff_velocity(PhaseMotion(times, q, qd, qdd), params, formulation)
