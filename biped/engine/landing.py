"""The landing phase (this project's addition; the paper stops at touchdown): from touchdown to rest.

The paper's flight puts the foot back at its takeoff offset, so at touchdown the CoM is ahead of the
ankle (configuration 1: 0.236 m) and moving at (1.53, -3.88) m/s. Nothing that keeps the foot flat can
stop that: the force that stops the CoM without pitching the body would meet the ground 0.54 m ahead of
the ankle (:func:`biped.engine.landing_profile.force_line_point`), the foot reaches 0.1 m. This module
plans a landing with the paper's own method instead, in coordinates relative to the landing foot (x, y =
CoM minus foot centre, m: the sole's centre on the ground, where eq. (14) puts the ZMP; the ankle is at
:func:`biped.model.kinematics.stance_ankle` from it, the foot centre itself in the paper's body):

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
must land a little nearer, at the **capture** gap (:func:`biped.engine.landing_profile.capture_gap`): with
the vertical profile fixed, x obeys a linear equation, and the one touchdown offset X whose solution does
not grow once the CoM height is constant is found in closed form from two fundamental solutions.

**Rest is approached, not reached.** x'' = w(t)^2 x is linear and homogeneous, so no finite time brings
x and xdot to zero together unless they were zero already. Once the CoM height is constant, x decays as
exp(-w s), w = sqrt(g / y); the phase ends when |x| has fallen below ``rest_tolerance``, and the robot
then stands with its CoM that close over the foot centre (the foot reaches l0/2 = 0.1 m either side in the
paper's body; a general body's sole :func:`biped.model.kinematics.support_polygon`).

**The vertical profile** (:class:`biped.engine.landing_profile.VerticalProfile`: down to rest by ``drop``,
optionally up by ``rise``) and the capture gap are in :mod:`biped.engine.landing_profile`. At landing the
profile's ``drop`` is re-solved by a root-finder (:func:`solve_profile`) from the touchdown state the
flight actually delivered, so that the CoM's divergent component x + xdot / w vanishes when the profile
comes to rest: the CoM of the RK4-integrated robot is the RK4 solution of the CoM equations above (both
are linear in the state's stages), so the plan and the robot agree to rounding, and the ZMP and H_cm
stay at rounding level over the landing (the landing runs' values: docs/landing.md).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from ..errors import SingularSystemError, UnreachableMotionError
from ..model.gap import GapPolynomials, aimed_landing_gap
from ..model.generated import batched, scalar
from ..model.kinematics import (ANGLES, RATES, X, ankle_position, body_coordinates, body_velocities, centre_of_mass,
                                foot_centre_offset, sole_length, stance_ankle, support_polygon)
from ..model.parameters import Parameters
from .landing_profile import (
    VerticalProfile,
    capture_gap,
    divergent_component,
    force_line_point,
    landing_times,
    profile_transfer,
)
from .linear_systems import solve_dense
from .stance import PhaseMotion, check_conditions, integrate_phase
from .torso_landing import simulate_torso_landing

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
        ``"velocity"`` (where the CoM velocity points at the ankle, the first idea for it: it cannot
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


def landing_gap(q, qd, params: Parameters, plan: LandingPlan) -> GapPolynomials:
    """The flight's gap polynomials with the landing-aware touchdown of ``plan`` (:func:`biped.model.gap.landing_aware`).

    From the takeoff state q, qd (12,): the foot touches down when the ballistic CoM (eqs. 15-16) is
    ``plan.touchdown_height`` (Y) over the ground, with velocity (vx0, -sqrt(vy0^2 + 2 g (d_y0 - Y + a_y))),
    d_y0 the CoM over the ankle at takeoff, so that the CoM is (X, Y) from the sole's centre, X the capture
    gap (:func:`capture_gap`) or the aimed one (:func:`biped.model.gap.aimed_landing_gap`): the gap (the
    CoM from the ankle) at touchdown is (X - a_x, Y - a_y), (a_x, a_y) the ankle in stance
    (:func:`biped.model.kinematics.stance_ankle`; (0, 0) in the paper's body).
    """
    from .flight import (
        takeoff_gap,  # the flight's own conditions, with the touchdown's changed
    )

    com, v = centre_of_mass(q, params)[0], centre_of_mass(qd, params)[0]
    ax, ay = stance_ankle(params)  # the plan's offsets are from the sole's centre, the gap's from the ankle
    d0y, vx, Y = float(com[1] - ankle_position(q, params)[0, 1]), float(v[0]), plan.touchdown_height
    vy = -math.sqrt(float(v[1]) ** 2 + 2.0 * params.g * (d0y - (Y - ay)))
    if plan.torso is not None:  # the torso-pitch landing: the touchdown offset is the plan's
        x = float(plan.touchdown_offset)
    elif plan.aim == "velocity":
        x = float(aimed_landing_gap(Y, vx, vy))
    else:
        x = capture_gap(Y, vx, vy, params.g, plan, params.dt)
    return takeoff_gap(q, qd, params, landing=(x - ax, Y - ay))


def solve_profile(x0: float, vx0: float, y0: float, v0: float, params: Parameters, plan: LandingPlan,
                  t_touchdown: float = 0.0) -> VerticalProfile:
    """The vertical profile whose ``drop`` (found by Brent's method near the plan's) captures the CoM.

    From the delivered touchdown state (m, m/s, relative to the foot). Raises
    :class:`UnreachableMotionError` if no drop in (0, 0.95 y0) brings the divergent component to zero:
    the foot landed where no landing with the ZMP at the foot centre can stop the robot.
    """
    from scipy.optimize import (
        brentq,  # here: scipy.optimize is slow to import, and most jumps never land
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
        f"it touches down with the CoM {x0:+.4f} m from the foot centre moving at ({vx0:.4g}, {v0:.4g}) m/s (a "
        f"force stopping it along its path would meet the ground {point:+.3f} m from the foot centre; the foot "
        f"reaches {sole_length(params) / 2:g} m); only a touchdown planned for it can "
        "(biped.engine.landing.landing_gap, aim 'capture')",
        "landing", t_touchdown)


@dataclass(frozen=True)
class LandingMotion:
    """The landing phase: its samples (absolute times and coordinates) and how it was planned.

    ``motion`` : :class:`biped.engine.stance.PhaseMotion`; ``profile`` : :class:`VerticalProfile`;
    ``foot_x`` : where the foot landed (its CoM's x), m; ``plan`` : :class:`LandingPlan`.
    """

    motion: PhaseMotion
    profile: VerticalProfile
    foot_x: float
    plan: LandingPlan
    paths: object = None  # the torso-pitch landing's biped.engine.torso_landing.TorsoPaths


def simulate_landing(params: Parameters, flight: PhaseMotion, plan: LandingPlan = LandingPlan()) -> LandingMotion:
    """The landing from the last flight sample (touchdown): eqs. (1)-(14) with the landing profile, RK4.

    The foot is taken flat and at rest with its CoM at x0(Tf) and the sole on the ground (the flight
    delivers it so to ~1e-10 m, m/s); the joint angles and rates are the flight's. The body formulation
    (12 coordinates, 12 x 12 systems of eq. 12-14) is integrated relative to the sole's centre (the
    ankle at :func:`biped.model.kinematics.stance_ankle`, the ZMP of eq. 14 at the origin) and shifted back.
    """
    qT, qdT, tT = flight.q[-1], flight.qd[-1], float(flight.t[-1])
    foot_x, ankle = float(qT[0]), stance_ankle(params)
    shift = foot_x - foot_centre_offset(params)[0]  # the sole's centre (the foot's CoM in the paper's body)
    if plan.torso is not None:
        motion, paths = simulate_torso_landing(params, flight, plan)
        q = motion.q.copy()
        q[:, X] += shift
        return LandingMotion(motion=PhaseMotion(motion.t, q, motion.qd, motion.qdd), profile=paths.vertical,
                             foot_x=foot_x, plan=plan, paths=paths)
    theta, theta_d = qT[ANGLES], qdT[ANGLES]
    q0 = body_coordinates(theta, ankle, params)[0]
    qd0 = body_velocities(theta, theta_d, np.zeros(2), params)[0]
    com, v = centre_of_mass(q0, params)[0], centre_of_mass(qd0, params)[0]
    profile = solve_profile(float(com[0]), float(v[0]), float(com[1]), float(v[1]), params, plan, tT)
    # after T1 the offset decays as exp(-w s): hold until it is below the tolerance
    transfer, w = profile_transfer(profile, float(com[1]), float(v[1]), params.dt)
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
        th, w = x[ANGLES], x[ANGLES + RATES]
        row = np.array(scalar.flight_reduced(th.tolist(), 0.0, 0.0, c)[6:9])  # eq. (21)'s row: H_cm = row . w
        w = w - row * (row @ w) / (row @ row)
        return np.concatenate([body_coordinates(th, ankle, params)[0],
                               body_velocities(th, w, np.zeros(2), params)[0]])

    states = integrate_phase(rates, times, np.concatenate([q0, qd0]), "landing", project, t_offset=tT)
    q, qd = states[:, :12], states[:, 12:]
    qdd, condition = solve_dense(batched.stance_body(q.T, qd.T, profile.acceleration(times), c), 12)
    check_conditions(condition, tT + times, "landing", "body")
    q = q.copy()
    q[:, X] += shift
    return LandingMotion(motion=PhaseMotion(tT + times, q, qd, qdd), profile=profile, foot_x=foot_x, plan=plan)


#: The robot counts as at rest when its CoM is within this of the foot centre (m) and every coordinate
#: rate is below REST_RATE (m/s, rad/s): ten times the default rest tolerance, far inside the foot.
REST_OFFSET = 1e-4
REST_RATE = 1e-3


def landing_record(trajectory) -> dict:
    """The landing outcomes of a jump for ``results.json`` (``"landing"``): plain numbers.

    Always: the touchdown state relative to the sole's centre (the ankle in the paper's body;
    ``touchdown_com_offset`` m, ``touchdown_com_velocity`` m/s) and ``force_line_point`` (m from it,
    :func:`force_line_point`) beside ``foot_half_length`` (half the sole): a force that stops the CoM
    without pitching must meet the ground within the foot. Without a landing phase (the paper's jump)
    ``"phase"`` is False. With one: the plan, the solved profile, the landing's ``duration`` (s),
    ``peak_vertical_grf`` (N and in weights), ``required_friction``, ``max_abs_zmp`` (m from the sole's
    centre), ``max_abs_angular_momentum`` (kg m^2/s) over the landing, the final CoM offset (m from the
    sole's centre) and speeds, ``at_rest``, ``only_foot_touches`` and ``ends_standing``.
    """
    from ..model.kinematics import joint_points

    r, p = trajectory, trajectory.params
    k = r.touchdown_index
    centre = r.foot - foot_centre_offset(p)  # the sole's centre (the paper's body: the foot's CoM)
    offset = (r.com[k] - centre[k]).tolist()
    velocity = r.com_velocity[k].tolist()
    heel, toe = support_polygon(p)
    record = {"phase": bool(np.any(r.landing)), "touchdown_com_offset": offset, "touchdown_com_velocity": velocity,
              "force_line_point": force_line_point(offset[0], offset[1], velocity[0], velocity[1]),
              "foot_half_length": sole_length(p) / 2}
    record["stoppable_at_touchdown"] = heel <= record["force_line_point"] <= toe
    if not record["phase"]:
        return record
    info, land = r.landing_info, r.landing
    weight = p.total_mass * p.g
    force = r.grf[land]
    zmp_land = r.zmp[r.landing[r.zmp_mask]]  # Trajectory.zmp: from the sole's centre
    final_offset = float(r.com[-1, 0] - centre[-1, 0])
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
        "final_angles": r.q[-1, ANGLES].tolist(),
        "lowest_point_besides_foot": lowest_other,
    })
    record["at_rest"] = bool(abs(final_offset) <= REST_OFFSET and rates <= REST_RATE)
    record["only_foot_touches"] = bool(lowest_other > 0.0)
    record["ends_standing"] = record["at_rest"] and record["only_foot_touches"]
    return record
