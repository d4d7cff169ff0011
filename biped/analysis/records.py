"""A jump as a record of plain numbers: what ``results.json`` and ``<name>.json`` hold (written by
:mod:`biped.io.files`).

Names are those of ``results.json`` (docs/reports.md): ``parameters`` (every parameter by name,
derived inertias included), ``takeoff``, ``flight_time``, ``foot_horizontal_distance``,
``foot_max_height``, ``com_max_height``, ``max_constraint_residual``, ``max_abs_angular_momentum``,
``max_abs_zmp``, ``paper`` with the paper's reported values where it reports any, ``checks`` and
``peak_torque``/``peak_power`` (each keyed ankle, knee, hip) and ``landing`` (:func:`biped.engine.landing.landing_record`).
"""

from __future__ import annotations

from ..engine.landing import landing_record
from ..engine.trajectory import Trajectory
from ..model.parameters import CONFIGURATIONS
from .checks import check_jump
from .limits import CheckLimits
from .inverse_dynamics import joint_loads

#: What the paper reports (Sec. IV), m. Configuration 2's height is "almost the same" as configuration 1's.
PAPER = {
    "config1": {"foot_horizontal_distance": 1.22, "foot_max_height": [0.9, 0.97]},
    "config2": {"foot_horizontal_distance": 0.5, "foot_max_height": "almost the same as configuration 1"},
}


def paper_configuration(params) -> str | None:
    """The paper's configuration these initial angles are, if any."""
    for name, angles in CONFIGURATIONS.items():
        if all(getattr(params, k) == v for k, v in angles.items()):
            return name
    return None


def jump_record(trajectory: Trajectory, limits: CheckLimits = CheckLimits()) -> dict:
    """The jump's parameters and outcomes, the paper's values for its configuration, the physical checks
    (:mod:`biped.analysis.checks`, judged by ``limits``: default the ``paper_scale`` preset of
    :mod:`biped.analysis.limits`, two H1 legs' motors on this project's body) and the peak joint torques and
    powers (:mod:`biped.analysis.inverse_dynamics`)."""
    record = {"parameters": trajectory.params.as_dict(), "formulation": trajectory.formulation}
    record.update(trajectory.outcomes())
    config = paper_configuration(trajectory.params)
    record["paper"] = PAPER.get(config, {})
    record["checks"] = check_jump(trajectory, limits)
    record.update(joint_loads(trajectory).peaks())
    record["landing"] = landing_record(trajectory)  # biped.engine.landing: the touchdown, and the landing phase if any
    return record
