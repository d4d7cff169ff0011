"""Many jumps at once: the single-jump path's RK4, stepping rule and equations, on arrays of shape (N,).

:func:`simulate_batch` advances N configurations together (no Python loop over configurations) in the
``reduced`` formulation of :mod:`biped.stance` and :mod:`biped.flight`: the stance state
(theta, theta_d) with M(theta) theta_dd = c and the projection after each step onto ydot_cm = the
profile's integral and H_cm = 0; the flight state theta with M(theta) theta_d = c. Each configuration
keeps its own time grid (MODEL.md's stepping rule: its own Ts, Tf, step counts and step sizes). The
configurations are ordered by step count, so that the ones still running are a prefix of the arrays and
each step works on that prefix only.

Only per-configuration summaries are kept, updated sample by sample: the outcomes of
:meth:`biped.trajectory.Trajectory.outcomes` (``takeoff`` flattened to ``takeoff_t``,
``takeoff_com_x``, ...), the extremes of :func:`biped.checks.summary` and the flags of
:func:`biped.checks.evaluate`. They agree with the single-jump path to 1e-9 (``tests/test_batch.py``).
A configuration whose system becomes singular or ill-conditioned (condition >=
:data:`biped.linear_systems.MAX_CONDITION`), whose state becomes non-finite, whose takeoff velocity misses
the integral of eq. (12) (:func:`biped.stance.check_takeoff_velocity`), or that leaves the stance
without upward velocity, or whose links turn more than :data:`RESOLVED_ANGLE_STEP` rad in one step
(``unresolved``: the single path's UnresolvedMotionError) is marked with the cause (:data:`FAILURES`)
and the time (not recorded for ``unresolved``), gets NaN outcomes,
and drops out; the others go on.

Large N runs in chunks of ``chunk_size`` configurations: memory is that of one chunk's working arrays
(a few hundred arrays of ``chunk_size`` floats) plus about 40 numbers per configuration for the results.
Measured: 1,000,000 configurations in chunks of 5,000 on 2 worker processes, largest resident size 423 MB
(the parent, results included) and 336 MB per worker.
"""

from __future__ import annotations

import ctypes
import sys
from dataclasses import dataclass, field

import numpy as np

from . import jump
from .checks import CheckLimits, evaluate
from .gap import GapPolynomials
from .generated import batched as generated
from .kinematics import CHAIN
from .linear_systems import MAX_CONDITION, solve3_columns
from .parameters import PROFILES, Parameters
from .profiles import CORNER, END_VALUE
from .reduced_systems import ReducedSystems
from .trajectory import LOADED_FRACTION

#: Parameters that may differ from one configuration to the next (the rest are shared).
VARYING = ("phi1", "phi2", "phi3", "Ts", "kappa_y", "kappa_x", "profile")

#: Causes of a failed jump, as written in ``BatchResult.failure`` ("" for a jump that succeeded).
FAILURES = ("singular-stance", "non-finite-stance", "no-flight", "singular-flight", "non-finite-flight",
            "unreachable-stance", "unresolved")

#: Outcome names: :meth:`Trajectory.outcomes` with ``takeoff`` flattened, then :func:`checks.summary`'s,
#: then ``max_link_rate``: the largest |phi_i'| over the jump, rad/s (not in results.json). Where
#: ``dt * max_link_rate`` is not small the RK4 steps do not resolve the motion and the outcomes are not to
#: be trusted (two round-off-close implementations then disagree): see :data:`RESOLVED_ANGLE_STEP`.
OUTCOMES = ("takeoff_t", "takeoff_com_x", "takeoff_com_y", "takeoff_com_velocity_x", "takeoff_com_velocity_y",
            "flight_time", "foot_horizontal_distance", "foot_max_height", "com_max_height",
            "max_constraint_residual", "max_abs_angular_momentum", "max_abs_zmp",
            "takeoff_vertical_grf", "min_vertical_grf", "required_friction", "min_point_height",
            "knee_min", "knee_max", "hip_min", "hip_max", "max_link_rate")

#: Largest link rotation per RK4 step (rad), dt * max_link_rate, for ``BatchResult.resolved``: the
#: single-jump path raises UnresolvedMotionError beyond it (see :data:`biped.jump.RESOLVED_ANGLE_STEP`).
RESOLVED_ANGLE_STEP = jump.RESOLVED_ANGLE_STEP

