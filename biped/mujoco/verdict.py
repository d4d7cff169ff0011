"""Whether a MuJoCo run stands and whether it is safe, read from MuJoCo's state.

:func:`judge` is the one verdict of every replay, closed loop and campaign trial: it stands or it falls
(the fall and posture checks). :func:`safety` is the one verdict of every campaign trial on top of it:
*safe* when it stands, lands within the limit preset's force (``max_grf`` over ``grf_window``) and holds
no joint at its torque limit longer than :data:`SATURATION_TIME`, each of the three with its margin
(:class:`Safety`). Times in s, lengths in m, angles in rad, forces in N, torques in N m.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..analysis.checks import averaged_peak
from ..analysis.inverse_dynamics import JOINTS
from ..analysis.limits import CheckLimits
from ..model.kinematics import foot_centre_offset, sole_length
from .sim import Replay

#: The robot has fallen once its torso has pitched this far from the torso angle the controller was
#: steering to, rad (whole-body rotation about the toe or heel: with stiff joints the foot turns with it).
FALL_PITCH = 0.5
#: Standing at the end: CoM speed below this, m/s, with the CoM over the foot.
REST_SPEED = 0.05
#: s: the longest a joint may stay at its torque limit at a stretch in a safe trial (:func:`safety`). A few
#: ms at the limit is the feedback clipped through the impact of touchdown; longer, and the joint no longer
#: does what the controller asks while the landing is being absorbed (four times the force's 5 ms window).
SATURATION_TIME = 0.02
#: A joint torque within this fraction of its limit counts as at the limit (the loop clips it exactly).
AT_LIMIT = 1e-6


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
    hold), and at the end the foot touches the floor, the CoM's x lies over the sole (:func:`support_margin`
    >= 0) and the CoM moves slower than :data:`REST_SPEED`.
    """
    down = fallen(run)
    after = np.flatnonzero(down[touchdown:]) if touchdown is not None else np.array([], int)
    fall = int(touchdown + after[0]) if len(after) else None
    if len(run.t) == 0:
        return Landing(run=run, touchdown=touchdown, fall=fall, stands=False)
    end = len(run.t) - 1
    over_foot = support_margin(run, end) >= 0
    at_rest = float(np.linalg.norm(run.com_velocity[end])) < REST_SPEED
    stands = (touchdown is not None and fall is None and run.diverged_at is None and run.held
              and bool(run.foot_contact[end]) and over_foot and at_rest)
    return Landing(run=run, touchdown=touchdown, fall=fall, stands=bool(stands))


def support_margin(run: Replay, k: int) -> float:
    """m, the CoM's distance inside the sole's nearer end at sample ``k``, the foot flat: half the sole
    (heel + toe) less |x_com - x_sole centre|, the sole's centre the foot's CoM x less its offset from it
    (:func:`~biped.model.kinematics.foot_centre_offset`; l0 / 2 and the foot's CoM itself in the paper's
    body)."""
    p = run.params
    centre = run.q[k, 0] - foot_centre_offset(p)[0]
    return float(sole_length(p) / 2 - abs(run.com[k, 0] - centre))


@dataclass(frozen=True)
class Safety:
    """A trial's safety verdict (:func:`safety`) and its margins; a margin is >= 0 where its part passes.

    stands : bool, :func:`judge`'s verdict.  support_margin : m, the CoM's distance inside the foot's nearer
    end at the run's last sample (:func:`support_margin`, the rest judge reads), None for an empty run.
    tilt_margin : rad, :data:`FALL_PITCH` less the torso's largest pitch from the angle the controller
    steered to, from touchdown to the end (None for an empty run).
    landing_force : m g, the largest ``grf_window`` mean of the vertical floor force after touchdown
    (:meth:`Landing.peak_vertical_grf_mg`).  force_margin : m g, ``max_grf`` less it (both None for an
    empty run: it blew up at its first sample).
    longest_saturation : s, the longest stretch any joint spent at its torque limit (:data:`AT_LIMIT`).
    saturation_margin : s, the allowed time (:data:`SATURATION_TIME`) less it.
    """

    stands: bool
    support_margin: float | None
    tilt_margin: float | None
    landing_force: float | None
    force_margin: float | None
    longest_saturation: float
    saturation_margin: float

    @property
    def safe(self) -> bool:
        """It stands, lands within the force limit and saturates no joint for longer than allowed."""
        return bool(self.stands and self.force_margin is not None and self.force_margin >= 0
                    and self.saturation_margin >= 0)

    def record(self) -> dict:
        """``safe``, ``landing_force_mg`` (m g), ``longest_saturation`` (s) and ``margins``: ``support`` (m),
        ``tilt`` (rad), ``force`` (m g), ``saturation`` (s); plain values."""
        return {"safe": self.safe, "landing_force_mg": self.landing_force,
                "longest_saturation": self.longest_saturation,
                "margins": {"support": self.support_margin, "tilt": self.tilt_margin, "force": self.force_margin,
                            "saturation": self.saturation_margin}}


def longest_saturation(run: Replay, torque_limit) -> float:
    """The longest time, s, any joint spent at a stretch at its limit ``torque_limit`` (3,) N m: the sum of
    the steps after consecutive samples with |torque| >= (1 - :data:`AT_LIMIT`) x the limit."""
    if len(run.t) == 0:
        return 0.0
    steps = np.append(np.diff(run.t), 0.0)
    at = np.abs(run.torque) >= (1 - AT_LIMIT) * np.asarray(torque_limit, dtype=float)
    longest = 0.0
    for j in range(at.shape[1]):
        stretch = 0.0
        for step, on in zip(steps, at[:, j]):
            stretch = stretch + step if on else 0.0
            longest = max(longest, stretch)
    return float(longest)


def safety(landed: Landing, limits: CheckLimits = CheckLimits(), torque_limit=None,
           saturation_time: float = SATURATION_TIME) -> Safety:
    """The one safety verdict of a trial (module docstring): ``landed`` (:func:`judge`'s) against the
    preset ``limits`` (``max_grf`` m g over ``grf_window`` s; the joint torques, unless ``torque_limit``
    (3,) N m is given) and ``saturation_time`` (s)."""
    run = landed.run
    limit = np.array([getattr(limits, f"{j}_torque") for j in JOINTS]) if torque_limit is None else torque_limit
    saturated = longest_saturation(run, limit)
    support = tilt = force = None
    if len(run.t):
        end = len(run.t) - 1
        support = support_margin(run, end)
        reference = run.planned_torso if run.planned_torso is not None else run.q[min(run.plan_end, end), 11]
        w = slice(landed.touchdown if landed.touchdown is not None else 0, None)
        tilt = float(FALL_PITCH - np.max(np.abs(run.q[w, 11] - (reference[w] if np.ndim(reference) else reference))))
        force = float(landed.peak_vertical_grf_mg(limits.grf_window))
    return Safety(stands=bool(landed.stands), support_margin=support, tilt_margin=tilt, landing_force=force,
                  force_margin=None if force is None else float(limits.max_grf - force), longest_saturation=saturated,
                  saturation_margin=float(saturation_time - saturated))
