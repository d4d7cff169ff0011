"""The torso-pitch landing (this project's extension of the landing): the CoM's path and the torso's
pitch prescribed, the ZMP free within the foot.

The landing of :mod:`biped.engine.landing` keeps eqs. (13)-(14) (ZMP at the foot centre, H_cm = 0), so
with the CoM's path prescribed nothing is left to hold the torso up: as the legs fold, the torso pitches
forward onto the thigh (hip flexion past 2.5 rad on the 1 m jumps, docs/safe-jump.md). This landing uses
the paper's kinematic method with three other prescribed quantities. In coordinates relative to the
fixed, flat foot (x, y = CoM minus foot centre, m: the sole's centre on the ground, the ankle at
:func:`biped.model.kinematics.stance_ankle` from it; in the paper's body the ankle itself), s = time since
touchdown:

- (a) the CoM's height y(s): the landing's :class:`biped.engine.landing_profile.VerticalProfile` (from the
  touchdown height and velocity with yddot = -g, R_y = 0 at touchdown, down by ``drop`` to rest);
- (b) its horizontal offset x(s) (:class:`PolynomialPath`): a degree-6 polynomial from the touchdown
  offset and velocity with xddot = 0 and x''' = x y''' / y (R = 0 at touchdown and, as it rises, along
  the line from the foot centre to the CoM, as in the landing with H_cm = 0) to rest over the foot
  centre (x = xdot = xddot = 0) at ``settle_time``;
- (c) the torso angle phi3(s) (:class:`PolynomialPath`, quintic): from its touchdown angle and rate, with
  the angular acceleration that keeps dH_cm/dt = 0 at touchdown (the ground moment starts from zero
  with the force), to rest at the plan's ``torso`` angle (rad, or ``"hold"``: its touchdown angle) at
  ``torso_time`` (default ``settle_time``).

The joint angles follow kinematically (eqs. 1-9 with the foot fixed): the rates solve
J(theta) theta_d = (xdot, ydot, phi3dot), J's first two rows the CoM offset's Jacobian in the joint
angles (the rows of eqs. 17-20 of the reduced flight, ``flight_reduced`` in
:mod:`biped.model.generated.scalar`, reused: no new derivation), its third (0, 0, 1). They are integrated
by RK4 (:mod:`biped.engine.rk4`) and after each step projected back onto the prescribed path (Newton on
phi1, phi2 with phi3 = phi3(s)). The accelerations come from the same rows differentiated once
(``flight_reduced_acceleration``) with (xddot, yddot, phi3ddot). The ZMP (eq. 14's moment over R_y) and
H_cm are then **outputs**, not imposed: the landing is valid only where R_y >= 0 and the ZMP stays within
the foot, within :func:`biped.model.kinematics.support_polygon` (|x_zmp| <= l0 / 2 in the paper's body;
:func:`check_support`, besides :mod:`biped.analysis.checks`). No capture
root-finding: x(s) is prescribed and comes to rest by construction; the touchdown offset is a plan
parameter (``touchdown_offset``) that the flight delivers (:func:`biped.engine.landing.landing_gap`).

Accuracy: tests/test_torso_landing.py holds the CoM and torso to their paths to 1e-12 m (rad) and the
ZMP to the inverse dynamics' centre of pressure to 1e-9 m; docs/safe-jump.md follows the torso, the ZMP
and H_cm over the designer's safe jump's landing.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..errors import SingularSystemError, UnreachableMotionError
from ..model.generated import batched, scalar
from ..model.kinematics import (ANGLES, body_accelerations, body_coordinates, body_velocities, centre_of_mass,
                                com_offset, stance_ankle, support_polygon)
from ..model.parameters import Parameters
from ..model.zmp import ground_reaction_force, zmp_x
from .landing_profile import VerticalProfile, corner_times
from .stance import PhaseMotion, integrate_phase

#: How long the landing holds its rest state after every path has ended, s (samples at rest for the checks).
REST_HOLD = 0.05
#: Newton's projection onto the path stops below this residual, m.
PROJECTION_TOLERANCE = 1e-13
#: Largest condition number of J (the knee near straight makes it singular).
MAX_JACOBIAN_CONDITION = 1e8


@dataclass(frozen=True)
class PolynomialPath:
    """A polynomial on [0, T] (``coefficients`` ascending in s, SI units), constant at its end value after T."""

    coefficients: tuple
    T: float

    @classmethod
    def solve(cls, start, end, T: float) -> "PolynomialPath":
        """The polynomial of lowest degree with the derivatives ``start`` (value, rate, ...) at s = 0 and
        ``end`` at s = T (s > 0); degree len(start) + len(end) - 1."""
        if not (math.isfinite(T) and T > 0):
            raise ValueError(f"landing path duration: {T!r} s must be a positive finite number")
        n = len(start) + len(end)
        A = np.zeros((n, n))
        b = np.array(list(start) + list(end), dtype=float)
        for i in range(len(start)):  # d^i/ds^i s^k at 0: i! for k = i
            A[i, i] = math.factorial(i)
        for i in range(len(end)):  # d^i/ds^i s^k at T: k! / (k - i)! T^(k - i)
            for k in range(i, n):
                A[len(start) + i, k] = math.factorial(k) / math.factorial(k - i) * T ** (k - i)
        return cls(coefficients=tuple(float(c) for c in np.linalg.solve(A, b)), T=float(T))

    @cached_property
    def _derivatives(self) -> list:
        """The coefficients of the path and of its derivatives of order 1-4 (ascending powers, floats):
        d/ds sum c_j s^j = sum j c_j s^(j-1), the products numpy's polyder forms."""
        out = [[float(c) for c in self.coefficients]]
        for _ in range(4):
            out.append([j * out[-1][j] for j in range(1, len(out[-1]))] or [0.0])
        return out

    def derivative(self, s, order: int = 0):
        """The value (order 0) or its order-th derivative (up to 4) at s (float or array); constant after T."""
        c = self._derivatives[order]
        if isinstance(s, float):  # RK4's stages: Horner on floats
            if order and s > self.T:
                return 0.0
            u, value = min(s, self.T), 0.0
            for a in reversed(c):
                value = value * u + a
            return value
        s_arr = np.asarray(s, dtype=float)
        value = np.polynomial.polynomial.polyval(np.minimum(s_arr, self.T), np.asarray(c))
        if order > 0:
            value = np.where(s_arr <= self.T, value, 0.0)
        return float(value) if np.ndim(s) == 0 else value


