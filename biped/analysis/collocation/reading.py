"""The collocation's answer read as a jump: sampled at a time step (:func:`sample`, :func:`trajectory`),
re-integrated (:func:`defects`), the constraints at their bounds (:func:`active_constraints`), the energy
spent and the landing force."""

from __future__ import annotations

import math

import numpy as np

from ...engine.rk4 import integrate
from ...engine.trajectory import FLIGHT, LANDING, Trajectory
from ...model.gap import GapPolynomials
from ...model.kinematics import (body_accelerations, body_coordinates, body_velocities, foot_centre_offset, foot_offset,
                                 sole_length)
from ...model.parameters import Parameters
from ..inverse_dynamics import JOINTS, joint_loads
from .dynamics import accelerations, com_x, flexion, joint_rates, sole_moment
from .interpolation import position_weights, quadratic, velocity_weights
from .problem import PHASE_CODES, PHASES, Problem
from .solution import Solution


def phase_nodes(solution: Solution, code: int) -> np.ndarray:
    """The indices of phase ``code``'s nodes in ``solution`` (its first to its last, junctions included)."""
    idx = np.flatnonzero(solution.phase == code)
    return idx


def interval_state(solution: Solution, k: int, tau):
    """s, s_d, s_dd, torque at ``tau`` (s, array) after node k, within its interval: the quadratic
    acceleration and torque through the node, midpoint and next node (the transcription's own)."""
    h = solution.t[k + 1] - solution.t[k]
    x = np.asarray(tau, dtype=float)[:, None] / h
    a0, am, a1 = solution.s_dd[k], solution.s_dd_mid[k], solution.s_dd[k + 1]
    s = solution.s[k] + solution.s_d[k] * x * h + h ** 2 * position_weights(x, a0, am, a1)
    v = solution.s_d[k] + h * velocity_weights(x, a0, am, a1)
    a = quadratic(x, a0, am, a1)
    u = quadratic(x, solution.torque[k], solution.torque_mid[k], solution.torque[k + 1])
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
        idx = phase_nodes(solution, code)
        t0, t1 = solution.t[idx[0]], solution.t[idx[-1]]
        steps = max(1, int(math.ceil((t1 - t0) / dt - 1e-9)))
        times = t0 + (t1 - t0) * np.arange(0 if p == 0 else 1, steps + 1) / steps
        k = np.clip(np.searchsorted(solution.t[idx], times, side="right") - 1, 0, len(idx) - 2)
        for j in np.unique(k):
            sel = k == j
            s, v, a, u = interval_state(solution, idx[j], times[sel] - solution.t[idx[j]])
            for name, value in (("t", times[sel]), ("s", s), ("s_d", v), ("s_dd", a), ("torque", u)):
                parts[name].append(value)
            parts["phase"].append(np.full(int(sel.sum()), code, dtype=np.int8))
    return {k: np.concatenate(v) for k, v in parts.items()}


def trajectory(solution: Solution, params: Parameters, dt: float | None = None) -> Trajectory:
    """The optimum as a :class:`~biped.engine.trajectory.Trajectory` (body coordinates from the joint
    angles and the foot, phi0 = 0), sampled by :func:`sample` at ``dt`` (default ``params.dt``), so that
    the checks, inverse dynamics and MuJoCo replays of every other jump apply to it unchanged (the ankle
    is the foot's CoM x0, y0 less :func:`~biped.model.kinematics.foot_offset`, the foot flat). Its
    flight follows no gap polynomials: ``gap`` holds zero polynomials over the flight time."""
    x = sample(solution, params.dt if dt is None else dt)
    theta = x["s"][:, 3:]
    q = body_coordinates(theta, x["s"][:, :2] - np.asarray(foot_offset(params)), params)  # the ankle (phi0 = 0)
    qd = body_velocities(theta, x["s_d"][:, 3:], x["s_d"][:, :2], params)
    qdd = body_accelerations(theta, x["s_d"][:, 3:], x["s_dd"][:, 3:], x["s_dd"][:, :2], params)
    gap = GapPolynomials(bx=np.zeros(5), ay=np.zeros(6), Tf=float(solution.durations[1]))
    return Trajectory(t=x["t"], q=q, qd=qd, qdd=qdd, phase=x["phase"], params=params, gap=gap, formulation="collocation")


