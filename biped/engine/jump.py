"""One whole jump: the support phase from rest, then the flight from its last sample, with error control.

The reduced formulation (the default) is the compiled kernel (:func:`biped.engine.kernel.solve`) on one
configuration; the body formulation (the paper's 12 coordinates, :mod:`biped.engine.stance` and
:mod:`biped.engine.flight`, Python) is the independent cross-check and gets the same error control here.

Error control: the jump is simulated at dt and at dt/2; 1.5 x 16/15 |y_dt - y_dt/2| (:data:`biped.engine.phases.SAFETY`) estimates the error of
every outcome at dt (:func:`biped.engine.phases.step_doubling`). Where an estimate exceeds ``params.tol``
(scaled by max(1, |y|)), dt is halved and the comparison repeated, down to dt / 2**(1 + REFINEMENTS);
a jump still not within tolerance raises :class:`UnresolvedMotionError` with the estimate. A joint
constraint residual above :data:`biped.engine.phases.RESIDUAL_TOLERANCE` fails the jump in either formulation.
The trajectory returned is the one at the accepted dt, its estimate in ``integration_error``.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..errors import UnresolvedMotionError
from ..model.gap import GapPolynomials
from ..model.kinematics import ANGLES, ankle_position, centre_of_mass
from ..model.parameters import Parameters
from ..model.profiles import end_value
from . import kernel, phases
from .flight import simulate_flight
from .kernel_api import kernel_constants, raise_failure
from .outcomes import ESTIMATED, OUTCOMES
from .stance import check_formulation, simulate_stance
from .trajectory import FLIGHT, LANDING, STANCE, Trajectory


def _integration_error(info, error, params: Parameters) -> dict:
    return {"estimate": float(info[4]), "largest_in": OUTCOMES[int(info[5])] if info[5] >= 0 else None,
            "dt": float(info[3]), "tol": params.tol, "rk4_steps": int(info[8]),
            "by_outcome": {OUTCOMES[i]: float(error[i]) for i in ESTIMATED}}


def _trajectory(t, q, qd, qdd, takeoff, params, formulation, integration_error=None) -> Trajectory:
    phase = np.where(np.arange(len(t)) <= takeoff, STANCE, FLIGHT).astype(np.int8)
    com, v = centre_of_mass(q[takeoff], params)[0], centre_of_mass(qd[takeoff], params)[0]
    ankle = ankle_position(q[takeoff], params)[0]
    gap = GapPolynomials.solve(com[0] - ankle[0], com[1] - ankle[1], v[0], v[1], params.g,
                               params.kappa_x, params.kappa_y)
    return Trajectory(t=t, q=q, qd=qd, qdd=qdd, phase=phase, params=params, gap=gap, formulation=formulation,
                      integration_error=integration_error)


def _body(params: Parameters) -> Trajectory:
    stance = simulate_stance(params, "body")
    flight, _ = simulate_flight(params, stance, "body")
    join = lambda a, b: np.concatenate([a, b[1:]])  # noqa: E731  (the takeoff sample is the stance's)
    return _trajectory(join(stance.t, flight.t), join(stance.q, flight.q), join(stance.qd, flight.qd),
                       join(stance.qdd, flight.qdd), len(stance.t) - 1, params, "body")


def _simulate_body(params: Parameters) -> Trajectory:
    """The body formulation with :func:`biped.engine.kernel.solve`'s error control, in Python."""
    info = np.full(len(kernel.INFO), np.nan)
    error = np.full(len(OUTCOMES), np.nan)
    if phases.over_step_bound(kernel.planned_steps(params.Ts, end_value(params.profile), params.dt, params.g)):
        info[0] = kernel.TOO_MANY_STEPS
        raise_failure(info, params, "body")
    dt = params.dt
    coarse = _body(params)
    worst, where, when, steps = np.inf, -1, np.nan, len(coarse.t) - 1
    for level in range(phases.REFINEMENTS + 1):
        fine = _body(params.replace(dt=dt / 2))  # a failure the coarse steps stepped over raises here
        steps += len(fine.t) - 1
        worst, where, at_takeoff = kernel.step_doubling(coarse.summary_array, fine.summary_array, ESTIMATED,
                                                        params.tol, error)
        if worst <= params.tol:
            break
        when = params.Ts if at_takeoff else params.Ts + coarse.flight_time
        coarse, dt = fine, dt / 2
        if phases.out_of_reach(worst, params.tol, phases.REFINEMENTS - level):
            break
    info[:] = [kernel.OK, when, np.nan, dt, worst, where, len(coarse.t), coarse.takeoff_index, steps]
    if not worst <= params.tol:
        info[0] = kernel.UNRESOLVED
    elif not coarse.max_constraint_residual <= phases.RESIDUAL_TOLERANCE:
        info[0], info[1], info[5] = kernel.UNRESOLVED, coarse.t[-1], -1
        info[4] = coarse.max_constraint_residual
    raise_failure(info, params, "body")
    return _trajectory(coarse.t, coarse.q, coarse.qd, coarse.qdd, coarse.takeoff_index, coarse.params, "body",
                       _integration_error(info, error, params))