@dataclass(frozen=True)
class TorsoPaths:
    """The three prescribed paths of the landing: ``vertical`` (:class:`biped.engine.landing_profile.VerticalProfile`),
    ``horizontal`` and ``torso`` (:class:`PolynomialPath`)."""

    vertical: object
    horizontal: PolynomialPath
    torso: PolynomialPath

    @property
    def end(self) -> float:
        """When every path is at rest, s."""
        return max(self.vertical.end, self.horizontal.T, self.torso.T)

    def targets(self, s, order: int = 0):
        """(x, y, phi3) or their order-th derivatives at s, (3,) or (3, n)."""
        vertical = (self.vertical.acceleration(s) if order == 2 else self.vertical.derivative(s, order)) \
            if isinstance(s, float) else self.vertical.derivative(s, order)
        return np.array([self.horizontal.derivative(s, order), vertical, self.torso.derivative(s, order)])

    def com_motion(self, s) -> tuple:
        """(x, xddot, y, yddot) of the CoM's paths at s (n,), m and m/s^2, relative to the foot centre: what
        :func:`biped.model.zmp.point_mass_zmp` screens a landing by (:mod:`biped.analysis.design`)."""
        s = np.asarray(s, dtype=float)
        return (self.horizontal.derivative(s), self.horizontal.derivative(s, 2),
                self.vertical.derivative(s), self.vertical.derivative(s, 2))


def horizontal_path(x0: float, vx0: float, vertical, settle_time: float) -> PolynomialPath:
    """x(s) from the touchdown offset x0 (m) and velocity vx0 (m/s) to rest at 0 at ``settle_time`` (s)
    (module docstring, (b)): the third derivative x0 y'''(0) / y0 at touchdown, the force rising along
    the line from the foot centre to the CoM."""
    jerk = x0 * float(vertical.derivative(0.0, 3)) / float(vertical.derivative(0.0))
    return PolynomialPath.solve((x0, vx0, 0.0, jerk), (0.0, 0.0, 0.0), settle_time)


