"""The designer: the paper's method searched for a safe forward jump of a given foot travel.

Given a foot travel ``D`` (m, foot to foot) and a limit preset (:mod:`biped.analysis.limits`, default
``h1``), :func:`design` looks for the jump of the paper's method with a planned landing
(:mod:`biped.engine.landing`) that

- travels at least ``D`` and flies at least ``min_flight`` s (0.35 s: a 1 m jump's flight);
- passes every check of :mod:`biped.analysis.checks` under the preset (ground, friction, ZMP, joint
  ranges, the 5 ms averaged landing force, joint torques, speeds and powers) and ends standing at rest;
- has the largest **margin**: the smallest, over every limit, of the normalised room left,
  ``1 - peak / limit`` for each joint's torque, speed and power, the landing force and the friction,
  and the room to each end of the knee, hip and ankle ranges over the range's width (:func:`margins`).
  A margin of 0.1 means that no quantity comes closer than 10 % of its limit.

The variables: the initial posture (phi1, phi2 and the hip flexion phi2 - phi3), Ts, the stance profile
(``paper`` or ``zero-force``, eq. 12), kappa_y, kappa_x, and the landing plan (touchdown height, drop,
rise; its rise time fixed at :data:`RISE_TIME`). Two families (``family``, :data:`FAMILIES`):

- ``torso`` (the default; :data:`VARIABLES`), the extension: the torso-pitch landing of
  :mod:`biped.engine.torso_landing` (CoM path and torso pitch prescribed, the ZMP free within the foot),
  with its touchdown offset, settle time, torso rest angle and torso time. The screen sets the touchdown
  offset to the one whose point-mass ZMP is least (:func:`best_offset`) and drops the candidates whose
  point-mass ZMP leaves the foot; the evolution strategy then varies the offset with the rest;
- ``paper`` (:data:`PAPER_VARIABLES`): the landing with the ZMP at the foot centre and H_cm = 0 of
  :mod:`biped.engine.landing`, its touchdown at the capture gap.

**The search.** Three stages within a bound: a count of whole simulations (``simulations``, default
:data:`SIMULATIONS`), so that the answer is the same on every machine, or, only when asked for, a
wall-clock ``budget`` in seconds (whose answer depends on the machine's speed):

1. a seeded sample of ``samples`` candidates (default :data:`SAMPLES`) is screened in closed form: the
   takeoff state from the compiled kernel (:func:`biped.analysis.batch.simulate_batch`, the stance is the
   same with any flight), then the touchdown (ballistic CoM, eqs. 15-16, down to the touchdown height),
   the capture gap (:func:`biped.engine.landing.capture_gap`; the torso family: :func:`best_offset`), the
   foot travel D = x_cm(Tf) - X and the landing's vertical force from its profile
   (:class:`biped.engine.landing.VerticalProfile`, R_y = m (yddot + g));
2. the screened candidates that reach D are simulated whole (the landing-aware flight and the landing
   phase, :func:`biped.engine.jump.simulate`, at ``search_dt``, without error control), best screened
   force margin first, and judged by every check, until those are done or the bound is reached;
3. a (1+1) evolution strategy (seeded Gaussian steps of 10 % of each range, widened by 1.5 on success and
   narrowed by 0.9 on failure) from the best of them, up to the bound: a step is kept when it
   reaches D with a larger margin (and passes, once a passing jump is known);

the winner is simulated again at the parameters' own dt with step-doubling error control over the
whole jump (landing included) and judged again: that is the answer. When no candidate passes, the answer
says so and names the limit that binds: the one with the smallest margin in the candidate of largest
margin among those that reach D.

Results are plain JSON (:meth:`Design.row`) so that :func:`biped.io.cache.cached` can keep them keyed by
the inputs and the source (``python -m biped design``).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from ..engine.jump import simulate
from ..engine.landing import LandingPlan, VerticalProfile, capture_gap
from ..engine.torso_landing import horizontal_path
from ..errors import JumpError
from ..model.gap import touchdown_time
from ..model.kinematics import sole_length
from ..model.parameters import Parameters
from ..model.zmp import point_mass_zmp
from .batch import simulate_batch
from .checks import check_jump
from .limits import JOINTS, CheckLimits

#: The searched variables of the paper's family (the landing with H_cm = 0): rad, rad, rad (hip flexion
#: phi2 - phi3), s, -, -, m, m, m, and the profile.
PAPER_VARIABLES = ("phi1", "phi2", "hip", "Ts", "kappa_y", "kappa_x", "touchdown_height", "drop", "rise")
#: The extended family's (the torso-pitch landing, :mod:`biped.engine.torso_landing`): the same and the
#: touchdown offset (m, CoM minus foot), the settle time (s), the torso's rest angle phi3 (rad) and its
#: time to rest (s).
VARIABLES = PAPER_VARIABLES + ("touchdown_offset", "settle_time", "torso", "torso_time")
#: Their search ranges.
RANGES = {"phi1": (0.6, 1.45), "phi2": (2.2, 3.4), "hip": (0.5, 2.4), "Ts": (0.07, 0.22), "kappa_y": (0.4, 0.95),
          "kappa_x": (0.8, 1.9), "touchdown_height": (0.45, 0.85), "drop": (0.08, 0.4), "rise": (0.0, 0.3),
          "touchdown_offset": (-0.3, 0.0), "settle_time": (0.3, 1.0), "torso": (0.9, 1.7),
          "torso_time": (0.3, 1.5)}
#: The screen keeps a torso-pitch landing whose point-mass ZMP (:func:`biped.model.zmp.point_mass_zmp` of :meth:`TorsoPaths.com_motion`) stays
#: within this fraction of the half foot (the links' rotation moves the landing's own ZMP).
SCREEN_ZMP = 1.0
#: The families: ``torso`` (default, the extended) and ``paper`` (the landing of eqs. 13-14).
FAMILIES = {"torso": VARIABLES, "paper": PAPER_VARIABLES}
PROFILES = ("paper", "zero-force")
#: The landing's rise time, s (fixed).
RISE_TIME = 0.8
#: The search's default bound: whole simulations (stages 2 and 3 together, each at ``search_dt``). A count,
#: not a time, so that the answer does not depend on the machine.
SIMULATIONS = 300
#: The candidates screened by default (stage 1).
SAMPLES = 2000
#: :func:`explore`'s default bound: whole simulations of screened candidates (a count, so that the
#: envelope does not depend on the machine).
EXPLORE_SIMULATIONS = 40
#: The flags every safe jump must pass (besides its margins).
FLAGS = ("unilateral_contact", "friction_ok", "zmp_inside_support", "above_ground", "joint_limits_ok", "grf_ok",
         "torque_ok", "speed_ok", "power_ok", "ankle_range_ok")


def margins(checks: dict, limits: CheckLimits, weight: float) -> dict[str, float]:
    """The normalised room to each limit (1, nothing used; 0, on the limit; < 0, beyond it), from a
    :func:`biped.analysis.checks.check_jump` record; ``weight`` m g (N). Module docstring."""
    out = {}
    for j in JOINTS:
        for kind in ("torque", "speed", "power"):
            out[f"{j} {kind}"] = 1.0 - checks[f"peak_{kind}_{j}"] / getattr(limits, f"{j}_{kind}")
    out["landing force"] = 1.0 - checks["max_vertical_grf_averaged"] / (limits.max_grf * weight)
    out["friction"] = 1.0 - checks["required_friction"] / limits.mu
    for joint in ("knee", "hip"):
        low, high = getattr(limits, f"{joint}_min"), getattr(limits, f"{joint}_max")
        out[f"{joint} flexion max"] = (high - checks[f"{joint}_max_flexion"]) / (high - low)
        out[f"{joint} flexion min"] = (checks[f"{joint}_min_flexion"] - low) / (high - low)
    if "ankle_min_angle" in checks:  # a record without the ankle's extremes leaves its range out
        width = limits.ankle_max - limits.ankle_min
        out["ankle angle max"] = (limits.ankle_max - checks["ankle_max_angle"]) / width
        out["ankle angle min"] = (checks["ankle_min_angle"] - limits.ankle_min) / width
    return out


@dataclass(frozen=True)
class Candidate:
    """One point of the search: ``values`` of :data:`VARIABLES` and the ``profile``."""

    values: tuple
    profile: str
    family: str = "torso"

    def parameters(self, base: Parameters, dt: float) -> Parameters:
        v = dict(zip(FAMILIES[self.family], self.values))
        return base.replace(phi1=v["phi1"], phi2=v["phi2"], phi3=v["phi2"] - v["hip"], Ts=v["Ts"],
                            kappa_y=v["kappa_y"], kappa_x=v["kappa_x"], profile=self.profile, dt=dt)

    def plan(self, rest_tolerance: float = LandingPlan.rest_tolerance) -> LandingPlan:
        v = dict(zip(FAMILIES[self.family], self.values))
        torso = {} if self.family == "paper" else {"torso": v["torso"], "touchdown_offset": v["touchdown_offset"],
                                                    "settle_time": v["settle_time"], "torso_time": v["torso_time"]}
        return LandingPlan(touchdown_height=v["touchdown_height"], drop=v["drop"], rise=v["rise"],
                           rise_time=RISE_TIME, rest_tolerance=rest_tolerance, **torso)


@dataclass(frozen=True)
class Design:
    """The designer's answer. ``feasible``: a jump reaching D with every check passing was found and
    holds when simulated again with error control. ``binding``: the limit with the smallest margin
    (of the answer, or of the best candidate that reaches D when none is feasible)."""

    D: float
    feasible: bool
    message: str
    params: Parameters | None = None
    plan: LandingPlan | None = None
    margin: float = math.nan
    binding: str | None = None
    margins: dict = field(default_factory=dict)
    travel: float = math.nan
    flight_time: float = math.nan
    screened: int = 0
    simulated: int = 0
    reaching: int = 0
    seconds: float = 0.0

    def row(self) -> dict:
        """The answer as plain JSON."""
        return {"D": self.D, "feasible": self.feasible, "message": self.message,
                "parameters": self.params.as_dict() if self.params else None,
                "plan": self.plan.as_dict() if self.plan else None, "margin": self.margin, "binding": self.binding,
                "margins": self.margins, "travel": self.travel, "flight_time": self.flight_time,
                "screened": self.screened, "simulated": self.simulated, "reaching": self.reaching,
                "seconds": self.seconds}


def sample(n: int, seed: int, family: str = "torso") -> list[Candidate]:
    """``n`` candidates drawn uniformly from :data:`RANGES` (seeded) for the ``family``'s variables, both
    profiles alternately, with the initial knee flexion phi2 - phi1 inside (0.2, 2.0) rad."""
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        values = tuple(float(rng.uniform(*RANGES[name])) for name in FAMILIES[family])
        if 0.2 < values[1] - values[0] < 2.0 and values[7] < values[6] - 0.1:
            out.append(Candidate(values, PROFILES[len(out) % 2], family))
    return out


def best_offset(profile: VerticalProfile, vx: float, settle_time: float) -> tuple[float, float]:
    """The touchdown offset X (m, in :data:`RANGES`) whose torso-pitch landing has the smallest largest
    point-mass ZMP (:func:`biped.model.zmp.point_mass_zmp`), and that ZMP (m):
    bounded Brent minimisation (scipy) of max |x_zmp| over 300 samples of the landing."""
    from scipy.optimize import minimize_scalar

    s = np.linspace(0.0, max(profile.end, settle_time), 300)
    vertical = profile.derivative(s), profile.derivative(s, 2)  # y, yddot (TorsoPaths.com_motion's): one for every X

    def worst(X):
        path = horizontal_path(X, vx, profile, settle_time)
        return float(np.nanmax(np.abs(point_mass_zmp(path.derivative(s), path.derivative(s, 2), *vertical,
                                                     profile.g))))

    found = minimize_scalar(worst, bounds=RANGES["touchdown_offset"], method="bounded", options={"xatol": 1e-4})
    return float(found.x), float(found.fun)


def screen(candidates: list[Candidate], base: Parameters, limits: CheckLimits, dt: float) -> list[dict]:
    """Closed-form estimates of each candidate (module docstring, stage 1): foot travel ``D`` (m),
    flight time ``Tf`` (s), the landing's peak vertical force in weights ``grf`` (its profile, before
    the drop is re-solved); NaN where the stance fails or the landing cannot be planned. For the torso
    family the candidate's touchdown offset is replaced (in ``candidates``) by :func:`best_offset`'s and
    the candidate dropped (NaN) unless that point-mass ZMP is within :data:`SCREEN_ZMP` of the half foot."""
    v = np.array([c.values for c in candidates])
    hip = v[:, 2]
    batch = simulate_batch(base.replace(dt=dt), phi1=v[:, 0], phi2=v[:, 1], phi3=v[:, 1] - hip, Ts=v[:, 3],
                           kappa_y=v[:, 4], kappa_x=v[:, 5], profile=np.array([c.profile for c in candidates]),
                           limits=limits)
    o = batch.outcomes
    g = base.g
    rows = []
    for k, c in enumerate(candidates):
        row = {"D": math.nan, "Tf": math.nan, "grf": math.nan}
        rows.append(row)
        x0, y0, vx, vy = (o[f"takeoff_com{s}"][k] for s in ("_x", "_y", "_velocity_x", "_velocity_y"))
        Y, drop, rise = c.values[6], c.values[7], c.values[8]
        if batch.failure[k] or not vy > 0 or not np.isfinite(x0):
            continue
        try:
            plan = c.plan()
            Tf = touchdown_time(y0, vy, g, Y)
            vy_td = -math.sqrt(vy * vy + 2.0 * g * (y0 - Y))
            X = capture_gap(Y, vx, vy_td, g, plan, dt) if plan.torso is None else plan.touchdown_offset
            profile = VerticalProfile.solve(Y, vy_td, g, drop, rise, RISE_TIME)
        except (JumpError, ValueError):
            continue
        s = np.linspace(0.0, profile.T1, 200)
        if plan.torso is not None:  # the torso-pitch landing: the offset of least point-mass ZMP, in the foot
            X, row["zmp"] = best_offset(profile, vx, plan.settle_time)
            if not row["zmp"] <= SCREEN_ZMP * sole_length(base) / 2:
                continue
            values = dict(zip(VARIABLES, c.values), touchdown_offset=X)
            candidates[k] = Candidate(tuple(values[name] for name in VARIABLES), c.profile, c.family)
        row.update({"D": float(x0 + vx * Tf - X), "Tf": float(Tf),
                    "grf": float(np.max(profile.acceleration(s)) / g + 1.0)})
    return rows


def evaluate(candidate: Candidate, base: Parameters, limits: CheckLimits, dt: float,
             error_control: bool = False, rest_tolerance: float = 1e-3):
    """Simulate a candidate whole and judge it: (trajectory, checks, margins) or None if it fails."""
    params = candidate.parameters(base, dt)
    try:
        r = simulate(params, landing=candidate.plan(rest_tolerance), error_control=error_control)
        checks = check_jump(r, limits)
    except (JumpError, ValueError):
        return None
    m = margins(checks, limits, params.total_mass * params.g)
    return r, checks, m


#: During the search (at ``search_dt``) a point may be this far below the ground (m): the touchdown
#: puts the foot on it to ~1e-9 m at 1 ms, a little less exactly at 2 ms. The answer is judged by the
#: preset's own ``ground_tolerance`` at the parameters' dt.
SEARCH_GROUND_TOLERANCE = 1e-6


def _score(r, checks, m, D, min_flight, obstacle=0.0, search=True):
    """(reaches, passes, margin): ``reaches`` D and the flight time (and clears a wall of height
    ``obstacle`` m at D/2 with the foot, :func:`biped.analysis.inverse_problem.wall_clearance`), ``passes``
    every flag and stands."""
    from .inverse_problem import wall_clearance

    reaches = r.foot_horizontal_distance >= D and r.flight_time >= min_flight \
        and (obstacle <= 0 or wall_clearance(r, D) >= obstacle)
    stands = bool(r.landing_info is not None)
    flags = [k for k in FLAGS if not (search and k == "above_ground")]
    ground = checks["min_point_height"] >= -SEARCH_GROUND_TOLERANCE if search else True
    passes = reaches and stands and ground and all(bool(checks[k]) for k in flags)
    return reaches, passes, min(m.values())


def design(D: float, *, obstacle: float = 0.0, limits: CheckLimits = CheckLimits(), base: Parameters | None = None,
           simulations: int | None = None, budget: float | None = None,
           samples: int = SAMPLES, seed: int = 0, min_flight: float = 0.35, search_dt: float = 2e-3,
           family: str = "torso") -> Design:
    """The safe jump of at least ``D`` m with the largest margin (module docstring).

    The search stops after ``simulations`` whole simulations (default :data:`SIMULATIONS`), so that its
    answer does not depend on the machine's speed; given ``budget`` (s) and no ``simulations``, it stops
    after that much wall time instead (the final check with error control comes after either; the
    seconds are reported). ``samples`` candidates screened; ``seed`` of the sample; ``obstacle`` m, a
    thin wall at D/2 the foot must clear (0: none); ``family`` (:data:`FAMILIES`) the landing searched.
    Raises ValueError naming a bad argument.
    """
    if family not in FAMILIES:
        raise ValueError(f"family: unknown family {family!r}; expected one of {', '.join(FAMILIES)}")
    if isinstance(obstacle, bool) or not isinstance(obstacle, (int, float)) or not 0 <= obstacle < math.inf:
        raise ValueError(f"obstacle: {obstacle!r} must be a finite number >= 0, m")
    numbers = (("D", D, 0.0), ("min_flight", min_flight, -1e-300), ("search_dt", search_dt, 0.0))
    for name, value, low in numbers + ((("budget", budget, 0.0),) if budget is not None else ()):
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value <= low:
            raise ValueError(f"{name}: {value!r} must be a positive finite number")
    for name, value in (("samples", samples),) + ((("simulations", simulations),) if simulations is not None else ()):
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise ValueError(f"{name}: {value!r} must be a positive integer")
    if simulations is None and budget is None:
        simulations = SIMULATIONS
    start = time.perf_counter()

    def spent():
        return simulated >= simulations if simulations is not None else time.perf_counter() - start > budget

    base = Parameters() if base is None else base
    candidates = sample(samples, seed, family)
    rows = screen(candidates, base, limits, search_dt)
    weight_limit = limits.max_grf
    # the candidates that reach D by the screen, least landing force first
    order = [k for k in np.argsort([r["grf"] if np.isfinite(r["grf"]) else np.inf for r in rows])
             if np.isfinite(rows[k]["D"]) and rows[k]["D"] >= D and rows[k]["Tf"] >= min_flight]
    reaching = len(order)
    best, best_any, simulated = None, None, 0
    simulated = 0
    for k in order:
        if spent():
            break
        if rows[k]["grf"] > 1.5 * weight_limit and best_any is not None:
            break  # the rest land harder still
        result = evaluate(candidates[k], base, limits, search_dt)
        simulated += 1
        if result is None:
            continue
        reaches, passes, margin = _score(*result, D, min_flight, obstacle)
        if reaches and (best_any is None or margin > best_any[1]):
            best_any = (k, margin, result)
        if passes and (best is None or margin > best[1]):
            best = (k, margin, result)
    # stage 3: a (1+1) evolution strategy from the best candidate that reaches D, for the budget left
    rng = np.random.default_rng(seed + 1)
    names = FAMILIES[family]
    width = np.array([RANGES[name][1] - RANGES[name][0] for name in names])
    incumbent = best if best is not None else best_any
    step = 0.1
    while incumbent is not None and not spent():
        k0, margin0, _ = incumbent
        values = np.array(candidates[k0].values) + rng.normal(0.0, step, len(names)) * width
        low, high = (np.array([RANGES[name][i] for name in names]) for i in (0, 1))
        values = np.clip(values, low, high)
        if not (0.2 < values[1] - values[0] < 2.0 and values[7] < values[6] - 0.1):
            continue
        candidates.append(Candidate(tuple(map(float, values)), candidates[k0].profile, family))
        result = evaluate(candidates[-1], base, limits, search_dt)
        simulated += 1
        if result is None:
            step = max(0.01, step * 0.9)
            continue
        reaches, passes, margin = _score(*result, D, min_flight, obstacle)
        better = reaches and margin > margin0 and (passes or best is None)
        if better:
            incumbent = (len(candidates) - 1, margin, result)
            best_any = incumbent if best_any is None or margin > best_any[1] else best_any
            if passes:
                best = incumbent
            step = min(0.2, step * 1.5)
        else:
            step = max(0.01, step * 0.9)
    seconds = time.perf_counter() - start
    stats = {"screened": len(candidates), "simulated": simulated, "reaching": reaching}
    if best is None:
        if best_any is None:
            return Design(D, False, f"no safe jump of {D:g} m: no candidate of the {len(candidates)} screened "
                          f"reaches it (at least {min_flight:g} s of flight) and lands", seconds=seconds, **stats)
        k, margin, (r, checks, m) = best_any
        binding = min(m, key=m.get)
        failed = [k for k in FLAGS if not checks[k]]
        return Design(D, False, f"no safe jump of {D:g} m found: the best that reaches it has margin {margin:.3f} "
                      f"(binds: {binding})" + (f"; it fails {', '.join(failed)}" if failed else ""), candidates[k].parameters(base, base.dt), candidates[k].plan(),
                      margin, binding, m, r.foot_horizontal_distance, r.flight_time, seconds=seconds, **stats)
    k = best[0]
    final = evaluate(candidates[k], base, limits, base.dt, error_control=True, rest_tolerance=LandingPlan.rest_tolerance)
    seconds = time.perf_counter() - start
    if final is None:
        return Design(D, False, "the search's best jump fails when simulated again with error control",
                      candidates[k].parameters(base, base.dt), candidates[k].plan(), seconds=seconds, **stats)
    r, checks, m = final
    reaches, passes, margin = _score(r, checks, m, D, min_flight, obstacle, search=False)
    binding = min(m, key=m.get)
    ok = passes and r.landing_info is not None
    text = (f"safe: travels {r.foot_horizontal_distance:.3f} m in {r.flight_time:.3f} s of flight, margin "
            f"{margin:.3f} (closest limit: {binding})" if ok else
            f"the search's best fails when simulated again with error control (margin {margin:.3f} on {binding})")
    return Design(D, ok, text, candidates[k].parameters(base, base.dt), candidates[k].plan(), margin, binding, m,
                  r.foot_horizontal_distance, r.flight_time, seconds=seconds, **stats)


#: The values of a simulated candidate that :func:`envelope` re-judges under other limits.
KEPT = tuple(f"peak_{k}_{j}" for j in JOINTS for k in ("torque", "speed", "power")) + (
    "max_vertical_grf_averaged", "required_friction", "knee_min_flexion", "knee_max_flexion", "hip_min_flexion",
    "hip_max_flexion", "min_point_height", "unilateral_contact", "zmp_inside_support", "ankle_min_angle",
    "ankle_max_angle")


def explore(*, base: Parameters | None = None, limits: CheckLimits = CheckLimits(),
            simulations: int = EXPLORE_SIMULATIONS, samples: int = SAMPLES, seed: int = 0, min_travel: float = 0.3,
            min_flight: float = 0.35, search_dt: float = 2e-3) -> list[dict]:
    """Simulate ``simulations`` of the screened candidates that travel at least ``min_travel`` m (by the
    screen), least landing force first, and keep for each that lands its travel (m), flight time (s), the
    foot's clearance over a wall half way (m, :func:`biped.analysis.inverse_problem.wall_clearance`) and
    the quantities of :data:`KEPT`: enough to judge it again under any limits (:func:`envelope`). The bound
    is a count of whole simulations (those that fail count too), so the rows are the same on every
    machine. Raises ValueError naming a bad ``simulations`` or ``samples``."""
    from .inverse_problem import wall_clearance

    for name, value in (("simulations", simulations), ("samples", samples)):
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise ValueError(f"{name}: {value!r} must be a positive integer")
    base = Parameters() if base is None else base
    candidates = sample(samples, seed)
    rows = screen(candidates, base, limits, search_dt)
    order = [k for k in np.argsort([r["grf"] if np.isfinite(r["grf"]) else np.inf for r in rows])
             if np.isfinite(rows[k]["D"]) and rows[k]["D"] >= min_travel and rows[k]["Tf"] >= min_flight]
    out = []
    for k in order[:simulations]:
        result = evaluate(candidates[k], base, limits, search_dt)
        if result is None:
            continue
        r, checks, _ = result
        travel = r.foot_horizontal_distance
        out.append({"values": list(candidates[k].values), "profile": candidates[k].profile, "travel": travel,
                    "flight_time": r.flight_time, "clearance": wall_clearance(r, travel),
                    "weight": r.params.total_mass * r.params.g, **{key: float(checks[key]) for key in KEPT}})
    return out


def passes(row: dict, limits: CheckLimits, min_flight: float = 0.35) -> bool:
    """Whether an :func:`explore` row passes every check under ``limits`` (the search's ground tolerance)."""
    m = margins(row, limits, row["weight"])
    return (row["flight_time"] >= min_flight and min(m.values()) >= 0 and bool(row["unilateral_contact"])
            and bool(row["zmp_inside_support"]) and row["min_point_height"] >= -SEARCH_GROUND_TOLERANCE)


def envelope(rows: list[dict], limits: CheckLimits, *, factors=(0.5, 0.75, 1.0, 1.5, 2.0),
             heights=(0.0, 0.1, 0.2, 0.3, 0.4, 0.5)) -> dict:
    """The farthest safe foot travel (m; 0 where none) among :func:`explore`'s rows: against the actuator
    budget (``limits`` scaled by each factor, :func:`biped.analysis.limits.scaled`) and against the
    height of a wall half way (m, under ``limits``)."""
    from .limits import scaled

    def farthest(ok):
        return max([r["travel"] for r in rows if ok(r)], default=0.0)

    by_factor = [farthest(lambda r, lim=scaled(limits, f): passes(r, lim)) for f in factors]
    by_height = [farthest(lambda r, h=h: passes(r, limits) and r["clearance"] >= h) for h in heights]
    return {"factors": list(factors), "travel_by_factor": by_factor, "heights": list(heights),
            "travel_by_height": by_height}