def simulate(params: Parameters | None = None, formulation: str = "reduced", landing=None,
             error_control: bool = True) -> Trajectory:
    """Simulate a jump with RK4 (MODEL.md's stepping rule) and step-doubling error control.

    Parameters
    ----------
    params : Parameters, optional
        Defaults to configuration 1 with MODEL.md's defaults.
    formulation : {"reduced", "body"}
        ``"reduced"``: the compiled kernel on the three joint angles; ``"body"``: the paper's 12 body
        coordinates in Python (the same jump to 1e-9, for cross-checking).
    landing : biped.engine.landing.LandingPlan, optional
        Plan the flight's touchdown for a landing (:func:`biped.engine.landing.landing_gap`) and add the
        landing phase after it (``phase`` 2, :func:`biped.engine.landing.simulate_landing`). Without it the
        jump is the paper's and ends at touchdown. Such a jump is integrated in Python (its flight follows
        another gap than the kernel's) with the same step-doubling error control over the whole jump,
        landing included (:func:`_simulate_landing`, :data:`LANDING_OUTCOMES`), and its joint constraint
        residual is checked.
    error_control : bool
        Only with ``landing``: False runs it once at dt, without an estimate (``integration_error``
        None), for a search's many candidates.

    Raises
    ------
    SingularSystemError
        If a phase's linear system becomes singular or ill-conditioned (names phase, time, condition).
    UnreachableMotionError
        If the stance ends without upward CoM velocity, or with another than eq. (12) prescribes.
    UnresolvedMotionError
        If the error estimate stays above ``params.tol`` down to the smallest dt, or a joint constraint
        residual exceeds :data:`biped.engine.phases.RESIDUAL_TOLERANCE`.
    JumpError
        If the motion diverges, or the jump would take more than :data:`biped.engine.phases.MAX_STEPS` steps.
    """
    params = Parameters() if params is None else params
    check_formulation(formulation)
    if landing is not None:
        return _simulate_landing(params, formulation, landing, error_control)
    if formulation == "body":
        return _simulate_body(params)
    info, _, error, t, q, qd, qdd = kernel.solve(
        np.array(params.initial_angles, dtype=float), params.Ts, params.kappa_x, params.kappa_y,
        end_value(params.profile), params.dt, *kernel_constants(params))
    raise_failure(info, params)
    used = params if info[3] == params.dt else params.replace(dt=float(info[3]))
    return _trajectory(t, q, qd, qdd, int(info[7]), used, "reduced", _integration_error(info, error, params))


#: The outcomes of a landing-aware jump that its step-doubling estimate compares
#: (:func:`landing_outcomes`): the paper's jump outcomes of :data:`biped.engine.outcomes.ESTIMATED`
#: over stance and flight, then the touchdown and the landing's end.
LANDING_OUTCOMES = tuple(OUTCOMES[i] for i in ESTIMATED) + (
    "touchdown_com_offset_x", "touchdown_com_offset_y", "touchdown_com_velocity_x", "touchdown_com_velocity_y",
    "landing_drop", "landing_duration", "final_com_offset", "final_com_height", "final_phi1", "final_phi2",
    "final_phi3")


