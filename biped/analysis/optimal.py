"""The optimal jump: multi-phase direct collocation of the same planar model (issue 18).

The paper's method searches one family of motions (a CoM profile, zero angular momentum, planned gap
polynomials). This module asks how far the best torque history would take the same robot within the
same limits: the bound the family is measured against.

**Equations of motion.** Lagrange's equations of the free chain, derived in SymPy
(:func:`biped.model.equations.lagrange_system`, printed by :mod:`biped.model.codegen` into
``lagrange`` of :mod:`biped.model.generated.batched`), in s = (x0, y0, phi0, phi1, phi2, phi3) (m, rad):

    M(s) s_dd = Q - h(s, s_d),   Q = (R_x, R_y, M_z - tau1, tau1 - tau2, tau2 - tau3, tau3)

with joint torques tau (N m; ankle, knee, hip; link below on link above, CCW) and the ground's force R
(N) and moment M_z (N m) about the foot centre (the centre of pressure is at M_z / R_y from it). The
same code object is evaluated on CasADi's symbols (its ``sin``/``cos`` swapped in), so the collocation,
the re-integration and the property tests use one definition.

**Phases** (durations T_s, T_f, T_l are decision variables, N nodes each, h = T / N):

1. stance: the foot flat and fixed at the origin (eqs. 1-3; its coordinates are constants); the robot
   starts at rest with its CoM over the foot (it could stand there); at takeoff the ground force is
   zero (R and M_z = 0: the foot unloads, no force step);
2. flight: R = M_z = 0; the foot flat **by construction** (phi0 = 0, eq. 3, as in the paper's flight):
   phi0 = phi0' = 0 at takeoff and phi0'' = 0 at every node and midpoint, so the quadratic acceleration
   keeps phi0 = 0 throughout, and the ankle torque is whatever the foot's equation needs (bounded by
   the ankle's limit); the foot's vertical acceleration is >= 0 at lift-off and touchdown;
3. touchdown: the foot flat, on the ground and **at rest** (velocity zero: no impact, as the
   landing-aware jumps of :mod:`biped.engine.landing`), at x0 = x_L, the travel;
4. landing: the foot fixed at x_L (constants), to rest: s_d = s_dd = 0 at the end (static).

**Transcription.** Nodes carry the state (s, s_d), the acceleration s_dd, the torques and (in support)
R and M_z; each interval's midpoint carries s_dd (and R, M_z). The acceleration is quadratic through node,
midpoint and next node, and the state follows by exact integration (Simpson's weights):

    s_d(h) = s_d0 + h (a0 + 4 am + a1) / 6,   s(h) = s0 + h s_d0 + h^2 (a0 + 2 am) / 6

The torques are linear over each interval (:attr:`Problem.linear_torque`); the mesh is graded per phase
(:attr:`Problem.grading`: fine at takeoff and after touchdown). Lagrange's equations hold at every node
and midpoint.

**Constraints** (the checks of :mod:`biped.analysis.checks`, with :data:`H1`): R_y >= 0,
|R_x| <= mu R_y, |M_z| <= (l0/2) R_y (ZMP within the foot), R_y <= ``max_grf`` m g; |tau_j| <= tau_max,
|omega_j| <= omega_max, |tau_j omega_j| <= P_max; knee flexion phi2 - phi1 and hip flexion phi2 - phi3
within their ranges; every drawn point (foot ends, ankle, knee, hip, head) at y >= 0. They hold at every
node and midpoint with the design margins of :class:`Margins`, and between them: at more points per
interval (:attr:`Problem.check_points`, ``support_points``, ``contact_points``) on the inverse dynamics of
the interpolated motion, which is what the checks compute on the resampled optimum; in flight that motion
must also need no ground force (within :attr:`Problem.flight_force`).

**Problems.** ``"travel"``: maximize x_L (with a small effort term, :data:`EFFORT_WEIGHT`, that makes
the optimum unique where travel does not fix it); ``"effort"``: minimize the integral of
sum (tau_j / tau_max_j)^2 dt (s) for a given x_L.

The solver is CasADi's IPOPT (measurements and choice: docs/optimal.md). A solve that does not converge
is returned with ``converged`` False and :func:`require_converged` raises on it.
"""

from __future__ import annotations

import math
import time
import types
from dataclasses import asdict, dataclass, field, replace

import numpy as np

from ..engine.rk4 import integrate
from ..engine.trajectory import FLIGHT, LANDING, STANCE, Trajectory
from ..model.gap import GapPolynomials
from ..model.generated import batched
from ..model.kinematics import body_accelerations, body_coordinates, body_velocities
from ..model.parameters import Parameters
from .limits import CheckLimits, preset
from .inverse_dynamics import JOINTS, joint_loads

PHASES = ("stance", "flight", "landing")
PHASE_CODES = (STANCE, FLIGHT, LANDING)
#: indices in q (MODEL.md's order) of the generalised coordinates s = (x0, y0, phi0, phi1, phi2, phi3)
S_INDEX = (0, 1, 2, 5, 8, 11)

#: weight of the effort term in the "travel" problem (objective -x_L + w * effort; effort in s)
EFFORT_WEIGHT = 1e-3


class NotConvergedError(RuntimeError):
    """The collocation's solver stopped without an optimum (its status is in the message)."""


# -- limits: issue 17's h1 preset ---------------------------------------------------------------------
#: The h1 preset of :mod:`biped.analysis.limits` (torques 80/600/400 N m, speeds 9/14/23 rad/s, powers
#: 180/2100/2300 W, knee flexion 0..2.05 rad, hip flexion -pi/6..2.5 rad, the vertical ground force at
#: most ``max_grf`` = 3.5 m g over ``grf_window`` = 5 ms). One definition: the preset's.
H1 = preset("h1")


