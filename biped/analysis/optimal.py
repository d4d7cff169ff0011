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

1. stance: the foot flat and fixed at the origin (eqs. 1-3); the robot starts at rest with its CoM over
   the foot (it could stand there); at takeoff the ground force is zero (R and M_z = 0: the foot
   unloads, no force step);
2. flight: R = M_z = 0; the foot stays flat (phi0 = 0, eq. 3, as in the paper's flight);
3. touchdown: the foot flat, on the ground and **at rest** (velocity zero: no impact, as the
   landing-aware jumps of :mod:`biped.engine.landing`), at x0 = x_L, the travel;
4. landing: the foot fixed at x_L, to rest: s_d = s_dd = 0 at the end (static, the CoM over the foot).

**Transcription.** At every node the state (s, s_d), the acceleration s_dd, the torques and (in
support) R and M_z are variables; the acceleration is piecewise linear in time, so that

    s_d[k+1] = s_d[k] + h (a[k] + a[k+1]) / 2,   s[k+1] = s[k] + h s_d[k] + h^2 (2 a[k] + a[k+1]) / 6

(exact for that acceleration), and the Lagrange equations hold at every node. Torques are continuous
across the phase junctions and piecewise linear between nodes (the history that is re-integrated).

**Constraints** at every node (the checks of :mod:`biped.analysis.checks`, with :data:`H1`): R_y >= 0,
|R_x| <= mu R_y, |M_z| <= (l0/2) R_y (ZMP within the foot), R_y <= max_grf m g, and in the landing
R_y <= ``landing_force`` m g (on the nodes: the force is piecewise linear between them, so the 5 ms
average is bounded too); |tau_j| <= tau_max, |omega_j| <= omega_max, |tau_j omega_j| <= P_max; knee
flexion phi2 - phi1 and hip flexion phi2 - phi3 within their ranges; every drawn point (foot ends,
ankle, knee, hip, head) at y >= 0.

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
from dataclasses import asdict, dataclass, field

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
@dataclass(frozen=True)
class JumpLimits:
    """The limits a jump must keep (the checks' :class:`CheckLimits` and the landing force).

    checks : CheckLimits (mu, joint ranges in rad, torques N m, speeds rad/s, powers W, max_grf in m g).
    landing_force : the largest vertical ground force in the landing, in weights m g, averaged over
        ``landing_window`` s.
    """

    checks: CheckLimits = field(default_factory=CheckLimits)
    landing_force: float = 10.0
    landing_window: float = 0.005

    def __post_init__(self):
        if not isinstance(self.checks, CheckLimits):
            raise TypeError(f"checks: {self.checks!r} is not a CheckLimits")
        for name in ("landing_force", "landing_window"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ValueError(f"{name}: {value!r} must be a positive finite number")

    def as_dict(self) -> dict:
        return {"checks": asdict(self.checks), "landing_force": self.landing_force,
                "landing_window": self.landing_window}


#: The h1 preset of :mod:`biped.analysis.limits` (torques 80/600/400 N m, speeds 9/14/23 rad/s, powers
#: 180/2100/2300 W, knee flexion 0..2.05 rad, hip flexion at most 2.5 rad), with its landing force: at most
#: ``max_grf`` (3.5 m g) over ``grf_window`` (5 ms). One definition: the preset's.
H1 = JumpLimits(checks=preset("h1"), landing_force=preset("h1").max_grf, landing_window=preset("h1").grf_window)


#: Wide limits for a first stage (:func:`solve_staged`): the robot's geometry only (no actuator limit
#: to speak of, joints anywhere short of folding through themselves, forces to 20 m g).
WIDE = JumpLimits(checks=CheckLimits(knee_min=-3.0, knee_max=3.2, hip_min=-3.0, hip_max=4.0, max_grf=20.0,
                                     **{f"{j}_{k}": v for j in JOINTS for k, v in
                                        (("torque", 1e4), ("speed", 100.0), ("power", 1e6))}),
                  landing_force=20.0)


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


def accelerations(s, s_d, torque, params: Parameters, support: bool):
    """s_dd (6,) and the ground's (R_x, R_y, M_z) for given torques (forward dynamics, NumPy).

    Flight: M s_dd = Q(tau, 0) + b over all six coordinates. Support (foot fixed): the foot's
    accelerations are zero, rows 3-5 give the joint angles' and rows 0-2 the ground's force and moment.
    """
    M, b = mass_matrix_and_bias(s, s_d, params)
    if not support:
        return np.linalg.solve(M, np.array(generalised_force(torque, (0.0, 0.0, 0.0))) + b), np.zeros(3)
    Q = np.array(generalised_force(torque, (0.0, 0.0, 0.0)))
    a = np.zeros(6)
    a[3:] = np.linalg.solve(M[3:, 3:], Q[3:] + b[3:])
    rest = M[:3] @ a - b[:3]  # = (R_x, R_y, M_z - tau1)
    return a, np.array([rest[0], rest[1], rest[2] + torque[0]])


# -- problem, guess, solution ------------------------------------------------------------------------
@dataclass(frozen=True)
class Problem:
    """One optimal-jump problem.

    objective : "travel" (the farthest jump) or "effort" (the least effort for ``travel`` m).
    travel : m, the landing distance of the "effort" problem (None for "travel").
    nodes : intervals per phase (stance, flight, landing).
    limits : JumpLimits.
    durations : ((min, max) s) per phase.
    tol : IPOPT's tolerance; max_iter its iteration limit.
    """

    objective: str = "travel"
    travel: float | None = None
    nodes: tuple = (12, 12, 15)
    limits: JumpLimits = H1
    durations: tuple = ((0.1, 0.5), (0.1, 1.0), (0.3, 2.0))
    tol: float = 1e-6
    max_iter: int = 1000

    def __post_init__(self):
        if self.objective not in ("travel", "effort"):
            raise ValueError(f"objective: {self.objective!r} is not 'travel' or 'effort'")
        if self.objective == "effort" and not (isinstance(self.travel, (int, float)) and self.travel > 0):
            raise ValueError(f"travel: {self.travel!r} must be a positive distance (m) for objective 'effort'")
        if len(self.nodes) != 3 or any(not isinstance(n, int) or n < 2 for n in self.nodes):
            raise ValueError(f"nodes: {self.nodes!r} must be three integers >= 2")
        if len(self.durations) != 3 or any(not (0 < lo < hi) for lo, hi in self.durations):
            raise ValueError(f"durations: {self.durations!r} must be three (min, max) with 0 < min < max")
        if not self.tol > 0 or not (isinstance(self.max_iter, int) and self.max_iter > 0):
            raise ValueError("tol and max_iter must be positive")

    def as_dict(self) -> dict:
        return {"objective": self.objective, "travel": self.travel, "nodes": list(self.nodes),
                "limits": self.limits.as_dict(), "durations": [list(d) for d in self.durations],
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
    lim = problem.limits.checks
    weight = params.total_mass * params.g
    tau_max = np.array([getattr(lim, f"{j}_torque") for j in JOINTS])
    speed_max = np.array([getattr(lim, f"{j}_speed") for j in JOINTS])
    power_max = np.array([getattr(lim, f"{j}_power") for j in JOINTS])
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

    opti = ca.Opti()
    T = [opti.variable() for _ in PHASES]
    travel = opti.variable()

    def path(name, support, s, v, a, u, f):
        """The dynamics and every path constraint at one collocation point (a node or a midpoint)."""
        opti.subject_to(residual(s, v, a, u, f) == 0)
        opti.subject_to(opti.bounded(-1, u, 1))
        rate = _joint_rates(v)
        for j in range(3):
            opti.subject_to(opti.bounded(-speed_max[j], rate[j], speed_max[j]))
            opti.subject_to(opti.bounded(-power_max[j], u[j] * tau_max[j] * rate[j], power_max[j]))
        knee, hip = _flexion(s)
        opti.subject_to(opti.bounded(lim.knee_min, knee, lim.knee_max))
        opti.subject_to(opti.bounded(lim.hip_min, hip, lim.hip_max))
        for y in _point_heights(s, params, ca.sin):
            opti.subject_to(y >= 0)
        # the foot: its accelerations zero where it is fixed (support), its angle's in flight (flat, eq. 3);
        # its positions and rates follow from the phase's first node by the collocation (set once only:
        # equalities at every node would be redundant, and IPOPT counts degrees of freedom)
        if support:
            opti.subject_to(a[:3] == 0)
            opti.subject_to(f[1] >= 0)
            opti.subject_to(opti.bounded(-lim.mu * f[1], f[0], lim.mu * f[1]))
            opti.subject_to(opti.bounded(-params.l0 / 2 * f[1], f[2], params.l0 / 2 * f[1]))
            opti.subject_to(f[1] <= (problem.limits.landing_force if name == "landing" else lim.max_grf))
        else:
            opti.subject_to(a[2] == 0)

    nodes = []
    effort = 0
    previous = None
    for p, (name, n) in enumerate(zip(PHASES, problem.nodes)):
        code = PHASE_CODES[p]
        support = name != "flight"
        S, V, A = opti.variable(6, n + 1), opti.variable(6, n + 1), opti.variable(6, n + 1)
        Am, U, Um = opti.variable(6, n), opti.variable(3, n + 1), opti.variable(3, n)
        F = opti.variable(3, n + 1) if support else ca.DM.zeros(3, n + 1)
        Fm = opti.variable(3, n) if support else ca.DM.zeros(3, n)
        h = T[p] / n
        lo, hi = problem.durations[p]
        opti.subject_to(opti.bounded(lo, T[p], hi))
        g = guess.at(code, np.linspace(0, 1, n + 1))
        gm = guess.at(code, (np.arange(n) + 0.5) / n)
        opti.set_initial(T[p], float(np.clip(guess.durations()[p], lo, hi)))
        opti.set_initial(S, g["s"].T)
        opti.set_initial(V, g["s_d"].T)
        opti.set_initial(A, g["s_dd"].T)
        opti.set_initial(Am, gm["s_dd"].T)
        opti.set_initial(U, np.clip(g["torque"] / tau_max, -1, 1).T)
        opti.set_initial(Um, np.clip(gm["torque"] / tau_max, -1, 1).T)
        if support:
            for var, values in ((F, g["force"]), (Fm, gm["force"])):
                f0 = values / weight
                f0[:, 1] = np.maximum(f0[:, 1], 0.0)
                opti.set_initial(var, f0.T)
        if previous is not None:  # the junction: state and torques continuous
            Sp, Vp, Up = previous
            opti.subject_to(S[:, 0] == Sp[:, -1])
            opti.subject_to(V[:, 0] == Vp[:, -1])
            opti.subject_to(U[:, 0] == Up[:, -1])
        for k in range(n):
            a0, am, a1 = A[:, k], Am[:, k], A[:, k + 1]
            opti.subject_to(V[:, k + 1] == V[:, k] + h * _velocity_weights(1.0, a0, am, a1))
            opti.subject_to(S[:, k + 1] == S[:, k] + h * V[:, k] + h ** 2 * _position_weights(1.0, a0, am, a1))
            s_mid = S[:, k] + h / 2 * V[:, k] + h ** 2 * _position_weights(0.5, a0, am, a1)
            v_mid = V[:, k] + h * _velocity_weights(0.5, a0, am, a1)
            path(name, support, s_mid, v_mid, am, Um[:, k], Fm[:, k])
            effort = effort + h / 6 * (ca.sumsqr(U[:, k]) + 4 * ca.sumsqr(Um[:, k]) + ca.sumsqr(U[:, k + 1]))
        for k in range(n + 1):
            path(name, support, S[:, k], V[:, k], A[:, k], U[:, k], F[:, k])
        if name == "stance":
            opti.subject_to(S[:3, 0] == 0)  # the foot flat at the origin
            opti.subject_to(V[:, 0] == 0)  # from rest
            cx = _com_x(S[:, 0], params, ca.cos)
            opti.subject_to(opti.bounded(-params.l0 / 2, cx, params.l0 / 2))  # it could stand there
            opti.subject_to(F[:, n] == 0)  # the foot unloads at takeoff
        if name == "flight":
            opti.subject_to(S[1, n] == 0)  # touchdown: flat (phi0 = 0 throughout) on the ground, at rest
            opti.subject_to(V[:2, n] == 0)
            opti.subject_to(S[0, n] == travel)
        if name == "landing":
            opti.subject_to(V[3:, n] == 0)  # at rest, static (the foot is at rest throughout)
            opti.subject_to(A[3:, n] == 0)
        nodes.append((S, V, A, Am, U, Um, F, Fm))
        previous = (S, V, U)
    opti.set_initial(travel, float(guess.s[np.flatnonzero(guess.phase == FLIGHT)[-1], 0]))
    if problem.objective == "travel":
        opti.minimize(-travel + EFFORT_WEIGHT * effort)
    else:
        opti.subject_to(travel == problem.travel)
        opti.minimize(effort)
    options = {"ipopt.tol": problem.tol, "ipopt.max_iter": problem.max_iter, "ipopt.print_level": 5 if verbose else 0,
               "print_time": False, "ipopt.sb": "yes", "ipopt.mu_strategy": "adaptive", "expand": True}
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
        parts["t"].append(offset + Tp * np.arange(n + 1) / n)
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


def solve_staged(params: Parameters, problem: Problem, guess: Guess, start_travel: float = 0.5) -> Solution:
    """``problem`` solved in stages, each from the one before: the least effort for ``start_travel`` m
    within :data:`WIDE` limits from ``guess`` (a dynamically consistent motion near the warm start), the
    same within the problem's limits (a feasible motion), then ``problem`` itself. From a warm start that
    breaks the limits, IPOPT on the farthest-jump problem directly ended in a far worse local optimum
    (docs/optimal.md). The solver record sums the stages (``stages`` lists each); the first stage that
    does not converge is returned as it is (flagged, never a result)."""
    stages = []
    current = guess
    plan = [Problem(objective="effort", travel=start_travel, nodes=problem.nodes, limits=limits,
                    durations=problem.durations, tol=problem.tol, max_iter=problem.max_iter)
            for limits in (WIDE, problem.limits)] + [problem]
    for step in plan:
        solution = solve(params, step, current)
        stages.append(dict(solution.solver))
        if not solution.converged:
            break
        current = guess_from_solution(solution)
    solver = {**solution.solver, "iterations": sum(s["iterations"] for s in stages),
              "seconds": sum(s["seconds"] for s in stages), "stages": stages,
              "converged": bool(solution.converged and len(stages) == len(plan))}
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

    Each interval is integrated from its node's state, with the interval's piecewise-linear torque and
    the phase's dynamics (:func:`accelerations`: the foot fixed in support, all six coordinates free in
    flight), at steps of at most ``dt`` s, and compared with the next node. Returns ``max_position``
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
