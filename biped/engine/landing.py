"""The landing phase (this project's addition; the paper stops at touchdown): from touchdown to rest.

The paper's flight puts the foot back at its takeoff offset, so at touchdown the CoM is ahead of the
ankle (configuration 1: 0.236 m) and moving at (1.53, -3.88) m/s. Nothing that keeps the foot flat can
stop that: the force that stops the CoM without pitching the body would meet the ground 0.54 m ahead of
the ankle (:func:`force_line_point`), the foot reaches 0.1 m. This module plans a landing with the
paper's own method instead, in coordinates relative to the landing foot (x, y = CoM minus foot centre, m):

- the flight chooses where and when the foot lands (:func:`landing_gap`, the landing-aware gap
  polynomials of :func:`biped.model.gap.landing_aware`): at rest, flat, with the CoM ``touchdown_height`` over
  it and at the capture offset below;
- then the foot stays flat and fixed at its new place (eqs. 1-3 with x0 = x_L), joints (4-9);
- eq. (12) with a landing profile ``a(s)`` of the vertical CoM acceleration, s = time since touchdown;
- eq. (14): ZMP at the foot centre, and eq. (13): the ground reaction passes through the foot centre and
  the CoM, so with eq. (14) the centroidal angular momentum stays zero. Together (MODEL.md)
  xddot = x (yddot + g) / y: a pendulum of varying length on the foot centre (tests/test_landing.py
  derives it from eq. 13).

That is the stance system of :mod:`biped.model.equations` (``stance_body`` in :mod:`biped.model.generated.scalar`,
translation invariant) with another a(s), integrated by RK4 (:mod:`biped.engine.rk4`) in the body formulation;
after each step the coordinates are rebuilt from the angles (eqs. 1-9 exact) and the rates moved back
onto H_cm = 0 (least change), as the reduced stance does.

**Why the foot must not land where the CoM velocity points at the ankle.** About the foot centre the
angular momentum is L = m (x ydot - y xdot) + H_cm; R passes through the foot centre, so dL/dt = -m g x.
At rest over the foot L = 0, hence L(touchdown) = m g * integral of x over the landing. With R_y >= 0 the
equation above keeps x on one side of the foot until it stops (x and xddot have the same sign), so the
integral is not zero: a landing with the CoM velocity pointing at the ankle (L = 0,
:func:`biped.model.gap.aimed_landing_gap`) falls back over the heel (``aim="velocity"``; tested). The foot
must land a little nearer, at the **capture** gap (:func:`capture_gap`): with the vertical profile
fixed, x obeys a linear equation, and the one touchdown offset X whose solution does not grow once the
CoM height is constant is found in closed form from two fundamental solutions.

**Rest is approached, not reached.** x'' = w(t)^2 x is linear and homogeneous, so no finite time brings
x and xdot to zero together unless they were zero already. Once the CoM height is constant, x decays as
exp(-w s), w = sqrt(g / y); the phase ends when |x| has fallen below ``rest_tolerance``, and the robot
then stands with its CoM that close over the foot centre (the foot reaches l0/2 = 0.1 m either side).

**The vertical profile** (:class:`VerticalProfile`): a quintic y(s) from the touchdown height and
velocity with yddot = -g (R_y = 0: the force rises from zero, no impact) down to rest at y0 - ``drop``
(ydot = yddot = 0), its duration T1 solved in closed form so that the jerk is zero at the end too
(y''' (T1) = 0: T1 = 2 (sqrt(4 v^2 + 5 g drop) - 2 v) / g, v the touchdown's downward speed); then,
optionally, a rest-to-rest rise by ``rise`` over ``rise_time`` (to stand taller); then constant. At
landing the profile's ``drop`` is re-solved by a root-finder (:func:`solve_profile`) from the touchdown
state the flight actually delivered, so that the CoM's divergent component x + xdot / w vanishes when
the profile comes to rest: the CoM of the RK4-integrated robot is the RK4 solution of the CoM equations
above (both are linear in the state's stages), so the plan and the robot agree to rounding.

Measured on the landing runs (docs/landing.md): |ZMP| 4e-16 m, |H_cm| 3e-14 kg m^2/s, the CoM
at rest 1.4e-5 m from the foot centre, peak R_y 7.0-7.5 m g.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from ..errors import SingularSystemError, UnreachableMotionError
from ..model.gap import GapPolynomials, aimed_landing_gap
from ..model.generated import batched, scalar
from ..model.kinematics import body_coordinates, body_velocities, centre_of_mass
from ..model.parameters import Parameters
from .linear_systems import solve_dense
from .rk4 import integrate
from .stance import PhaseMotion, check_conditions, integrate_phase

AIMS = ("capture", "velocity")


@dataclass(frozen=True)
class LandingPlan:
    """How the robot lands (:mod:`biped.engine.landing`).

    touchdown_height : m, the CoM's height over the foot at touchdown (the paper's: its takeoff height;
        lower, the leg is bent at touchdown and can reach ahead of the CoM).
    drop : m, how far the CoM sinks from touchdown to rest (the knees absorb the fall over it).
    rise : m, how far the CoM rises again after the drop, in ``rise_time`` s (rest to rest), to stand taller.
    rest_tolerance : m, the landing ends when the CoM is this close over the foot centre.
    aim : ``"capture"`` (the foot lands where the landing can stop the CoM, :func:`capture_gap`) or
        ``"velocity"`` (where the CoM velocity points at the ankle, the issue's first idea: it cannot
        come to rest, and :func:`simulate_landing` says so).
    max_duration : s, the longest landing accepted.
    torso : None (the landing above: ZMP at the foot centre, H_cm = 0), or the torso's rest angle phi3
        (rad), or ``"hold"`` (its touchdown angle): the torso-pitch landing of
        :mod:`biped.engine.torso_landing` (CoM path and torso pitch prescribed, the ZMP free in the foot).
    touchdown_offset : m, with ``torso``: the CoM's offset from the foot centre at touchdown (negative:
        the foot lands ahead of the CoM); the flight delivers it (:func:`landing_gap`) in place of the
        capture gap.
    settle_time : s, with ``torso``: when the CoM's horizontal offset comes to rest.
    torso_time : s, with ``torso``: when the torso comes to rest (None: ``settle_time``).
    """

    touchdown_height: float = 0.55
    drop: float = 0.25
    rise: float = 0.0
    rise_time: float = 0.6
    rest_tolerance: float = 1e-5
    aim: str = "capture"
    max_duration: float = 10.0
    torso: object = None
    touchdown_offset: float = -0.1
    settle_time: float = 0.5
    torso_time: float | None = None

    def __post_init__(self):
        for name in ("touchdown_height", "drop", "rise_time", "rest_tolerance", "max_duration"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) \
                    or value <= 0:
                raise ValueError(f"landing {name}: {value!r} must be a positive finite number")
        if isinstance(self.rise, bool) or not isinstance(self.rise, (int, float)) or not 0 <= self.rise < math.inf:
            raise ValueError(f"landing rise: {self.rise!r} must be a finite number >= 0")
        if self.aim not in AIMS:
            raise ValueError(f"landing aim: unknown aim {self.aim!r}; expected one of {', '.join(AIMS)}")
        if self.torso is not None and self.torso != "hold" and (
                isinstance(self.torso, bool) or not isinstance(self.torso, (int, float))
                or not math.isfinite(self.torso)):
            raise ValueError(f"landing torso: {self.torso!r} must be None, 'hold' or a finite angle in rad")
        if isinstance(self.touchdown_offset, bool) or not isinstance(self.touchdown_offset, (int, float)) \
                or not math.isfinite(self.touchdown_offset):
            raise ValueError(f"landing touchdown_offset: {self.touchdown_offset!r} must be a finite number (m)")
        if isinstance(self.settle_time, bool) or not isinstance(self.settle_time, (int, float)) \
                or not (math.isfinite(self.settle_time) and self.settle_time > 0):
            raise ValueError(f"landing settle_time: {self.settle_time!r} must be a positive finite number (s)")
        if self.torso_time is not None and (isinstance(self.torso_time, bool) or not isinstance(
                self.torso_time, (int, float)) or not (math.isfinite(self.torso_time) and self.torso_time > 0)):
            raise ValueError(f"landing torso_time: {self.torso_time!r} must be None or a positive finite number (s)")

    def as_dict(self) -> dict:
        """The plan as plain values; without ``torso`` the fields of the torso-pitch landing are left
        out (the records of the landing with H_cm = 0 stay as they were)."""
        out = asdict(self)
        if self.torso is None:
            for name in ("torso", "touchdown_offset", "settle_time", "torso_time"):
                del out[name]
        return out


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

    def derivative(self, s, order: int = 0):
        """y (m), ydot (m/s), yddot (m/s^2) or the jerk (m/s^3), order 0-3, at s (s, float or array)."""
        P = np.polynomial.polynomial
        c = np.asarray(self.coefficients)
        if order:
            c = P.polyder(c, order)
        s_arr = np.asarray(s, dtype=float)
        value = P.polyval(np.minimum(s_arr, self.T1), c)
        if order > 0:
            value = np.where(s_arr <= self.T1, value, 0.0)
        if self.T2 > 0:  # the rise: rest-to-rest quintic h(u) = 10 u^3 - 15 u^4 + 6 u^5
            u = np.clip((s_arr - self.T1) / self.T2, 0.0, 1.0)
            h = np.array([0.0, 0.0, 0.0, 10.0, -15.0, 6.0])
            up = self.rise * P.polyval(u, P.polyder(h, order) if order else h) / self.T2**order
            if order > 0:
                up = np.where((s_arr > self.T1) & (s_arr <= self.end), up, 0.0)
            value = value + up
        return float(value) if np.ndim(s) == 0 else value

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


def landing_times(profile: VerticalProfile, duration: float, dt: float) -> np.ndarray:
    """Sample times since touchdown, s, up to ``duration``: [0, T1], [T1, T1 + T2] and the rest, each in
    ceil(length / dt) equal steps, so that no RK4 step straddles a corner of the profile (MODEL.md's
    stepping rule, as at the stance's corner)."""
    corners = [0.0, profile.T1] + ([profile.end] if profile.T2 > 0 else [])
    duration = max(duration, corners[-1])
    corners = corners + ([duration] if duration > corners[-1] else [])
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


def _growth(profile: VerticalProfile, y0: float, v0: float, dt: float):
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
    transfer, w = _growth(profile, y0, v0, dt)
    x, xd = transfer @ np.array([x0, vx0])
    return float(x + xd / w)


def capture_gap(y0: float, vx: float, vy: float, g: float, plan: LandingPlan, dt: float) -> float:
    """The touchdown gap d_x(Tf) = CoM - foot (m) from which the landing comes to rest (closed form).

    ``y0`` the touchdown CoM height over the foot (m), ``vx``, ``vy`` the touchdown CoM velocity (m/s,
    vy < 0). The divergent component at T1 is linear in the offset X: X = -vx (T01 + T11 / w) /
    (T00 + T10 / w), T the RK4 transfer of (x, xdot) over the profile.
    """
    profile = VerticalProfile.solve(y0, vy, g, plan.drop, plan.rise, plan.rise_time)
    T, w = _growth(profile, y0, vy, dt)
    return float(-vx * (T[0, 1] + T[1, 1] / w) / (T[0, 0] + T[1, 0] / w))


def landing_gap(q, qd, params: Parameters, plan: LandingPlan) -> GapPolynomials:
    """The flight's gap polynomials with the landing-aware touchdown of ``plan`` (:func:`biped.model.gap.landing_aware`).

    From the takeoff state q, qd (12,): the foot touches down when the ballistic CoM (eqs. 15-16) is
    ``plan.touchdown_height`` over the ground, with velocity (vx0, -sqrt(vy0^2 + 2 g (d_y0 - Y))), so the
    touchdown gap is (X, Y) with X the capture gap (:func:`capture_gap`) or the aimed one
    (:func:`biped.model.gap.aimed_landing_gap`).
    """
    from .flight import (
        takeoff_gap,  # the flight's own conditions, with the touchdown's changed
    )

    com, v = centre_of_mass(q, params)[0], centre_of_mass(qd, params)[0]
    d0y, vx, Y = float(com[1] - q[1]), float(v[0]), plan.touchdown_height
    vy = -math.sqrt(float(v[1]) ** 2 + 2.0 * params.g * (d0y - Y))
    if plan.torso is not None:  # the torso-pitch landing: the touchdown offset is the plan's
        x = float(plan.touchdown_offset)
    elif plan.aim == "velocity":
        x = float(aimed_landing_gap(Y, vx, vy))
    else:
        x = capture_gap(Y, vx, vy, params.g, plan, params.dt)
    return takeoff_gap(q, qd, params, landing=(x, Y))


def solve_profile(x0: float, vx0: float, y0: float, v0: float, params: Parameters, plan: LandingPlan,
                  t_touchdown: float = 0.0) -> VerticalProfile:
    """The vertical profile whose ``drop`` (found by Brent's method near the plan's) captures the CoM.

    From the delivered touchdown state (m, m/s, relative to the foot). Raises
    :class:`UnreachableMotionError` if no drop in (0, 0.95 y0) brings the divergent component to zero:
    the foot landed where no landing with the ZMP at the foot centre can stop the robot.
    """
    from scipy.optimize import (
        brentq,  # here: importing scipy.optimize costs a notebook 0.5 s, most never land
    )

    def miss(drop):
        return divergent_component(profile(drop), x0, vx0, y0, v0, params.dt)

    def profile(drop):
        return VerticalProfile.solve(y0, v0, params.g, drop, plan.rise, plan.rise_time)

    nominal = plan.drop
    for width in (1e-3, 1e-2, 0.1):
        lo, hi = max(nominal - width, 1e-4 * y0), min(nominal + width, 0.95 * y0)
        if lo < hi and miss(lo) * miss(hi) <= 0:
            drop = brentq(miss, lo, hi, xtol=1e-15, rtol=4 * np.finfo(float).eps, maxiter=200)
            return profile(drop)
    lo, hi = 1e-4 * y0, 0.95 * y0
    grid = np.linspace(lo, hi, 60)
    values = [miss(d) for d in grid]
    for a, b, fa, fb in zip(grid[:-1], grid[1:], values[:-1], values[1:]):
        if fa * fb <= 0:
            return profile(brentq(miss, a, b, xtol=1e-15, maxiter=200))
    point = force_line_point(x0, y0, vx0, v0)
    raise UnreachableMotionError(
        f"landing phase: no CoM drop in (0, {hi:.3g}) m brings the robot to rest with the ZMP at the foot centre: "
        f"it touches down with the CoM {x0:+.4f} m from the ankle moving at ({vx0:.4g}, {v0:.4g}) m/s (a force "
        f"stopping it along its path would meet the ground {point:+.3f} m from the ankle; the foot reaches "
        f"{params.l0 / 2:g} m); only a touchdown planned for it can (biped.engine.landing.landing_gap, aim 'capture')",
        "landing", t_touchdown)


def force_line_point(x: float, y: float, vx: float, vy: float) -> float:
    """Where the line through the CoM along its velocity meets the ground, m from the foot centre.

    A force that stops the CoM along its path without pitching the body acts along that line. At
    touchdown relative to the foot: x, y (m) and velocity vx, vy < 0 (m/s).
    """
    return float(x - y * vx / vy)


@dataclass(frozen=True)
class LandingMotion:
    """The landing phase: its samples (absolute times and coordinates) and how it was planned.

    ``motion`` : :class:`biped.engine.stance.PhaseMotion`; ``profile`` : :class:`VerticalProfile`;
    ``foot_x`` : where the foot landed, m; ``plan`` : :class:`LandingPlan`.
    """

    motion: PhaseMotion
    profile: VerticalProfile
    foot_x: float
    plan: LandingPlan
    paths: object = None  # the torso-pitch landing's biped.engine.torso_landing.TorsoPaths


def simulate_landing(params: Parameters, flight: PhaseMotion, plan: LandingPlan = LandingPlan()) -> LandingMotion:
    """The landing from the last flight sample (touchdown): eqs. (1)-(14) with the landing profile, RK4.

    The foot is taken flat and at rest at (x0(Tf), 0) (the flight delivers it so to ~1e-10 m, m/s);
    the joint angles and rates are the flight's. The body formulation (12 coordinates, 12 x 12 systems
    of eq. 12-14) is integrated relative to the foot and shifted back.
    """
    qT, qdT, tT = flight.q[-1], flight.qd[-1], float(flight.t[-1])
    foot_x = float(qT[0])
    if plan.torso is not None:
        from .torso_landing import REST_HOLD, simulate_torso_landing

        def times_for(paths):
            corners = sorted({0.0, paths.vertical.T1, paths.vertical.end, paths.horizontal.T, paths.torso.T,
                              paths.end + REST_HOLD})
            pieces = [np.zeros(1)]
            for a, b in zip(corners[:-1], corners[1:]):
                n = max(1, int(np.ceil((b - a) / params.dt - 1e-9)))
                pieces.append(a + (b - a) * np.arange(1, n + 1) / n)
            return np.concatenate(pieces)

        motion, paths = simulate_torso_landing(params, flight, plan, times_for, VerticalProfile.solve)
        q = motion.q.copy()
        q[:, [0, 3, 6, 9]] += foot_x
        return LandingMotion(motion=PhaseMotion(motion.t, q, motion.qd, motion.qdd), profile=paths.vertical,
                             foot_x=foot_x, plan=plan, paths=paths)
    theta, theta_d = qT[[5, 8, 11]], qdT[[5, 8, 11]]
    q0 = body_coordinates(theta, np.zeros(2), params)[0]
    qd0 = body_velocities(theta, theta_d, np.zeros(2), params)[0]
    com, v = centre_of_mass(q0, params)[0], centre_of_mass(qd0, params)[0]
    profile = solve_profile(float(com[0]), float(v[0]), float(com[1]), float(v[1]), params, plan, tT)
    # after T1 the offset decays as exp(-w s): hold until it is below the tolerance
    transfer, w = _growth(profile, float(com[1]), float(v[1]), params.dt)
    x1 = abs(float((transfer @ np.array([com[0], v[0]]))[0]))
    duration = profile.end + max(0.0, math.log(max(x1, plan.rest_tolerance) / plan.rest_tolerance) / w)
    if duration > plan.max_duration:
        raise UnreachableMotionError(f"landing phase: coming to rest within {plan.rest_tolerance:g} m would take "
                                     f"{duration:.3g} s, longer than max_duration = {plan.max_duration:g} s",
                                     "landing", tT)
    times = landing_times(profile, duration, params.dt)
    c = params.model_constants

    def rates(s, x):
        # a plain LU solve at each stage (a tenth of solve_dense's time, which also computes the
        # condition number); the condition of every sample is checked after the integration
        entries = scalar.stance_body(x[:12].tolist(), x[12:].tolist(), profile.acceleration(s), c)
        try:
            acc = np.linalg.solve(np.reshape(entries[:144], (12, 12)), entries[144:])
        except np.linalg.LinAlgError:
            raise SingularSystemError("landing", tT + s, math.inf, "body") from None
        return np.concatenate([x[12:], acc])

    def project(s, x):
        # eqs. (1)-(9) at position and velocity level from the integrated angles and rates (the body
        # system holds them at acceleration level only, so over a long landing they drift by ~1e-9 m),
        # then the rates moved (least change) back onto H_cm = 0 (eqs. 13-14 from H_cm = 0 at touchdown).
        th, w = x[[5, 8, 11]], x[[17, 20, 23]]
        row = np.array(scalar.flight_reduced(th.tolist(), 0.0, 0.0, c)[6:9])  # eq. (21)'s row: H_cm = row . w
        w = w - row * (row @ w) / (row @ row)
        return np.concatenate([body_coordinates(th, np.zeros(2), params)[0],
                               body_velocities(th, w, np.zeros(2), params)[0]])

    states = integrate_phase(rates, times, np.concatenate([q0, qd0]), "landing", project, t_offset=tT)
    q, qd = states[:, :12], states[:, 12:]
    qdd, condition = solve_dense(batched.stance_body(q.T, qd.T, profile.acceleration(times), c), 12)
    check_conditions(condition, tT + times, "landing", "body")
    q = q.copy()
    q[:, [0, 3, 6, 9]] += foot_x
    return LandingMotion(motion=PhaseMotion(tT + times, q, qd, qdd), profile=profile, foot_x=foot_x, plan=plan)


#: The robot counts as at rest when its CoM is within this of the foot centre (m) and every coordinate
#: rate is below REST_RATE (m/s, rad/s): ten times the default rest tolerance, far inside the foot.
REST_OFFSET = 1e-4
REST_RATE = 1e-3


def landing_record(trajectory) -> dict:
    """The landing outcomes of a jump for ``results.json`` (``"landing"``): plain numbers.

    Always: the touchdown state relative to the ankle (``touchdown_com_offset`` m,
    ``touchdown_com_velocity`` m/s) and ``force_line_point`` (m from the ankle, :func:`force_line_point`)
    beside ``foot_half_length``: a force that stops the CoM without pitching must meet the ground
    within the foot. Without a landing phase (the paper's jump) ``"phase"`` is False. With one: the plan,
    the solved profile, the landing's ``duration`` (s), ``peak_vertical_grf`` (N and in weights),
    ``required_friction``, ``max_abs_zmp`` (m), ``max_abs_angular_momentum`` (kg m^2/s) over the landing,
    the final CoM offset (m) and speeds, ``at_rest``, ``only_foot_touches`` and ``ends_standing``.
    """
    from ..model.kinematics import joint_points

    r, p = trajectory, trajectory.params
    k = r.touchdown_index
    offset = (r.com[k] - r.foot[k]).tolist()
    velocity = r.com_velocity[k].tolist()
    record = {"phase": bool(np.any(r.landing)), "touchdown_com_offset": offset, "touchdown_com_velocity": velocity,
              "force_line_point": force_line_point(offset[0], offset[1], velocity[0], velocity[1]),
              "foot_half_length": p.l0 / 2}
    record["stoppable_at_touchdown"] = abs(record["force_line_point"]) <= p.l0 / 2
    if not record["phase"]:
        return record
    info, land = r.landing_info, r.landing
    weight = p.total_mass * p.g
    force = r.grf[land]
    zmp_land = r.zmp[r.landing[r.zmp_mask]]
    final_offset = float(r.com[-1, 0] - r.foot[-1, 0])
    rates = float(np.max(np.abs(r.qd[-1])))
    points = joint_points(r.q[land], p)  # knee, hip, head must stay above the ground; the foot is on it
    lowest_other = float(min(np.min(points[n][:, 1]) for n in ("knee", "hip", "head")))
    record.update({
        "plan": info.plan.as_dict(),
        "profile": {"T1": info.profile.T1, "drop": info.profile.drop, "coefficients": list(info.profile.coefficients),
                    "rise": info.profile.rise, "T2": info.profile.T2},
        "foot_x": info.foot_x,
        "duration": float(r.t[-1] - r.t[k]),
        "peak_vertical_grf": float(np.max(force[:, 1])),
        "peak_vertical_grf_weights": float(np.max(force[:, 1]) / weight),
        "required_friction": float(np.max(np.abs(force[1:, 0]) / force[1:, 1])),
        "max_abs_zmp": float(np.max(np.abs(zmp_land))) if len(zmp_land) else 0.0,
        "max_abs_angular_momentum": float(np.max(np.abs(r.angular_momentum[land]))),
        "final_com_offset": final_offset,
        "final_com_height": float(r.com[-1, 1]),
        "final_com_velocity": r.com_velocity[-1].tolist(),
        "final_max_rate": rates,
        "final_angles": r.q[-1, [5, 8, 11]].tolist(),
        "lowest_point_besides_foot": lowest_other,
    })
    record["at_rest"] = bool(abs(final_offset) <= REST_OFFSET and rates <= REST_RATE)
    record["only_foot_touches"] = bool(lowest_other > 0.0)
    record["ends_standing"] = record["at_rest"] and record["only_foot_touches"]
    return record
