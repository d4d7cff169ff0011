"""Whether a MuJoCo run stands, read from MuJoCo's state: the fall and posture checks and the landing force.

:func:`judge` is the one verdict of every replay, closed loop and campaign trial. Times in s, lengths in
m, angles in rad, forces in N, torques in N m.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..analysis.checks import averaged_peak
from ..analysis.inverse_dynamics import JOINTS
from .sim import Replay

#: The robot has fallen once its torso has pitched this far from the torso angle the controller was
#: steering to, rad (whole-body rotation about the toe or heel: with stiff joints the foot turns with it).
FALL_PITCH = 0.5
#: Standing at the end: CoM speed below this, m/s, with the CoM over the foot.
REST_SPEED = 0.05


@dataclass(frozen=True, eq=False)
class Landing:
    """A run to its end and its final posture held; the verdict read from MuJoCo.

    run : Replay.  touchdown : int or None, MuJoCo's touchdown sample.
    fall : int or None, the first sample after touchdown at which the robot has fallen (:func:`fallen`).
    stands : bool, never fallen, and at the end the foot on the floor, the CoM over the foot and at rest.
    """

    run: Replay
    touchdown: int | None
    fall: int | None
    stands: bool

    @property
    def fall_time(self) -> float | None:
        """Time from MuJoCo's touchdown to the fall, s; None if it does not fall."""
        if self.fall is None or self.touchdown is None:
            return None
        return float(self.run.t[self.fall] - self.run.t[self.touchdown])

    @property
    def window(self) -> slice:
        """Samples from touchdown to the fall (or the end)."""
        start = self.touchdown if self.touchdown is not None else len(self.run.t) - 1
        return slice(start, (self.fall + 1) if self.fall is not None else len(self.run.t))

    @property
    def why(self) -> str | None:
        """Why it does not stand (None if it stands)."""
        if self.stands:
            return None
        run = self.run
        if run.diverged_at is not None:
            return f"the simulation blew up at {run.diverged_at:.3f} s"
        if self.touchdown is None:
            return "never touched down"
        if self.fall is not None:
            return fall_reason(run, self.fall)
        if not run.held:
            return "the plan's end was never reached"
        return "not at rest over the foot at the end"

    def peak_vertical_grf_mg(self, averaging: float) -> float:
        """The largest mean over ``averaging`` s (:func:`biped.analysis.checks.averaged_peak`) of MuJoCo's
        vertical floor force over :attr:`window`, in weights m g of the robot run (perturbed as it
        was); the one sample's force where the window holds one (a fall on touching down)."""
        w, run = self.window, self.run
        force = (averaged_peak(run.t[w], run.grf[w, 1], averaging) if w.stop - w.start > 1
                 else float(run.grf[w.start, 1]))
        return float(force) / (run.params.total_mass * run.params.g)

    def record(self) -> dict:
        """``stands``, ``fall_time`` (s or None), ``peak_vertical_grf`` (N) and ``peak_torque`` (N m, keyed
        ankle, knee, hip), from touchdown to the fall or the end; ``fallen_by`` says what MuJoCo showed."""
        w = self.window
        run = self.run
        return {
            "stands": bool(self.stands),
            "fall_time": self.fall_time,
            "peak_vertical_grf": float(np.max(run.grf[w, 1])),
            "peak_torque": {j: float(np.max(np.abs(run.torque[w, i]))) for i, j in enumerate(JOINTS)},
            "fallen_by": fall_reason(run, self.fall) if self.fall is not None else None,
            "touchdown_time": float(run.t[self.touchdown]) if self.touchdown is not None else None,
            "hold_time": float(run.t[-1] - run.t[run.plan_end]) if run.plan_end < len(run.t) else 0.0,  # 0: diverged before the hold
        }


def fallen(run: Replay) -> np.ndarray:
    """Samples (M,) at which the robot lies fallen: a link other than the foot touches the floor, or
    the torso has pitched more than :data:`FALL_PITCH` from the angle the controller was steering it to
    (``planned_torso``: the plan's at that sample, the held posture's in the hold; a landing that turns
    the torso by design is not a fall). A Replay without it: from the torso's angle when the hold began."""
    if run.planned_torso is not None:
        reference = run.planned_torso
    else:
        reference = run.q[min(run.plan_end, len(run.q) - 1), 11]
    return run.other_contact | (np.abs(run.q[:, 11] - reference) > FALL_PITCH)


def fall_reason(run: Replay, k: int) -> str:
    """What MuJoCo shows at sample ``k``: the link on the floor, or the torso pitch."""
    if run.other_contact[k]:
        return "link on the floor"
    return "torso pitched beyond {:.2f} rad".format(FALL_PITCH)


def judge(run: Replay, touchdown: int | None) -> Landing:
    """The verdict on ``run`` from its ``touchdown`` sample (None: it never touched down).

    It stands when it never :func:`fallen` after touchdown, did not blow up, reached its plan's end (the
    hold), and at the end the foot touches the floor, the CoM's x lies over the foot (within l0 / 2 of
    the ankle) and the CoM moves slower than :data:`REST_SPEED`.
    """
    down = fallen(run)
    after = np.flatnonzero(down[touchdown:]) if touchdown is not None else np.array([], int)
    fall = int(touchdown + after[0]) if len(after) else None
    if len(run.t) == 0:
        return Landing(run=run, touchdown=touchdown, fall=fall, stands=False)
    end = len(run.t) - 1
    over_foot = abs(run.com[end, 0] - run.q[end, 0]) <= run.params.l0 / 2
    at_rest = float(np.linalg.norm(run.com_velocity[end])) < REST_SPEED
    stands = (touchdown is not None and fall is None and run.diverged_at is None and run.held
              and bool(run.foot_contact[end]) and over_foot and at_rest)
    return Landing(run=run, touchdown=touchdown, fall=fall, stands=bool(stands))
