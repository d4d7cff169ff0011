"""The nonlinear program of one :class:`~biped.analysis.collocation.problem.Problem` (CasADi's ``Opti``):
its variables and constraints phase by phase, the objective, and its start from a
:class:`~biped.analysis.collocation.guess.Guess`.

**Transcription.** Nodes carry the state (s, s_d), the acceleration s_dd, the torques and (in support)
R and M_z; each interval's midpoint carries s_dd (and R, M_z). The acceleration is quadratic through node,
midpoint and next node, and the state follows by exact integration (Simpson's weights,
:mod:`biped.analysis.collocation.interpolation`):

    s_d(h) = s_d0 + h (a0 + 4 am + a1) / 6,   s(h) = s0 + h s_d0 + h^2 (a0 + 2 am) / 6

The torques are linear over each interval (:attr:`Problem.linear_torque`); the mesh is graded per phase
(:attr:`Problem.grading`: fine at takeoff and after touchdown). Lagrange's equations
(:mod:`biped.analysis.collocation.dynamics`) hold at every node and midpoint; the checks' limits with the
problem's margins hold there and at the problem's check points (module docstring of
:mod:`biped.analysis.collocation.problem`). Torques are scaled by their limits and forces by the weight.

The program is built in one order (variables and constraints phase by phase, as :class:`Transcription`
adds them), which fixes IPOPT's iterates: a change of order is a change of result.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...engine.trajectory import FLIGHT
from ...model.kinematics import foot_centre_offset, sole_length
from ...model.parameters import Parameters
from ..inverse_dynamics import JOINTS
from .dynamics import (com_x, flexion, generalised_force, joint_rates, lagrange_with, plus_term, point_heights,
                       sole_moment)
from .guess import Guess
from .interpolation import position_weights, quadratic, velocity_weights
from .problem import EFFORT_WEIGHT, PHASE_CODES, PHASES, Problem
from .reading import phase_nodes
from .solution import Solution

INF = np.inf


@dataclass(frozen=True)
class Bounds:
    """The checks' limits with the problem's margins, as the constraints use them.

    keep : 1 - the margins' fraction.  mu : the design friction coefficient.  weight : m g, N.
    tau_max, speed_max, power_max : (3,) N m (the limit itself: torques are scaled by it), rad/s and W
    (with the margin).  knee_range, hip_range : (min, max) rad, with the angle margin.  ankle_range :
    (min, max) rad, the ankle angle phi1 - phi0 with the angle margin, or None where the limits' range is
    [0, pi] (the shank above the sole, which the knee's height above the ground already holds in support).
    half_foot : m, the ZMP's room either side of the sole's centre.  max_grf : m g, the limits' (``keep``
    is applied at use).  landing_grf : m g, the landing's ceiling on R_y (:meth:`Margins.grf_ceiling`).
    foot : (x, y) m, the foot's CoM from the sole's centre, the foot flat on the ground
    (:func:`~biped.model.kinematics.foot_centre_offset`).
    """

    keep: float
    mu: float
    weight: float
    tau_max: np.ndarray
    speed_max: np.ndarray
    power_max: np.ndarray
    knee_range: tuple
    hip_range: tuple
    ankle_range: tuple | None
    half_foot: float
    max_grf: float
    landing_grf: float
    foot: tuple


def bounds(params: Parameters, problem: Problem) -> Bounds:
    """The :class:`Bounds` of ``problem`` for the robot ``params``; ValueError for a friction margin above
    the checks' mu, a landing ceiling above their max_grf or a ``rest_offset`` the ZMP margin leaves no
    room for."""
    lim, margin = problem.limits, problem.margins
    keep = 1.0 - margin.fraction
    mu = margin.mu(lim)  # the design friction coefficient
    landing_grf = margin.grf_ceiling(lim)
    weight = params.total_mass * params.g
    tau_max = np.array([getattr(lim, f"{j}_torque") for j in JOINTS])
    speed_max = keep * np.array([getattr(lim, f"{j}_speed") for j in JOINTS])
    power_max = keep * np.array([getattr(lim, f"{j}_power") for j in JOINTS])
    knee_range = (lim.knee_min + margin.angle, lim.knee_max - margin.angle)
    hip_range = (lim.hip_min + margin.angle, lim.hip_max - margin.angle)
    ankle_range = (None if (lim.ankle_min, lim.ankle_max) == (0.0, np.pi)
                   else (lim.ankle_min + margin.angle, lim.ankle_max - margin.angle))
    half_foot = sole_length(params) / 2 - margin.zmp
    if problem.rest_offset is not None and problem.rest_offset > half_foot:
        raise ValueError(f"rest_offset: {problem.rest_offset!r} m is not inside the foot's {half_foot:g} m "
                         "(half its length less the ZMP margin)")
    return Bounds(keep=keep, mu=mu, weight=weight, tau_max=tau_max, speed_max=speed_max, power_max=power_max,
                  knee_range=knee_range, hip_range=hip_range, ankle_range=ankle_range, half_foot=half_foot,
                  max_grf=lim.max_grf, landing_grf=landing_grf, foot=foot_centre_offset(params))


def dynamics_functions(params: Parameters, b: Bounds):
    """CasADi functions of one point: ``residual(s, v, a, u, f)`` = M a - b - Q (Lagrange's equations,
    torques u in tau_max, forces f in m g), and ``inverse(s, v, a)`` -> (u, f), the torques and ground
    force the motion needs (inverse dynamics, as the checks compute it)."""
    import casadi as ca

    lagrange = lagrange_with(ca.sin, ca.cos)
    constants = params.model_constants
    tau_max, weight = b.tau_max, b.weight
    sx, vx, ax = ca.SX.sym("s", 6), ca.SX.sym("v", 6), ca.SX.sym("a", 6)
    ux, fx = ca.SX.sym("u", 3), ca.SX.sym("f", 3)
    out = lagrange([sx[i] for i in range(6)], [vx[i] for i in range(6)], constants)
    M = ca.reshape(ca.vertcat(*out[:36]), 6, 6).T
    b_ = ca.vertcat(*out[36:])
    Q = ca.vertcat(*generalised_force([ux[i] * tau_max[i] for i in range(3)],
                                      [fx[0] * weight, fx[1] * weight, fx[2] * weight]))
    leg = params.lengths[1] + params.lengths[2]  # m, the leg (shank and thigh)
    unit = ca.DM([weight, weight, weight * leg, weight * leg, weight * leg, weight * leg])  # N and N m
    residual = ca.Function("residual", [sx, vx, ax, ux, fx], [(M @ ax - b_ - Q) / unit])
    # inverse dynamics of a motion, as the checks compute it (Newton-Euler from the torso down, the
    # ground's force from the whole body's momentum): Q = M s_dd - b read back as torques and (R, M_z)
    qx = M @ ax - b_
    t3 = qx[5]
    t2 = qx[4] + t3
    t1 = qx[3] + t2
    inverse = ca.Function("inverse", [sx, vx, ax], [ca.vertcat(t1, t2, t3) / tau_max,
                                                     ca.vertcat(qx[0], qx[1], qx[2] + t1) / weight])
    return residual, inverse


def sole_bernstein(y0, v0, a0, am, a1, h):
    """The Bernstein coefficients (b0..b4) over x in [0, 1] of the height y(x h) = y0 + x h v0 + h^2 P(x) of
    the transcription's motion over one interval (P: :func:`~biped.analysis.collocation.interpolation.position_weights`
    of the quadratic acceleration through a0, am, a1), a quartic in x: y(x) = sum_j b_j C(4, j) x^j (1 - x)^(4 - j),
    so min_j b_j <= y <= max_j b_j throughout (exact: b0 = y(0), b4 = y(1)). NumPy numbers or CasADi symbols."""
    c1, c2 = -3 * a0 + 4 * am - a1, 2 * a0 - 4 * am + 2 * a1
    m = (y0, h * v0, h ** 2 * a0 / 2, h ** 2 * c1 / 6, h ** 2 * c2 / 12)  # the monomials' coefficients
    return (m[0], m[0] + m[1] / 4, m[0] + m[1] / 2 + m[2] / 6, m[0] + 3 * m[1] / 4 + m[2] / 2 + m[3] / 4,
            m[0] + m[1] + m[2] + m[3] + m[4])


def mesh(problem: Problem, p: int):
    """Phase ``p``'s interval widths (fractions of its duration) and its node times as fractions, 0 to 1."""
    widths = problem.widths(p)
    edges = np.concatenate([[0.0], np.cumsum(widths)])
    edges[-1] = 1.0
    return widths, edges


