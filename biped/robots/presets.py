"""The limits a lumped robot is judged by, from its own file: the data of an honest ``h1`` preset (issue 27,
item 4; :mod:`biped.analysis.limits` keeps its presets until that item lands).

From a :class:`~biped.robots.body.LumpedBody`: the joint ranges are the robot's hinge ranges as the checks'
angles (:meth:`~biped.robots.body.LumpedBody.flexion_ranges`: ankle angle phi1 - phi0, knee flexion
phi2 - phi1, hip flexion phi2 - phi3), the ankle's included; the torque limits are one leg's hinge torque
(the smaller end of its range) times the number of legs the planar leg stands for. The MJCF gives no joint
speeds: they, the landing force, its window, the friction and the ground tolerance come from ``base``
(default ``PRESETS["h1"]``, whose speeds are the H1 URDF's, :mod:`biped.analysis.limits`), and each power
limit is torque x speed / 4, as there (the peak power of a linear torque-speed line).
"""

from __future__ import annotations

from dataclasses import fields

from ..analysis.limits import PRESETS, CheckLimits
from .body import LumpedBody
from .mapping import JOINTS, RobotModelError


def limit_values(body: LumpedBody, base: CheckLimits | None = None) -> dict[str, float]:
    """Every field of :class:`~biped.analysis.limits.CheckLimits` for ``body`` (module docstring), plus
    ``ankle_min`` and ``ankle_max`` (rad, the ankle angle phi1 - phi0); rad, N m, rad/s, W.

    Raises :class:`~biped.robots.mapping.RobotModelError` naming a joint without a range or a torque limit,
    or one no actuator turns both ways.
    """
    values = (PRESETS["h1"] if base is None else base).as_dict()
    ranges = body.flexion_ranges()
    for k, joint in enumerate(JOINTS):
        if ranges[joint] is None or body.torque_limit[k] is None:
            missing = "range" if ranges[joint] is None else "torque limit"
            raise RobotModelError(f"joint {body.joint_names[k]!r}: the file gives no {missing}")
        values[f"{joint}_min"], values[f"{joint}_max"] = ranges[joint]
        torque = body.joint_map.legs * min(abs(end) for end in body.torque_limit[k])
        if not torque > 0:
            raise RobotModelError(f"joint {body.joint_names[k]!r}: no actuator can turn it both ways")
        values[f"{joint}_torque"] = torque
        values[f"{joint}_power"] = torque * values[f"{joint}_speed"] / 4
    return values


def check_limits(body: LumpedBody, base: CheckLimits | None = None) -> tuple[CheckLimits, tuple[float, float]]:
    """:func:`limit_values` as a checked :class:`~biped.analysis.limits.CheckLimits` and the ankle range
    (min, max), rad, which CheckLimits does not hold yet."""
    values = limit_values(body, base)
    names = {f.name for f in fields(CheckLimits)}
    return CheckLimits(**{k: v for k, v in values.items() if k in names}), (values["ankle_min"], values["ankle_max"])