def landing_outcomes(trajectory: Trajectory) -> np.ndarray:
    """The values of :data:`LANDING_OUTCOMES` (m, s, m/s, rad, N as in OUTCOMES), (len(LANDING_OUTCOMES),).

    The landing's extremes are left out as the kernel's round-off outcomes are: a sampled peak converges
    as dt^2, not dt^4, and says nothing of the states' error; the states at touchdown and at rest do.
    """
    r = trajectory
    k = r.touchdown_index
    info = r.landing_info
    return np.concatenate([r.summary_array[ESTIMATED], r.com[k] - r.foot[k], r.com_velocity[k],
                           [info.profile.drop, r.t[-1] - r.t[k], r.com[-1, 0] - r.foot[-1, 0], r.com[-1, 1]],
                           r.q[-1, ANGLES]])


def _landing_once(params: Parameters, formulation: str, landing) -> Trajectory:
    """The jump with a landing-aware flight and the landing phase (biped.engine.landing), at params.dt."""
    from .landing import landing_gap, simulate_landing

    stance = simulate_stance(params, formulation)
    planned = landing_gap(stance.q[-1], stance.qd[-1], params, landing)
    flight, gap = simulate_flight(params, stance, formulation, gap=planned)
    phase = np.concatenate([np.full(len(stance.t), STANCE), np.full(len(flight.t) - 1, FLIGHT)]).astype(np.int8)
    join = lambda a, b: np.concatenate([a, b[1:]])  # noqa: E731  (the takeoff sample is the stance's)
    t, q, qd, qdd = join(stance.t, flight.t), join(stance.q, flight.q), join(stance.qd, flight.qd), \
        join(stance.qdd, flight.qdd)
    info = simulate_landing(params, flight, landing)  # the touchdown sample stays the flight's
    land = info.motion
    phase = np.concatenate([phase, np.full(len(land.t) - 1, LANDING)]).astype(np.int8)
    t, q, qd, qdd = join(t, land.t), join(q, land.q), join(qd, land.qd), join(qdd, land.qdd)
    trajectory = Trajectory(t=t, q=q, qd=qd, qdd=qdd, phase=phase, params=params, gap=gap,
                            formulation=formulation, landing_info=info)
    if not trajectory.max_constraint_residual <= phases.RESIDUAL_TOLERANCE:
        raise UnresolvedMotionError("flight", float(t[trajectory.touchdown_index]), trajectory.max_constraint_residual,
                                    params.dt, params.tol, "max_constraint_residual")
    return trajectory


def _simulate_landing(params: Parameters, formulation: str, landing, error_control: bool = True) -> Trajectory:
    """The landing-aware jump with step doubling over the whole jump, the landing phase included.

    As :func:`_simulate_body`: the jump at dt and dt/2, SAFETY x 16/15 |y_dt - y_dt/2| of every
    :data:`LANDING_OUTCOMES` (scaled by max(1, |y|)) against ``params.tol``, dt halved while above it
    (down to dt / 2**(1 + REFINEMENTS)); the trajectory at the accepted dt carries the estimate in
    ``integration_error`` (``largest_in`` names the outcome). ``error_control`` False: one run at dt
    (a search's candidates), ``integration_error`` None.
    """
    coarse = _landing_once(params, formulation, landing)
    if not error_control:
        return coarse
    dt, steps = params.dt, len(coarse.t) - 1
    worst, where, error = np.inf, -1, np.full(len(LANDING_OUTCOMES), np.nan)
    for level in range(phases.REFINEMENTS + 1):
        fine = _landing_once(params.replace(dt=dt / 2), formulation, landing)
        steps += len(fine.t) - 1
        worst, where, _ = kernel.step_doubling(landing_outcomes(coarse), landing_outcomes(fine),
                                               np.arange(len(LANDING_OUTCOMES)), params.tol, error)
        if worst <= params.tol:
            break
        if level == phases.REFINEMENTS or phases.out_of_reach(worst, params.tol, phases.REFINEMENTS - level):
            raise UnresolvedMotionError("landing", float(coarse.t[-1]), worst, dt, params.tol,
                                        LANDING_OUTCOMES[where])
        coarse, dt = fine, dt / 2
    estimate = {"estimate": worst, "largest_in": LANDING_OUTCOMES[where], "dt": dt, "tol": params.tol,
                "rk4_steps": int(steps), "by_outcome": dict(zip(LANDING_OUTCOMES, map(float, error)))}
    return dataclasses.replace(coarse, params=coarse.params if dt == params.dt else params.replace(dt=dt),
                               integration_error=estimate)