(_SINGULAR_STANCE, _NONFINITE_STANCE, _NO_FLIGHT, _SINGULAR_FLIGHT, _NONFINITE_FLIGHT, _UNREACHABLE_STANCE,
 _UNRESOLVED) = range(1, 8)


@dataclass(frozen=True)
class BatchResult:
    """Summaries of N jumps.

    Attributes
    ----------
    params : Parameters
        The shared parameters (lengths, masses, inertias, g, dt); its own values of the varying ones
        are not used.
    parameters : dict of str to ndarray, shape (N,)
        Every varying parameter (:data:`VARYING`) per configuration; ``profile`` as strings.
    outcomes : dict of str to ndarray of float, shape (N,)
        :data:`OUTCOMES`, NaN where the jump failed. Units as in :class:`Trajectory` (m, s, m/s,
        kg m^2/s, N, rad).
    checks : dict of str to ndarray, shape (N,)
        :func:`biped.checks.evaluate` of the extremes (flags False where the jump failed).
    failure : ndarray of str, shape (N,)
        The cause (:data:`FAILURES`), ``""`` where the jump succeeded.
    failure_time : ndarray of float, shape (N,)
        When it failed, s (NaN for a success): the RK4 stage or sample time, as the single-jump path's
        exceptions report it.
    """

    params: Parameters
    parameters: dict
    outcomes: dict
    checks: dict
    failure: np.ndarray
    failure_time: np.ndarray

    def __len__(self) -> int:
        return len(self.failure)

    @property
    def ok(self) -> np.ndarray:
        """Mask of the jumps that succeeded, (N,)."""
        return self.failure == ""

    @property
    def resolved(self) -> np.ndarray:
        """Mask of the jumps whose links turn at most :data:`RESOLVED_ANGLE_STEP` rad per RK4 step, (N,)."""
        return self.outcomes["max_link_rate"] * self.params.dt <= RESOLVED_ANGLE_STEP

    def arrays(self) -> dict[str, np.ndarray]:
        """Flat name -> array mapping: parameters, outcomes, boolean check flags, ``resolved``, failure,
        failure_time."""
        flags = {k: v for k, v in self.checks.items() if v.dtype == bool}
        return {**self.parameters, **self.outcomes, **flags, "resolved": self.resolved, "failure": self.failure,
                "failure_time": self.failure_time}


def configurations(params: Parameters | None = None, n: int | None = None, **varying) -> dict[str, np.ndarray]:
    """Per-configuration values of :data:`VARYING`, checked, each of shape (N,).

    A missing one takes its value from ``params``. Raises ``ValueError`` naming the parameter (and the
    first bad configuration) for an unknown name, a non-finite value, Ts <= 0, dt > Ts or an unknown
    profile.
    """
    params = Parameters() if params is None else params
    unknown = sorted(set(varying) - set(VARYING))
    if unknown:
        raise ValueError(f"{unknown[0]}: not a parameter that can vary per configuration "
                         f"(those are: {' '.join(VARYING)})")
    values = {}
    for name in VARYING:
        value = varying.get(name)
        value = getattr(params, name) if value is None else value
        values[name] = np.asarray(value, dtype=str if name == "profile" else float)
        if values[name].ndim > 1:
            raise ValueError(f"{name}: expected a number or a 1-d array, got shape {values[name].shape}")
    sizes = {len(v) for v in values.values() if v.ndim == 1}
    if n is None:
        n = sizes.pop() if len(sizes) == 1 else (1 if not sizes else None)
    if n is None or any(s != n for s in sizes):
        raise ValueError("configurations: the varying parameters have different lengths "
                         + ", ".join(f"{k} {len(v)}" for k, v in values.items() if v.ndim == 1))
    values = {k: np.array(np.broadcast_to(v, (n,))) for k, v in values.items()}
    for name in VARYING[:-1]:
        bad = ~np.isfinite(values[name])
        if name == "Ts":
            bad |= ~(values[name] > 0.0)
        _raise_first(name, bad, values[name], "must be finite" + (" and positive" if name == "Ts" else ""))
    _raise_first("Ts", values["Ts"] < params.dt, values["Ts"], f"is smaller than dt = {params.dt!r} s")
    _raise_first("profile", ~np.isin(values["profile"], PROFILES), values["profile"],
                 f"is not a profile ({', '.join(PROFILES)})")
    return values


