"""The Unitree H1 of MuJoCo Menagerie, vendored unchanged in ``robots/unitree_h1/`` (robots/README.md), and
its mapping onto the planar model.

Both legs are the planar leg (a two-footed jump): ``left_ankle`` / ``right_ankle``, ``left_knee`` /
``right_knee`` and ``left_hip_pitch`` / ``right_hip_pitch`` are the planar ankle, knee and hip; the hips'
yaw and roll, the waist (``torso``) and the arms are held at the pose (the keyframe ``home`` of
``scene.xml``, where all of them are 0), their bodies in the torso with the pelvis. The foot's forward
axis is the ankle body's +x, the torso's axis the pelvis's +z.
"""

from __future__ import annotations

from ..sources import ROOT
from .mapping import Leg, Mapping

#: The vendored model: ``scene.xml`` includes ``h1.xml`` and adds the floor and the keyframe ``home``.
MJCF = ROOT / "robots" / "unitree_h1" / "scene.xml"

#: The H1's joints as the planar model's (module docstring).
MAPPING = Mapping(
    torso="pelvis",
    legs=tuple(Leg(ankle=f"{side}_ankle", knee=f"{side}_knee", hip=f"{side}_hip_pitch") for side in ("left", "right")),
    held=("left_hip_yaw", "left_hip_roll", "right_hip_yaw", "right_hip_roll", "torso",
          *(f"{side}_{joint}" for side in ("left", "right")
            for joint in ("shoulder_pitch", "shoulder_roll", "shoulder_yaw", "elbow"))),
)
