"""One optimal-jump problem: its phases, limits, design margins and objective (:class:`Problem`).

**Phases** (durations T_s, T_f, T_l are decision variables, N nodes each, h = T / N):

1. stance: the foot flat with its sole centred on the origin (eqs. 1-3; its coordinates are constants); the robot
   starts at rest with its CoM over the foot (it could stand there); at takeoff the ground force is
   zero (R and M_z = 0: the foot unloads, no force step);
2. flight: R = M_z = 0; the foot flat **by construction** (phi0 = 0, eq. 3, as in the paper's flight):
   phi0 = phi0' = 0 at takeoff and phi0'' = 0 at every node and midpoint, so the quadratic acceleration
   keeps phi0 = 0 throughout, and the ankle torque is whatever the foot's equation needs (bounded by
   the ankle's limit); the foot's vertical acceleration is >= 0 at lift-off and touchdown;
3. touchdown: the foot flat, on the ground and **at rest** (velocity zero: no impact, as the
   landing-aware jumps of :mod:`biped.engine.landing`), at x0 = x_L, the travel;
4. landing: the sole centred at x_L (the travel; constants), to rest: s_d = s_dd = 0 at the end (static).

**Constraints** (the checks of :mod:`biped.analysis.checks`, with :data:`PAPER_SCALE`): R_y >= 0,
|R_x| <= mu R_y, the ZMP within the sole (|moment about the sole's centre| <= (heel + toe) / 2 R_y),
R_y <= ``max_grf`` m g; |tau_j| <= tau_max,
|omega_j| <= omega_max, |tau_j omega_j| <= P_max; knee flexion phi2 - phi1 and hip flexion phi2 - phi3
within their ranges, and the ankle angle phi1 - phi0 where the limits narrow it from [0, pi] (the
``h1`` presets); every drawn point (foot ends, ankle, knee, hip, head) at y >= 0. They hold at every
node and midpoint with the design margins of :class:`Margins`, and between them: at more points per
interval (:attr:`Problem.check_points`, ``support_points``, ``contact_points``) on the inverse dynamics of
the interpolated motion, which is what the checks compute on the resampled optimum; in flight that motion
must also need no ground force (within :attr:`Problem.flight_force`). With :attr:`Problem.sole_hull` the
flight's sole is above the ground throughout each interval, not only at the points.

**Problems.** ``"travel"``: maximize x_L (with a small effort term, :data:`EFFORT_WEIGHT`, that makes
the optimum unique where travel does not fix it); ``"effort"``: minimize the integral of
sum (tau_j / tau_max_j)^2 dt (s) for a given x_L.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np

from ...engine.trajectory import FLIGHT, LANDING, STANCE
from ..inverse_dynamics import JOINTS
from ..limits import CheckLimits, preset

PHASES = ("stance", "flight", "landing")
PHASE_CODES = (STANCE, FLIGHT, LANDING)

#: weight of the effort term in the "travel" problem (objective -x_L + w * effort; effort in s)
EFFORT_WEIGHT = 1e-3

#: The paper_scale preset of :mod:`biped.analysis.limits` (torques 80/600/400 N m, speeds 9/14/23 rad/s,
#: powers 180/2100/2300 W, knee flexion 0..2.05 rad, hip flexion -pi/6..2.5 rad, the vertical ground force
#: at most ``max_grf`` = 3.5 m g over ``grf_window`` = 5 ms): the limits the collocation solves under by
#: default. One definition: the preset's. (The ankle's range is not a constraint of the collocation.)
PAPER_SCALE = preset("paper_scale")

#: :data:`PAPER_SCALE` under the name notebook 9 imports (the limits were the ``h1`` preset's before
#: that name went to the Unitree H1's own limits).
H1 = PAPER_SCALE


#: Wide limits for a first stage (:func:`biped.analysis.collocation.solve.solve_staged`): the robot's
#: geometry only (no actuator limit to speak of, joints anywhere short of folding through themselves,
#: forces to 20 m g).
WIDE = CheckLimits(knee_min=-3.0, knee_max=3.2, hip_min=-3.0, hip_max=4.0, max_grf=20.0,
                   **{f"{j}_{k}": v for j in JOINTS for k, v in
                      (("torque", 1e4), ("speed", 100.0), ("power", 1e6))})


@dataclass(frozen=True)
class Margins:
    """Design margins the collocation keeps inside the checks' limits, so that the limits hold between
    the collocation points too (the checks themselves are never loosened).

    fraction : torques, speeds, powers and the vertical ground force are bounded at (1 - fraction) of
        their limits.
    length : m, the knee, hip and head are kept at least ``length`` above the ground (the foot's
        points are on it in support and at touchdown).
    zmp : m, the ZMP is kept ``zmp`` inside the foot's ends (between the collocation points it moves
        further out than at them).
    angle : rad, the knee and hip flexion are kept ``angle`` inside their ranges.
    friction : the friction coefficient the design may use (None: the limits' ``mu``); the cone is then
        |R_x| <= (1 - fraction) friction R_y. Lower than the checks' mu, it plans for a floor more
        slippery than the one the checks assume (:data:`ROBUST`: the campaign's lowest, 0.6).
    support : m g, the foot stays loaded with at least this vertical force at the support's nodes and
        midpoints, but for the stance's last interval (where it unloads for takeoff) and the landing's
        first (where it loads): a foot all but unloaded in a countermovement lifts under an actuation
        delay (docs/optimal.md).
    landing_grf : m g, the ceiling the landing plans its vertical ground force under, at every point
        where the limits hold (None: ``(1 - fraction) max_grf``, as in the stance). Below the checks'
        ``max_grf`` it leaves a perturbed landing room under the limit (a landing that plans a lower
        peak needs a longer landing phase: :attr:`Problem.durations`); above it is refused.
    """

    fraction: float = 0.02
    length: float = 0.002
    zmp: float = 0.005
    angle: float = 0.01
    friction: float | None = None
    support: float = 0.0
    landing_grf: float | None = None

    def __post_init__(self):
        for name in ("fraction", "length", "zmp", "angle", "support"):
            value, top = getattr(self, name), 1.0 if name == "support" else 0.5
            if not (isinstance(value, (int, float)) and math.isfinite(value) and 0 <= value < top):
                raise ValueError(f"{name}: {value!r} must be a number in [0, {top:g})")
        if self.friction is not None and not (isinstance(self.friction, (int, float)) and math.isfinite(self.friction)
                                              and self.friction > 0):
            raise ValueError(f"friction: {self.friction!r} must be None or a positive friction coefficient")
        if self.landing_grf is not None and not (isinstance(self.landing_grf, (int, float))
                                                 and not isinstance(self.landing_grf, bool)
                                                 and math.isfinite(self.landing_grf) and self.landing_grf > 0):
            raise ValueError(f"landing_grf: {self.landing_grf!r} must be None or a positive force, m g")

    def mu(self, limits: CheckLimits) -> float:
        """The friction coefficient the design uses under ``limits``; ValueError if above the checks'."""
        if self.friction is None:
            return limits.mu
        if self.friction > limits.mu:
            raise ValueError(f"friction: {self.friction!r} is above the checks' mu {limits.mu!r}: not a margin")
        return float(self.friction)

    def grf_ceiling(self, limits: CheckLimits) -> float:
        """m g, the landing's planned ceiling on R_y under ``limits``; ValueError if above their max_grf."""
        if self.landing_grf is None:
            return (1.0 - self.fraction) * limits.max_grf
        if self.landing_grf > limits.max_grf:
            raise ValueError(f"landing_grf: {self.landing_grf!r} m g is above the checks' max_grf "
                             f"{limits.max_grf!r}: not a margin")
        return float(self.landing_grf)

    def as_dict(self) -> dict:
        return asdict(self)


#: The margins a feedback controller needs when the robot is perturbed (MuJoCo's campaign,
#: :mod:`biped.mujoco.campaign`): a tenth of every torque, speed and power left for the feedback, the
#: centre of pressure 5 cm inside the foot's ends (half the foot is room for balance), friction of the
#: campaign's most slippery floor, and the foot loaded with half the weight until it pushes off
#: (docs/optimal.md says how each margin was chosen and what the campaign makes of them).
ROBUST = Margins(fraction=0.1, zmp=0.05, friction=0.6, support=0.5)


@dataclass(frozen=True)
class Problem:
    """One optimal-jump problem.

    objective : "travel" (the farthest jump) or "effort" (the least effort for ``travel`` m).
    travel : m, the landing distance of the "effort" problem (None for "travel").
    nodes : intervals per phase (stance, flight, landing).
    grading : per phase, the last interval's length over the first's (geometric in between): below 1
        the mesh is finer at the phase's end (the stance's takeoff), above 1 at its start (the
        landing's touchdown), where the forces change fastest.
    limits : CheckLimits (the checks' thresholds; ``max_grf`` bounds R_y in the stance and landing).
    margins : Margins kept inside ``limits`` at the collocation points.
    check_points : fractions of each interval, besides the node and the midpoint, where the checks'
        quantities (the torques and ground force by inverse dynamics of the interpolated motion, as the
        checks compute them) are held within the limits too, in flight.
    support_points : the same in the stance and landing, where the friction and ZMP ratios change fast
        wherever R_y is small.
    linear_torque : the torques linear over each interval (the midpoint's the mean of the nodes'):
        free midpoint torques can alternate between node and midpoint, meeting the equations at the
        collocation points and breaking them between (docs/optimal.md).
    flight_force : m g, at the check points of the flight the ground force and foot moment that the
        interpolated motion needs (inverse dynamics; zero for a motion that obeys the flight's equations)
        are held within this: the resampled flight obeys its equations between the collocation points.
    contact_points : more check points in the stance's last interval (and, mirrored, the landing's
        first), where R and M_z reach zero and the friction and ZMP ratios are sensitive.
    rest_offset : m, the jump starts and the landing ends at rest, static, with the CoM within this of
        the foot centre (None: the start at rest anywhere over the foot, with the ZMP margin). A jump
        that maximises travel otherwise starts with its CoM over the toe and ends with it over the heel,
        at the ZMP margin from the foot's ends, where no robot stands (docs/optimal.md).
    rest_torso : rad, the torso within this of upright (phi3 = pi/2) where the jump starts and where the
        landing ends (None: anywhere its hip's range lets it; a robot whose hip extends to -pi/2, the H1's,
        then ends its landing with the torso lying back).
    torso_range : rad, the torso within this of upright at every node and midpoint of every phase (None:
        anywhere its hip's range lets it; the H1's farthest jumps swing it back past horizontal in the
        landing, ``rest_torso`` or not).
    sole_hull : in flight the sole's height, flat (phi0 = 0), is a quartic in time over each interval; held
        >= 0 throughout it by its Bernstein coefficients (the quartic lies within their hull:
        :func:`~biped.analysis.collocation.transcription.sole_bernstein`), not only at the collocation and
        check points, where a foot grazing the ground before touchdown can dip below it between them; and
        the foot's height and rate continuous at takeoff scaled by 1e3 as at the touchdown, so that the
        flight starts on the ground to 1e-11 m (False: at the points only, the takeoff held to 1e-8).
    durations : ((min, max) s) per phase.
    tol : IPOPT's tolerance; max_iter its iteration limit.
    """

    objective: str = "travel"
    travel: float | None = None
    nodes: tuple = (16, 12, 18)
    grading: tuple = (0.4, 1.0, 4.0)
    limits: CheckLimits = PAPER_SCALE
    margins: Margins = field(default_factory=Margins)
    check_points: tuple = (0.25, 0.75)
    support_points: tuple = (0.125, 0.25, 0.375, 0.625, 0.75, 0.875)
    linear_torque: bool = True
    flight_force: float = 0.02
    contact_points: tuple = (0.875, 0.95, 0.99)
    rest_offset: float | None = None
    rest_torso: float | None = None
    torso_range: float | None = None
    sole_hull: bool = False
    durations: tuple = ((0.1, 0.5), (0.1, 1.0), (0.3, 1.5))
    tol: float = 1e-6
    max_iter: int = 1500

    def __post_init__(self):
        if self.objective not in ("travel", "effort"):
            raise ValueError(f"objective: {self.objective!r} is not 'travel' or 'effort'")
        if self.objective == "effort" and not (isinstance(self.travel, (int, float)) and self.travel > 0):
            raise ValueError(f"travel: {self.travel!r} must be a positive distance (m) for objective 'effort'")
        if len(self.nodes) != 3 or any(not isinstance(n, int) or n < 2 for n in self.nodes):
            raise ValueError(f"nodes: {self.nodes!r} must be three integers >= 2")
        if len(self.grading) != 3 or any(not (isinstance(g, (int, float)) and 0.05 <= g <= 20) for g in self.grading):
            raise ValueError(f"grading: {self.grading!r} must be three ratios in [0.05, 20]")
        if not isinstance(self.limits, CheckLimits):
            raise TypeError(f"limits: {self.limits!r} is not a CheckLimits")
        if not isinstance(self.margins, Margins):
            raise TypeError(f"margins: {self.margins!r} is not a Margins")
        for name in ("check_points", "support_points"):
            if any(not (0 < x < 1) or x == 0.5 for x in getattr(self, name)):
                raise ValueError(f"{name}: {getattr(self, name)!r} must be fractions in (0, 1) other than 0.5")
        if any(not (0 < x < 1) for x in self.contact_points):
            raise ValueError(f"contact_points: {self.contact_points!r} must be fractions in (0, 1)")
        if not (isinstance(self.flight_force, (int, float)) and self.flight_force > 0):
            raise ValueError(f"flight_force: {self.flight_force!r} must be a positive force (m g)")
        if self.rest_offset is not None and not (isinstance(self.rest_offset, (int, float))
                                                 and math.isfinite(self.rest_offset) and self.rest_offset >= 0):
            raise ValueError(f"rest_offset: {self.rest_offset!r} must be None or a distance >= 0, m")
        if self.rest_torso is not None and not (isinstance(self.rest_torso, (int, float))
                                                and math.isfinite(self.rest_torso) and 0 <= self.rest_torso < math.pi / 2):
            raise ValueError(f"rest_torso: {self.rest_torso!r} must be None or an angle in [0, pi/2), rad")
        if self.torso_range is not None and not (isinstance(self.torso_range, (int, float))
                                                 and math.isfinite(self.torso_range) and 0 < self.torso_range < math.pi):
            raise ValueError(f"torso_range: {self.torso_range!r} must be None or an angle in (0, pi), rad")
        if not isinstance(self.sole_hull, bool):
            raise TypeError(f"sole_hull: {self.sole_hull!r} is not a bool")
        if len(self.durations) != 3 or any(not (0 < lo < hi) for lo, hi in self.durations):
            raise ValueError(f"durations: {self.durations!r} must be three (min, max) with 0 < min < max")
        if not self.tol > 0 or not (isinstance(self.max_iter, int) and self.max_iter > 0):
            raise ValueError("tol and max_iter must be positive")

    def widths(self, phase: int) -> np.ndarray:
        """The intervals' lengths of phase ``phase`` as fractions of its duration (they sum to 1)."""
        n = self.nodes[phase]
        w = self.grading[phase] ** (np.arange(n) / max(n - 1, 1))
        return w / w.sum()

    def as_dict(self) -> dict:
        return {"objective": self.objective, "travel": self.travel, "nodes": list(self.nodes),
                "grading": list(self.grading), "limits": self.limits.as_dict(), "margins": self.margins.as_dict(),
                "check_points": list(self.check_points),
                "support_points": list(self.support_points), "linear_torque": self.linear_torque,
                "flight_force": self.flight_force, "contact_points": list(self.contact_points),
                "rest_offset": self.rest_offset, "durations": [list(d) for d in self.durations],
                "tol": self.tol, "max_iter": self.max_iter,
                **({} if self.rest_torso is None else {"rest_torso": self.rest_torso}),
                **({} if self.torso_range is None else {"torso_range": self.torso_range}),
                **({"sole_hull": True} if self.sole_hull else {})}