def _raise_first(name, bad, values, message):
    if np.any(bad):
        k = int(np.argmax(bad))
        raise ValueError(f"{name}: {values[k].item()!r} (configuration {k}) {message}")


def simulate_batch(params: Parameters | None = None, *, chunk_size: int = 10_000, workers: int = 1,
                   limits: CheckLimits = CheckLimits(), systems: str = "compact", progress=None,
                   **varying) -> BatchResult:
    """Simulate N jumps with RK4, the single-jump path's stepping rule and equations.

    Parameters
    ----------
    params : Parameters, optional
        Shared parameters (lengths, masses, inertias, g, dt) and defaults of the varying ones.
    chunk_size : int
        Configurations advanced together; memory grows with it, speed barely beyond a few thousand.
    workers : int
        Processes that run chunks side by side (forked; 1 runs everything in this process). Results
        do not depend on it, nor on ``chunk_size``.
    limits : CheckLimits
        Thresholds of the physical checks.
    systems : {"compact", "generated"}
        ``"compact"`` evaluates the reduced systems in the closed form of
        :mod:`biped.reduced_systems` (fast); ``"generated"`` calls :mod:`biped.generated.batched`
        (the single-jump path's functions; slower, for cross-checking).
    progress : callable, optional
        Called with the number of configurations done after each chunk (e.g. a tqdm bar's ``update``).
    **varying : float or array_like, shape (N,)
        Any of :data:`VARYING`: phi1, phi2, phi3 (rad), Ts (s), kappa_y, kappa_x, profile (str).

    Returns
    -------
    BatchResult
    """
    params = Parameters() if params is None else params
    if not (isinstance(chunk_size, (int, np.integer)) and chunk_size >= 1):
        raise ValueError(f"chunk_size: {chunk_size!r} must be a positive integer")
    if not (isinstance(workers, (int, np.integer)) and workers >= 1):
        raise ValueError(f"workers: {workers!r} must be a positive integer")
    if systems not in ("compact", "generated"):
        raise ValueError(f"systems: unknown systems {systems!r}; expected compact or generated")
    config = configurations(params, **varying)
    n = len(config["Ts"])
    keep_freed_memory()
    engine = _Engine(params, systems)
    outcomes = {name: np.full(n, np.nan) for name in OUTCOMES}
    failure = np.zeros(n, dtype=np.int8)
    failure_time = np.full(n, np.nan)
    parts = [slice(start, min(n, start + chunk_size)) for start in range(0, n, chunk_size)]
    for part, chunk in zip(parts, _map(engine.run, [{k: v[part] for k, v in config.items()} for part in parts],
                                       workers)):
        failure[part], failure_time[part] = chunk.pop("failure"), chunk.pop("failure_time")
        for name in OUTCOMES:
            outcomes[name][part] = chunk[name]
        if progress is not None:
            progress(part.stop - part.start)
    # a jump the steps do not resolve is noise: the single path raises UnresolvedMotionError; here it
    # fails with NaN outcomes (its max_link_rate, the evidence, is kept; the time is not recorded)
    unresolved = (failure == 0) & ~(outcomes["max_link_rate"] * params.dt <= RESOLVED_ANGLE_STEP)
    failure[unresolved] = _UNRESOLVED
    for name in OUTCOMES:
        if name != "max_link_rate":
            outcomes[name][unresolved] = np.nan
    checks = evaluate({k: outcomes[k] for k in ("takeoff_vertical_grf", "min_vertical_grf", "required_friction",
                                                "max_abs_zmp", "min_point_height", "knee_min", "knee_max",
                                                "hip_min", "hip_max")},
                      params.l0, params.total_mass * params.g, limits)
    names = np.array([""] + list(FAILURES))
    return BatchResult(params=params, parameters=config, outcomes=outcomes, checks=checks,
                       failure=names[failure], failure_time=failure_time)


def _map(function, items, workers):
    """``map(function, items)`` in order, in ``workers`` forked processes when that can help."""
    workers = min(workers, len(items))
    if workers <= 1:
        yield from map(function, items)
        return
    import multiprocessing

    method = "fork" if "fork" in multiprocessing.get_all_start_methods() else None
    with multiprocessing.get_context(method).Pool(workers) as pool:
        yield from pool.imap(function, items)


