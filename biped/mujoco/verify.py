"""MuJoCo's check of any planned jump given as a torque and state history.

:func:`verify` takes a :class:`~biped.engine.trajectory.Trajectory` (the states q, qd, qdd at every
sample; the torques are its Newton-Euler ones, :mod:`biped.analysis.inverse_dynamics`) and returns
:func:`biped.mujoco.replay.dynamics_record`'s record: MuJoCo's inverse dynamics against ours, the open-loop
and tracking replays against the plan, the landing held, and the robustness table of
:data:`biped.mujoco.replay.ROBUSTNESS`. ``campaign``, a function of the Trajectory returning a JSON
value, adds another study under ``"campaign"``: the hook for the randomized robustness campaign,
so that the optimal jump gets the same campaign as the safe jump without a copy of it (notebook 9 passes
``lambda r: biped.mujoco.campaign.campaign(r, 20, limits=H1)``: plan tracked, torques saturated at the
preset's limits).
``landing``, a function of the Trajectory returning a :class:`biped.mujoco.verdict.Landing`, replaces the
default nominal landing (:func:`biped.mujoco.replay.landing`: :data:`~biped.mujoco.gains.TRACKING`, torques
unbounded), so that the nominal verdict can use the campaign's controller (notebook 9: torques saturated at
the preset's limits, :data:`~biped.mujoco.gains.LANDING_TRACKING`, ``retime=True``).
"""

from __future__ import annotations

from ..engine.trajectory import Trajectory
from . import replay as mr
from .verdict import Landing


def verify(trajectory: Trajectory, *, hold_time: float = mr.HOLD_TIME, cases=None, campaign=None,
           landing=None) -> dict:
    """The ``"dynamics"`` record of ``trajectory`` (see the module docstring); ``cases``: the robustness
    table's model errors (default :data:`biped.mujoco.replay.ROBUSTNESS`); ``hold_time`` s of the landing
    hold (of the default landing; a ``landing`` function sets its own)."""
    if not isinstance(trajectory, Trajectory):
        raise TypeError(f"trajectory: {trajectory!r} is not a Trajectory")
    if campaign is not None and not callable(campaign):
        raise TypeError(f"campaign: {campaign!r} is not a function of the Trajectory")
    if landing is not None and not callable(landing):
        raise TypeError(f"landing: {landing!r} is not a function of the Trajectory")
    landed = mr.landing(trajectory, hold_time=hold_time) if landing is None else landing(trajectory)
    if not isinstance(landed, Landing):
        raise TypeError(f"landing: returned {type(landed).__name__}, not a biped.mujoco.verdict.Landing")
    table = mr.robustness(trajectory, cases)
    record = mr.dynamics_record(trajectory, landed=landed, table=table)
    if campaign is not None:
        record["campaign"] = campaign(trajectory)
    return record