@dataclass(frozen=True)
class PhaseVariables:
    """One phase's quantities in the program. S, V, A (6, n + 1) and Am (6, n): s, s_d, s_dd at the
    nodes and midpoints (in support the foot's rows are constants); U (3, n + 1), Um (3, n): torques in
    tau_max; F, Fm: (R_x, R_y, M_z) in m g (zeros in flight and at the takeoff: the foot unloads).
    Sj, Vj, Aj, Amj: the decision variables of the coordinates ``free`` (all six in flight, the joint
    angles in support); Fj: F's (its columns but the stance's last)."""

    S: object
    V: object
    A: object
    Am: object
    U: object
    Um: object
    F: object
    Fm: object
    Sj: object
    Vj: object
    Aj: object
    Amj: object
    Fj: object
    free: slice


class Transcription:
    """The program of ``problem`` for the robot ``params``, built on construction (``opti``, the
    durations ``T``, the travel ``travel``, the effort ``effort`` and each phase's :class:`PhaseVariables`
    in ``phases``). :meth:`start` sets its initial point from a guess."""

    def __init__(self, params: Parameters, problem: Problem):
        import casadi as ca

        self.ca, self.params, self.problem = ca, params, problem
        self.bounds = bounds(params, problem)
        self.residual, self.inverse = dynamics_functions(params, self.bounds)
        self.opti = ca.Opti()
        self.T = [self.opti.variable() for _ in PHASES]
        self.travel = self.opti.variable()
        self.phases: list[PhaseVariables] = []
        self.effort = 0
        self._rows, self._low, self._high = [], [], []
        for p in range(len(PHASES)):
            self._add_phase(p)
        if problem.objective == "travel":
            self.opti.minimize(-self.travel + EFFORT_WEIGHT * self.effort)
        else:
            self.equal(self.travel, problem.travel)
            self.opti.minimize(self.effort)
        # one constraint block, in the order the rows were stated (Opti's cost is per call, not per row)
        self.opti.subject_to(self.opti.bounded(ca.DM(np.concatenate(self._low)), ca.vertcat(*self._rows),
                                               ca.DM(np.concatenate(self._high))))

    def within(self, low, expr, high) -> None:
        """The constraint low <= expr <= high, element by element (low, high numbers or arrays of expr's
        size, +-INF for a side left open; low == high an equality)."""
        rows = self.ca.vec(expr)
        size = rows.shape[0]
        self._rows.append(rows)
        self._low.append(np.broadcast_to(np.ravel(np.asarray(low, dtype=float)), (size,)))
        self._high.append(np.broadcast_to(np.ravel(np.asarray(high, dtype=float)), (size,)))

    def equal(self, expr, value=0.0) -> None:
        """The constraint expr == value."""
        self.within(value, expr, value)

    # -- the constraints at one point ---------------------------------------------------------------
    def limits_at(self, support, s, v, u, f):
        """The checks' limits (with the margins) at one point: torques u (in tau_max), ground force f
        (in m g; None where it is zero by construction, the takeoff), speeds and powers (each in its
        limit), joint ranges, heights. In support the foot's points are constants on the ground and
        R_y >= 0 follows from the friction cone: neither is stated (a constant or redundant constraint
        active at the solution is degenerate, and IPOPT crawls on it)."""
        b = self.bounds
        keep, tau_max, speed_max, power_max = b.keep, b.tau_max, b.speed_max, b.power_max
        self.within(-keep, u, keep)
        rate = joint_rates(v)
        for j in range(3):
            self.within(-1, rate[j] / speed_max[j], 1)  # (in its limit)
            self.within(-1, u[j] * rate[j] * (tau_max[j] / power_max[j]), 1)
        knee, hip = flexion(s)
        self.within(b.knee_range[0], knee, b.knee_range[1])
        self.within(b.hip_range[0], hip, b.hip_range[1])
        if b.ankle_range is not None:
            self.within(b.ankle_range[0], s[3] - s[2], b.ankle_range[1])
        for i, y in enumerate(point_heights(s, self.params, self.ca.sin, self.ca.cos)):
            if i >= 3 or not support:  # the foot's points reach the ground
                self.within(0.0 if i < 3 else self.problem.margins.length, y, INF)
        if support and f is not None:
            centre = sole_moment(f, b.foot)  # the ground's moment about the sole's centre
            for ratio, side in ((keep * b.mu, f[0]), (b.half_foot, centre)):  # the friction cone, the ZMP in the sole
                self.within(0, ratio * f[1] + side, INF)
                self.within(0, ratio * f[1] - side, INF)
            self.within(-INF, f[1], self.grf_ceiling)

    def path(self, support, s, v, a, u, f, loaded=True):
        """The dynamics and every path constraint at one collocation point (a node or a midpoint);
        ``loaded`` False: the ground force is zero there by construction (the takeoff), unbounded."""
        self.equal(self.residual(s, v, a, u, f))
        self.limits_at(support, s, v, u, f if loaded else None)
        if self.problem.torso_range is not None:  # near upright throughout
            self.within(np.pi / 2 - self.problem.torso_range, s[5], np.pi / 2 + self.problem.torso_range)
        # the foot: its accelerations zero where it is fixed (support), its angle's in flight (flat, eq. 3:
        # with phi0 = phi0' = 0 at takeoff and phi0'' = 0 at every node and midpoint, the quadratic
        # acceleration keeps phi0 = 0 throughout; the ankle torque is then what the foot's equation needs);
        # its positions and rates follow from the phase's first node by the collocation (set once only:
        # equalities at every node would be redundant, and IPOPT counts degrees of freedom)
        if not support:  # (in support the foot's coordinates are constants)
            self.equal(a[2])

    def check_point(self, support, s, v, a):
        """The limits at a point between the collocation points, on the inverse dynamics of the
        interpolated motion (what :func:`biped.analysis.checks.check_jump` sees when resampled); in
        flight the ground force that motion would need (zero where it obeys the flight's equations)
        within ``flight_force`` m g (and the foot's moment within ``flight_force`` m g m)."""
        u, f = self.inverse(s, v, a)
        self.limits_at(support, s, v, u, f)
        if not support:
            self.within(-self.problem.flight_force, f, self.problem.flight_force)

    # -- one phase --------------------------------------------------------------------------------------
    def _variables(self, name: str, n: int) -> PhaseVariables:
        """Phase ``name``'s variables, n intervals (the foot's coordinates constants in support: the
        origin in the stance, x_L on the ground in the landing)."""
        ca, opti = self.ca, self.opti
        support = name != "flight"
        U, Um = opti.variable(3, n + 1), opti.variable(3, n)
        if support:
            fx, fy = self.bounds.foot  # the foot's CoM; the sole's centre at the origin and at x_L
            foot = ca.vertcat(fx, fy, 0) if name == "stance" else ca.vertcat(plus_term(self.travel, fx, 1.0), fy, 0)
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
        Fj = opti.variable(3, n if name == "stance" else n + 1) if support else None
        F = ca.DM.zeros(3, n + 1) if not support else (ca.horzcat(Fj, ca.DM.zeros(3, 1)) if name == "stance" else Fj)
        Fm = opti.variable(3, n) if support else ca.DM.zeros(3, n)
        return PhaseVariables(S=S, V=V, A=A, Am=Am, U=U, Um=Um, F=F, Fm=Fm, Sj=Sj, Vj=Vj, Aj=Aj, Amj=Amj, Fj=Fj,
                              free=free)

    def _add_phase(self, p: int) -> None:
        """Phase ``p``: its variables, duration bounds, junction with the phase before (state and torques
        continuous), its intervals, its nodes' path constraints and its end conditions."""
        name, n = PHASES[p], self.problem.nodes[p]
        support = name != "flight"
        x = self._variables(name, n)
        b = self.bounds  # R_y's ceiling in this phase (the landing's may be planned lower)
        self.grf_ceiling = b.landing_grf if name == "landing" else b.keep * b.max_grf
        lo, hi = self.problem.durations[p]
        self.within(lo, self.T[p], hi)
        if self.phases:  # the junction: state and torques continuous
            before, free = self.phases[-1], x.free
            # (the landing's foot is the flight's end by the touchdown conditions); with the sole's hull the
            # foot's height and its rate at takeoff scaled by 1e3 as at the touchdown: the flight's sole leaves
            # the ground within 1e-11 m of it
            scale = self.ca.DM([1.0, 1e3, 1.0, 1.0, 1.0, 1.0]) if self.problem.sole_hull and name == "flight" else None
            for state, was in ((x.S[free, 0], before.S[free, -1]), (x.V[free, 0], before.V[free, -1])):
                self.equal(state - was if scale is None else scale * (state - was))
            self.equal(x.U[:, 0] - before.U[:, -1])
        self._intervals(p, name, x)
        for k in range(n + 1):
            self.path(support, x.S[:, k], x.V[:, k], x.A[:, k], x.U[:, k], x.F[:, k],
                      loaded=not (name == "stance" and k == n))
        self._phase_ends(name, n, x)
        self.phases.append(x)

    def _intervals(self, p: int, name: str, x: PhaseVariables) -> None:
        """Each interval of phase ``p``: the collocation of its end, the path constraints at its midpoint,
        the linear torque, the check points between, and its share of the effort (Simpson's rule)."""
        problem, ca = self.problem, self.ca
        support = name != "flight"
        S, V, A, Am, U, Um = x.S, x.V, x.A, x.Am, x.U, x.Um
        widths, _ = mesh(problem, p)
        n = problem.nodes[p]
        for k in range(n):
            h = self.T[p] * float(widths[k])
            a0, am, a1 = A[:, k], Am[:, k], A[:, k + 1]
            rows = slice(3, 6) if support else slice(0, 6)  # in support the foot is a constant, not a variable
            self.equal(V[rows, k + 1] - V[rows, k] - h * velocity_weights(1.0, a0, am, a1)[rows])
            self.equal(S[rows, k + 1] - S[rows, k] - h * V[rows, k] - h ** 2 * position_weights(1.0, a0, am, a1)[rows])
            s_mid = S[:, k] + h / 2 * V[:, k] + h ** 2 * position_weights(0.5, a0, am, a1)
            v_mid = V[:, k] + h * velocity_weights(0.5, a0, am, a1)
            self.path(support, s_mid, v_mid, am, Um[:, k], x.Fm[:, k])
            if problem.linear_torque:  # no node-midpoint chatter (docs/optimal.md)
                self.equal(Um[:, k] - (U[:, k] + U[:, k + 1]) / 2)
            extra = problem.support_points if support else problem.check_points
            if name == "stance" and k == n - 1:
                extra = extra + problem.contact_points
            if name == "landing" and k == 0:
                extra = extra + tuple(1 - c for c in problem.contact_points)
            for c in extra:  # a fraction of the interval
                self.check_point(support, S[:, k] + c * h * V[:, k] + h ** 2 * position_weights(c, a0, am, a1),
                                 V[:, k] + h * velocity_weights(c, a0, am, a1), quadratic(c, a0, am, a1))
            if problem.sole_hull and not support:
                self._sole_hull(k, n, S[1, k] - self.bounds.foot[1], V[1, k], a0[1], am[1], a1[1], h)
            self.effort = self.effort + h / 6 * (ca.sumsqr(U[:, k]) + 4 * ca.sumsqr(Um[:, k]) + ca.sumsqr(U[:, k + 1]))

    def _sole_hull(self, k: int, n: int, y0, v0, a0, am, a1, h) -> None:
        """Flight interval k of n: the sole's height (flat) >= 0 throughout it, by its inner Bernstein
        coefficients (:func:`sole_bernstein`; b0, b4 are its nodes' heights, held already), scaled by 1e3 as
        the touchdown (the checks allow 1e-9 m below the ground). In the first interval b1 = b0 + h v0 / 4 and
        b2 = b0 + h v0 / 2 + h^2 a0 / 12 hold by the takeoff (on the ground at rest, y0'' >= 0), in the last
        b3 and b2 by the touchdown: stated again they would be redundant rows, active at the solution."""
        b = sole_bernstein(y0, v0, a0, am, a1, h)
        inner = (3,) if k == 0 else (1,) if k == n - 1 else (1, 2, 3)
        self.within(0.0, 1e3 * self.ca.vertcat(*(b[j] for j in inner)), INF)

    def _phase_ends(self, name: str, n: int, x: PhaseVariables) -> None:
        """The conditions at a phase's ends: the stance from rest and unloading at takeoff, the touchdown
        flat and at rest at x_L, the foot's load in support, the landing to rest."""
        problem, half_foot = self.problem, self.bounds.half_foot
        S, V, A, F, Fm = x.S, x.V, x.A, x.F, x.Fm
        if name == "stance":
            self.equal(V[3:, 0])  # from rest (the foot flat at the origin: constants)
            cx = com_x(S[:, 0], self.params, self.ca.sin, self.ca.cos)
            stand = half_foot if problem.rest_offset is None else problem.rest_offset
            self.within(-stand, cx, stand)  # it stands there
            if problem.rest_offset is not None:  # static: the force is the weight, no step when it starts
                self.equal(A[3:, 0])
            if problem.rest_torso is not None:  # upright
                self.within(np.pi / 2 - problem.rest_torso, S[5, 0], np.pi / 2 + problem.rest_torso)
        if name == "flight":
            # the foot leaves and reaches the ground at rest: y0 ~ y0'' (t - t_c)^2 / 2 there, so y0'' >= 0
            # keeps it above the ground between the points
            self.within(0, A[1, 0], INF)
            self.within(0, A[1, n], INF)
            fx, fy = self.bounds.foot  # the foot's CoM from the sole's centre
            self.equal(1e3 * plus_term(S[1, n], -fy, 1.0))  # scaled: the checks allow 1e-9 m below the ground
            self.equal(S[2, n])  # (phi0'' = 0 keeps phi0 = 0 only to the tolerance)
            self.equal(V[2, n])  # touchdown: flat (phi0 = 0 throughout) on the ground, at rest
            self.equal(1e3 * V[:2, n])
            self.equal(plus_term(S[0, n], -fx, 1.0) - self.travel)  # x_L: the sole's centre
        load = problem.margins.support
        if name != "flight" and load > 0:  # the foot loaded, but where it unloads and loads
            first, last = (0, n - 1) if name == "stance" else (1, n)
            self.within(load, F[1, first:last + 1], INF)
            if last - 1 >= first:
                self.within(load, Fm[1, first:last], INF)
        if name == "landing":
            self.equal(V[3:, n])  # at rest, static (the foot is at rest throughout)
            self.equal(A[3:, n])
            if problem.rest_offset is not None:  # standing at the end: the CoM near the foot centre
                cx = com_x(S[:, n], self.params, self.ca.sin, self.ca.cos) - self.travel
                self.within(-problem.rest_offset, cx, problem.rest_offset)
            if problem.rest_torso is not None:  # upright
                self.within(np.pi / 2 - problem.rest_torso, S[5, n], np.pi / 2 + problem.rest_torso)

    # -- the initial point -------------------------------------------------------------------------------
    def start(self, guess: Guess) -> None:
        """The initial point from ``guess``: each phase's duration (within its bounds) and its values at
        the nodes and midpoints (torques clipped to their limits, R_y to >= 0), the travel the guess's."""
        opti, b = self.opti, self.bounds
        for p, x in enumerate(self.phases):
            code, free = PHASE_CODES[p], x.free
            widths, edges = mesh(self.problem, p)
            lo, hi = self.problem.durations[p]
            g = guess.at(code, edges)
            gm = guess.at(code, edges[:-1] + widths / 2)
            opti.set_initial(self.T[p], float(np.clip(guess.durations()[p], lo, hi)))
            opti.set_initial(x.Sj, g["s"][:, free].T)
            opti.set_initial(x.Vj, g["s_d"][:, free].T)
            opti.set_initial(x.Aj, g["s_dd"][:, free].T)
            opti.set_initial(x.Amj, gm["s_dd"][:, free].T)
            opti.set_initial(x.U, np.clip(g["torque"] / b.tau_max, -1, 1).T)
            opti.set_initial(x.Um, np.clip(gm["torque"] / b.tau_max, -1, 1).T)
            if code != FLIGHT:
                for var, values in ((x.Fj, g["force"][:x.Fj.shape[1]]), (x.Fm, gm["force"])):
                    f0 = values / b.weight
                    f0[:, 1] = np.maximum(f0[:, 1], 0.0)
                    opti.set_initial(var, f0.T)
        opti.set_initial(self.travel, float(guess.s[np.flatnonzero(guess.phase == FLIGHT)[-1], 0]) - b.foot[0])

    def start_at(self, solution: Solution) -> None:
        """The program's point set to ``solution`` (a solution of this problem's mesh): to evaluate its
        constraints there (:func:`constraint_violation`)."""
        opti, b = self.opti, self.bounds
        for p, x in enumerate(self.phases):
            idx, free = phase_nodes(solution, PHASE_CODES[p]), x.free
            opti.set_initial(self.T[p], float(solution.durations[p]))
            for var, values in ((x.Sj, solution.s), (x.Vj, solution.s_d), (x.Aj, solution.s_dd)):
                opti.set_initial(var, values[idx][:, free].T)
            opti.set_initial(x.Amj, solution.s_dd_mid[idx[:-1]][:, free].T)
            opti.set_initial(x.U, (solution.torque[idx] / b.tau_max).T)
            opti.set_initial(x.Um, (solution.torque_mid[idx[:-1]] / b.tau_max).T)
            if PHASE_CODES[p] != FLIGHT:
                opti.set_initial(x.Fj, (solution.force[idx][:x.Fj.shape[1]] / b.weight).T)
                opti.set_initial(x.Fm, (solution.force_mid[idx[:-1]] / b.weight).T)
        opti.set_initial(self.travel, float(solution.travel))


def constraint_violation(params: Parameters, problem: Problem, solution: Solution) -> float:
    """The largest violation of ``problem``'s constraints at ``solution``, in each constraint's own units
    (0 where all hold): the program is built again and evaluated at the solution's values, so that a
    stored solution can be judged without its solver. IPOPT relaxes the bounds by 1e-8 of their size
    (its ``bound_relax_factor``), so a converged solve can show a little more than its 1e-8 tolerance."""
    if [len(phase_nodes(solution, c)) - 1 for c in PHASE_CODES] != list(problem.nodes):
        raise ValueError(f"solution: its nodes per phase are not the problem's {problem.nodes!r}")
    nlp = Transcription(params, problem)
    nlp.start_at(solution)
    opti = nlp.opti
    g = np.ravel(opti.value(opti.g, opti.initial()))
    low, high = np.ravel(opti.value(opti.lbg)), np.ravel(opti.value(opti.ubg))
    return float(max(0.0, np.max(low - g), np.max(g - high)))
