"""Closed-loop landing in MuJoCo: the controller re-plans from what it measures, not from the plan.

The controller does not know the perturbation (:mod:`biped.mujoco.campaign`). What it knows is the
plan's model and what a robot's sensors give: its joint angles and rates, its links' poses, the foot's
contact and the floor force under it. It is :class:`ClosedLoop`, a controller of
:func:`biped.mujoco.sim.run`; :func:`closed_loop_landing` builds the world and runs it.

0. **Before the jump it weighs itself** (:func:`biped.mujoco.weighing.weigh`): standing still on its foot,
   the mean vertical floor force over g. The difference from the model's mass is put on the torso, its
   inertia scaled with it (:func:`biped.mujoco.weighing.estimated_parameters`): the controller's model
   from then on, for every re-plan, its feed-forward torques and the hold's static torques. (A robot
   carrying an unknown payload does the same; the campaign's torso mass error is of this kind.)

It runs the planned stance with feed-forward plus joint PD tracking
(:data:`biped.mujoco.gains.CLOSED_LOOP_TRACKING`: in flight the ankle levels the foot by its own pitch,
stiffly enough that the foot meets the floor flat), then

1. **at the plan's takeoff time** it reads MuJoCo's state (body coordinates and rates, MODEL.md's order)
   and re-plans the flight from it: the landing-aware gap polynomials of the measured takeoff state
   (:func:`biped.engine.landing.landing_gap`: where the foot lands, the capture gap of the measured CoM
   velocity, or with a torso-pitch plan, ``LandingPlan(torso=...)``, the plan's touchdown offset), the
   flight integrated from the measured angles **with the measured centroidal angular momentum**
   (:func:`biped.engine.flight.simulate_flight`'s ``angular_momentum``: a perturbed stance takes off
   turning, and a flight planned with H_cm = 0 would put the foot where the turning body does not);
2. **at the measured touchdown** (the foot touching the floor again after it lifted, once half the planned
   flight is over: a contact before is the foot brushing the takeoff floor) it re-solves the landing
   from the measured angles and rates with the foot taken at rest where it touched
   (:func:`biped.engine.landing.simulate_landing`, which re-solves its drop by Brent's method so that the
   CoM comes to rest over the foot; a torso-pitch plan instead prescribes the CoM's and torso's paths from
   the measured state to rest, with no root-finding, and fails only if its ZMP would leave the foot,
   :mod:`biped.engine.torso_landing`);
3. then holds the landing's final posture, as :func:`biped.mujoco.replay.landing` does;
4. **with the foot flat** (landing and hold) a balance term leans the ankle's reference by
   ``balance`` x the capture point's error: its measured offset from the foot centre
   (:func:`biped.mujoco.balance.capture_offset`) less the plan's at that sample (in the hold, the plan's
   last, at rest over the foot). The shank tilts towards where the CoM would come to rest, so a CoM
   drifting back over the heel is brought forward (the joint tracking alone holds the joint angles, not
   the CoM over the foot); on the plan the term is zero;
5. **with the foot flat on the floor** (landing and hold) the ankle's torque is held to what the foot can
   take without tipping (:func:`biped.mujoco.balance.ankle_torque_bound`: the measured vertical floor
   force times the distance to a centre of pressure ``cop_margin`` inside the foot's end), so that the
   balance term cannot tip the foot onto its heel. A foot already on its edge is not bounded: the ankle's
   torque is what turns it flat again.

Feed-forward torques come from inverse dynamics of the re-planned motion
(:func:`biped.analysis.inverse_dynamics.joint_loads`); every joint torque saturates at ``torque_limit``
(N m). Before the measured touchdown of a late floor, the flight plan's last posture is held by the PD
loop. The robot's fall or standing is judged from MuJoCo's state by :func:`biped.mujoco.verdict.judge`.

**Without a landing plan** (``plan=None``: a jump that has none to re-plan by, the collocation optimum of
:mod:`biped.analysis.collocation`), the weighing and the balance term act as above, and

- in flight the knee and hip follow :func:`biped.mujoco.placement.placement_reference`: the plan's ankle
  seen from the measured CoM, with the torso where it is (the stance's small H_cm error then turns the
  torso, not the leg); with ``ground_reference``, at the plan's height above the floor instead of under
  the CoM (:data:`OPTIMUM_LANDING` has it);
- at takeoff the flight's clock is **scaled to the measured ballistic CoM**
  (:func:`biped.mujoco.placement.flight_time_scale`), and the landing follows it;
- the landing **keeps the (scaled) plan's clock**, early or late: the foot that touches a few mm early on
  its slow final approach is pressed down the last millimetres by the plan's flight (starting the plan's
  landing at the early touchdown instead leaves the CoM behind the foot; docs/optimal.md).

**Options for the landing against the measured floor** (:class:`ClosedLoopOptions`, off by default;
:mod:`biped.mujoco.soft_landing`; ``contact_stiffness`` and ``force_limit`` act with a plan too, the others
without one only): the landing started at the measured touchdown
(``touchdown_from_contact``), the joints softened at contact (``contact_stiffness``), the measured floor
force above a limit yielding the CoM's reference (``force_limit``, an admittance), the landing re-planned
from the measured touchdown state (``replan_landing``), a foot that touches early kept on the floor
(``contact_reference``) and the foot's last approach slowed (``approach_speed``).

What each part gives is measured in docs/safe-jump.md, docs/optimal.md and docs/mujoco.md.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace

import numpy as np

from ..engine.flight import simulate_flight
from ..engine.landing import LandingPlan, landing_gap, simulate_landing
from ..engine.stance import PhaseMotion
from ..engine.trajectory import FLIGHT, LANDING, STANCE, Trajectory
from ..errors import JumpError
from ..model.kinematics import centre_of_mass
from ..model.momentum import centroidal_angular_momentum
from .balance import BALANCE, COP_MARGIN, ankle_torque_bound, capture_offset
from .gains import CLOSED_LOOP_COMPLIANT, CLOSED_LOOP_TRACKING, HOLD, Gains
from .mjcf import build, generalized
from .placement import com_over_ankle, flight_time_scale, ground_rise, placement_reference, rescaled_flight
from .plan import interpolate, plan_arrays
from .replay import HOLD_TIME
from .soft_landing import (Admittance, LandingOffset, approach_lift, contact_gains, landing_from, lowered,
                           touchdown_height, touched_drop)
from .sim import HOLD_STEP, LIFT_HEIGHT, Command, Observation, Perturbation, run, start_on_plan, static_torques
from .verdict import Landing, judge
from .weighing import estimated_parameters, weigh


@dataclass(frozen=True)
class ClosedLoopOptions:
    """The closed loop's options (the module docstring's parts, each switchable to measure what it gives).

    feedback : the joint PD gains (:data:`biped.mujoco.gains.CLOSED_LOOP_TRACKING`).
    hold_time : s, how long the landing's final posture is held; hold : the hold's gains.
    balance : rad/m, the balance gain (0: none; part 4).
    weighed : weigh the robot first (False: the controller's model is the plan's; part 0).
    measured_momentum : the re-planned flight keeps the measured H_cm (False: H_cm = 0, the paper's
        flight; part 1).
    place_foot : without a plan, the foot placed against the measured CoM (False: the plan's joint angles).
    rescale_flight : without a plan, the flight's clock scaled to the measured takeoff (False: the plan's).
    cop_margin : m, the ankle's torque bound with the foot flat on the floor (None: the preset's limit
        only; part 5).
    touchdown_from_contact : without a plan, the landing starts at the measured touchdown, not on the plan's
        clock: an early contact skips the rest of the flight, a late one holds the flight's last posture
        until the foot touches (:mod:`biped.mujoco.soft_landing`).
    contact_stiffness : the joints' support gains times this at the measured touchdown (kd times its square
        root), back to the full gains linearly over ``contact_time`` s (1: no schedule).
    force_limit : m g, the measured vertical floor force above this lowers the landing's CoM reference (an
        admittance of natural frequency ``admittance_frequency`` rad/s); None: none.
    replan_landing : without a plan, the landing re-planned from the measured touchdown: the plan's landing
        started then (an early touchdown) or continued on its clock (a late one), its CoM height over the
        ankle offset by the measured error at touchdown (height and rate), the offset returned to the plan
        critically damped at ``contact_return`` rad/s (:class:`biped.mujoco.soft_landing.LandingOffset`).
    contact_reference : without a plan, from the measured touchdown the CoM's reference over the ankle is
        lowered by the plan's foot height where the foot touched less its height now, then returned to
        the plan's from the plan's touchdown on at ``contact_return`` rad/s (critically damped): a foot that
        touches early stays on the floor instead of being lifted by the rest of the planned flight
        (:func:`biped.mujoco.soft_landing.touched_drop`); and before a late touchdown the landing's ankle
        torque, which assumes the floor's push and tips the foot in the air, is left out.
    approach_speed : m/s, without a plan, the foot is held over the plan's in the flight's last approach so
        that it comes down to the plan's touchdown no faster than this (None: the plan's approach).
    ground_reference : with ``place_foot``, the ankle placed at the plan's height above the takeoff floor
        rather than the plan's height under the measured CoM (:func:`biped.mujoco.placement.ground_rise`):
        the foot then comes down on the plan's approach whatever the CoM's height error.
    """

    feedback: Gains = CLOSED_LOOP_TRACKING
    hold_time: float = HOLD_TIME
    hold: Gains = HOLD
    balance: float = BALANCE
    weighed: bool = True
    measured_momentum: bool = True
    place_foot: bool = True
    rescale_flight: bool = True
    cop_margin: float | None = COP_MARGIN
    touchdown_from_contact: bool = False
    contact_stiffness: float = 1.0
    contact_time: float = 0.1
    force_limit: float | None = None
    admittance_frequency: float = 10.0
    contact_reference: bool = False
    contact_return: float = 8.0
    replan_landing: bool = False
    approach_speed: float | None = None  # m/s (:func:`biped.mujoco.soft_landing.approach_lift`)
    ground_reference: bool = False

    def __post_init__(self):
        if not (np.isfinite(self.contact_stiffness) and 0 < self.contact_stiffness <= 1):
            raise ValueError(f"contact_stiffness: {self.contact_stiffness!r} must be in (0, 1]")
        if not (np.isfinite(self.contact_time) and self.contact_time >= 0):
            raise ValueError(f"contact_time: {self.contact_time!r} s must be a non-negative number")
        if self.force_limit is not None and not (np.isfinite(self.force_limit) and self.force_limit > 1):
            raise ValueError(f"force_limit: {self.force_limit!r} must be more than the weight, 1 m g")
        if not (np.isfinite(self.admittance_frequency) and self.admittance_frequency > 0):
            raise ValueError(f"admittance_frequency: {self.admittance_frequency!r} rad/s must be positive")
        for name in ("contact_return", "approach_speed"):
            value = getattr(self, name)
            if value is not None and not (np.isfinite(value) and value > 0):
                raise ValueError(f"{name}: {value!r} must be a positive number")


#: The closed loop for a jump without a landing plan (the collocation's optimum, notebook 9): the compliant
#: support gains (:data:`biped.mujoco.gains.CLOSED_LOOP_COMPLIANT`, which an actuation delay of 2 ms does not
#: set chattering), the foot kept on the floor from an early touchdown (``contact_reference``) and placed
#: at the plan's height above the floor in flight (``ground_reference``). docs/mujoco.md measures each part.
OPTIMUM_LANDING = ClosedLoopOptions(feedback=CLOSED_LOOP_COMPLIANT, contact_reference=True, ground_reference=True)


def _compose(params, gap, parts, landing_info=None) -> Trajectory:
    """A Trajectory from phase motions [(PhaseMotion, phase code)], joined at their shared samples."""
    t, q, qd, qdd, phase = [], [], [], [], []
    for k, (m, code) in enumerate(parts):
        s = slice(0 if k == 0 else 1, None)
        t.append(m.t[s]), q.append(m.q[s]), qd.append(m.qd[s]), qdd.append(m.qdd[s])
        phase.append(np.full(len(m.t[s]), code, dtype=np.int8))
    return Trajectory(t=np.concatenate(t), q=np.concatenate(q), qd=np.concatenate(qd), qdd=np.concatenate(qdd),
                      phase=np.concatenate(phase), params=params, gap=gap, formulation="reduced",
                      landing_info=landing_info)


def _measured(t: float, q, qd) -> PhaseMotion:
    return PhaseMotion(np.array([t]), q[None], qd[None], np.zeros((1, 12)))


class ClosedLoop:
    """The closed loop of the module docstring, as a controller of :func:`biped.mujoco.sim.run`.

    ``trajectory``: the plan; ``plan``: its LandingPlan or None; ``plan_params``: the controller's model
    (weighed); ``controller``: its MuJoCo model (for static torques); ``resting``: (3,) N m;
    ``info``: the record of what it re-planned (:func:`closed_loop_landing`), filled as it goes.
    """

    #: a sample's forward dynamics after the command still use the previous step's length (the step is
    #: set just before stepping); kept so that the closed loop's runs stay as they were computed
    forward_at_new_step = False

    def __init__(self, trajectory: Trajectory, plan: LandingPlan | None, plan_params, controller, resting,
                 options: ClosedLoopOptions, info: dict):
        self.trajectory, self.plan, self.plan_params, self.controller = trajectory, plan, plan_params, controller
        self.options, self.info, self.resting = options, info, resting
        self.params = trajectory.params
        self.own = trajectory if plan_params is self.params else replace(trajectory, params=plan_params)
        self.arrays = plan_arrays(trajectory)  # (t, qpos, qvel, torque, phase, capture offset) being followed
        self.com_height = centre_of_mass(self.own.q, plan_params)[:, 1]  # m, the plan's CoM sample by sample
        phase = self.arrays[4]
        self.takeoff_k = int(np.count_nonzero(phase == STANCE)) - 1
        k = self.takeoff_k + 1
        self.stance = PhaseMotion(trajectory.t[:k], trajectory.q[:k], trajectory.qd[:k], trajectory.qdd[:k])
        # a contact in the first half of the planned flight is the foot leaving the takeoff floor (its toe
        # or heel brushing it), not a touchdown
        self.earliest_touchdown = 0.5 * float(trajectory.t[trajectory.takeoff_index] + trajectory.t[trajectory.touchdown_index])
        self.k, self.lifted, self.landed_at, self.stage = 0, False, None, "plan"
        self.final = self.hold_ff = self.hold_until = None
        self.touched, self.touched_height, self.last_step = None, 0.0, trajectory.params.dt  # s, m, s
        self.offset = None  # replan_landing's LandingOffset, from the measured touchdown
        weight = plan_params.total_mass * plan_params.g
        self.admittance = (None if options.force_limit is None
                           else Admittance(options.force_limit * weight, plan_params.total_mass, options.admittance_frequency))

    def __call__(self, t: float, seen: Observation) -> Command:
        q, qd, contacts = seen.q, seen.qd, seen.contacts
        self.lifted = self.lifted or q[1] > LIFT_HEIGHT
        if self.stage == "plan" and self.k == self.takeoff_k:
            self._at_takeoff(t, q, qd)
        if (self.stage in ("plan", "flight") and self.lifted and contacts.foot and self.landed_at is None
                and t >= self.earliest_touchdown):
            self._at_touchdown(t, q, qd)
        t_plan = self.arrays[0]
        after = np.flatnonzero(t_plan > t + 1e-12)
        if self.stage == "landing" and not len(after):
            self.stage = "hold"
        servo = None
        if self.stage == "hold" and self.final is None:
            servo = self._enter_hold(t)
        command = self._hold(t, seen, servo) if self.stage == "hold" else self._track(t, seen, after)
        self.k += 1
        return command

    def _at_takeoff(self, t: float, q, qd) -> None:
        """Re-plan the flight from the measured takeoff state (part 1), or without a plan, follow the
        jump's own flight on the controller's model, its clock scaled to the measured CoM."""
        info, plan_params = self.info, self.plan_params
        if self.plan is None:
            self.arrays = plan_arrays(self.own)
            info["takeoff_angular_momentum"] = float(centroidal_angular_momentum(q, qd, plan_params)[0])
            if self.options.rescale_flight:
                info["flight_time_scale"] = flight_time_scale(q, qd, self.own, plan_params)
                self.arrays = rescaled_flight(self.arrays, t, info["flight_time_scale"])
            self.stage = "flight"
            return
        try:
            gap = landing_gap(q, qd, plan_params, self.plan)
            spin = float(centroidal_angular_momentum(q, qd, plan_params)[0]) if self.options.measured_momentum else 0.0
            flight_motion, gap = simulate_flight(plan_params, _measured(t, q, qd), "reduced", gap=gap, angular_momentum=spin)
            info["takeoff_angular_momentum"] = spin
            self.arrays = plan_arrays(_compose(plan_params, gap, [(self.stance, STANCE), (flight_motion, FLIGHT)]))
            info["takeoff_replan"] = True
        except (JumpError, ValueError) as error:
            info["replan_error"] = str(error)
        self.stage = "flight"

    def _at_touchdown(self, t: float, q, qd) -> None:
        """Re-solve the landing from the measured touchdown state (part 2); without a plan, keep the plan's
        clock; where no landing can be solved, the plan's landing from now."""
        self.landed_at = self.k
        info, trajectory = self.info, self.trajectory
        land = None
        if self.plan is not None:
            try:
                land = simulate_landing(self.plan_params, _measured(t, q, qd), self.plan)
            except (JumpError, ValueError) as error:
                info["replan_error"] = str(error)
        if land is not None:
            stance = self.stance
            contact = PhaseMotion(np.array([stance.t[-1], t]), np.array([stance.q[-1], q]),
                                  np.array([stance.qd[-1], qd]), np.zeros((2, 12)))
            new = _compose(self.plan_params, trajectory.gap, [(stance, STANCE), (contact, FLIGHT),
                           (land.motion, LANDING)], landing_info=land)
            arrays = plan_arrays(new)
            keep = arrays[0] >= t - 1e-12
            self.arrays = tuple(a[keep] for a in arrays)
            info["touchdown_replan"], info["foot_x"] = True, land.foot_x
        elif self.plan is not None:
            # no landing from the measured state: the original plan's landing, from now
            arrays = plan_arrays(self.own)
            keep = np.arange(len(arrays[0])) >= trajectory.touchdown_index
            shift = t - float(arrays[0][trajectory.touchdown_index])
            self.arrays = (arrays[0][keep] + shift, *(a[keep] for a in arrays[1:]))
        elif self.options.touchdown_from_contact or self.options.replan_landing:
            if self.options.touchdown_from_contact and t < self.arrays[0][int(np.flatnonzero(self.arrays[4] == FLIGHT)[-1])]:
                self.arrays = landing_from(self.arrays, t)
            if self.options.replan_landing:
                self.offset = self._measured_offset(t, q, qd)
        # without a plan the landing keeps the plan's clock (module docstring), unless touchdown_from_contact
        self.stage, self.touched = "landing", t
        if self.options.contact_reference and self.plan is None:
            self.touched_height = touchdown_height(self.arrays, t)

    def _enter_hold(self, t: float) -> tuple:
        """The hold's start: the final posture, its static torques on the controller's model; the servos'
        gains to switch to."""
        self.final = self.arrays[1][-1].copy()
        self.hold_ff = static_torques(self.controller, self.final)
        self.hold_until = t + self.options.hold_time
        return (self.options.hold.kp_support, self.options.hold.kd_support)

    def _lean(self, seen: Observation, j: int) -> float:
        """The balance term (part 4): rad added to the ankle's reference, with the foot flat in the
        landing and the hold."""
        balance = self.options.balance
        if balance and self.stage in ("landing", "hold") and seen.contacts.flat:
            return balance * (capture_offset(seen.q, seen.qd, self.plan_params) - self.arrays[5][j])
        return 0.0

    def _ankle_bound(self, seen: Observation):
        """The ankle's torque bound with the foot flat (part 5), from the floor force read before the
        command; None where it does not act."""
        margin = self.options.cop_margin
        if margin is not None and self.stage in ("landing", "hold") and seen.contacts.flat:
            return np.array([ankle_torque_bound(seen.contacts.grf[1], self.params, margin), np.inf, np.inf])
        return None

    def _hold(self, t: float, seen: Observation, servo) -> Command:
        target = self.final[3:].copy()
        target[0] = self.final[3] + self._lean(seen, len(self.arrays[0]) - 1)
        return Command(self.hold_ff, HOLD_STEP, t + HOLD_STEP, float(np.sum(self.final[2:6])), integrator="implicit",
                       servo=servo, servo_target=target, delayed=False, bound=self._ankle_bound(seen), hold=True,
                       last=t >= self.hold_until - 1e-12)

    def _track(self, t: float, seen: Observation, after) -> Command:
        """Feed-forward of the plan being followed at this time (its last sample past its end) plus PD on
        its joint angles, the balance lean on the ankle; from the measured touchdown the gains and the
        reference of :mod:`biped.mujoco.soft_landing`, where the options ask for them."""
        t_plan, qpos_plan, qvel_plan, tau_plan, phase_plan, _ = self.arrays
        in_plan = len(after) > 0
        j = max(0, int(after[0]) - 1) if in_plan else len(t_plan) - 1
        waiting = self._waiting(j)
        if waiting is not None:  # touchdown_from_contact: the flight's last posture until the foot touches
            j, after, in_plan = waiting, (), False
        lean = self._lean(seen, j)
        step = float(t_plan[after[0]] - t) if in_plan else self.params.dt
        mid = t + step / 2
        ff = interpolate(t_plan, tau_plan, phase_plan, [mid])[0] if in_plan else tau_plan[len(t_plan) - 1 if waiting is None else j]
        reference, rate = qpos_plan[j].copy(), qvel_plan[j]
        d, touching = seen.data, seen.contacts.foot
        if self.options.place_foot and self.plan is None and self.stage == "flight" and not touching and phase_plan[j] == FLIGHT:
            rise = (ground_rise(float(centre_of_mass(seen.q, self.plan_params)[0, 1]), float(self.com_height[j]))
                    if self.options.ground_reference else 0.0)
            reference = placement_reference(reference, d.qpos, self.plan_params, rise)
        if (self.options.contact_reference and self.plan is None and self.stage == "flight" and not touching
                and phase_plan[j] == LANDING):  # a late floor: the landing's ankle torque would tip the foot in the air
            ff = np.array([0.0, ff[1], ff[2]])
        if self.options.approach_speed is not None and self.plan is None and self.stage == "flight" and not touching:
            reference, rate = lowered(reference, rate, *approach_lift(self.arrays, t, self.options.approach_speed),
                                       self.plan_params)
        feedback = self.options.feedback
        if self.touched is not None and self.stage == "landing":
            feedback = contact_gains(feedback, self.options.contact_stiffness, t - self.touched, self.options.contact_time)
            reference, rate = self._landing_reference(t, seen, reference, rate)
        self.last_step = step
        reference[3] += lean
        command = ff + feedback.torques(reference, rate, d.qpos, d.qvel, flight=not seen.contacts.flat)
        return Command(command, step, t + step, float(np.sum(qpos_plan[j, 2:6])), bound=self._ankle_bound(seen))

    def _landing_reference(self, t: float, seen: Observation, reference, rate):
        """From the measured touchdown, the reference and its rate with the CoM over the ankle lowered as
        the options ask: by where the foot touched (``contact_reference``), by the re-planned landing's
        offset (``replan_landing``) and by the admittance (``force_limit``)."""
        if self.options.contact_reference and self.plan is None:
            drop = touched_drop(self.arrays, self.touched_height, t, self.options.contact_return)
            if drop != (0.0, 0.0):
                reference, rate = lowered(reference, rate, *drop, self.plan_params)
        if self.offset is not None:
            reference, rate = lowered(reference, rate, *self.offset.drop(t - self.touched), self.plan_params)
        if self.admittance is not None:
            reference, rate = lowered(reference, rate, *self.admittance(seen.contacts.grf[1], self.last_step),
                                      self.plan_params)
        return reference, rate

    def _waiting(self, j: int):
        """With ``touchdown_from_contact`` and no plan, the flight's last sample while the foot has not
        touched down past the plan's touchdown time; else None."""
        if not (self.options.touchdown_from_contact and self.plan is None and self.stage == "flight"):
            return None
        flight = np.flatnonzero(self.arrays[4] == FLIGHT)
        return int(flight[-1]) if len(flight) and j >= flight[-1] else None

    def _measured_offset(self, t: float, q, qd) -> LandingOffset:
        """The measured CoM height over the ankle and its rate against the plan's at ``t`` (part of
        ``replan_landing``)."""
        times, qpos, qvel = self.arrays[0], self.arrays[1], self.arrays[2]
        j = min(max(int(np.searchsorted(times, t + 1e-12)), 0), len(times) - 1)  # the landing's sample now
        planned, planned_rate = com_over_ankle(qpos[j], qvel[j], self.plan_params)
        now, now_rate = com_over_ankle(generalized(q)[0], generalized(qd)[0], self.plan_params)
        return LandingOffset(now[1] - planned[1], now_rate[1] - planned_rate[1], self.options.contact_return)