def touchdown_torso_acceleration(theta, theta_d, params: Parameters) -> float:
    """phi3ddot at touchdown (rad/s^2) that keeps dH_cm/dt = 0 with xddot = 0 and yddot = -g: the
    flight's acceleration rows (the time derivative of eqs. 17-21, foot at rest) solved at s = 0."""
    e = scalar.flight_reduced_acceleration(list(map(float, theta)), list(map(float, theta_d)), 0.0, -params.g,
                                           params.model_constants)
    return float(np.linalg.solve(np.reshape(e[:9], (3, 3)), e[9:])[2])


def jacobian(theta, params: Parameters) -> np.ndarray:
    """J (3, 3): d(x, y, phi3)/d(phi1, phi2, phi3) with the foot fixed (rows 0-1 of ``flight_reduced``)."""
    e = scalar.flight_reduced(list(map(float, theta)), 0.0, 0.0, params.model_constants)
    J = np.reshape(np.asarray(e[:9], dtype=float), (3, 3))
    J[2] = (0.0, 0.0, 1.0)
    return J


def project(theta, target, params: Parameters, s: float, t_offset: float = 0.0) -> np.ndarray:
    """theta with phi3 = target[2] and the CoM offset from the sole's centre at target[:2] (m): Newton on
    (phi1, phi2)."""
    th = np.array(theta, dtype=float)
    th[2] = target[2]
    ankle = stance_ankle(params)
    aim = np.array([target[0] - ankle[0], target[1] - ankle[1]])  # the CoM from the ankle
    for _ in range(20):
        miss = com_offset(th, params)[0] - aim
        if np.max(np.abs(miss)) <= PROJECTION_TOLERANCE:
            return th
        J = jacobian(th, params)[:2, :2]
        th[:2] -= np.linalg.solve(J, miss)
    if np.max(np.abs(com_offset(th, params)[0] - aim)) <= 1e-10:
        return th
    raise UnreachableMotionError(f"landing phase: the legs cannot put the CoM at ({target[0]:.4g}, {target[1]:.4g}) m "
                                 f"from the foot with the torso at {target[2]:.4g} rad (no posture near the last)",
                                 "landing", t_offset + s)