@dataclass
class _Running:
    """Per-configuration running summaries of one chunk, updated sample by sample."""

    n: int
    values: dict = field(default_factory=dict)

    NAMES_MAX = ("com_max_height", "foot_max_height", "max_constraint_residual", "max_abs_angular_momentum",
                 "max_abs_zmp", "required_friction", "knee_max", "hip_max", "max_link_rate")
    NAMES_MIN = ("min_vertical_grf", "min_point_height", "knee_min", "hip_min")
    NAMES_STATE = ("knee_last", "hip_last", "knee_turns", "hip_turns")

    def __post_init__(self):
        for name in self.NAMES_MAX:
            self.values[name] = np.full(self.n, -np.inf)
        for name in self.NAMES_MIN:
            self.values[name] = np.full(self.n, np.inf)
        for name in self.NAMES_STATE:
            self.values[name] = np.zeros(self.n)
        self.values["foot_max_height"][:] = 0.0  # the foot is on the ground through the stance

    def take(self, index) -> "_Running":
        part = _Running(len(index))
        part.values = {k: v[index] for k, v in self.values.items()}
        return part

    def put(self, index, part: "_Running") -> None:
        for k, v in part.values.items():
            self.values[k][index] = v


class _Engine:
    """The constants and the per-phase integration of one chunk."""

    def __init__(self, params: Parameters, systems: str):
        self.params = params
        self.reduced = ReducedSystems(params)
        self.systems = systems
        self.constants = params.model_constants
        self.dt, self.g, self.m = params.dt, params.g, params.total_mass
        self.l1, self.l2, self.l3 = params.lengths[1:]
        self.chain = (CHAIN * np.asarray(params.lengths[1:])).tolist()  # m, kinematics.CHAIN scaled

    # -- the systems, evaluated on the active prefix --------------------------------------------
    def stance_accelerations(self, th, thd, a_cm, trig, C):
        if self.systems == "generated":
            entries = generated.stance_reduced(th, thd, a_cm, self.constants)
        else:
            entries = self.reduced.stance(trig, thd, a_cm, C)
        return entries, solve3_columns(entries)

    def flight_rates(self, th, gx_d, gy_d, trig, C):
        if self.systems == "generated":
            entries = generated.flight_reduced(th, gx_d, gy_d, self.constants)
        else:
            entries = self.reduced.flight(trig, gx_d, gy_d, C)
        return entries, solve3_columns(entries)

    # -- one chunk ------------------------------------------------------------------------------
    def run(self, config: dict) -> dict:
        n = len(config["Ts"])
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            out = {name: np.full(n, np.nan) for name in OUTCOMES}
            failure = np.zeros(n, dtype=np.int8)
            failure_time = np.full(n, np.nan)
            running = _Running(n)
            takeoff = self.stance(config, running, failure, failure_time, out)
            alive = np.flatnonzero(failure == 0)
            vy0 = takeoff["vy"][alive]
            no_flight = alive[~(vy0 > 0.0)]
            failure[no_flight], failure_time[no_flight] = _NO_FLIGHT, config["Ts"][no_flight]
            alive = np.flatnonzero(failure == 0)
            self.flight(config, takeoff, alive, running, failure, failure_time, out)
            ok = failure == 0
            v = running.values
            for name in ("com_max_height", "foot_max_height", "max_constraint_residual", "max_abs_angular_momentum",
                         "max_abs_zmp", "required_friction", "min_vertical_grf", "min_point_height",
                         "max_link_rate"):
                out[name] = v[name]
            shift_knee = 2 * np.pi * np.round((config["phi2"] - config["phi1"] - np.pi / 2) / (2 * np.pi))
            shift_hip = 2 * np.pi * np.round((config["phi2"] - config["phi3"] - np.pi / 2) / (2 * np.pi))
            out["knee_min"], out["knee_max"] = v["knee_min"] - shift_knee, v["knee_max"] - shift_knee
            out["hip_min"], out["hip_max"] = v["hip_min"] - shift_hip, v["hip_max"] - shift_hip
            for name in OUTCOMES:
                out[name] = np.where(ok, out[name], np.nan)
        out["failure"], out["failure_time"] = failure, failure_time
        return out

    # -- samples --------------------------------------------------------------------------------
    def sample(self, v, k, trig, th, thd, momentum_row, foot_y):
        """Update the running summaries of the first ``k`` configurations with one sample each.

        ``foot_y`` is the ankle height (m): 0 in stance. Returns the CoM height above the ankle (m).
        """
        s1, s2, s3, c1, c2, c3 = trig
        (L10, _, _), (L20, L21, _), (L30, L31, L32) = self.chain
        K1, K2, K3 = self.reduced.K
        m = self.m
        # body coordinates relative to the ankle, as kinematics.body_coordinates builds them
        x1, y1 = L10 * c1, L10 * s1
        x2, y2 = L20 * c1 + L21 * c2, L20 * s1 + L21 * s2
        x3, y3 = L30 * c1 + L31 * c2 + L32 * c3, L30 * s1 + L31 * s2 + L32 * s3
        h1, h2, h3 = 0.5 * self.l1, 0.5 * self.l2, 0.5 * self.l3
        residual = np.maximum.reduce([
            np.abs(x1 - h1 * c1), np.abs(y1 - h1 * s1),
            np.abs(x2 - h2 * c2 - x1 - h1 * c1), np.abs(y2 - h2 * s2 - y1 - h1 * s1),
            np.abs(x3 - h3 * c3 - x2 - h2 * c2), np.abs(y3 - h3 * s3 - y2 - h2 * s2)])
        _max(v["max_constraint_residual"], k, residual)
        # lowest drawn point: ankle (and foot ends) at foot_y, then knee, hip, head
        knee = self.l1 * s1
        hip = knee + self.l2 * s2
        head = hip + self.l3 * s3
        _min(v["min_point_height"], k, foot_y + np.minimum(np.minimum(np.minimum(knee, hip), head), 0.0))
        H = momentum_row[0] * thd[0] + momentum_row[1] * thd[1] + momentum_row[2] * thd[2]
        _max(v["max_abs_angular_momentum"], k, np.abs(H))
        _max(v["max_link_rate"], k, np.maximum(np.maximum(np.abs(thd[0]), np.abs(thd[1])), np.abs(thd[2])))
        self._flexion(v, k, "knee", th[1] - th[0])
        self._flexion(v, k, "hip", th[1] - th[2])
        return (K1 * s1 + K2 * s2 + K3 * s3) / m

    @staticmethod
    def _flexion(v, k, name, raw):
        """Running ``np.unwrap`` of a joint angle (checks.joint_flexion), and its min and max."""
        last, turns = v[f"{name}_last"][:k], v[f"{name}_turns"][:k]
        step = raw - last
        jump = np.abs(step) >= np.pi
        if np.any(jump):
            wrapped = np.mod(step + np.pi, 2 * np.pi) - np.pi
            wrapped = np.where((wrapped == -np.pi) & (step > 0), np.pi, wrapped)
            turns += np.where(jump, wrapped - step, 0.0)
        v[f"{name}_last"][:k] = raw
        value = raw + turns
        _min(v[f"{name}_min"], k, value)
        _max(v[f"{name}_max"], k, value)

    # -- stance ---------------------------------------------------------------------------------
    def stance(self, config, running, failure, failure_time, out):
        """Integrate the stance of every configuration; fill the takeoff outcomes.

        Returns the takeoff state (in the chunk's order): theta (3, n), theta_d (3, n), CoM velocity.
        """
        dt, g, m = self.dt, self.g, self.m
        Ts = config["Ts"]
        corner = CORNER * Ts
        n1 = np.maximum(1, np.ceil(corner / dt - 1e-9))
        n2 = np.maximum(1, np.ceil((Ts - corner) / dt - 1e-9))
        steps = (n1 + n2).astype(np.int64)
        order = np.argsort(-steps, kind="stable")
        k_of = np.searchsorted(-steps[order], -np.arange(int(steps.max()) + 1), side="left")  # steps > j

        Ts, corner, n1, n2 = Ts[order], corner[order], n1[order], n2[order]
        span = Ts - corner
        width = (1.0 - CORNER) * Ts
        end = np.zeros(len(Ts))  # yddot_cm(Ts) / g of each configuration's profile
        for name, value in END_VALUE.items():
            end[config["profile"][order] == name] = value
        end_g = end * g
        th = np.stack([config["phi1"][order], config["phi2"][order], config["phi3"][order]])
        thd = np.zeros_like(th)
        run = running.take(order)
        v = run.values
        v["knee_last"][:] = th[1] - th[0]
        v["hip_last"][:] = th[1] - th[2]
        code = np.zeros(len(Ts), dtype=np.int8)
        when = np.full(len(Ts), np.nan)

        def time_of(j, k):
            """Sample j of the first k configurations' stance grids (profiles.stance_times), s."""
            return np.where(j <= n1[:k], corner[:k] * j / n1[:k], corner[:k] + span[:k] * (j - n1[:k]) / n2[:k])

        def profile(t, k):
            """Eq. (12) at times t (profiles.com_acceleration), m/s^2."""
            s = (t - corner[:k]) / width[:k]
            return np.where(s <= 0.0, 2.0 * g, end_g[:k] * s + 2.0 * g * (1.0 - s))

        def rates(t, x, k, trig=None):
            """RK4's f(t, x) for the first k configurations, failing those with a singular system."""
            th_, thd_ = x[:3], x[3:]
            trig = self.reduced.trig(th_) if trig is None else trig
            C = self.reduced.differences(trig)
            entries, (a0, a1, a2, ok) = self.stance_accelerations(th_, thd_, profile(t, k), trig, C)
            _fail(code, when, ~ok, t, k, _SINGULAR_STANCE, entries, _NONFINITE_STANCE)
            return np.stack([thd_[0], thd_[1], thd_[2], a0, a1, a2]), trig, C, entries

        def take_sample(k, trig, C, x, acc, entries):
            com_y = self.sample(v, k, trig, x[:3], x[3:], self.reduced.momentum_row(C), 0.0)
            _max(v["com_max_height"], k, com_y)
            # eq. (11): R = m (xdd_cm, ydd_cm + g); eq. (14)'s left side is row 3 of M thdd - c
            _, (ax, ay) = self.reduced.com_rates(trig, x[3:], acc)
            Rx, Ry = m * ax, m * (ay + g)
            moment = entries[6] * acc[0] + entries[7] * acc[1] + entries[8] * acc[2] - entries[11]
            loaded = Ry > LOADED_FRACTION * m * g
            _min(v["min_vertical_grf"], k, Ry)
            _max(v["required_friction"], k, np.where(loaded, np.abs(Rx) / Ry, -np.inf))
            _max(v["max_abs_zmp"], k, np.where(loaded, np.abs(moment / Ry), -np.inf))
            return Ry

        shifted = self.reduced.shifted_trig
        x = np.concatenate([th, thd])
        t = time_of(0, len(Ts))
        trig = None
        for j in range(len(k_of) - 1):
            k = int(k_of[j])  # configurations with a step j -> j + 1
            xk, tk = x[:, :k], t[:k]
            t_next = time_of(j + 1, k)
            h = t_next - tk
            half = 0.5 * h
            k1, trig1, C1, e1 = rates(tk, xk, k, None if trig is None else trig[:, :k])
            take_sample(k, trig1, C1, xk, k1[3:], e1)
            step = half * k1
            k2, *_ = rates(tk + half, xk + step, k, shifted(trig1, xk[:3], step[:3]))
            step = half * k2
            k3, *_ = rates(tk + half, xk + step, k, shifted(trig1, xk[:3], step[:3]))
            step = h * k3
            k4, *_ = rates(tk + h, xk + step, k, shifted(trig1, xk[:3], step[:3]))
            xn = xk + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
            trig = self.reduced.trig(xn[:3])
            xn[3:] = self._project(t_next, xn[3:], trig, corner[:k], width[:k], end[:k])
            _fail(code, when, ~np.all(np.isfinite(xn), axis=0), t_next, k, _NONFINITE_STANCE)
            x[:, :k] = xn
            t[:k] = t_next

        # the takeoff sample t = Ts: checked and summarised like the others (stance.check_conditions)
        k = len(Ts)
        acc, trig, C, entries = rates(t, x, k)
        Ry = take_sample(k, trig, C, x, acc[3:], entries)
        ox, oy = self.reduced.com_offset(trig)
        vx, vy = self.reduced.com_rates(trig, x[3:])
        # stance.check_takeoff_velocity: a stance too close to singular for its steps misses eq. (12)
        planned = self._planned_vy(Ts, corner, width, end)
        missed = ~(np.abs(vy - planned) <= 1e-6 * np.maximum(np.abs(planned), 1.0))
        _fail(code, when, missed, t, k, _UNREACHABLE_STANCE)
        restore = np.empty_like(order)
        restore[order] = np.arange(len(order))
        running.put(order, run)
        failure[:] = code[restore]
        failure_time[:] = when[restore]
        for name, value in (("takeoff_t", t), ("takeoff_com_x", ox), ("takeoff_com_y", oy),
                            ("takeoff_com_velocity_x", vx), ("takeoff_com_velocity_y", vy),
                            ("takeoff_vertical_grf", Ry)):
            out[name] = value[restore]
        return {"th": np.ascontiguousarray(x[:3, restore]), "t": t[restore], "x": ox[restore], "y": oy[restore],
                "vx": vx[restore], "vy": vy[restore]}

    def _planned_vy(self, t, corner, width, end):
        """ydot_cm(t), the integral of eq. (12) (profiles.com_vertical_velocity), m/s."""
        g = self.g
        s = (t - corner) / width
        return np.where(t <= corner, 2.0 * g * t,
                        2.0 * g * corner + width * g * (end * s * s / 2.0 + 2.0 * (s - s * s / 2.0)))

    def _project(self, t, thd, trig, corner, width, end):
        """stance.simulate_stance's projection of theta_d onto ydot_cm(t) and H_cm = 0 (least change)."""
        g = self.g
        s1, s2, s3, c1, c2, c3 = trig
        K1, K2, K3 = (k / self.m for k in self.reduced.K)
        u = (K1 * c1, K2 * c2, K3 * c3)  # d(y_cm - y0)/d theta
        v = self.reduced.momentum_row(self.reduced.differences(trig, sines=False))
        w = thd
        vy = self._planned_vy(t, corner, width, end)
        miss_u = vy - (u[0] * w[0] + u[1] * w[1] + u[2] * w[2])
        miss_v = -(v[0] * w[0] + v[1] * w[1] + v[2] * w[2])
        uu = u[0] * u[0] + u[1] * u[1] + u[2] * u[2]
        uv = u[0] * v[0] + u[1] * v[1] + u[2] * v[2]
        vv = v[0] * v[0] + v[1] * v[1] + v[2] * v[2]
        det = uu * vv - uv * uv
        a, b = (vv * miss_u - uv * miss_v) / det, (uu * miss_v - uv * miss_u) / det
        return np.stack([w[0] + a * u[0] + b * v[0], w[1] + a * u[1] + b * v[1], w[2] + a * u[2] + b * v[2]])

    # -- flight ---------------------------------------------------------------------------------
    def flight(self, config, takeoff, alive, running, failure, failure_time, out):
        """Integrate the flight of the configurations ``alive`` (chunk indices); fill their outcomes."""
        if len(alive) == 0:
            return
        dt, g = self.dt, self.g
        x0, y0, vx0, vy0 = (takeoff[k][alive] for k in ("x", "y", "vx", "vy"))
        gap = GapPolynomials.solve(x0, y0, vx0, vy0, g, config["kappa_x"][alive], config["kappa_y"][alive])
        Tf = gap.Tf
        steps = np.maximum(1, np.ceil(Tf / dt - 1e-9)).astype(np.int64)
        order = np.argsort(-steps, kind="stable")
        k_of = np.searchsorted(-steps[order], -np.arange(int(steps.max()) + 1), side="left")
        index = alive[order]
        Tf, nf = Tf[order], steps[order].astype(float)
        x0, y0, vx0, vy0 = x0[order], y0[order], vx0[order], vy0[order]
        t0 = takeoff["t"][index]
        # rates of the gap polynomials, highest power first (flight._rate_coefficients)
        rx = [k * gap.bx[k][order] for k in range(1, 5)][::-1]
        ry = [k * gap.ay[k][order] for k in range(1, 6)][::-1]
        th = np.ascontiguousarray(takeoff["th"][:, index])  # C order: each angle's row contiguous
        run = running.take(index)
        v = run.values
        code = np.zeros(len(index), dtype=np.int8)
        when = np.full(len(index), np.nan)

        def horner(coefficients, s, k):
            result = coefficients[0][:k]
            for a in coefficients[1:]:
                result = result * s + a[:k]
            return result

        def rates(s, theta, k, gap_rates=None, trig=None):
            """RK4's f(tau, theta) for the first k configurations, failing those with a singular system."""
            trig = self.reduced.trig(theta) if trig is None else trig
            C = self.reduced.differences(trig, sines=False)
            gx_d, gy_d = (horner(rx, s, k), horner(ry, s, k)) if gap_rates is None else gap_rates
            entries, (w0, w1, w2, ok) = self.flight_rates(theta, gx_d, gy_d, trig, C)
            _fail(code, when, ~ok, t0[:k] + s, k, _SINGULAR_FLIGHT, entries,
                  _NONFINITE_FLIGHT)
            return np.stack([w0, w1, w2]), trig, C, entries

        def take_sample(k, tau, theta, thd, trig, C, entries):
            com_y = y0[:k] + vy0[:k] * tau - 0.5 * g * tau**2  # eq. (16), corrected
            foot_y = com_y - self.reduced.com_offset(trig)[1]
            self.sample(v, k, trig, theta, thd, entries[6:9], foot_y)
            _max(v["com_max_height"], k, com_y)
            _max(v["foot_max_height"], k, foot_y)

        shifted = self.reduced.shifted_trig
        tau = np.zeros(len(index))
        for j in range(len(k_of) - 1):
            k = int(k_of[j])  # configurations with a step j -> j + 1
            thk, sk = th[:, :k], tau[:k]
            s_next = Tf[:k] * (j + 1) / nf[:k]
            h = s_next - sk
            half = 0.5 * h
            k1, trig1, C1, e1 = rates(sk, thk, k)
            if j > 0:  # sample 0 is the takeoff, summarised with the stance
                take_sample(k, sk, thk, k1, trig1, C1, e1)
            middle = (horner(rx, sk + half, k), horner(ry, sk + half, k))  # shared by stages 2 and 3
            step = half * k1
            k2, *_ = rates(sk + half, thk + step, k, middle, shifted(trig1, thk, step))
            step = half * k2
            k3, *_ = rates(sk + half, thk + step, k, middle, shifted(trig1, thk, step))
            step = h * k3
            k4, *_ = rates(sk + h, thk + step, k, None, shifted(trig1, thk, step))
            thn = thk + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
            _fail(code, when, ~np.all(np.isfinite(thn), axis=0), t0[:k] + s_next, k, _NONFINITE_FLIGHT)
            th[:, :k] = thn
            tau[:k] = s_next

        # the landing sample tau = Tf
        k = len(index)
        thd, trig, C, entries = rates(tau, th, k)
        take_sample(k, tau, th, thd, trig, C, entries)
        landing_x = x0 + vx0 * tau - self.reduced.com_offset(trig)[0]
        running.put(index, run)
        failure[index] = code
        failure_time[index] = when
        out["flight_time"][index] = (t0 + tau) - t0
        out["foot_horizontal_distance"][index] = landing_x - 0.0


