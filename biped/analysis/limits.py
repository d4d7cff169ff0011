"""The limits a jump is judged by, as named presets, each with its source (:data:`PRESETS`).

:class:`CheckLimits` is the set of thresholds of :mod:`biped.analysis.checks`; :data:`PRESETS` names
the sets this project uses, and ``CheckLimits()`` is ``PRESETS["h1"]``. One definition serves the
checks, the batched engine, the obstacle search, the designer (:mod:`biped.analysis.design`) and
anyone else (``PRESETS[name]``, :func:`preset`, :func:`scaled`).

``h1`` -- a robot of this size that exists: the Unitree H1 (1.8 m, 47 kg), the nearest published size
to this 1.6 m, 29 kg model. Sources, all in ``unitreerobotics/unitree_rl_gym`` (commit 276801e, read
with ``git show HEAD:<file>`` in its mirror):

- **Actuators**, ``resources/robots/h1/urdf/h1.urdf``: ``left_hip_pitch_joint`` effort 200 N m,
  velocity 23 rad/s; ``left_knee_joint`` 300 N m, 14 rad/s; ``left_ankle_joint`` 40 N m, 9 rad/s. The
  planar model's one leg is both legs moving together (a two-footed jump), so the torque limits are
  twice one joint's: 80 / 600 / 400 N m (ankle / knee / hip); speeds are one joint's: 9 / 14 / 23 rad/s.
  The URDF gives no power: the limit is tau_max omega_max / 4, the peak power of a motor with a linear
  torque-speed line (stall torque, no-load speed): 180 / 2100 / 2300 W.
- **Joint ranges.** Every pitch joint turns about +y, with x forward and z up. A positive rotation about
  +y takes a limb hanging along -z to (-sin a, 0, -cos a): backwards. So Unitree's knee angle is
  flexion (0 straight, positive with the shank swung back, as our knee flexion phi2 - phi1), and
  Unitree's hip pitch is *minus* our hip flexion phi2 - phi3 (a negative hip pitch swings the thigh
  forward, towards the torso; Unitree's crouch defaults in ``legged_gym/envs/h1/h1_config.py``, hip
  pitch < 0 with knee > 0, agree).

  - knee: ``left_knee_joint`` lower -0.26, upper 2.05 in both ``h1/urdf/h1.urdf`` and
    ``h1_2/h1_2.urdf``: ``knee_max`` = 2.05 rad. ``knee_min`` stays 0 (the project's bound, stricter
    than the URDF's -0.26: the planar model's straight leg is a singular posture, notebook 1).
  - hip: ``left_hip_pitch_joint`` is -1.57..1.57 in ``h1.urdf`` (flexion at most 1.57 rad) and
    -3.14..2.5 in ``h1_2/h1_2.urdf`` (flexion at most 3.14, extension at most 2.5). ``hip_max`` = 2.5
    rad is the **project's** bound, not a URDF's flexion limit: it lies between H1's 1.57 and H1-2's
    3.14, and it is where the torso and thigh of a real body meet (the URDF's range ignores their
    volume: at 3.14 the torso would lie inside the thigh; a human hip flexes to about 2.1-2.4 rad with
    the knee bent). The number 2.5 is H1-2's bound on the other side (extension). ``hip_min`` stays
    -pi/6 (hip extension 0.52 rad, stricter than both URDFs).
- **Landing force**, ``max_grf`` = 3.5 weights m g, judged on the vertical ground force averaged over
  ``grf_window`` = 5 ms (the largest mean of R_y over any 5 ms): human landings from jumps peak at
  3-6 body weights; a short spike is averaged out, as a force plate's filter and a joint's compliance do.

``geometric`` -- the project's earlier bounds, kept to compare with: knee flexion [0, pi], hip flexion
[-pi/6, pi] (pi: the torso folded onto the thigh, the paper's starting posture), 10 m g on the raw peak
(the ``h1`` actuators).

:func:`scaled` multiplies the actuator budget (torques and powers; speeds kept) by a factor: the
designer's envelope (0.5 to 2 times ``h1``).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, replace

JOINTS = ("ankle", "knee", "hip")


@dataclass(frozen=True)
class CheckLimits:
    """Thresholds of the physical checks (:mod:`biped.analysis.checks`); the defaults are ``h1``.

    mu : friction coefficient available at the foot (rubber on concrete: about 0.8-1.0).
    knee_min, knee_max : knee flexion range, rad (0 straight); h1: [0, 2.05] (module docstring).
    hip_min, hip_max : hip flexion range, rad (0 torso in line with thigh, pi folded onto it); h1:
        [-pi/6, 2.5].
    ground_tolerance : how far below y = 0 a point may be before it counts as in the ground, m.
    max_grf : largest vertical ground force accepted, in weights m g, averaged over ``grf_window`` s.
        h1: 3.5 m g over 5 ms. The paper's stance needs 3 m g (eq. 12's 2 g plus gravity); its landing
        held in MuJoCo peaks far above (docs/mujoco.md), the landing-aware runs of notebook 3 above too
        (docs/landing.md).
    grf_window : s, the averaging window of ``max_grf`` (0: the raw peak of the samples).
    ankle_torque, knee_torque, hip_torque : peak joint torque, N m (two Unitree H1 legs).
    ankle_speed, knee_speed, hip_speed : peak joint speed, rad/s (one H1 joint).
    ankle_power, knee_power, hip_power : peak joint power, W (torque x speed / 4).
    """

    mu: float = 1.0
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
        if self.knee_min >= self.knee_max or self.hip_min >= self.hip_max:
            raise ValueError("joint limits: each minimum must be below its maximum")

    def as_dict(self) -> dict:
        return asdict(self)


#: The named limit sets (module docstring for each one's sources).
PRESETS = {
    "h1": CheckLimits(),
    "geometric": CheckLimits(knee_max=math.pi, hip_max=math.pi + 1e-9, max_grf=10.0, grf_window=0.0),
}


def preset(name: str) -> CheckLimits:
    """The preset ``name`` of :data:`PRESETS`; a ValueError naming the known ones otherwise."""
    try:
        return PRESETS[name]
    except (KeyError, TypeError):
        raise ValueError(f"limits: unknown preset {name!r}; expected one of {', '.join(PRESETS)}") from None


def scaled(limits: CheckLimits, factor: float) -> CheckLimits:
    """``limits`` with every torque and power limit times ``factor`` (> 0); speeds, ranges and the
    landing force unchanged (a stronger motor of the same speed)."""
    if isinstance(factor, bool) or not isinstance(factor, (int, float)) or not math.isfinite(factor) or factor <= 0:
        raise ValueError(f"factor: {factor!r} must be a positive finite number")
    return replace(limits, **{f"{j}_{k}": getattr(limits, f"{j}_{k}") * factor
                              for j in JOINTS for k in ("torque", "power")})