#: Wide limits for a first stage (:func:`solve_staged`): the robot's geometry only (no actuator limit
#: to speak of, joints anywhere short of folding through themselves, forces to 20 m g).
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
    zmp : m, the ZMP is kept ``zmp`` inside the foot's ends (2 mm left it by 0.3 mm between points
        of a 32 ms stance interval).
    angle : rad, the knee and hip flexion are kept ``angle`` inside their ranges.
    friction : the friction coefficient the design may use (None: the limits' ``mu``); the cone is then
        |R_x| <= (1 - fraction) friction R_y. Lower than the checks' mu, it plans for a floor more
        slippery than the one the checks assume (:data:`ROBUST`: the campaign's lowest, 0.6).
    support : m g, the foot stays loaded with at least this vertical force at the support's nodes and
        midpoints, but for the stance's last interval (where it unloads for takeoff) and the landing's
        first (where it loads): a stance that all but lifts its foot in a countermovement (0.05 m g for
        0.1 s) lifted it in MuJoCo under a 1-2 ms actuation delay.
    """

    fraction: float = 0.02
    length: float = 0.002
    zmp: float = 0.005
    angle: float = 0.01
    friction: float | None = None
    support: float = 0.0

    def __post_init__(self):
        for name in ("fraction", "length", "zmp", "angle", "support"):
            value, top = getattr(self, name), 1.0 if name == "support" else 0.5
            if not (isinstance(value, (int, float)) and math.isfinite(value) and 0 <= value < top):
                raise ValueError(f"{name}: {value!r} must be a number in [0, {top:g})")
        if self.friction is not None and not (isinstance(self.friction, (int, float)) and math.isfinite(self.friction)
                                              and self.friction > 0):
            raise ValueError(f"friction: {self.friction!r} must be None or a positive friction coefficient")

    def mu(self, limits: CheckLimits) -> float:
        """The friction coefficient the design uses under ``limits``; ValueError if above the checks'."""
        if self.friction is None:
            return limits.mu
        if self.friction > limits.mu:
            raise ValueError(f"friction: {self.friction!r} is above the checks' mu {limits.mu!r}: not a margin")
        return float(self.friction)

    def as_dict(self) -> dict:
        return asdict(self)


#: The margins a feedback controller needs when the robot is perturbed (MuJoCo's campaign,
#: :mod:`biped.mujoco.campaign`): a tenth of every torque, speed and power left for the feedback, the
#: centre of pressure 5 cm inside the foot's ends (half the foot is room for balance), friction of the
#: campaign's most slippery floor, and the foot loaded with half the weight until it pushes off. With the
#: default margins MuJoCo's perturbed stance tipped on the foot's edge, slipped, or lifted the foot in a
#: countermovement; with these and the closed loop of :mod:`biped.mujoco.closed_loop` the farthest jump's
#: campaign stands (docs/optimal.md says how each margin was chosen).
ROBUST = Margins(fraction=0.1, zmp=0.05, friction=0.6, support=0.5)


# -- the equations of motion, from the derivation --------------------------------------------------
def _lagrange_with(sin, cos):
    """``batched.lagrange`` (generated from :func:`biped.model.equations.lagrange_system`) with its
    ``sin`` and ``cos`` taken from the given functions (CasADi's, for symbols)."""
    f = batched.lagrange
    return types.FunctionType(f.__code__, {**f.__globals__, "sin": sin, "cos": cos}, f.__name__)


def mass_matrix_and_bias(s, s_d, params: Parameters):
    """M(s) (6, 6) and b = -h(s, s_d) (6,) of Lagrange's equations M s_dd = Q + b (NumPy floats)."""
    out = batched.lagrange(list(map(float, s)), list(map(float, s_d)), params.model_constants)
    values = np.array([float(v) for v in out])
    return values[:36].reshape(6, 6), values[36:]


def generalised_force(torque, force):
    """Q (6,) from joint torques (ankle, knee, hip; N m) and the ground's (R_x, R_y, M_z) (N, N, N m)."""
    t1, t2, t3 = torque
    rx, ry, mz = force
    return [rx, ry, mz - t1, t1 - t2, t2 - t3, t3]


def accelerations(s, s_d, torque, params: Parameters, support: bool, foot_flat: bool = True):
    """s_dd (6,) and the ground's (R_x, R_y, M_z) for given torques (forward dynamics, NumPy).

    Support (foot fixed): the foot's accelerations are zero, rows 3-5 give the joint angles' and rows
    0-2 the ground's force and moment. Flight with ``foot_flat`` (the collocation's flight, eq. 3): the
    foot held flat, phi0'' = 0, and the ankle torque is not the given one but what the foot's equation
    needs (:func:`flat_foot_flight`); without it, M s_dd = Q(tau, 0) + b over all six coordinates
    (the light foot then turns fast under any ankle-torque error: a stiff mode).
    """
    if not support and foot_flat:
        return flat_foot_flight(s, s_d, torque, params)[0], np.zeros(3)
    M, b = mass_matrix_and_bias(s, s_d, params)
    if not support:
        return np.linalg.solve(M, np.array(generalised_force(torque, (0.0, 0.0, 0.0))) + b), np.zeros(3)
    Q = np.array(generalised_force(torque, (0.0, 0.0, 0.0)))
    a = np.zeros(6)
    a[3:] = np.linalg.solve(M[3:, 3:], Q[3:] + b[3:])
    rest = M[:3] @ a - b[:3]  # = (R_x, R_y, M_z - tau1)
    return a, np.array([rest[0], rest[1], rest[2] + torque[0]])


def flat_foot_flight(s, s_d, torque, params: Parameters):
    """Flight with the foot held flat (phi0'' = 0, R = M_z = 0): the five free accelerations
    (x0, y0, phi1, phi2, phi3) and the ankle torque tau1 (N m) that holds the foot, from Lagrange's six
    equations M s_dd = Q + b with the knee and hip torques given (``torque[0]`` is not used).
    Returns s_dd (6,, phi0'' = 0) and tau1."""
    M, b = mass_matrix_and_bias(s, s_d, params)
    rhs = np.array(generalised_force((0.0, torque[1], torque[2]), (0.0, 0.0, 0.0))) + b
    free = [0, 1, 3, 4, 5]
    A = np.column_stack([M[:, free], -np.array([0.0, 0.0, -1.0, 1.0, 0.0, 0.0])])  # Q's dependence on tau1
    z = np.linalg.solve(A, rhs)
    a = np.zeros(6)
    a[free] = z[:5]
    return a, float(z[5])


# -- problem, guess, solution ------------------------------------------------------------------------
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
        with free midpoint torques IPOPT found flights whose torques alternate between node and
        midpoint (hip +-392 N m), which meet the equations at the collocation points and break them
        between (0.74 kN of unbalanced force in the resampled flight; docs/optimal.md).
    flight_force : m g, at the check points of the flight the ground force and foot moment that the
        interpolated motion needs (inverse dynamics; zero for a motion that obeys the flight's equations)
        are held within this: the resampled flight obeys its equations between the collocation points.
    contact_points : more check points in the stance's last interval (and, mirrored, the landing's
        first), where R and M_z reach zero and the friction and ZMP ratios are sensitive.
    rest_offset : m, the jump starts and the landing ends at rest, static, with the CoM within this of
        the foot centre (None: the start at rest anywhere over the foot, with the ZMP margin). A jump
        that maximises travel otherwise starts with its CoM over the toe and ends with it over the heel,
        5 mm from the foot's ends, where no robot stands: in MuJoCo the perturbed stance tipped on its
        toe, and the landing's final posture could not be held (docs/optimal.md).
    durations : ((min, max) s) per phase.
    tol : IPOPT's tolerance; max_iter its iteration limit.
    """

    objective: str = "travel"
    travel: float | None = None
    nodes: tuple = (16, 12, 18)
    grading: tuple = (0.4, 1.0, 4.0)
    limits: CheckLimits = H1
    margins: Margins = field(default_factory=Margins)
    check_points: tuple = (0.25, 0.75)
    support_points: tuple = (0.125, 0.25, 0.375, 0.625, 0.75, 0.875)
    linear_torque: bool = True
    flight_force: float = 0.02
    contact_points: tuple = (0.875, 0.95, 0.99)
    rest_offset: float | None = None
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
                "tol": self.tol, "max_iter": self.max_iter}


@dataclass(frozen=True, eq=False)
class Guess:
    """A warm start: dense samples of a motion with its phases.

    t : (n,) s; s, s_d, s_dd : (n, 6) generalised coordinates, rates, accelerations;
    torque : (n, 3) N m; force : (n, 3) ground (R_x, R_y, M_z), N and N m; phase : (n,) 0/1/2.
    A jump without a landing phase gets one that holds its touchdown posture for ``hold`` s.
    """

    t: np.ndarray
    s: np.ndarray
    s_d: np.ndarray
    s_dd: np.ndarray
    torque: np.ndarray
    force: np.ndarray
    phase: np.ndarray
    label: str = ""

    def durations(self) -> tuple:
        out = []
        for code in PHASE_CODES:
            idx = np.flatnonzero(self.phase == code)
            start = idx[0] - 1 if code != STANCE and idx[0] > 0 else idx[0]
            out.append(float(self.t[idx[-1]] - self.t[start]))
        return tuple(out)

    def at(self, code: int, fractions) -> dict:
        """The guess's values at the given fractions (0..1) of phase ``code``'s duration."""
        idx = np.flatnonzero(self.phase == code)
        if code != STANCE and idx[0] > 0:
            idx = np.concatenate([[idx[0] - 1], idx])
        t = self.t[idx]
        query = t[0] + np.asarray(fractions) * (t[-1] - t[0])
        pick = lambda a: np.stack([np.interp(query, t, a[idx, j]) for j in range(a.shape[1])], axis=1)  # noqa: E731
        return {"s": pick(self.s), "s_d": pick(self.s_d), "s_dd": pick(self.s_dd), "torque": pick(self.torque),
                "force": pick(self.force)}


def guess_from_trajectory(trajectory: Trajectory, hold: float = 0.6, label: str = "") -> Guess:
    """A :class:`Guess` from any jump of this project (the landing-aware runs, or issue 17's safe jump):
    its samples, its Newton-Euler torques and ground force (:mod:`biped.analysis.inverse_dynamics`) and
    the moment of R about the foot centre. Without a landing phase, the touchdown posture is held
    ``hold`` s."""
    r = trajectory
    loads = joint_loads(r)
    s, s_d, s_dd = r.q[:, S_INDEX], r.qd[:, S_INDEX], r.qdd[:, S_INDEX]
    moment = np.zeros(len(r.t))
    moment[r.zmp_mask] = r.zmp * loads.grf[r.zmp_mask, 1]
    force = np.column_stack([loads.grf, moment])
    t, phase, torque = np.asarray(r.t), np.asarray(r.phase), loads.torque
    if not np.any(phase == LANDING):
        n = 10
        extra = t[-1] + hold * np.arange(1, n + 1) / n
        weight = r.params.total_mass * r.params.g
        t = np.concatenate([t, extra])
        s = np.vstack([s, np.repeat(s[-1:], n, 0)])
        s_d = np.vstack([s_d, np.zeros((n, 6))])
        s_dd = np.vstack([s_dd, np.zeros((n, 6))])
        torque = np.vstack([torque, np.repeat(torque[-1:], n, 0)])
        force = np.vstack([force, np.repeat([[0.0, weight, 0.0]], n, 0)])
        phase = np.concatenate([phase, np.full(n, LANDING, dtype=phase.dtype)])
    return Guess(t=t, s=s, s_d=s_d, s_dd=s_dd, torque=torque, force=force, phase=phase, label=label)


ARRAYS = ("t", "phase", "s", "s_d", "s_dd", "s_dd_mid", "torque", "torque_mid", "force", "force_mid")


@dataclass(frozen=True, eq=False)
class Solution:
    """The collocation's answer at its nodes and interval midpoints.

    durations : (Ts, Tf, Tl) s.  t : (n,) node times, s.  phase : (n,) 0/1/2; each phase's nodes, so a
    junction's time appears twice (state and torque equal, the accelerations differ).
    s, s_d, s_dd : (n, 6) m, rad and rates.  torque : (n, 3) N m.  force : (n, 3) (R_x, R_y, M_z), N, N m.
    s_dd_mid, torque_mid, force_mid : the same at the midpoint of the interval that starts at each node
    (zero after a phase's last node, which starts none).  travel : m, x_L.  effort : s (the integral of
    sum (tau/tau_max)^2).  solver : name, version, converged, status, iterations, objective, seconds.
    """

    durations: tuple
    t: np.ndarray
    phase: np.ndarray
    s: np.ndarray
    s_d: np.ndarray
    s_dd: np.ndarray
    s_dd_mid: np.ndarray
    torque: np.ndarray
    torque_mid: np.ndarray
    force: np.ndarray
    force_mid: np.ndarray
    travel: float
    effort: float
    solver: dict

    @property
    def converged(self) -> bool:
        return bool(self.solver["converged"])

    def as_dict(self) -> dict:
        return {"durations": list(self.durations), **{k: getattr(self, k).tolist() for k in ARRAYS},
                "travel": self.travel, "effort": self.effort, "solver": dict(self.solver)}

    @classmethod
    def from_dict(cls, d: dict) -> "Solution":
        arrays = {k: np.asarray(d[k], dtype=float) for k in ARRAYS}
        arrays["phase"] = arrays["phase"].astype(np.int8)
        return cls(durations=tuple(d["durations"]), travel=float(d["travel"]), effort=float(d["effort"]),
                   solver=dict(d["solver"]), **arrays)


def require_converged(solution: Solution) -> Solution:
    """``solution`` if its solver converged; otherwise :class:`NotConvergedError` (never drawn as a result)."""
    if not solution.converged:
        raise NotConvergedError(f"the collocation did not converge: {solution.solver.get('status')} "
                                f"after {solution.solver.get('iterations')} iterations")
    return solution


# -- the transcription -------------------------------------------------------------------------------
def _joint_rates(v):
    return [v[3] - v[2], v[4] - v[3], v[5] - v[4]]


def _flexion(s):
    return [s[4] - s[3], s[4] - s[5]]  # knee phi2 - phi1, hip phi2 - phi3


def _point_heights(s, params: Parameters, sin):
    """Heights (m) of the foot ends, ankle, knee, hip and head for s (phi0 = 0 is a constraint)."""
    l0, l1, l2, l3 = params.lengths
    y0, p0, p1, p2, p3 = s[1], s[2], s[3], s[4], s[5]
    knee = y0 + l1 * sin(p1)
    hip = knee + l2 * sin(p2)
    return [y0 + l0 / 2 * sin(p0), y0 - l0 / 2 * sin(p0), y0, knee, hip, hip + l3 * sin(p3)]


def _com_x(s, params: Parameters, cos):
    l0, l1, l2, l3 = params.lengths
    m0, m1, m2, m3 = params.masses
    x0, p1, p2, p3 = s[0], s[3], s[4], s[5]
    x1 = x0 + l1 / 2 * cos(p1)
    x2 = x1 + l1 / 2 * cos(p1) + l2 / 2 * cos(p2)
    x3 = x2 + l2 / 2 * cos(p2) + l3 / 2 * cos(p3)
    return (m0 * x0 + m1 * x1 + m2 * x2 + m3 * x3) / params.total_mass


def _velocity_weights(x, a0, am, a1):
    """(v(x h) - v0) / h for the quadratic acceleration through a0, am, a1 at 0, h/2, h (x in [0, 1])."""
    c0, c1, c2 = a0, -3 * a0 + 4 * am - a1, 2 * a0 - 4 * am + 2 * a1
    return c0 * x + c1 * x ** 2 / 2 + c2 * x ** 3 / 3


def _quadratic(x, a0, am, a1):
    """The quadratic through a0, am, a1 at 0, 1/2, 1, at x."""
    return a0 * (2 * x - 1) * (x - 1) + am * 4 * x * (1 - x) + a1 * x * (2 * x - 1)


def _position_weights(x, a0, am, a1):
    """(s(x h) - s0 - x h v0) / h^2 for the same acceleration: at x = 1, (a0 + 2 am) / 6 (Simpson's)."""
    c0, c1, c2 = a0, -3 * a0 + 4 * am - a1, 2 * a0 - 4 * am + 2 * a1
    return c0 * x ** 2 / 2 + c1 * x ** 3 / 6 + c2 * x ** 4 / 12


def solve(params: Parameters, problem: Problem, guess: Guess, *, verbose: bool = False) -> Solution:
    """Solve ``problem`` for the robot ``params`` from ``guess`` (CasADi, IPOPT); see the module docstring.

    Returns the :class:`Solution` whether or not IPOPT converged (``solution.converged``).
    """
    import casadi as ca

    if not isinstance(params, Parameters):
        raise TypeError(f"params: {params!r} is not a Parameters")
    if not isinstance(problem, Problem):
        raise TypeError(f"problem: {problem!r} is not a Problem")
    if not isinstance(guess, Guess):
        raise TypeError(f"guess: {guess!r} is not a Guess")
    lim, margin = problem.limits, problem.margins
    keep = 1.0 - margin.fraction
    mu = margin.mu(lim)  # the design friction coefficient
    weight = params.total_mass * params.g
    tau_max = np.array([getattr(lim, f"{j}_torque") for j in JOINTS])
    speed_max = keep * np.array([getattr(lim, f"{j}_speed") for j in JOINTS])
    power_max = keep * np.array([getattr(lim, f"{j}_power") for j in JOINTS])
    knee_range = (lim.knee_min + margin.angle, lim.knee_max - margin.angle)
    hip_range = (lim.hip_min + margin.angle, lim.hip_max - margin.angle)
    half_foot = params.l0 / 2 - margin.zmp
    if problem.rest_offset is not None and problem.rest_offset > half_foot:
        raise ValueError(f"rest_offset: {problem.rest_offset!r} m is not inside the foot's {half_foot:g} m "
                         "(half its length less the ZMP margin)")
    lagrange = _lagrange_with(ca.sin, ca.cos)
    constants = params.model_constants

    sx, vx, ax = ca.SX.sym("s", 6), ca.SX.sym("v", 6), ca.SX.sym("a", 6)
    ux, fx = ca.SX.sym("u", 3), ca.SX.sym("f", 3)
    out = lagrange([sx[i] for i in range(6)], [vx[i] for i in range(6)], constants)
    M = ca.reshape(ca.vertcat(*out[:36]), 6, 6).T
    b = ca.vertcat(*out[36:])
    Q = ca.vertcat(*generalised_force([ux[i] * tau_max[i] for i in range(3)],
                                      [fx[0] * weight, fx[1] * weight, fx[2] * weight]))
    residual = ca.Function("residual", [sx, vx, ax, ux, fx], [M @ ax - b - Q])
    # inverse dynamics of a motion, as the checks compute it (Newton-Euler from the torso down, the
    # ground's force from the whole body's momentum): Q = M s_dd - b read back as torques and (R, M_z)
    qx = M @ ax - b
    t3 = qx[5]
    t2 = qx[4] + t3
    t1 = qx[3] + t2
    inverse = ca.Function("inverse", [sx, vx, ax], [ca.vertcat(t1, t2, t3) / tau_max,
                                                     ca.vertcat(qx[0], qx[1], qx[2] + t1) / weight])

    opti = ca.Opti()
    T = [opti.variable() for _ in PHASES]
    travel = opti.variable()

    def limits_at(support, s, v, u, f):
        """The checks' limits (with the margins) at one point: torques u (in tau_max), ground force f
        (in m g), speeds, powers, joint ranges, heights."""
        opti.subject_to(opti.bounded(-keep, u, keep))
        rate = _joint_rates(v)
        for j in range(3):
            opti.subject_to(opti.bounded(-speed_max[j], rate[j], speed_max[j]))
            opti.subject_to(opti.bounded(-power_max[j], u[j] * tau_max[j] * rate[j], power_max[j]))
        knee, hip = _flexion(s)
        opti.subject_to(opti.bounded(knee_range[0], knee, knee_range[1]))
        opti.subject_to(opti.bounded(hip_range[0], hip, hip_range[1]))
        for i, y in enumerate(_point_heights(s, params, ca.sin)):
            opti.subject_to(y >= (0.0 if i < 3 else margin.length))  # the foot's points reach the ground
        if support:
            opti.subject_to(f[1] >= 0)
            opti.subject_to(opti.bounded(-keep * mu * f[1], f[0], keep * mu * f[1]))
            opti.subject_to(opti.bounded(-half_foot * f[1], f[2], half_foot * f[1]))
            opti.subject_to(f[1] <= keep * lim.max_grf)

    def path(name, support, s, v, a, u, f):
        """The dynamics and every path constraint at one collocation point (a node or a midpoint)."""
        opti.subject_to(residual(s, v, a, u, f) == 0)
        limits_at(support, s, v, u, f)
        # the foot: its accelerations zero where it is fixed (support), its angle's in flight (flat, eq. 3:
        # with phi0 = phi0' = 0 at takeoff and phi0'' = 0 at every node and midpoint, the quadratic
        # acceleration keeps phi0 = 0 throughout; the ankle torque is then what the foot's equation needs);
        # its positions and rates follow from the phase's first node by the collocation (set once only:
        # equalities at every node would be redundant, and IPOPT counts degrees of freedom)
        if not support:  # (in support the foot's coordinates are constants)
            opti.subject_to(a[2] == 0)

    def check_point(support, s, v, a):
        """The limits at a point between the collocation points, on the inverse dynamics of the
        interpolated motion (what :func:`biped.analysis.checks.check_jump` sees when resampled); in
        flight the ground force that motion would need (zero where it obeys the flight's equations)
        within ``flight_force`` m g (and the foot's moment within ``flight_force`` m g m)."""
        u, f = inverse(s, v, a)
        limits_at(support, s, v, u, f)
        if not support:
            opti.subject_to(opti.bounded(-problem.flight_force, f, problem.flight_force))

    nodes = []
    effort = 0
    previous = None
    for p, (name, n) in enumerate(zip(PHASES, problem.nodes)):
        code = PHASE_CODES[p]
        support = name != "flight"
        U, Um = opti.variable(3, n + 1), opti.variable(3, n)
        if support:  # the foot fixed and flat: its coordinates are constants (the origin, or x_L on the ground)
            foot = ca.vertcat(0, 0, 0) if name == "stance" else ca.vertcat(travel, 0, 0)
            Sj, Vj, Aj, Amj = (opti.variable(3, n + 1), opti.variable(3, n + 1), opti.variable(3, n + 1),
                               opti.variable(3, n))
            S = ca.vertcat(ca.repmat(foot, 1, n + 1), Sj)
            V, A = ca.vertcat(ca.MX.zeros(3, n + 1), Vj), ca.vertcat(ca.MX.zeros(3, n + 1), Aj)
            Am = ca.vertcat(ca.MX.zeros(3, n), Amj)
            free = slice(3, 6)
        else:
            Sj, Vj, Aj, Amj = S, V, A, Am = (opti.variable(6, n + 1), opti.variable(6, n + 1),
                                              opti.variable(6, n + 1), opti.variable(6, n))
            free = slice(0, 6)
        F = opti.variable(3, n + 1) if support else ca.DM.zeros(3, n + 1)
        Fm = opti.variable(3, n) if support else ca.DM.zeros(3, n)
        widths = problem.widths(p)
        edges = np.concatenate([[0.0], np.cumsum(widths)])
        edges[-1] = 1.0
        lo, hi = problem.durations[p]
        opti.subject_to(opti.bounded(lo, T[p], hi))
        g = guess.at(code, edges)
        gm = guess.at(code, edges[:-1] + widths / 2)
        opti.set_initial(T[p], float(np.clip(guess.durations()[p], lo, hi)))
        opti.set_initial(Sj, g["s"][:, free].T)
        opti.set_initial(Vj, g["s_d"][:, free].T)
        opti.set_initial(Aj, g["s_dd"][:, free].T)
        opti.set_initial(Amj, gm["s_dd"][:, free].T)
        opti.set_initial(U, np.clip(g["torque"] / tau_max, -1, 1).T)
        opti.set_initial(Um, np.clip(gm["torque"] / tau_max, -1, 1).T)
        if support:
            for var, values in ((F, g["force"]), (Fm, gm["force"])):
                f0 = values / weight
                f0[:, 1] = np.maximum(f0[:, 1], 0.0)
                opti.set_initial(var, f0.T)
        if previous is not None:  # the junction: state and torques continuous
            Sp, Vp, Up = previous
            # (the landing's foot is the flight's end by the touchdown conditions below)
            opti.subject_to(S[free, 0] == Sp[free, -1])
            opti.subject_to(V[free, 0] == Vp[free, -1])
            opti.subject_to(U[:, 0] == Up[:, -1])
        for k in range(n):
            h = T[p] * float(widths[k])
            a0, am, a1 = A[:, k], Am[:, k], A[:, k + 1]
            rows = slice(3, 6) if support else slice(0, 6)  # in support the foot is a constant, not a variable
            opti.subject_to(V[rows, k + 1] == V[rows, k] + h * _velocity_weights(1.0, a0, am, a1)[rows])
            opti.subject_to(S[rows, k + 1] == S[rows, k] + h * V[rows, k]
                            + h ** 2 * _position_weights(1.0, a0, am, a1)[rows])
            s_mid = S[:, k] + h / 2 * V[:, k] + h ** 2 * _position_weights(0.5, a0, am, a1)
            v_mid = V[:, k] + h * _velocity_weights(0.5, a0, am, a1)
            path(name, support, s_mid, v_mid, am, Um[:, k], Fm[:, k])
            if problem.linear_torque:  # no node-midpoint chatter (docs/optimal.md)
                opti.subject_to(Um[:, k] == (U[:, k] + U[:, k + 1]) / 2)
            extra = problem.support_points if support else problem.check_points
            if name == "stance" and k == n - 1:
                extra = extra + problem.contact_points
            if name == "landing" and k == 0:
                extra = extra + tuple(1 - x for x in problem.contact_points)
            for x in extra:
                check_point(support, S[:, k] + x * h * V[:, k] + h ** 2 * _position_weights(x, a0, am, a1),
                            V[:, k] + h * _velocity_weights(x, a0, am, a1), _quadratic(x, a0, am, a1))
            effort = effort + h / 6 * (ca.sumsqr(U[:, k]) + 4 * ca.sumsqr(Um[:, k]) + ca.sumsqr(U[:, k + 1]))
        for k in range(n + 1):
            path(name, support, S[:, k], V[:, k], A[:, k], U[:, k], F[:, k])
        if name == "stance":
            opti.subject_to(V[3:, 0] == 0)  # from rest (the foot flat at the origin: constants)
            cx = _com_x(S[:, 0], params, ca.cos)
            stand = half_foot if problem.rest_offset is None else problem.rest_offset
            opti.subject_to(opti.bounded(-stand, cx, stand))  # it stands there
            if problem.rest_offset is not None:  # static: the force is the weight, no step when it starts
                opti.subject_to(A[3:, 0] == 0)
            opti.subject_to(1e3 * F[:, n] == 0)  # the foot unloads at takeoff (scaled: held to 1e-3 of the tolerance)
        if name == "flight":
            # the foot leaves and reaches the ground at rest: y0 ~ y0'' (t - t_c)^2 / 2 there, so y0'' >= 0
            # keeps it above the ground between the points
            opti.subject_to(A[1, 0] >= 0)
            opti.subject_to(A[1, n] >= 0)
            opti.subject_to(1e3 * S[1, n] == 0)  # scaled: the checks allow 1e-9 m below the ground
            opti.subject_to(S[2, n] == 0)  # (phi0'' = 0 keeps phi0 = 0 only to the tolerance)
            opti.subject_to(V[2, n] == 0)  # touchdown: flat (phi0 = 0 throughout) on the ground, at rest
            opti.subject_to(1e3 * V[:2, n] == 0)
            opti.subject_to(S[0, n] == travel)
        if support and margin.support > 0:  # the foot loaded, but where it unloads and loads
            first, last = (0, n - 1) if name == "stance" else (1, n)
            opti.subject_to(F[1, first:last + 1] >= margin.support)
            if last - 1 >= first:
                opti.subject_to(Fm[1, first:last] >= margin.support)
        if name == "landing":
            opti.subject_to(V[3:, n] == 0)  # at rest, static (the foot is at rest throughout)
            opti.subject_to(A[3:, n] == 0)
            if problem.rest_offset is not None:  # standing at the end: the CoM near the foot centre
                cx = _com_x(S[:, n], params, ca.cos) - travel
                opti.subject_to(opti.bounded(-problem.rest_offset, cx, problem.rest_offset))
        nodes.append((S, V, A, Am, U, Um, F, Fm))
        previous = (S, V, U)
    opti.set_initial(travel, float(guess.s[np.flatnonzero(guess.phase == FLIGHT)[-1], 0]))
    if problem.objective == "travel":
        opti.minimize(-travel + EFFORT_WEIGHT * effort)
    else:
        opti.subject_to(travel == problem.travel)
        opti.minimize(effort)
    options = {"ipopt.tol": problem.tol, "ipopt.max_iter": problem.max_iter, "ipopt.print_level": 5 if verbose else 0,
               "print_time": False, "ipopt.sb": "yes", "ipopt.mu_strategy": "adaptive", "ipopt.constr_viol_tol": 1e-8,
               "ipopt.acceptable_tol": 1e-5, "ipopt.acceptable_constr_viol_tol": 1e-8, "expand": True}
    opti.solver("ipopt", options)
    start = time.perf_counter()
    try:
        sol = opti.solve()
        value, converged = sol.value, True
    except RuntimeError:
        value, converged = opti.debug.value, False
    seconds = time.perf_counter() - start
    stats = opti.stats()
    status = str(stats.get("return_status"))
    converged = converged and bool(stats.get("success"))
    parts = {k: [] for k in ("t", "phase", "s", "s_d", "s_dd", "s_dd_mid", "torque", "torque_mid", "force", "force_mid")}
    offset = 0.0
    for p, (S, V, A, Am, U, Um, F, Fm) in enumerate(nodes):
        n = problem.nodes[p]
        Tp = float(value(T[p]))
        val = lambda var, rows, cols: (np.zeros((cols, rows)) if isinstance(var, ca.DM)  # noqa: E731
                                       else np.asarray(value(var), dtype=float).reshape(rows, cols).T)
        pad = lambda a: np.vstack([a, np.zeros((1, a.shape[1]))])  # noqa: E731  (no interval after a phase's last node)
        edges = np.concatenate([[0.0], np.cumsum(problem.widths(p))])
        edges[-1] = 1.0
        parts["t"].append(offset + Tp * edges)
        parts["phase"].append(np.full(n + 1, PHASE_CODES[p], dtype=np.int8))
        parts["s"].append(val(S, 6, n + 1))
        parts["s_d"].append(val(V, 6, n + 1))
        parts["s_dd"].append(val(A, 6, n + 1))
        parts["s_dd_mid"].append(pad(val(Am, 6, n)))
        parts["torque"].append(val(U, 3, n + 1) * tau_max)
        parts["torque_mid"].append(pad(val(Um, 3, n) * tau_max))
        parts["force"].append(val(F, 3, n + 1) * weight)
        parts["force_mid"].append(pad(val(Fm, 3, n) * weight))
        offset += Tp
    arrays = {k: np.concatenate(v) for k, v in parts.items()}
    solver = {"name": "casadi+ipopt", "version": ca.__version__, "converged": bool(converged), "status": status,
              "iterations": int(stats.get("iter_count", -1)), "objective": float(value(opti.f)),
              "seconds": float(seconds)}
    return Solution(durations=tuple(float(value(x)) for x in T), travel=float(value(travel)),
                    effort=float(value(effort)), solver=solver, **arrays)


def guess_from_solution(solution: Solution, label: str = "") -> Guess:
    """A :class:`Guess` from a :class:`Solution`'s nodes (to continue from one problem to another)."""
    x = sample(solution, min(solution.durations) / 200)  # midpoints too, through the interpolation
    force = np.zeros((len(x["t"]), 3))
    for code in (STANCE, LANDING):
        idx = _phase_nodes(solution, code)
        sel = x["phase"] == code
        for j in range(3):
            force[sel, j] = np.interp(x["t"][sel], solution.t[idx], solution.force[idx, j])
    return Guess(t=x["t"], s=x["s"], s_d=x["s_d"], s_dd=x["s_dd"], torque=x["torque"], force=force,
                 phase=x["phase"], label=label)


def solve_staged(params: Parameters, problem: Problem, guess: Guess, start_travel: float | None = 0.5,
                 wide: bool = True, restarts: int = 0) -> Solution:
    """``problem`` solved in stages, each from the one before: the least effort for ``start_travel`` m
    within :data:`WIDE` limits from ``guess`` (a dynamically consistent motion near the warm start), the
    same within the problem's limits (a feasible motion), then ``problem`` itself. From a warm start that
    breaks the limits, IPOPT on the farthest-jump problem directly ended in a far worse local optimum
    (docs/optimal.md). ``wide`` False leaves out the first stage, ``start_travel`` None both (a guess
    that keeps the limits already, as the safe jump of docs/safe-jump.md does, goes to ``problem``
    directly). ``restarts``: a stage that stops without converging is solved again from its last
    iterate, at most this many times (each is listed in ``stages``). The solver record sums the stages (``stages`` lists each); the first stage that
    does not converge is returned as it is (flagged, never a result)."""
    stages = []
    current = guess
    warm = [] if start_travel is None else [
        replace(problem, objective="effort", travel=start_travel, limits=limits)
        for limits in ((WIDE, problem.limits) if wide else (problem.limits,))]
    plan = warm + [problem]
    for step in plan:
        solution = solve(params, step, current)
        stages.append(dict(solution.solver))
        for _ in range(restarts):  # IPOPT again from where it stopped (its iterate as the guess)
            if solution.converged:
                break
            solution = solve(params, step, guess_from_solution(solution))
            stages.append({**solution.solver, "restart": True})
        if not solution.converged:
            break
        current = guess_from_solution(solution)
    solver = {**solution.solver, "iterations": sum(s["iterations"] for s in stages),
              "seconds": sum(s["seconds"] for s in stages), "stages": stages,
              "converged": bool(solution.converged and sum(1 for s in stages if not s.get("restart")) == len(plan))}
    return Solution(**{**{k: getattr(solution, k) for k in ARRAYS + ("durations", "travel", "effort")}, "solver": solver})


# -- the optimum as a jump: samples, Trajectory, defects -----------------------------------------
def _phase_nodes(solution: Solution, code: int):
    idx = np.flatnonzero(solution.phase == code)
    return idx


def _interval_state(solution: Solution, k: int, tau):
    """s, s_d, s_dd, torque at ``tau`` (s, array) after node k, within its interval: the quadratic
    acceleration and torque through the node, midpoint and next node (the transcription's own)."""
    h = solution.t[k + 1] - solution.t[k]
    x = np.asarray(tau, dtype=float)[:, None] / h
    a0, am, a1 = solution.s_dd[k], solution.s_dd_mid[k], solution.s_dd[k + 1]
    s = solution.s[k] + solution.s_d[k] * x * h + h ** 2 * _position_weights(x, a0, am, a1)
    v = solution.s_d[k] + h * _velocity_weights(x, a0, am, a1)
    quadratic = lambda y0, ym, y1: y0 * (2 * x - 1) * (x - 1) + ym * 4 * x * (1 - x) + y1 * x * (2 * x - 1)  # noqa: E731
    a = quadratic(a0, am, a1)
    u = quadratic(solution.torque[k], solution.torque_mid[k], solution.torque[k + 1])
    return s, v, a, u


def sample(solution: Solution, dt: float) -> dict:
    """The optimum at steps of at most ``dt`` (s) in each phase, as the project's jumps are sampled: the
    takeoff sample ends the stance, the touchdown sample ends the flight (phase codes of
    :mod:`biped.engine.trajectory`). Returns ``t`` (n,), ``s``, ``s_d``, ``s_dd`` (n, 6), ``torque``
    (n, 3, N m, the collocation's piecewise-linear history) and ``phase`` (n,)."""
    if not (isinstance(dt, (int, float)) and math.isfinite(dt) and dt > 0):
        raise ValueError(f"dt: {dt!r} must be a positive time step (s)")
    parts = {k: [] for k in ("t", "s", "s_d", "s_dd", "torque", "phase")}
    for p, code in enumerate(PHASE_CODES):
        idx = _phase_nodes(solution, code)
        t0, t1 = solution.t[idx[0]], solution.t[idx[-1]]
        steps = max(1, int(math.ceil((t1 - t0) / dt - 1e-9)))
        times = t0 + (t1 - t0) * np.arange(0 if p == 0 else 1, steps + 1) / steps
        k = np.clip(np.searchsorted(solution.t[idx], times, side="right") - 1, 0, len(idx) - 2)
        for j in np.unique(k):
            sel = k == j
            s, v, a, u = _interval_state(solution, idx[j], times[sel] - solution.t[idx[j]])
            for name, value in (("t", times[sel]), ("s", s), ("s_d", v), ("s_dd", a), ("torque", u)):
                parts[name].append(value)
            parts["phase"].append(np.full(int(sel.sum()), code, dtype=np.int8))
    return {k: np.concatenate(v) for k, v in parts.items()}


def trajectory(solution: Solution, params: Parameters, dt: float | None = None) -> Trajectory:
    """The optimum as a :class:`~biped.engine.trajectory.Trajectory` (body coordinates from the joint
    angles and the foot, phi0 = 0), sampled by :func:`sample` at ``dt`` (default ``params.dt``), so that
    the checks, inverse dynamics and MuJoCo replays of every other jump apply to it unchanged. Its
    flight follows no gap polynomials: ``gap`` holds zero polynomials over the flight time."""
    x = sample(solution, params.dt if dt is None else dt)
    theta, foot = x["s"][:, 3:], x["s"][:, :2]
    q = body_coordinates(theta, foot, params)
    qd = body_velocities(theta, x["s_d"][:, 3:], x["s_d"][:, :2], params)
    qdd = body_accelerations(theta, x["s_d"][:, 3:], x["s_dd"][:, 3:], x["s_dd"][:, :2], params)
    gap = GapPolynomials(bx=np.zeros(5), ay=np.zeros(6), Tf=float(solution.durations[1]))
    return Trajectory(t=x["t"], q=q, qd=qd, qdd=qdd, phase=x["phase"], params=params, gap=gap, formulation="collocation")


def _rates(params: Parameters, solution: Solution, k: int, support: bool):
    h = solution.t[k + 1] - solution.t[k]

    def f(tau, x):
        _, _, _, u = _interval_state(solution, k, [tau])
        a, _ = accelerations(x[:6], x[6:], u[0], params, support)
        return np.concatenate([x[6:], a])

    return f, h


def defects(solution: Solution, params: Parameters, dt: float = 1e-3) -> dict:
    """The collocation against the project's RK4 (:func:`biped.engine.rk4.integrate`) with its torques.

    Each interval is integrated from its node's state, with the interval's torque (quadratic through
    node, midpoint and next node) and the phase's dynamics (:func:`accelerations`: the foot fixed in
    support; in flight the five-coordinate system with the foot held flat, the ankle torque computed
    from that constraint at each RK4 stage, not interpolated: :func:`flat_foot_flight`), at steps of at
    most ``dt`` s, and compared with the next node. Returns ``max_position``
    (m or rad) and ``max_rate`` (m/s or rad/s) over all intervals, and the same per phase; and
    ``open_loop_phase``: each phase integrated whole from its first node (the error then grows with the
    motion's instability, the landing's above all).
    """
    out = {"dt": dt, "by_phase": {}}
    worst_s = worst_v = 0.0
    for name, code in zip(PHASES, PHASE_CODES):
        idx = _phase_nodes(solution, code)
        support = code != FLIGHT
        ps = pv = 0.0
        for k in idx[:-1]:
            f, h = _rates(params, solution, k, support)
            steps = max(1, int(math.ceil(h / dt - 1e-9)))
            x = integrate(f, np.linspace(0.0, h, steps + 1), np.concatenate([solution.s[k], solution.s_d[k]]))[-1]
            ps = max(ps, float(np.max(np.abs(x[:6] - solution.s[k + 1]))))
            pv = max(pv, float(np.max(np.abs(x[6:] - solution.s_d[k + 1]))))
        x = np.concatenate([solution.s[idx[0]], solution.s_d[idx[0]]])
        whole = 0.0
        for k in idx[:-1]:
            f, h = _rates(params, solution, k, support)
            steps = max(1, int(math.ceil(h / dt - 1e-9)))
            x = integrate(f, np.linspace(0.0, h, steps + 1), x)[-1]
            whole = max(whole, float(np.max(np.abs(x[:6] - solution.s[k + 1]))))
        out["by_phase"][name] = {"max_position": ps, "max_rate": pv, "open_loop_position": whole}
        worst_s, worst_v = max(worst_s, ps), max(worst_v, pv)
    out["max_position"], out["max_rate"] = worst_s, worst_v
    return out


def energy_spent(trajectory: Trajectory, loads=None) -> float:
    """The integral of sum_j |tau_j omega_j| over a jump (J), from its Newton-Euler loads
    (:mod:`biped.analysis.inverse_dynamics`): positive and negative work both spent (trapezoidal rule)."""
    loads = joint_loads(trajectory) if loads is None else loads
    p = np.sum(np.abs(loads.power), axis=1)
    return float(np.sum((p[1:] + p[:-1]) / 2 * np.diff(trajectory.t)))


def landing_force(trajectory: Trajectory, window: float) -> float:
    """The largest vertical ground force after touchdown averaged over ``window`` s (N): the quantity
    the landing-force limit of :class:`JumpLimits` bounds; the peak of a jump without a landing phase."""
    r = trajectory
    after = r.t >= r.t[r.touchdown_index]
    t, f = r.t[after], r.grf[after, 1]
    if len(t) < 2:
        return float(np.max(r.grf[:, 1]))
    grid = np.arange(t[0], t[-1], min(window / 10, float(np.min(np.diff(t)))))
    values = np.interp(grid, t, f)
    n = max(1, int(round(window / (grid[1] - grid[0])))) if len(grid) > 1 else 1
    if len(values) <= n:
        return float(np.mean(values))
    return float(np.max(np.convolve(values, np.ones(n) / n, mode="valid")))


def active_constraints(solution: Solution, params: Parameters, problem: Problem | None = None,
                       within: float = 0.01) -> dict:
    """The constraints at their bound in ``solution`` (``problem``'s limits with its margins; default
    :class:`Problem`): each one whose value at a node or midpoint comes within ``within`` (a fraction of
    the bound, or of the range for the joint ranges and of the foot's half length for the ZMP) of it,
    with the phase(s) where, and the durations at their bounds. Returns {name: "phase, phase"}."""
    problem = Problem() if problem is None else problem
    lim, margin = problem.limits, problem.margins
    keep = 1.0 - margin.fraction
    found: dict = {}

    def note(name, phase):
        found.setdefault(name, [])
        if phase not in found[name]:
            found[name].append(phase)

    for name, code in zip(PHASES, PHASE_CODES):
        idx = _phase_nodes(solution, code)
        rows = [(solution.s[k], solution.s_d[k], solution.torque[k], solution.force[k]) for k in idx]
        for k in idx[:-1]:
            s, v, _, _ = _interval_state(solution, k, [(solution.t[k + 1] - solution.t[k]) / 2])
            rows.append((s[0], v[0], solution.torque_mid[k], solution.force_mid[k]))
        for s, v, u, f in rows:
            rate = _joint_rates(v)
            for j, joint in enumerate(JOINTS):
                for kind, value in (("torque", abs(u[j])), ("speed", abs(rate[j])), ("power", abs(u[j] * rate[j]))):
                    if value >= (1 - within) * keep * getattr(lim, f"{joint}_{kind}"):
                        note(f"{joint} {kind}", name)
            knee, hip = _flexion(s)
            for label, x, lo, hi in (("knee flexion", knee, lim.knee_min, lim.knee_max),
                                     ("hip flexion", hip, lim.hip_min, lim.hip_max)):
                room = within * (hi - lo)
                if x <= lo + margin.angle + room:
                    note(f"{label} min", name)
                if x >= hi - margin.angle - room:
                    note(f"{label} max", name)
            if code != FLIGHT and f[1] > 1e-6 * params.total_mass * params.g:
                weight = params.total_mass * params.g
                if f[1] >= (1 - within) * keep * lim.max_grf * weight:
                    note("vertical ground force", name)
                if abs(f[0]) >= (1 - within) * keep * margin.mu(lim) * f[1]:
                    note("friction", name)
                if abs(f[2]) >= (1 - within) * (params.l0 / 2 - margin.zmp) * f[1]:
                    note("ZMP at the foot's end", name)
    for p, (name, (lo, hi)) in enumerate(zip(PHASES, problem.durations)):
        d = solution.durations[p]
        if d <= lo * (1 + within) or d >= hi * (1 - within):
            note(f"{name} duration", f"{d:.3f} s")
    return {k: ", ".join(v) for k, v in found.items()}
