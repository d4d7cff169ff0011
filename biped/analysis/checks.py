"""Physical checks the paper did not make: can a real robot do this jump?

The paper's jump is kinematic: it prescribes motion and never asks whether the ground can supply the
forces or the joints can reach the angles. The checks, each a number and a pass/fail:

- ``min_vertical_grf`` (N): R_y >= 0 through the stance (the ground can push, not pull);
- ``takeoff_vertical_grf`` (N): R_y at takeoff. The ``paper`` profile leaves 2 m g there (the robot
  leaves the ground while pushing on it: an impossible step in the force); ``zero-force`` reaches 0.
  Reported, and flagged by ``takeoff_force_continuous``, but not part of ``ok`` (the paper's own jump
  would fail it by construction);
- ``required_friction``: max |R_x| / R_y over the stance, against the friction coefficient ``mu``.
  Eq. (13) makes R point from the foot centre to the CoM, so it equals max |x_cm| / y_cm;
- ``zmp_inside_support``: the ZMP within the foot, [-l0/2, l0/2] (eq. 14 puts it at 0);
- ``min_point_height`` (m): the lowest point of the robot over the jump, >= 0 (no point below ground);
- ``joint_limits_ok``: knee and hip flexion within :class:`CheckLimits` over the whole jump;
- ``max_vertical_grf`` (N): the largest R_y, against ``max_grf`` weights (``grf_ok``);
- actuator limits (``actuators_ok``): each joint's peak torque (N m), speed (rad/s) and power (W)
  against :class:`CheckLimits` (``torque_ok``, ``speed_ok``, ``power_ok``). Torques and powers come from
  :mod:`biped.analysis.inverse_dynamics`; a summary without them (the batched engine's, which has no inverse
  dynamics) leaves these checks out, and ``ok`` is then judged without them.

The ground checks run over every sample with the foot on the ground: the stance and, if the jump has
one, the landing phase (:mod:`biped.engine.landing`).

**Actuator limits, nominal.** The defaults are those of the Unitree H1 (a 1.8 m, 47 kg electric biped;
the closest published size to this 1.6 m, 29 kg model, with its per-joint limits public in the URDF of
``unitreerobotics/unitree_rl_gym``, ``resources/robots/h1/urdf/h1.urdf``: hip pitch 200 N m and
23 rad/s, knee 300 N m and 14 rad/s, ankle 40 N m and 9 rad/s). The planar model's one leg stands for
both legs moving together (a two-footed jump), so torque limits are twice one H1 joint's; speeds are
one joint's. The URDF gives no power: the limit is tau_max omega_max / 4, the peak power of a motor with
a linear torque-speed line (stall torque, no-load speed). They are nominal numbers for the size of
robot, not a model of H1 (whose legs differ from this model's).

Joint angles (rad): knee flexion = phi2 - phi1 (0 with the leg straight, positive with the knee ahead of
the ankle-hip line, as a human knee bends), hip flexion = phi2 - phi3 (0 with torso and thigh in line,
pi with the torso folded onto the thigh: the paper's starting posture). Both are unwrapped continuously
from the initial posture, so a full turn is seen as such.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from ..engine.trajectory import Trajectory
from ..model import samples
from ..model.kinematics import lowest_point_height
from .inverse_dynamics import JOINTS, joint_loads


@dataclass(frozen=True)
class CheckLimits:
    """Thresholds of the physical checks.

    mu : friction coefficient available at the foot (rubber on concrete: about 0.8-1.0).
    knee_min, knee_max : knee flexion range, rad (0 straight; beyond pi the shank would pass the thigh).
    hip_min, hip_max : hip flexion range, rad (pi: torso folded onto the thigh, where the paper starts).
    ground_tolerance : how far below y = 0 a point may be before it counts as in the ground, m.
    max_grf : largest vertical ground force accepted, in weights m g. 10: a nominal bound below the
        8-19 m g of the paper's landing held in MuJoCo (issue 11); the paper's stance needs 3, the planned
        landings of :mod:`biped.engine.landing` 7-7.5 (docs/landing.md).
    ankle_torque, knee_torque, hip_torque : peak joint torque, N m (two Unitree H1 legs, module docstring).
    ankle_speed, knee_speed, hip_speed : peak joint speed, rad/s (one H1 joint).
    ankle_power, knee_power, hip_power : peak joint power, W (torque x speed / 4).
    """

    mu: float = 1.0
    knee_min: float = 0.0
    knee_max: float = math.pi
    hip_min: float = -math.pi / 6
    hip_max: float = math.pi + 1e-9
    ground_tolerance: float = 1e-9
    max_grf: float = 10.0
    ankle_torque: float = 2 * 40.0
    knee_torque: float = 2 * 300.0
    hip_torque: float = 2 * 200.0
    ankle_speed: float = 9.0
    knee_speed: float = 14.0
    hip_speed: float = 23.0
    ankle_power: float = 2 * 40.0 * 9.0 / 4
    knee_power: float = 2 * 300.0 * 14.0 / 4
    hip_power: float = 2 * 200.0 * 23.0 / 4

    def __post_init__(self):
        for name, value in asdict(self).items():
            if not (isinstance(value, (int, float)) and math.isfinite(value)):
                raise ValueError(f"{name}: {value!r} is not a finite number")
        if self.mu <= 0:
            raise ValueError(f"mu: {self.mu!r} must be positive")
        for name in ("max_grf",) + tuple(f"{j}_{k}" for j in JOINTS for k in ("torque", "speed", "power")):
            if getattr(self, name) <= 0:
                raise ValueError(f"{name}: {getattr(self, name)!r} must be positive")
        if self.knee_min >= self.knee_max or self.hip_min >= self.hip_max:
            raise ValueError("joint limits: each minimum must be below its maximum")


def joint_flexion(q) -> np.ndarray:
    """Knee and hip flexion, rad, (N, 2), unwrapped along the samples (see the module docstring)."""
    return samples.flexion(np.ascontiguousarray(np.atleast_2d(q), dtype=float))


#: The extremes :func:`evaluate` compares (names of :data:`biped.engine.outcomes.OUTCOMES`).
EXTREMES = ("takeoff_vertical_grf", "min_vertical_grf", "required_friction", "max_abs_zmp", "min_point_height",
            "knee_min", "knee_max", "hip_min", "hip_max")


def joint_speeds(qd) -> np.ndarray:
    """Ankle, knee and hip speeds, rad/s, (N, 3): phi1' - phi0', phi2' - phi1', phi3' - phi2'."""
    return samples.joint_rates(np.ascontiguousarray(np.atleast_2d(qd), dtype=float))


def actuator_extremes(trajectory: Trajectory, loads=None) -> dict[str, float]:
    """Peak |torque| (N m), |speed| (rad/s) and |power| (W) per joint, keyed ``peak_<kind>_<joint>``."""
    loads = joint_loads(trajectory) if loads is None else loads
    speed = joint_speeds(trajectory.qd)
    out = {}
    for k, j in enumerate(JOINTS):
        out[f"peak_torque_{j}"] = float(np.max(np.abs(loads.torque[:, k])))
        out[f"peak_speed_{j}"] = float(np.max(np.abs(speed[:, k])))
        out[f"peak_power_{j}"] = float(np.max(np.abs(loads.power[:, k])))
    return out


def summary(trajectory: Trajectory, actuators: bool = False) -> dict[str, float]:
    """The extremes the checks compare, from one trajectory.

    A jump without a landing phase: :attr:`Trajectory.summary` (the engine's outcomes, the batch's
    too). With a landing phase: over the samples with the foot on the ground (stance and landing), from
    the samples here. ``actuators`` adds :func:`actuator_extremes` (inverse dynamics) and
    ``max_vertical_grf``, which the batch has not.
    """
    r = trajectory
    if not np.any(r.landing):
        extra = {**actuator_extremes(r), "max_vertical_grf": float(np.max(r.grf[r.support][:, 1]))} if actuators else {}
        return {**extra, **{name: r.summary[name] for name in EXTREMES}}
    force, loaded = r.grf[r.support], r.grf[r.loaded]  # N, (n_support, 2) and (n_loaded, 2)
    flexion = joint_flexion(r.q)
    extra = {**actuator_extremes(r), "max_vertical_grf": float(np.max(force[:, 1]))} if actuators else {}
    return {**extra,
        "takeoff_vertical_grf": float(r.grf[r.takeoff_index, 1]),
        "min_vertical_grf": float(np.min(force[:, 1])),
        "required_friction": float(np.max(np.abs(loaded[:, 0]) / loaded[:, 1])),
        "max_abs_zmp": float(np.max(np.abs(r.zmp))),
        "min_point_height": float(np.min(lowest_point_height(r.q, r.params))),
        "knee_min": float(np.min(flexion[:, 0])), "knee_max": float(np.max(flexion[:, 0])),
        "hip_min": float(np.min(flexion[:, 1])), "hip_max": float(np.max(flexion[:, 1])),
    }


def evaluate(extremes: dict, foot_length, weight, limits: CheckLimits = CheckLimits()) -> dict:
    """Pass/fail of every check from :func:`summary`'s extremes (floats or arrays of shape (N,)).

    ``foot_length`` is l0 (m), ``weight`` is m g (N).
    """
    e = {k: np.asarray(v, dtype=float) for k, v in extremes.items()}
    checks = {
        "takeoff_vertical_grf": e["takeoff_vertical_grf"],
        "min_vertical_grf": e["min_vertical_grf"],
        "required_friction": e["required_friction"],
        "zmp_inside_support": e["max_abs_zmp"] <= np.asarray(foot_length) / 2,
        "min_point_height": e["min_point_height"],
        "joint_limits_ok": (e["knee_min"] >= limits.knee_min) & (e["knee_max"] <= limits.knee_max)
        & (e["hip_min"] >= limits.hip_min) & (e["hip_max"] <= limits.hip_max),
    }
    checks["unilateral_contact"] = e["min_vertical_grf"] >= -1e-9 * np.asarray(weight)
    checks["friction_ok"] = e["required_friction"] <= limits.mu
    checks["above_ground"] = e["min_point_height"] >= -limits.ground_tolerance
    checks["takeoff_force_continuous"] = np.abs(e["takeoff_vertical_grf"]) <= 1e-6 * np.asarray(weight)
    checks["ok"] = (checks["unilateral_contact"] & checks["friction_ok"] & checks["zmp_inside_support"]
                    & checks["above_ground"] & checks["joint_limits_ok"])
    if "max_vertical_grf" in e:
        checks["max_vertical_grf"] = e["max_vertical_grf"]
        checks["grf_ok"] = e["max_vertical_grf"] <= limits.max_grf * np.asarray(weight)
        checks["ok"] = checks["ok"] & checks["grf_ok"]
    if all(f"peak_{k}_{j}" in e for k in ("torque", "speed", "power") for j in JOINTS):
        for kind in ("torque", "speed", "power"):
            flag = np.asarray(True)
            for j in JOINTS:
                checks[f"peak_{kind}_{j}"] = e[f"peak_{kind}_{j}"]
                flag = flag & (e[f"peak_{kind}_{j}"] <= getattr(limits, f"{j}_{kind}"))
            checks[f"{kind}_ok"] = flag
        checks["actuators_ok"] = checks["torque_ok"] & checks["speed_ok"] & checks["power_ok"]
        checks["ok"] = checks["ok"] & checks["actuators_ok"]
    for key in ("knee_min", "knee_max", "hip_min", "hip_max"):
        checks[f"{key}_flexion"] = e[key]
    return checks


def check_jump(trajectory: Trajectory, limits: CheckLimits = CheckLimits()) -> dict:
    """Every check of one jump as plain Python values (for results.json's ``"checks"``)."""
    p = trajectory.params
    checks = evaluate(summary(trajectory, actuators=True), p.l0, p.total_mass * p.g, limits)
    record = {k: (bool(v) if v.dtype == bool else float(v)) for k, v in checks.items()}
    record["limits"] = asdict(limits)
    return record
