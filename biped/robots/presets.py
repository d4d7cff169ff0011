"""The limits a lumped robot is judged by, from its own file: the data of the ``h1`` preset of
:mod:`biped.analysis.limits` (issue 27, item 4), which a test holds to :func:`check_limits` of the lumped H1.

From a :class:`~biped.robots.body.LumpedBody`: the joint ranges are the robot's hinge ranges as the checks'
angles (:meth:`~biped.robots.body.LumpedBody.flexion_ranges`: ankle angle phi1 - phi0, knee flexion
phi2 - phi1, hip flexion phi2 - phi3), the ankle's included; the torque limits are one leg's hinge torque
(the smaller end of its range) times the number of legs the planar leg stands for. The MJCF gives no joint
speeds: they, the landing force, its window, the friction and the ground tolerance come from ``base``
(default ``PRESETS["paper_scale"]``, whose speeds are the H1 URDF's, :mod:`biped.analysis.limits`), and each
power limit is torque x speed / 4, as there (the peak power of a linear torque-speed line).
"""

from __future__ import annotations

from ..analysis.limits import PRESETS, CheckLimits
from .body import LumpedBody
from .mapping import JOINTS, RobotModelError


def limit_values(body: LumpedBody, base: CheckLimits | None = None) -> dict[str, float]:
    """Every field of :class:`~biped.analysis.limits.CheckLimits` for ``body`` (module docstring), the ankle's
    range ``ankle_min``, ``ankle_max`` (rad, the ankle angle phi1 - phi0) included; rad, N m, rad/s, W.

    Raises :class:`~biped.robots.mapping.RobotModelError` naming a joint without a range or a torque limit,
    or one no actuator turns both ways.
    """
    values = (PRESETS["paper_scale"] if base is None else base).as_dict()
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


def check_limits(body: LumpedBody, base: CheckLimits | None = None) -> CheckLimits:
    """:func:`limit_values` as a checked :class:`~biped.analysis.limits.CheckLimits`."""
    return CheckLimits(**limit_values(body, base))