_MALLOC_TUNED = []


def keep_freed_memory() -> None:
    """Let glibc keep freed memory in the process instead of returning it to the system at once.

    Each RK4 stage makes a few hundred short-lived arrays of ``chunk_size`` floats. With glibc's
    defaults the top of the heap is trimmed whenever 128 kB are free, and every array then faults its
    pages back in: measured 3-4 times slower. Raising the trim threshold to 256 MB (and the mmap
    threshold to 32 MB) keeps the memory of one chunk's working set; it is process-wide and done once.
    Elsewhere than glibc it does nothing.
    """
    if _MALLOC_TUNED or not sys.platform.startswith("linux"):
        return
    _MALLOC_TUNED.append(True)
    try:
        libc = ctypes.CDLL("libc.so.6")
        libc.mallopt(-1, 256 * 2**20)  # M_TRIM_THRESHOLD
        libc.mallopt(-3, 32 * 2**20)  # M_MMAP_THRESHOLD
    except (OSError, AttributeError):
        pass


def _fail(code, when, bad, t, k, cause, entries=None, nonfinite_cause=None):
    """Mark the first ``k`` configurations where ``bad`` (and not failed yet) with ``cause`` at ``t``.

    A system with a non-finite entry (the state overflowed) counts as ``nonfinite_cause``.
    """
    new = bad & (code[:k] == 0)
    if np.any(new):
        cause = np.full(k, cause, dtype=code.dtype)
        if entries is not None:
            finite = np.logical_and.reduce([np.isfinite(e) for e in np.broadcast_arrays(*entries)])
            cause[~finite] = nonfinite_cause
        code[:k][new] = cause[new]
        when[:k][new] = t[new]


def _max(target, k, value):
    np.maximum(target[:k], value, out=target[:k])


def _min(target, k, value):
    np.minimum(target[:k], value, out=target[:k])