def closed_loop_landing(trajectory: Trajectory, plan: LandingPlan | None, *, torque_limit=None,
                        options: ClosedLoopOptions | None = None, **keywords) -> tuple[Landing, dict]:
    """The jump ``trajectory`` (a landing-aware one, planned with ``plan``) in MuJoCo with the closed loop
    of the module docstring. ``keywords``: the world's perturbations (the fields of a
    :class:`biped.mujoco.sim.Perturbation`) and the controller's options (the fields of
    :class:`ClosedLoopOptions`, each replacing that of ``options``; ``options`` None: the defaults); a
    keyword that is neither is refused (TypeError, naming it).

    ``plan`` None: a jump with no landing plan to re-plan by (the collocation's optimum,
    :mod:`biped.analysis.collocation`): the flight is the jump's own, with the foot placed against the
    measured CoM (``place_foot``), and the landing keeps the plan's clock (module docstring), scaled at
    takeoff to the measured flight (``rescale_flight``); the weighing and the balance term act as with a
    plan. ``place_foot`` and ``rescale_flight`` act only without a plan (a plan's flight is re-planned
    from the measured state).

    Returns the :class:`biped.mujoco.verdict.Landing` and what the controller re-planned: ``takeoff_replan``
    and ``touchdown_replan`` (bool), ``foot_x`` (m, where the re-planned landing put the foot),
    ``replan_error`` (the message of a re-plan the model could not make: a flight not re-planned keeps
    the plan's; a landing not re-solved follows the plan's landing from the measured touchdown on),
    ``weighed_mass`` (kg, or None: not weighed; ``weighing_error`` says why when the robot stood still in
    neither the landing's rest posture nor the start's), ``takeoff_angular_momentum`` (kg m^2/s, the measured H_cm the
    re-planned flight keeps) and ``flight_time_scale`` (without a plan: the scale of the flight's clock,
    :func:`biped.mujoco.placement.flight_time_scale`; None where it was not scaled).
    """
    world_keys, option_keys = {f.name for f in fields(Perturbation)}, {f.name for f in fields(ClosedLoopOptions)}
    unknown = sorted(set(keywords) - world_keys - option_keys)
    if unknown:
        raise TypeError(f"closed_loop_landing: no keyword {', '.join(unknown)} (a Perturbation's or ClosedLoopOptions' field)")
    world = Perturbation(**{k: v for k, v in keywords.items() if k in world_keys})
    options = replace(ClosedLoopOptions() if options is None else options,
                      **{k: v for k, v in keywords.items() if k in option_keys})
    mu = world.mu
    params = trajectory.params
    robot = world.robot(params)
    d = robot.data()
    start = world.start(trajectory.q[0])
    plan_params, info = _weighed_model(robot, trajectory, options.weighed)
    controller = build(plan_params, **({} if mu is None else {"mu": mu}))  # its static torques: the model's
    resting = static_torques(controller, start)
    loop = ClosedLoop(trajectory, plan, plan_params, controller, resting, options, info)
    start_on_plan(robot, d, trajectory, start, loop.arrays[3], resting, world.delay)
    shift_at = 0.5 * float(trajectory.q[trajectory.touchdown_index, 0])
    replay = run(robot, d, loop, perturbation=world, shift_at=shift_at, torque_limit=torque_limit,
                 until=float(trajectory.t[-1]) + 5.0)  # never touched down: stop
    return judge(replay, loop.landed_at), info


def _weighed_model(robot, trajectory: Trajectory, weighed: bool):
    """The controller's model (the plan's, or with the mass the foot's sensor weighs before the jump, in
    the landing's rest posture, else in the start's) and the re-plan record to fill."""
    params = trajectory.params
    mass, plan_params, weighing_error = None, params, None
    if weighed:  # a robot that stands still in neither posture is not weighed
        for sample in (-1, 0):
            posture = generalized(trajectory.q[sample])[0]
            try:
                mass = weigh(robot, posture, static_torques(build(params), posture))
            except ValueError as error:
                weighing_error = str(error)
                continue
            plan_params, weighing_error = estimated_parameters(params, mass), None
            break
    info = {"takeoff_replan": False, "touchdown_replan": False, "foot_x": None, "replan_error": None,
            "weighed_mass": mass, "weighing_error": weighing_error, "takeoff_angular_momentum": None,
            "flight_time_scale": None}
    return plan_params, info
