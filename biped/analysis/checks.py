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
- ``zmp_inside_support``: the ZMP within the sole, [-(heel + toe)/2, (heel + toe)/2] about its centre
  (:func:`biped.model.kinematics.support_polygon`; [-l0/2, l0/2] in the paper's body; eq. 14 puts it at 0);
- ``min_point_height`` (m): the lowest point of the robot over the jump, >= 0 (no point below ground);
- ``joint_limits_ok``: knee and hip flexion within :class:`CheckLimits` over the whole jump;
- ``ankle_range_ok``: the ankle angle within :class:`CheckLimits`' ``ankle_min``..``ankle_max`` over the
  whole jump (``ankle_min_angle``, ``ankle_max_angle``, rad). A summary without the ankle's extremes (the
  batched engine's: :data:`biped.engine.outcomes.OUTCOMES` has none) leaves it out, and ``ok`` is then
  judged without it;
- ``max_vertical_grf`` (N): the largest R_y of the samples; ``max_vertical_grf_averaged`` (N): the
  largest mean of R_y over ``grf_window`` s (:func:`averaged_peak`), against ``max_grf`` weights (``grf_ok``);
- actuator limits (``actuators_ok``): each joint's peak torque (N m), speed (rad/s) and power (W)
  against :class:`CheckLimits` (``torque_ok``, ``speed_ok``, ``power_ok``). Torques and powers come from
  :mod:`biped.analysis.inverse_dynamics`; a summary without them (the batched engine's, which has no inverse
  dynamics) leaves these checks out, and ``ok`` is then judged without them.

The ground checks run over every sample with the foot on the ground: the stance and, if the jump has
one, the landing phase (:mod:`biped.engine.landing`).

**Limits.** :class:`CheckLimits` and its named presets live in :mod:`biped.analysis.limits`
(``PRESETS``, each with its source); the default is ``paper_scale``, this project's body judged by two
Unitree H1 legs' torques, one joint's speeds, torque x speed / 4 for power, the knee flexed at most 2.05
rad and the hip at most 2.5 rad (the project's bound), the ankle angle within 0..pi (the shank above the
sole), and the vertical ground force averaged over 5 ms at most 3.5 m g (:func:`averaged_peak`);
``h1`` is the Unitree H1's own limits, its ankle's range included.

Joint angles (rad): knee flexion = phi2 - phi1 (0 with the leg straight, positive with the knee ahead of
the ankle-hip line, as a human knee bends), hip flexion = phi2 - phi3 (0 with torso and thigh in line,
pi with the torso folded onto the thigh: the paper's starting posture), the ankle angle = phi1 - phi0
(pi/2 with the shank normal to the sole, less with the shank leaning forward over the toes; the paper's
foot stays flat, phi0 = 0). All are unwrapped continuously from the initial posture, so a full turn is
seen as such. The ankle's extremes are those of the quintic Hermite interpolant through the samples
(:func:`biped.engine.outcomes.smooth_max`, as the engine's knee and hip) for a jump without a landing
phase, and of the samples with one (as the knee's and hip's there).
"""

from __future__ import annotations

from dataclasses import asdict

import numpy as np

from ..engine.outcomes import smooth_max, smooth_min
from ..engine.trajectory import Trajectory
from ..model import samples
from ..model.kinematics import lowest_point_height, sole_length
from ..model.samples import ankle_angle
from .inverse_dynamics import JOINTS, joint_loads
from .limits import CheckLimits

__all__ = ["CheckLimits", "ankle_angle", "averaged_peak", "check_jump", "evaluate", "summary"]


def joint_flexion(q) -> np.ndarray:
    """Knee and hip flexion, rad, (N, 2), unwrapped along the samples (see the module docstring)."""
    return samples.flexion(np.ascontiguousarray(np.atleast_2d(q), dtype=float))


def ankle_extremes(trajectory: Trajectory) -> dict[str, float]:
    """The smallest and largest ankle angle of the jump, rad, keyed ``ankle_min``, ``ankle_max`` (module
    docstring: the quintic interpolant without a landing phase, the samples with one)."""
    r = trajectory
    angle = ankle_angle(r.q)
    if np.any(r.landing):
        return {"ankle_min": float(np.min(angle)), "ankle_max": float(np.max(angle))}
    rate = samples.joint_rates(np.ascontiguousarray(r.qd, dtype=float))[:, 0].copy()
    second = samples.joint_rates(np.ascontiguousarray(r.qdd, dtype=float))[:, 0].copy()
    t, k = np.ascontiguousarray(r.t, dtype=float), int(r.takeoff_index)
    return {"ankle_min": float(smooth_min(t, angle, rate, second, k)),
            "ankle_max": float(smooth_max(t, angle, rate, second, k))}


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


def averaged_peak(t, force, window: float) -> float:
    """The largest mean of ``force`` over any interval of length ``window`` s within [t0, tN] (N).

    The samples are joined by straight lines (the trapezoidal rule); ``window`` 0 gives the largest
    sample. A window longer than the record gives the mean over the whole record.
    """
    t, force = np.asarray(t, dtype=float), np.asarray(force, dtype=float)
    if not window > 0:
        return float(np.max(force))
    if t[-1] - t[0] <= window:
        return float(np.trapezoid(force, t) / max(t[-1] - t[0], np.finfo(float).tiny)) if len(t) > 1 else float(force[0])
    area = np.concatenate([[0.0], np.cumsum(np.diff(t) * (force[1:] + force[:-1]) / 2)])

    def cumulative(x):  # the integral from t0 to x of the piecewise-linear force
        k = np.clip(np.searchsorted(t, x, side="right") - 1, 0, len(t) - 2)
        h = x - t[k]
        slope = (force[k + 1] - force[k]) / (t[k + 1] - t[k])
        return area[k] + h * (force[k] + slope * h / 2)

    # the mean over [s, s + window] is largest with an end of the interval on a sample
    starts = np.concatenate([t[t <= t[-1] - window], t[t >= t[0] + window] - window])
    return float(np.max((cumulative(starts + window) - cumulative(starts)) / window))


def summary(trajectory: Trajectory, actuators: bool = False,
            grf_window: float = CheckLimits().grf_window) -> dict[str, float]:
    """The extremes the checks compare, from one trajectory.

    A jump without a landing phase: :attr:`Trajectory.summary` (the engine's outcomes, the batch's
    too). With a landing phase: over the samples with the foot on the ground (stance and landing), from
    the samples here. Both add the ankle angle's extremes (:func:`ankle_extremes`), which the batch has
    not. ``actuators`` adds :func:`actuator_extremes` (inverse dynamics) and ``max_vertical_grf`` (N),
    which the batch has not, and ``max_vertical_grf_averaged`` (N, the largest mean of R_y over
    ``grf_window`` s, zero in flight: :func:`averaged_peak`).
    """
    r = trajectory

    def forces():
        return {"max_vertical_grf": float(np.max(r.grf[r.support][:, 1])),
                "max_vertical_grf_averaged": averaged_peak(r.t, np.where(r.support, r.grf[:, 1], 0.0), grf_window)}

    if not np.any(r.landing):
        extra = {**actuator_extremes(r), **forces()} if actuators else {}
        return {**extra, **{name: r.summary[name] for name in EXTREMES}, **ankle_extremes(r)}
    force, loaded = r.grf[r.support], r.grf[r.loaded]  # N, (n_support, 2) and (n_loaded, 2)
    flexion = joint_flexion(r.q)
    extra = {**actuator_extremes(r), **forces()} if actuators else {}
    return {**extra,
        "takeoff_vertical_grf": float(r.grf[r.takeoff_index, 1]),
        "min_vertical_grf": float(np.min(force[:, 1])),
        "required_friction": float(np.max(np.abs(loaded[:, 0]) / loaded[:, 1])),
        "max_abs_zmp": float(np.max(np.abs(r.zmp))),
        "min_point_height": float(np.min(lowest_point_height(r.q, r.params))),
        "knee_min": float(np.min(flexion[:, 0])), "knee_max": float(np.max(flexion[:, 0])),
        "hip_min": float(np.min(flexion[:, 1])), "hip_max": float(np.max(flexion[:, 1])),
        **ankle_extremes(r),
    }


def evaluate(extremes: dict, foot_length, weight, limits: CheckLimits = CheckLimits()) -> dict:
    """Pass/fail of every check from :func:`summary`'s extremes (floats or arrays of shape (N,)).

    ``foot_length`` is the sole's length heel + toe (m; l0 in the paper's body: :func:`sole_length`), ``weight``
    is m g (N). Extremes without ``ankle_min`` and ``ankle_max`` (the batch's) leave the ankle's range out of
    ``ok``.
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
        judged = e.get("max_vertical_grf_averaged", e["max_vertical_grf"])
        checks["max_vertical_grf_averaged"] = judged
        checks["grf_ok"] = judged <= limits.max_grf * np.asarray(weight)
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
    if "ankle_min" in e and "ankle_max" in e:
        checks["ankle_range_ok"] = (e["ankle_min"] >= limits.ankle_min) & (e["ankle_max"] <= limits.ankle_max)
        checks["ok"] = checks["ok"] & checks["ankle_range_ok"]
        checks["ankle_min_angle"], checks["ankle_max_angle"] = e["ankle_min"], e["ankle_max"]
    return checks


def check_jump(trajectory: Trajectory, limits: CheckLimits = CheckLimits()) -> dict:
    """Every check of one jump as plain Python values (for results.json's ``"checks"``)."""
    p = trajectory.params
    checks = evaluate(summary(trajectory, actuators=True, grf_window=limits.grf_window), sole_length(p), p.total_mass * p.g,
                      limits)
    record = {k: (bool(v) if v.dtype == bool else float(v)) for k, v in checks.items()}
    record["limits"] = asdict(limits)
    return record