def _rates(params: Parameters, solution: Solution, k: int, support: bool):
    h = solution.t[k + 1] - solution.t[k]

    def f(tau, x):
        _, _, _, u = interval_state(solution, k, [tau])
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
        idx = phase_nodes(solution, code)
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
    the checks' ``max_grf`` bounds (over ``grf_window``, :class:`biped.analysis.limits.CheckLimits`); the
    peak of a jump without a landing phase."""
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
        idx = phase_nodes(solution, code)
        rows = [(solution.s[k], solution.s_d[k], solution.torque[k], solution.force[k]) for k in idx]
        for k in idx[:-1]:
            s, v, _, _ = interval_state(solution, k, [(solution.t[k + 1] - solution.t[k]) / 2])
            rows.append((s[0], v[0], solution.torque_mid[k], solution.force_mid[k]))
        for s, v, u, f in rows:
            rate = joint_rates(v)
            for j, joint in enumerate(JOINTS):
                for kind, value in (("torque", abs(u[j])), ("speed", abs(rate[j])), ("power", abs(u[j] * rate[j]))):
                    if value >= (1 - within) * keep * getattr(lim, f"{joint}_{kind}"):
                        note(f"{joint} {kind}", name)
            if problem.torso_range is not None and abs(s[5] - math.pi / 2) >= (1 - within) * problem.torso_range:
                note("torso range", name)
            knee, hip = flexion(s)
            for label, x, lo, hi in (("knee flexion", knee, lim.knee_min, lim.knee_max),
                                     ("hip flexion", hip, lim.hip_min, lim.hip_max)):
                room = within * (hi - lo)
                if x <= lo + margin.angle + room:
                    note(f"{label} min", name)
                if x >= hi - margin.angle - room:
                    note(f"{label} max", name)
            if code != FLIGHT and f[1] > 1e-6 * params.total_mass * params.g:
                weight = params.total_mass * params.g
                ceiling = margin.grf_ceiling(lim) if code == LANDING else keep * lim.max_grf
                if f[1] >= (1 - within) * ceiling * weight:
                    note("vertical ground force", name)
                if abs(f[0]) >= (1 - within) * keep * margin.mu(lim) * f[1]:
                    note("friction", name)
                if abs(sole_moment(f, foot_centre_offset(params))) >= (1 - within) * (sole_length(params) / 2 - margin.zmp) * f[1]:
                    note("ZMP at the foot's end", name)
    _note_rest(solution, params, problem, within, note)
    for p, (name, (lo, hi)) in enumerate(zip(PHASES, problem.durations)):
        d = solution.durations[p]
        if d <= lo * (1 + within) or d >= hi * (1 - within):
            note(f"{name} duration", f"{d:.3f} s")
    return {k: ", ".join(v) for k, v in found.items()}


def _note_rest(solution: Solution, params: Parameters, problem: Problem, within: float, note) -> None:
    """:func:`active_constraints`' rests: the CoM within ``rest_offset`` of the sole's centre and the torso
    within ``rest_torso`` of upright, at the stance's first node ("start") and the landing's last ("end")."""
    ends = (("start", phase_nodes(solution, PHASE_CODES[0])[0], 0.0),
            ("end", phase_nodes(solution, PHASE_CODES[2])[-1], solution.travel))
    for label, k, centre in ends:
        s = solution.s[k]
        offset = com_x(s, params, np.sin, np.cos) - centre  # the stance's sole centre at 0, the landing's at x_L
        if problem.rest_offset is not None and abs(offset) >= (1 - within) * problem.rest_offset:
            note("rest CoM offset", label)
        if problem.rest_torso is not None and abs(s[5] - math.pi / 2) >= (1 - within) * problem.rest_torso:
            note("rest torso", label)
