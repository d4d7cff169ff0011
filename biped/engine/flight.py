"""The flight phase (paper Sec. III-B): ballistic CoM, planned foot, zero angular momentum.

Eqs. (3)-(9) and (17)-(21) at velocity level, A(q) qd = b(q, t), integrated by RK4 from the takeoff
configuration over 0 <= tau <= Tf = 2 vy_cm0 / g in ceil(Tf / dt) equal steps (MODEL.md). This module
holds the ``"body"`` formulation (12 coordinates, the paper's; Python); the ``"reduced"`` one (joint
angles; the ankle follows x0 = x_cm(t) - d(theta) and the CoM is exactly ballistic) is
:mod:`biped.engine.kernel`'s.
"""

from __future__ import annotations

import numpy as np

from ..errors import SingularSystemError, UnreachableMotionError
from ..model.gap import GapPolynomials, horner
from ..model.generated import batched, scalar
from ..model.kinematics import ANGLES, ankle_position, centre_of_mass
from ..model.parameters import Parameters
from .linear_systems import MAX_CONDITION, solve_dense
from .phases import ballistic_com, flight_steps
from .stance import PhaseMotion, check_conditions, check_formulation, integrate_phase


def takeoff_gap(q, qd, params: Parameters, landing=None) -> GapPolynomials:
    """The gap polynomials fixed by the takeoff state ``q``, ``qd`` (12,), MODEL.md's conditions.

    ``landing`` = (X, Y), m: the gap at touchdown in place of the paper's (:meth:`GapPolynomials.solve`).
    """
    com, v = centre_of_mass(q, params)[0], centre_of_mass(qd, params)[0]
    if not v[1] > 0.0:
        raise UnreachableMotionError(
            f"flight phase: the CoM leaves the stance with vertical velocity {v[1]:.6g} m/s <= 0, so "
            "there is no flight (try a larger Ts or the other profile)", "flight", params.Ts)
    ankle = ankle_position(q, params)[0]  # the gap is the CoM seen from the ankle
    return GapPolynomials.solve(com[0] - ankle[0], com[1] - ankle[1], v[0], v[1], params.g, params.kappa_x,
                                params.kappa_y, landing)


def flight_times(Tf: float, dt: float) -> np.ndarray:
    """tau of every flight sample, s: [0, Tf] in ceil(Tf / dt) equal steps."""
    n = flight_steps(Tf, dt)
    return Tf * np.arange(n + 1) / n


def _rate_coefficients(coefficients):
    """Coefficients of the derivative, ascending powers, as Python floats (for :func:`biped.model.gap.horner`)."""
    return [k * a for k, a in enumerate(np.asarray(coefficients).tolist())][1:]


def simulate_flight(params: Parameters, takeoff: PhaseMotion, formulation: str = "reduced", gap=None,
                    angular_momentum: float = 0.0):
    """The flight from the last sample of ``takeoff`` (the stance). Returns ``(PhaseMotion, gap)``.

    The flight's times are absolute: t = Ts + tau. ``gap``: the gap polynomials to follow, by default
    MODEL.md's from the takeoff state (:func:`takeoff_gap`; the landing-aware flight passes its own).
    ``angular_momentum``: the centroidal angular momentum H_cm the flight keeps, kg m^2/s (eq. 21 with
    this right-hand side in place of 0; angular momentum is conserved in flight whatever it is). The
    paper's is 0; a controller re-planning from a measured takeoff passes the measured one
    (:mod:`biped.mujoco.closed_loop`). The reduced formulation only.
    """
    check_formulation(formulation)
    H0 = float(angular_momentum)
    if not np.isfinite(H0):
        raise ValueError(f"angular_momentum: {angular_momentum!r} kg m^2/s must be finite")
    if H0 != 0.0 and formulation != "reduced":
        raise ValueError(f"angular_momentum: a flight with H_cm = {H0:g} kg m^2/s needs the reduced formulation, "
                         f"not {formulation!r}")
    q0, qd0, t0 = takeoff.q[-1], takeoff.qd[-1], float(takeoff.t[-1])
    gap = takeoff_gap(q0, qd0, params) if gap is None else gap
    tau = flight_times(gap.Tf, params.dt)
    c = params.model_constants
    g = params.g
    com0, v0 = centre_of_mass(q0, params)[0], centre_of_mass(qd0, params)[0]
    vx0, vy0 = float(v0[0]), float(v0[1])
    rx, ry = _rate_coefficients(gap.bx), _rate_coefficients(gap.ay)
    gx_d, gy_d = gap.x(tau, 1), gap.y(tau, 1)
    gx_dd, gy_dd = gap.x(tau, 2), gap.y(tau, 2)

    if formulation == "reduced":  # the landing-aware flight (its own gap); the paper's is biped.engine.kernel's
        from ..model.kinematics import (
            body_accelerations,
            body_coordinates,
            body_velocities,
            com_offset,
        )
        from .linear_systems import solve3, solve3_batched

        def system(entries):  # eq. (21)'s right-hand side, entry 11: H_cm
            return entries if H0 == 0.0 else (*entries[:11], H0)

        def rates(s, th):  # th: a list of 3 floats (integrate's floats=True)
            w0, w1, w2, condition = solve3(system(scalar.flight_reduced(th, horner(rx, s), horner(ry, s), c)))
            if not condition < MAX_CONDITION:
                raise SingularSystemError("flight", t0 + s, condition, formulation)
            return [w0, w1, w2]

        theta = integrate_phase(rates, tau, q0[ANGLES], "flight", t_offset=t0, floats=True)
        theta_d, condition = solve3_batched(system(batched.flight_reduced(theta.T, gx_d, gy_d, c)))
        check_conditions(condition, t0 + tau, "flight", formulation)
        theta_dd, condition = solve3_batched(batched.flight_reduced_acceleration(theta.T, theta_d.T, gx_dd, gy_dd, c))
        check_conditions(condition, t0 + tau, "flight", formulation)
        cx, cy, cvx, cvy = ballistic_com(tau, com0[0], com0[1], vx0, vy0, g)
        ankle = np.stack([cx, cy], axis=1) - com_offset(theta, params)
        ankle_d = np.stack([cvx, cvy], axis=1) - np.stack([gx_d, gy_d], axis=1)
        ankle_dd = np.stack([-gx_dd, -g - gy_dd], axis=1)
        motion = PhaseMotion(t0 + tau, body_coordinates(theta, ankle, params),
                             body_velocities(theta, theta_d, ankle_d, params),
                             body_accelerations(theta, theta_d, theta_dd, ankle_dd, params))
        return motion, gap

    def rates(s, x):
        v, condition = solve_dense(scalar.flight_body(x.tolist(), *ballistic_com(s, 0.0, 0.0, vx0, vy0, g)[2:],
                                                      horner(rx, s), horner(ry, s), c), 12)
        if not condition < MAX_CONDITION:
            raise SingularSystemError("flight", t0 + s, condition, formulation)
        return v

    q = integrate_phase(rates, tau, q0, "flight", t_offset=t0)
    qd, condition = solve_dense(batched.flight_body(q.T, *ballistic_com(tau, 0.0, 0.0, vx0, vy0, g)[2:], gx_d, gy_d, c), 12)
    check_conditions(condition, t0 + tau, "flight", formulation)
    qdd, condition = solve_dense(batched.flight_body_acceleration(q.T, qd.T, gx_dd, gy_dd, c), 12)
    check_conditions(condition, t0 + tau, "flight", formulation)
    return PhaseMotion(t0 + tau, q, qd, qdd), gap
