"""The limits a jump is judged by, as named presets, each with its source (:data:`PRESETS`).

:class:`CheckLimits` is the set of thresholds of :mod:`biped.analysis.checks`; :data:`PRESETS` names
the sets this project uses, and ``CheckLimits()`` is ``PRESETS["paper_scale"]``. One definition serves
the checks, the batched engine, the obstacle search, the designer (:mod:`biped.analysis.design`) and
anyone else (``PRESETS[name]``, :func:`preset`, :func:`scaled`). The angles are those of the checks
(MODEL.md's coordinates): the ankle angle phi1 - phi0 (pi/2 with the shank normal to the sole, less with
the shank leaning forward over the toes), knee flexion phi2 - phi1 (0 straight), hip flexion phi2 - phi3
(0 torso in line with the thigh, pi folded onto it).

Unitree's published numbers (``unitreerobotics/unitree_rl_gym``, commit 276801e, read with
``git show HEAD:<file>`` in its mirror) map to these angles as :mod:`biped.robots` reads the H1's MJCF
(docs/robots.md): every pitch hinge turns about +y (x forward, z up), so knee = knee flexion,
hip pitch = -(hip flexion), ankle pitch = (ankle angle) - pi/2 (the leg straight down with the foot flat at
zero, as the H1-2 URDF's joint origins, (0, 0, -0.4) from hip to knee and knee to ankle, and its standing
defaults in ``legged_gym/envs/h1_2/h1_2_config.py``, hip pitch -0.16, knee 0.36, ankle -0.2 = -(-0.16 +
0.36), a flat foot under an upright pelvis, agree). The planar leg is both legs moving together (a
two-footed jump), so every torque limit is twice one leg's; speeds are one joint's; a URDF or MJCF gives no
power, and each power limit is tau_max omega_max / 4, the peak power of a motor with a linear torque-speed
line (stall torque, no-load speed).

``paper_scale`` -- this project's own body (``Parameters()``: 29 kg, 1.6 m, MODEL.md) judged by two H1
legs' motors and the project's own joint bounds. It is **not** a robot that exists: no H1 has this body
or these ranges. The default (``CheckLimits()``), and what every run of the paper's body is judged by.

- **Actuators**, ``resources/robots/h1/urdf/h1.urdf``: ``left_hip_pitch_joint`` effort 200 N m,
  velocity 23 rad/s; ``left_knee_joint`` 300 N m, 14 rad/s; ``left_ankle_joint`` 40 N m, 9 rad/s: torques
  80 / 600 / 400 N m (ankle / knee / hip), speeds 9 / 14 / 23 rad/s, powers 180 / 2100 / 2300 W.
- **Knee**: flexion 0..2.05 rad. 2.05 is ``left_knee_joint``'s upper bound in both ``h1/urdf/h1.urdf``
  and ``h1_2/h1_2.urdf``; 0 is the project's (stricter than the URDFs' -0.26: the planar model's straight
  leg is a singular posture, notebook 1).
- **Hip**: flexion -pi/6..2.5 rad, the **project's** bounds, neither robot's: H1 flexes to 1.57
  (``left_hip_pitch_joint`` -1.57..1.57 in ``h1.urdf``), H1-2 to 3.14 (-3.14..2.5 in ``h1_2.urdf``);
  2.5 lies between them and is where the torso and thigh of a real body meet (the URDFs' ranges ignore
  the links' volume; a human hip flexes to about 2.1-2.4 rad with the knee bent); the number is H1-2's
  bound on the other side (extension). -pi/6 (extension 0.52 rad) is stricter than both URDFs.
- **Ankle**: 0..pi rad, what the paper's model allows: the shank above the sole (its foot a flat bar with
  the ankle on the sole, MODEL.md; at 0 or pi the shank lies along the foot). No robot's range.
- **Landing force**, ``max_grf`` = 3.5 weights m g, judged on the vertical ground force averaged over
  ``grf_window`` = 5 ms (the largest mean of R_y over any 5 ms): human landings from jumps peak at
  3-6 body weights; a short spike is averaged out, as a force plate's filter and a joint's compliance do.
  Friction ``mu`` = 1.0 (rubber on concrete: about 0.8-1.0).

``h1`` -- the Unitree H1's own limits, as MuJoCo Menagerie models it (``robots/unitree_h1/h1.xml``,
docs/robots.md), read from the file by :func:`biped.robots.presets.check_limits` (a test holds these
literals to it; this module does not import :mod:`biped.robots`): knee flexion -0.26..2.05 rad
(``left_knee`` range), hip flexion -1.57..1.57 (``left_hip_pitch`` -1.57..1.57), ankle angle
pi/2 - 0.87..pi/2 + 0.52 = 0.7008..2.0908 rad (``left_ankle`` -0.87..0.52), torques twice its motors'
40 / 300 / 200 N m. The MJCF gives no speeds: they are ``h1.urdf``'s, as ``paper_scale``'s, and so
are the powers, the landing force, its window and the friction. Meant for the H1's body (a lumped
:class:`~biped.robots.body.LumpedBody`); the paper's body fails it from the start (hip flexion pi).

``h1_2`` -- the Unitree H1-2's limits from ``resources/robots/h1_2/h1_2.urdf`` (commit 106ac93 last
changed it): ``left_hip_pitch_joint`` -3.14..2.5, 200 N m, 23 rad/s (hip flexion -2.5..3.14);
``left_knee_joint`` -0.26..2.05, 300 N m, 14 rad/s; ``left_ankle_pitch_joint`` -0.897334..0.523598,
60 N m, 9 rad/s (ankle angle 0.6735..2.0944 rad); the right leg's are the same. Torques 120 / 600 / 400
N m, powers 270 / 2100 / 2300 W; the landing force, its window and the friction as ``paper_scale``'s.
Limits only: this repository has no H1-2 body (its URDF's meshes are not in that repository, so the foot's
sole cannot be read from it).

``geometric`` -- the project's earlier bounds, kept to compare with: knee flexion [0, pi], hip flexion
[-pi/6, pi] (pi: the torso folded onto the thigh, the paper's starting posture), the ankle as
``paper_scale``'s, 10 m g on the raw peak (the ``paper_scale`` actuators).

:func:`scaled` multiplies the actuator budget (torques and powers; speeds kept) by a factor: the
designer's envelope (0.5 to 2 times ``paper_scale``).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, replace

JOINTS = ("ankle", "knee", "hip")


@dataclass(frozen=True)
class CheckLimits:
    """Thresholds of the physical checks (:mod:`biped.analysis.checks`); the defaults are ``paper_scale``
    (module docstring for each number's source).

    mu : friction coefficient available at the foot (rubber on concrete: about 0.8-1.0).
    ankle_min, ankle_max : ankle angle range, rad (phi1 - phi0; pi/2 the shank normal to the sole);
        paper_scale: [0, pi], the shank above the sole.
    knee_min, knee_max : knee flexion range, rad (0 straight); paper_scale: [0, 2.05].
    hip_min, hip_max : hip flexion range, rad (0 torso in line with thigh, pi folded onto it);
        paper_scale: [-pi/6, 2.5].
    ground_tolerance : how far below y = 0 a point may be before it counts as in the ground, m.
    max_grf : largest vertical ground force accepted, in weights m g, averaged over ``grf_window`` s.
        paper_scale: 3.5 m g over 5 ms. The paper's stance needs 3 m g (eq. 12's 2 g plus gravity); its landing
        held in MuJoCo peaks far above (docs/mujoco.md), the landing-aware runs of notebook 3 above too
        (docs/landing.md).
    grf_window : s, the averaging window of ``max_grf`` (0: the raw peak of the samples).
    ankle_torque, knee_torque, hip_torque : peak joint torque, N m (paper_scale: two Unitree H1 legs).
    ankle_speed, knee_speed, hip_speed : peak joint speed, rad/s (paper_scale: one H1 joint).
    ankle_power, knee_power, hip_power : peak joint power, W (torque x speed / 4).
    """

    mu: float = 1.0
    ankle_min: float = 0.0
    ankle_max: float = math.pi
    knee_min: float = 0.0
    knee_max: float = 2.05
    hip_min: float = -math.pi / 6
    hip_max: float = 2.5
    ground_tolerance: float = 1e-9
    max_grf: float = 3.5
    grf_window: float = 0.005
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
            if isinstance(value, bool) or not (isinstance(value, (int, float)) and math.isfinite(value)):
                raise ValueError(f"{name}: {value!r} is not a finite number")
        if self.mu <= 0:
            raise ValueError(f"mu: {self.mu!r} must be positive")
        if self.grf_window < 0:
            raise ValueError(f"grf_window: {self.grf_window!r} must be >= 0 s")
        for name in ("max_grf",) + tuple(f"{j}_{k}" for j in JOINTS for k in ("torque", "speed", "power")):
            if getattr(self, name) <= 0:
                raise ValueError(f"{name}: {getattr(self, name)!r} must be positive")
        if self.ankle_min >= self.ankle_max or self.knee_min >= self.knee_max or self.hip_min >= self.hip_max:
            raise ValueError("joint limits: each minimum must be below its maximum")

    def as_dict(self) -> dict:
        return asdict(self)


#: The named limit sets (module docstring for each one's sources).
PRESETS = {
    "paper_scale": CheckLimits(),
    "h1": CheckLimits(ankle_min=math.pi / 2 - 0.87, ankle_max=math.pi / 2 + 0.52, knee_min=-0.26, knee_max=2.05,
                      hip_min=-1.57, hip_max=1.57),
    "h1_2": CheckLimits(ankle_min=math.pi / 2 - 0.897334, ankle_max=math.pi / 2 + 0.523598, knee_min=-0.26,
                        knee_max=2.05, hip_min=-2.5, hip_max=3.14, ankle_torque=2 * 60.0,
                        ankle_power=2 * 60.0 * 9.0 / 4),
    "geometric": CheckLimits(knee_max=math.pi, hip_max=math.pi + 1e-9, max_grf=10.0, grf_window=0.0),
}


def preset(name: str) -> CheckLimits:
    """The preset ``name`` of :data:`PRESETS`; a ValueError naming the known ones otherwise."""
    try:
        return PRESETS[name]
    except (KeyError, TypeError):
        raise ValueError(f"limits: unknown preset {name!r}; expected one of {', '.join(PRESETS)}") from None


def preset_name(limits) -> str | None:
    """The name of the preset of :data:`PRESETS` whose every threshold is ``limits``' (a CheckLimits or its
    ``as_dict``), or None (limits of no preset: scaled, or changed by hand)."""
    values = limits.as_dict() if isinstance(limits, CheckLimits) else limits
    if not isinstance(values, dict):
        return None
    return next((name for name, known in PRESETS.items() if known.as_dict() == values), None)


def scaled(limits: CheckLimits, factor: float) -> CheckLimits:
    """``limits`` with every torque and power limit times ``factor`` (> 0); speeds, ranges and the
    landing force unchanged (a stronger motor of the same speed)."""
    if isinstance(factor, bool) or not isinstance(factor, (int, float)) or not math.isfinite(factor) or factor <= 0:
        raise ValueError(f"factor: {factor!r} must be a positive finite number")
    return replace(limits, **{f"{j}_{k}": getattr(limits, f"{j}_{k}") * factor
                              for j in JOINTS for k in ("torque", "power")})
