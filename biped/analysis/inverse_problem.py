"""The inverse problem the paper names as future work: a jump over a given obstacle.

"Find the initial configuration of the biped and the required acceleration to get desired horizontal and
vertical distance ... jumping motion for the given obstacle size" (paper, Sec. V). Given a landing
distance D (m) and an obstacle of height H (m), a thin wall placed at mid-flight (x = D/2), find the
initial angles (phi1, phi2, phi3), the stance time Ts (which sets the push, eq. 12) and the tuck ratio
kappa_y such that

- the foot lands D ahead: ``foot_horizontal_distance = D``;
- the foot clears the wall: its lowest height while any part of it (length l0) is above x = D/2 is at
  least H;
- every physical check of :mod:`biped.analysis.checks` passes (unilateral contact, friction, joint limits, no
  point below the ground) — these are the optimiser's inequality constraints;

and among such jumps take the one with the least effort: the smallest root-mean-square joint torque over
the jump (inverse dynamics; smooth, unlike the peak torque, which is reported too). SLSQP from
scipy.optimize, with finite differences; jumps are simulated with a coarser step (``search_dt``) during
the search and the answer is simulated again at the parameters' own dt and checked. A target no feasible
jump reaches is reported as such, with the constraints that stay violated.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import minimize

from ..engine.jump import simulate
from ..engine.trajectory import Trajectory
from ..errors import JumpError
from ..model.kinematics import sole_length
from ..model.parameters import Parameters
from .checks import CheckLimits, evaluate, summary
from .limits import PRESETS
from .inverse_dynamics import joint_loads

#: The design variables and their bounds (rad, rad, rad, s, -).
VARIABLES = ("phi1", "phi2", "phi3", "Ts", "kappa_y")
BOUNDS = ((0.5, 1.5), (math.pi - 0.5, math.pi + 0.3), (-0.4, 0.6), (0.10, 0.40), (0.35, 1.0))

#: Slack the search keeps on each inequality of CONSTRAINTS[1:] (normalised units, rad for the joints), so
#: that the answer still passes when simulated again at the finer dt. None on the ground clearance: the
#: foot stands on the ground (height 0) through the stance.
MARGIN = np.array([1e-3, 1e-3, 1e-3, 1e-3, 1e-3, 1e-3, 1e-3, 0.0, 1e-3, 1e-3, 1e-3])

CONSTRAINTS = ("landing distance", "obstacle clearance", "unilateral contact", "friction", "knee flexion min",
               "knee flexion max", "hip flexion min", "hip flexion max", "ground clearance",
               "ankle speed", "knee speed", "hip speed")


def wall_clearance(trajectory: Trajectory, D: float) -> float:
    """Lowest foot height (m) while the foot, a bar of length l0, is over the wall at x = D/2 in flight.

    If the foot never gets over the wall, minus how far it stays from it (m): negative, and growing
    continuously as the jump falls shorter, so that an optimiser can follow it.
    """
    r = trajectory
    half = r.params.l0 / 2
    distance = np.abs(r.foot[r.flight, 0] - D / 2)
    over = distance <= half
    if np.any(over):
        return float(np.min(r.foot[r.flight][over, 1]))
    return -float(np.min(distance) - half)


@dataclass(frozen=True)
class JumpDesign:
    """The answer to one target: the parameters found and how well they do.

    ``feasible`` is True when the final jump, simulated at the parameters' own dt, lands within
    ``tolerance`` of D, clears the wall and passes every check. ``violations`` names what fails otherwise.
    """

    D: float
    H: float
    params: Parameters | None
    feasible: bool
    message: str
    landing_distance: float = math.nan
    clearance: float = math.nan
    peak_torque: float = math.nan
    evaluations: int = 0
    violations: tuple = field(default_factory=tuple)

    def row(self) -> dict:
        """The design as a flat record (for tables and JSON); parameters None when none was found."""
        values = {name: getattr(self.params, name) for name in VARIABLES} if self.params else {}
        return {"D": self.D, "H": self.H, "feasible": self.feasible, "message": self.message,
                "landing_distance": self.landing_distance, "clearance": self.clearance,
                "peak_torque": self.peak_torque, "evaluations": self.evaluations,
                "violations": list(self.violations), "parameters": values}


class _Problem:
    """Objective and constraints of one target, each jump simulated once per design vector."""

    def __init__(self, D, H, base: Parameters, limits: CheckLimits, search_dt: float):
        self.D, self.H, self.base, self.limits = D, H, base, limits
        self.search_dt = search_dt
        self.scale_torque = base.total_mass * base.g * (base.l1 + base.l2)  # N m
        self._cache: dict[bytes, tuple[float, np.ndarray]] = {}

    def params(self, x, dt=None) -> Parameters:
        return self.base.replace(**dict(zip(VARIABLES, map(float, x))), dt=dt or self.search_dt)

    def measures(self, trajectory: Trajectory) -> tuple[float, np.ndarray]:
        """(objective, constraint values >= 0 when met; the first is the equality)."""
        p, lim = trajectory.params, self.limits
        e = summary(trajectory)
        mg = p.total_mass * p.g
        torque = joint_loads(trajectory).torque
        effort = float(np.sqrt(np.mean(np.sum(torque**2, axis=1))))
        constraints = np.array([
            (trajectory.foot_horizontal_distance - self.D) / max(self.D, 0.1),
            (wall_clearance(trajectory, self.D) - self.H) / max(self.H, 0.1),
            e["min_vertical_grf"] / mg,
            lim.mu - e["required_friction"],
            e["knee_min"] - lim.knee_min, lim.knee_max - e["knee_max"],
            e["hip_min"] - lim.hip_min, lim.hip_max - e["hip_max"],
            e["min_point_height"] + lim.ground_tolerance,
            # the actuators' speed limits (biped.analysis.checks.CheckLimits), normalised by the limit
            *[1.0 - trajectory.peak_joint_speed[j] / getattr(lim, f"{j}_speed") for j in ("ankle", "knee", "hip")],
        ])
        return effort / self.scale_torque, constraints

    def evaluate(self, x) -> tuple[float, np.ndarray]:
        key = np.asarray(x, dtype=float).tobytes()
        if key not in self._cache:
            try:
                value = self.measures(simulate(self.params(x)))
                if not (np.isfinite(value[0]) and np.all(np.isfinite(value[1]))):
                    raise JumpError("non-finite measure", "search", 0.0)
            except (JumpError, ValueError):
                value = (10.0, -np.ones(len(CONSTRAINTS)))  # a failed jump violates everything
            self._cache[key] = value
        return self._cache[key]

    @property
    def evaluations(self) -> int:
        return len(self._cache)


def solve_jump(D: float, H: float, base: Parameters | None = None, limits: CheckLimits = PRESETS["geometric"],
               search_dt: float = 2e-3, tolerance: float = 1e-3, maxiter: int = 60) -> JumpDesign:
    """Find a jump that lands ``D`` m ahead over a wall of height ``H`` m at mid-flight.

    Starts from ``base`` (default: configuration 1). ``limits``: the constraints' thresholds, by default
    the ``geometric`` preset of :mod:`biped.analysis.limits` (knee flexion up to pi, hip up to pi: the
    search as it was built, starting from the paper's folded posture). Its answer is judged like every
    jump by ``paper_scale`` in its record, where it fails the hip range (2.5 rad) honestly; the
    designer (:mod:`biped.analysis.design`) searches within ``paper_scale``. ``tolerance`` (m) is how close the final landing
    must be to D, and the slack allowed on the clearance. Raises ``ValueError`` for a non-positive D or
    a negative H.
    """
    for name, value, ok in (("D", D, D > 0), ("H", H, H >= 0)):
        if not (isinstance(value, (int, float)) and math.isfinite(value) and ok):
            raise ValueError(f"{name}: {value!r} must be a finite {'positive' if name == 'D' else 'non-negative'} number, m")
    base = Parameters.configuration(1) if base is None else base
    problem = _Problem(float(D), float(H), base, limits, min(search_dt, base.Ts / 10))
    lower, upper = np.array([b[0] for b in BOUNDS]), np.array([b[1] for b in BOUNDS])
    first = np.array([getattr(base, name) for name in VARIABLES])
    # start inside the joint limits with room to spare: the paper's posture has the hip folded flat
    # (flexion pi), on its limit
    first[2] = max(first[2], first[1] - (limits.hip_max - 0.1))
    # then a longer push with more tuck, in case the first start stalls (much longer and the leg is
    # straight before takeoff: beyond Ts of about 0.25 s the stance becomes singular)
    starts = [first, np.array([first[0], first[1], first[2], 0.22, 0.6])]
    best = None
    for x0 in starts:
        result = minimize(lambda x: problem.evaluate(x)[0], np.clip(x0, lower, upper), method="SLSQP",
                          bounds=BOUNDS,
                          constraints=[{"type": "eq", "fun": lambda x: problem.evaluate(x)[1][0]},
                                       {"type": "ineq", "fun": lambda x: problem.evaluate(x)[1][1:] - MARGIN}],
                          options={"maxiter": maxiter, "ftol": 1e-7, "eps": 1e-4})
        design = _verify(problem, result.x, result.message, tolerance)
        if design.feasible:
            return design
        rank = (design.params is None, len(design.violations))
        if best is None or rank < (best.params is None, len(best.violations)):
            best = design
    return best


def _verify(problem: _Problem, x, message: str, tolerance: float) -> JumpDesign:
    """Simulate the optimiser's answer at the parameters' own dt and judge it."""
    params = problem.params(x, dt=problem.base.dt)
    try:
        trajectory = simulate(params)
    except JumpError as error:
        return JumpDesign(problem.D, problem.H, None, False, f"no feasible jump found: {error}",
                          evaluations=problem.evaluations, violations=("simulation",))
    distance = trajectory.foot_horizontal_distance
    clearance = wall_clearance(trajectory, problem.D)
    violations = []
    if abs(distance - problem.D) > tolerance:
        violations.append(f"landing distance {distance:.3f} m instead of {problem.D:.3f} m")
    if clearance < problem.H - tolerance:
        violations.append(f"foot {clearance:.3f} m high over the wall, below H = {problem.H:.3f} m")
    flags = evaluate(summary(trajectory), sole_length(params), params.total_mass * params.g, problem.limits)
    for key in ("unilateral_contact", "friction_ok", "zmp_inside_support", "above_ground", "joint_limits_ok"):
        if not bool(flags[key]):
            violations.append(f"check {key} fails")
    feasible = not violations
    text = (f"feasible: lands {distance:.3f} m ahead, foot {clearance:.3f} m over the wall" if feasible
            else "no feasible jump found: " + "; ".join(violations))
    peak = max(joint_loads(trajectory).peaks()["peak_torque"].values())
    return JumpDesign(problem.D, problem.H, params, feasible, f"{text} (optimiser: {message})", distance,
                      clearance, peak, problem.evaluations, tuple(violations))