def simulate_torso_landing(params: Parameters, flight: PhaseMotion, plan) -> tuple:
    """The torso-pitch landing from the last flight sample (touchdown); returns (PhaseMotion relative to
    the sole's centre, :class:`TorsoPaths`). ``plan``: the :class:`biped.engine.landing.LandingPlan` (with
    ``torso``). Samples at ``params.dt`` between the paths' corners (:func:`landing_times`).

    Raises :class:`UnreachableMotionError` if the legs cannot follow the paths, R_y < 0 or the ZMP
    leaves the foot (:func:`check_support`); :class:`SingularSystemError` if J is singular (knee straight).
    """
    qT, qdT, tT = flight.q[-1], flight.qd[-1], float(flight.t[-1])
    theta, theta_d = qT[ANGLES].astype(float), qdT[ANGLES].astype(float)
    ankle = stance_ankle(params)
    q0 = body_coordinates(theta, ankle, params)[0]
    qd0 = body_velocities(theta, theta_d, np.zeros(2), params)[0]
    x0, y0 = map(float, centre_of_mass(q0, params)[0])
    vx0, vy0 = map(float, centre_of_mass(qd0, params)[0])
    vertical = VerticalProfile.solve(y0, vy0, params.g, plan.drop, plan.rise, plan.rise_time)
    horizontal = horizontal_path(x0, vx0, vertical, plan.settle_time)
    rest = float(theta[2]) if plan.torso == "hold" else float(plan.torso)
    torso = PolynomialPath.solve((float(theta[2]), float(theta_d[2]),
                                  touchdown_torso_acceleration(theta, theta_d, params)), (rest, 0.0, 0.0),
                                 plan.settle_time if plan.torso_time is None else plan.torso_time)
    paths = TorsoPaths(vertical, horizontal, torso)
    times = landing_times(paths, params.dt)

    def rates(s, th):
        J = jacobian(th, params)
        try:
            return np.linalg.solve(J, paths.targets(s, 1))
        except np.linalg.LinAlgError:
            raise SingularSystemError("landing", tT + s, math.inf, "reduced") from None

    def projected(s, th):
        return project(th, paths.targets(s), params, s, tT)

    th = integrate_phase(rates, times, project(theta, paths.targets(0.0), params, 0.0, tT), "landing", projected,
                         t_offset=tT)
    # the rates and accelerations at every sample from the paths (J theta_d = path rates, and its derivative)
    c = params.model_constants
    targets_d, targets_dd = paths.targets(times, 1), paths.targets(times, 2)
    A = np.stack(np.broadcast_arrays(*batched.flight_reduced(th.T, 0.0, 0.0, c)[:9]), axis=-1).reshape(-1, 3, 3)
    A[:, 2] = (0.0, 0.0, 1.0)
    condition = np.linalg.cond(A, 1)
    bad = ~(condition < MAX_JACOBIAN_CONDITION)
    if np.any(bad):
        k = int(np.argmax(bad))
        raise SingularSystemError("landing", tT + float(times[k]), float(condition[k]), "reduced")
    thd = np.linalg.solve(A, targets_d.T[:, :, None])[:, :, 0]
    e = batched.flight_reduced_acceleration(th.T, thd.T, targets_dd[0], targets_dd[1], c)
    A2 = np.stack(np.broadcast_arrays(*e[:9]), axis=-1).reshape(-1, 3, 3)
    b2 = np.stack(np.broadcast_arrays(*e[9:]), axis=-1)
    A2[:, 2], b2[:, 2] = (0.0, 0.0, 1.0), targets_dd[2]
    thdd = np.linalg.solve(A2, b2[:, :, None])[:, :, 0]
    thd[0] = theta_d  # the touchdown sample stays the flight's (equal to the paths' rates to rounding)
    q = body_coordinates(th, ankle, params)
    qd = body_velocities(th, thd, np.zeros(2), params)
    qdd = body_accelerations(th, thd, thdd, np.zeros(2), params)
    check_support(q, qdd, params, tT + times)
    return PhaseMotion(tT + times, q, qd, qdd), paths


def landing_times(paths: TorsoPaths, dt: float) -> np.ndarray:
    """Sample times since touchdown, s: to :data:`REST_HOLD` after the last path ends, ``dt`` (s) apart or
    less, no RK4 step straddling a corner of a path (:func:`biped.engine.landing_profile.corner_times`)."""
    return corner_times(sorted({0.0, paths.vertical.T1, paths.vertical.end, paths.horizontal.T, paths.torso.T,
                                paths.end + REST_HOLD}), dt)


def check_support(q, qdd, params: Parameters, times) -> None:
    """Raise :class:`UnreachableMotionError` where R_y < 0 or the ZMP leaves the foot (outside
    :func:`biped.model.kinematics.support_polygon`, |x_zmp| > l0/2 in the paper's body), q (N, 12) relative to
    the sole's centre.

    R_y is allowed 1e-9 m g of rounding below zero; the ZMP is judged where R_y > 1e-6 m g (where it is
    defined, as :attr:`biped.engine.trajectory.Trajectory.loaded`).
    """
    weight = params.total_mass * params.g
    force = ground_reaction_force(qdd, params)
    low = force[:, 1] < -1e-9 * weight
    if np.any(low):
        k = int(np.argmax(low))
        raise UnreachableMotionError(f"landing phase: the ground would have to pull (R_y = {force[k, 1]:.4g} N)",
                                     "landing", float(times[k]))
    loaded = force[:, 1] > 1e-6 * weight
    zmp = np.zeros(len(q))
    zmp[loaded] = zmp_x(q[loaded], qdd[loaded], params)
    heel, toe = support_polygon(params)
    out = (zmp < heel) | (zmp > toe)
    if np.any(out):
        k = int(np.argmax(out))
        raise UnreachableMotionError(f"landing phase: the ZMP leaves the foot ({zmp[k]:+.4f} m from its centre; "
                                     f"the foot reaches {toe:g} m)", "landing", float(times[k]))
