"""Closed-loop landing in MuJoCo: the controller re-plans from what it measures, not from the plan.

The controller does not know the perturbation (:mod:`biped.mujoco.campaign`). What it knows is the
plan's model and what a robot's sensors give: its joint angles and rates, its links' poses, the foot's
contact and the floor force under it.

0. **Before the jump it weighs itself** (:func:`weigh`): standing still on its foot, the mean vertical
   floor force over g. The difference from the model's mass is put on the torso, its inertia scaled
   with it (:func:`estimated_parameters`): the controller's model from then on, for every re-plan, its
   feed-forward torques and the hold's static torques. (A robot carrying an unknown payload does the
   same; the campaign's torso mass error is of this kind.)

It runs the planned stance with feed-forward plus joint PD tracking (:data:`CLOSED_LOOP_TRACKING`: in flight
the ankle levels the foot by its own pitch, stiffly enough that the foot meets the floor flat), then

1. **at the plan's takeoff time** it reads MuJoCo's state (body coordinates and rates, MODEL.md's order)
   and re-plans the flight from it: the landing-aware gap polynomials of the measured takeoff state
   (:func:`biped.engine.landing.landing_gap`: where the foot lands, the capture gap of the measured CoM
   velocity, or with a torso-pitch plan, ``LandingPlan(torso=...)``, the plan's touchdown offset), the
   flight integrated from the measured angles **with the measured centroidal angular momentum**
   (:func:`biped.engine.flight.simulate_flight`'s ``angular_momentum``: a perturbed stance takes off
   turning, and a flight planned with H_cm = 0 would put the foot where the turning body does not);
2. **at the measured touchdown** (the foot touching the floor again after it lifted, once half the planned
   flight is over: a contact before is the foot brushing the takeoff floor, early or late against
   the plan when the landing floor is higher or lower: ``floor_shift`` as in
   :func:`biped.mujoco.replay.replay`) it re-solves the landing from the measured angles and
   rates with the foot taken at rest where it touched (:func:`biped.engine.landing.simulate_landing`,
   which re-solves its drop by Brent's method so that the CoM comes to rest over the foot; a torso-pitch
   plan instead prescribes the CoM's and torso's paths from the measured state to rest, with no
   root-finding, and fails only if its ZMP would leave the foot, :mod:`biped.engine.torso_landing`);
3. then holds the landing's final posture, as :func:`biped.mujoco.replay.landing` does;
4. **with the foot flat** (landing and hold) a balance term leans the ankle's reference by
   ``balance`` x the capture point's error: its measured offset from the foot centre
   (:func:`capture_offset`, :data:`BALANCE`) less the plan's at that sample (in the hold, the plan's
   last, at rest over the foot). The shank tilts towards where the CoM would come to rest, so a CoM
   drifting back over the heel is brought forward (the joint tracking alone holds the joint angles, not
   the CoM over the foot); on the plan the term is zero;
5. **with the foot flat on the floor** (landing and hold) the ankle's torque is held to what the foot can
   take without tipping (:func:`ankle_torque_bound`: the measured vertical floor force times the distance
   to a centre of pressure :data:`COP_MARGIN` inside the foot's end). Without it, on the collocation
   optimum's perturbed trials, the balance term asked the ankle for more in the hold with the CoM near the
   heel: the foot tipped onto its heel, the term (which needs the foot flat) stopped and started again as
   the foot's flatness came and went, the floor force chattered between 0.2 and 1.5 m g, and the robot
   tipped back over its heel. A foot already on its edge is not bounded: the ankle's torque is what turns
   it flat again (bounded there too, the optimum's nominal landing rocked on its toe for 40 ms after an
   early touchdown and slapped down at 10.5 m g).

Feed-forward torques come from inverse dynamics of the re-planned motion
(:func:`biped.analysis.inverse_dynamics.joint_loads`); every joint torque saturates at ``torque_limit``
(N m). Before the measured touchdown of a late floor, the flight plan's last posture is held by the PD
loop. The robot's fall or standing is judged from MuJoCo's state by the same rules as
:func:`biped.mujoco.replay.landing` (:func:`biped.mujoco.replay.fallen`).

**Without a landing plan** (``plan=None``: a jump that has none to re-plan by, the collocation optimum of
:mod:`biped.analysis.optimal`), the weighing and the balance term act as above, and

- in flight the knee and hip follow :func:`placement_reference`: the plan's ankle seen from the measured
  CoM, with the torso where it is (the stance's small H_cm error then turns the torso, not the leg);
- at takeoff the flight's clock is **scaled to the measured ballistic CoM** (:func:`flight_time_scale`:
  the time the measured CoM takes to come down to the plan's touchdown height, over the plan's flight
  time), and the landing follows it: a stance that takes off a little slower upwards brings the foot to
  its touchdown place against the CoM that much sooner;
- the landing **keeps the (scaled) plan's clock**, early or late: the foot that touches a few mm early on its slow
  final approach is pressed down the last millimetres by the plan's flight. Starting the plan's landing
  at the early touchdown instead (``retime`` of :func:`biped.mujoco.replay.replay`) left the optimum's CoM
  5.6 cm further behind the foot than the landing starts from (the touchdown 33 ms early), and it stalled
  behind the heel and fell (docs/optimal.md).

What each part gives, on ``safe_jump_far``'s 20-trial campaign (docs/safe-jump.md, a table of all eight
combinations): without the ankle's bound (5), the re-plans alone, 11 of 20 stand; with the weighing, the
measured angular momentum and the balance term, 19 of 20; with the bound, every combination stands 20 of
20. On the collocation optimum's campaign (docs/optimal.md): 16 of 20 before the
touchdown was held to the flight's second half and the flight's clock was scaled, 19 of 20 with both,
20 of 20 with the ankle's bound (5) too; with :data:`CLOSED_LOOP_TRACKING`'s stiffer flight ankle, 100 of
seeds 0-99 (97 with the tracking campaigns' gains) and 99 of seeds 100-199.
"""

from __future__ import annotations

from dataclasses import replace

import mujoco
import numpy as np

from ..analysis.inverse_dynamics import joint_loads
from ..engine.flight import simulate_flight
from ..engine.landing import LandingPlan, landing_gap, simulate_landing
from ..engine.stance import PhaseMotion
from ..engine.trajectory import FLIGHT, LANDING, STANCE, Trajectory
from ..errors import JumpError
from ..model.kinematics import CHAIN, centre_of_mass
from ..model.momentum import centroidal_angular_momentum
from .mjcf import body_state, build, generalized, set_servo_gains
from .replay import (
    HOLD,
    HOLD_STEP,
    HOLD_TIME,
    LANDING_TRACKING,
    LIFT_HEIGHT,
    REST_SPEED,
    Gains,
    Landing,
    Replay,
    _body_rates,
    _contact_state,
    _delayed,
    _flat_contacts,
    _foot_flat,
    _phase_aware_interpolation,
    _preload,
    fallen,
    static_torques,
)


#: The closed loop's joint gains: :data:`~biped.mujoco.replay.LANDING_TRACKING`'s (the foot levelled in
#: flight by its own pitch) with that flight ankle five times stiffer, kp 100 N m/rad and kd 1 N m s/rad
#: (natural frequency sqrt(kp / I0) = 173 rad/s on the 0.0033 kg m^2 foot, damping ratio 0.87; RK4 at
#: 1 ms: kd dt / I0 = 0.3). At kp 20 the light foot swung +-0.17 rad in the collocation optimum's flight
#: as the leg moved above it, met the floor 0.068 rad off flat, bounced on its toe and came down on its
#: heel, then slapped flat: 4.67 m g (5 ms mean) against the plan's 3.15. At kp 100 it swings +-0.04
#: rad and meets the floor 0.014 rad off flat: 3.47 m g (docs/optimal.md). Stiffer is not better: at kp
#: 1000 (550 rad/s) a 2 ms actuation delay lags the foot's loop by 1.1 rad, and 22 of 40 trials fell.
CLOSED_LOOP_TRACKING = replace(LANDING_TRACKING, kp_flight=(100.0, *LANDING_TRACKING.kp_flight[1:]),
                               kd_flight=(1.0, *LANDING_TRACKING.kd_flight[1:]))
#: The balance gain, rad per m of capture-point error (:func:`capture_offset`, measured less planned): how
#: far the ankle's reference leans the shank towards the capture point with the foot flat (landing and hold). Campaigns
#: of safe_jump_far stand 20 of 20 at 2, 4 and 8 (docs/safe-jump.md).
BALANCE = 4.0
#: The pendulum height below which :func:`capture_offset` takes this one, m (a CoM at the ankle).
MIN_PENDULUM_HEIGHT = 0.05


#: m: with the foot flat on the floor the ankle's torque is held to the moment that puts the centre of
#: pressure this far inside the foot's end (:func:`ankle_torque_bound`). The collocation optimum's campaign
#: of seeds 0-39 stands 40 of 40 with the bound, 37 of 40 without it (docs/optimal.md).
COP_MARGIN = 0.01


def ankle_torque_bound(vertical_force: float, params, margin: float = COP_MARGIN) -> float:
    """The largest ankle torque (N m) the foot can take without tipping on its edge: the vertical floor
    force (N, measured; none pulls) times the distance from the ankle, over the foot centre, to a centre
    of pressure ``margin`` (m) inside the foot's end, l0 / 2 - margin. The (light) foot's moment balance:
    the ankle's torque on it is the floor's moment about the ankle, R_y x_cop."""
    if not 0 <= margin < params.l0 / 2:
        raise ValueError(f"margin: {margin!r} m must be in [0, {params.l0 / 2:g}) (half the foot's length)")
    return max(float(vertical_force), 0.0) * (params.l0 / 2 - margin)


#: The flight's clock is scaled by at most this fraction either way (:func:`flight_time_scale`).
MAX_FLIGHT_RESCALE = 0.15


def flight_time_scale(q, qd, trajectory: Trajectory, params) -> float:
    """The measured flight's duration over the plan's: the time the ballistic CoM of the measured takeoff
    state (q, qd (12,), the controller's masses ``params``) takes to come down to the plan's touchdown CoM
    height, over the plan's flight time; within 1 +- :data:`MAX_FLIGHT_RESCALE`, and 1 where the CoM would not come down
    to it. (A stance that takes off 4 % slower upwards lands some 17 ms early: on the optimum the foot
    then met the floor 65 ms before the plan's touchdown, on its slow final approach.)"""
    y, vy = centre_of_mass(q, params)[0, 1], centre_of_mass(qd, params)[0, 1]
    landing_height = centre_of_mass(trajectory.q[trajectory.touchdown_index], trajectory.params)[0, 1]
    reach = vy * vy + 2 * params.g * (y - landing_height)
    if not reach >= 0:
        return 1.0
    planned = float(trajectory.t[trajectory.touchdown_index] - trajectory.t[trajectory.takeoff_index])
    ratio = (vy + np.sqrt(reach)) / params.g / planned
    return float(np.clip(ratio, 1 - MAX_FLIGHT_RESCALE, 1 + MAX_FLIGHT_RESCALE))


def _rescaled_flight(arrays, takeoff: float, scale: float):
    """The plan's arrays (:func:`_plan_arrays`) with its flight's clock scaled by ``scale`` from ``takeoff``
    (s) and its landing shifted to follow: the flight's rates over ``scale``."""
    t, qpos, qvel, tau, phase, xi = arrays
    t, qvel = t.copy(), qvel.copy()
    flight = phase == FLIGHT
    after = t > takeoff
    end = float(np.max(t[flight]))
    t[flight & after] = takeoff + scale * (t[flight & after] - takeoff)
    t[phase == LANDING] += (scale - 1) * (end - takeoff)
    qvel[flight & after] /= scale
    return t, qpos, qvel, tau, phase, xi


def _plan_arrays(trajectory: Trajectory):
    """(t, qpos, qvel, feed-forward torque, phase, capture offset) of a plan, sample by sample."""
    loads = joint_loads(trajectory)
    return (np.asarray(trajectory.t), generalized(trajectory.q), generalized(trajectory.qd), loads.torque,
            np.asarray(trajectory.phase), capture_offset(trajectory.q, trajectory.qd, trajectory.params))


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


def capture_offset(q, qd, params):
    """The capture point's offset from the foot centre, m: xi = x + xdot / omega, omega = sqrt(g / y), with
    (x, y) the CoM minus the foot centre and xdot its velocity against the foot's, from body coordinates
    q, qd ((12,) or (N, 12)) and the controller's masses ``params``; a float or (N,). A linear inverted
    pendulum on the foot comes to rest over it when xi = 0; xi < 0: it would fall back over the heel."""
    m = np.asarray(params.masses, dtype=float) / params.total_mass
    q, qd = np.asarray(q, dtype=float), np.asarray(qd, dtype=float)
    x = q[..., [0, 3, 6, 9]] @ m - q[..., 0]
    y = q[..., [1, 4, 7, 10]] @ m - q[..., 1]
    xdot = qd[..., [0, 3, 6, 9]] @ m - qd[..., 0]
    xi = x + xdot / np.sqrt(params.g / np.maximum(y, MIN_PENDULUM_HEIGHT))
    return float(xi) if np.ndim(xi) == 0 else xi


def placement_reference(reference, qpos, params) -> np.ndarray:
    """The flight's joint reference (MuJoCo's qpos, (6,)) that puts the ankle where the plan's sample
    ``reference`` has it **seen from the CoM**, with the torso where it is now (``qpos``, measured).

    A stance that takes off with a centroidal angular momentum a little off the plan's turns the whole
    body in flight: tracking the planned joint angles then brings the foot down early or late (on one
    collocation optimum, 4 % of H_cm short at takeoff left the foot 13 mm low 50 ms before touchdown). The CoM seen from the
    ankle is A1 u(phi1) + A2 u(phi2) + A3 u(phi3) (u(a) = (cos a, sin a); A_j = sum over the links i above
    of m_i times the share of l_j that lies below their centres, over the total mass): with the torso's
    measured phi3 this is a two-link arm of lengths A1, A2 in (phi1, phi2), solved in closed form on the
    plan's branch of the knee. The joints' references become those of (the plan's phi0, that phi1 and
    phi2, the measured phi3), so the shank and thigh take the plan's place against the CoM, the foot its
    planned pitch, and the torso takes up the rotation (in flight :data:`CLOSED_LOOP_TRACKING`
    levels the foot by its own pitch). Where the arm cannot reach, the plan's reference is returned
    unchanged."""
    plan_phi = np.cumsum(reference[2:6])
    now_phi = np.cumsum(qpos[2:6])
    lengths = np.asarray(params.lengths[1:], dtype=float)
    A = np.asarray(params.masses[1:], dtype=float) @ (CHAIN * lengths) / params.total_mass
    u = lambda a: np.array([np.cos(a), np.sin(a)])  # noqa: E731
    target = A[0] * u(plan_phi[1]) + A[1] * u(plan_phi[2]) + A[2] * u(plan_phi[3])
    w = target - A[2] * u(now_phi[3])
    c = (w @ w - A[0] ** 2 - A[1] ** 2) / (2 * A[0] * A[1])
    if not abs(c) <= 1:
        return np.asarray(reference, dtype=float)
    bend = np.arctan2(np.sign(np.sin(plan_phi[2] - plan_phi[1])) * np.sqrt(1 - c * c), c)
    shank = np.arctan2(w[1], w[0]) - np.arctan2(A[1] * np.sin(bend), A[0] + A[1] * np.cos(bend))
    shank += 2 * np.pi * np.round((plan_phi[1] - shank) / (2 * np.pi))  # the plan's turn
    thigh = shank + bend
    thigh += 2 * np.pi * np.round((plan_phi[2] - thigh) / (2 * np.pi))
    out = np.array(reference, dtype=float)
    out[3], out[4], out[5] = shank - plan_phi[0], thigh - shank, now_phi[3] - thigh
    return out


def weigh(robot, qpos, feedforward, hold: Gains = HOLD, settle: float = 1.0, window: float = 0.2) -> float:
    """The robot's mass (kg) as its foot's force sensor reads it: standing still on the floor before the
    jump in posture ``qpos`` (6,; one with its CoM over the foot, such as the landing's final one), held
    by the posture servos with the ``feedforward`` torques (3,) N m of the controller's model, the mean
    vertical floor force over the last ``window`` s of ``settle`` s, over g. On a copy of the world
    (``robot``'s model compiled again), so the jump's own model and state are untouched."""
    scale = build(robot.params, mu=robot.mu)
    set_servo_gains(scale, hold.kp_support, hold.kd_support)
    scale.model.opt.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    scale.model.opt.timestep = HOLD_STEP
    d = scale.data()
    _preload(scale, d, qpos, feedforward, 0.0)
    d.ctrl[3:] = qpos[3:]
    readings = []
    steps = int(round(settle / HOLD_STEP))
    for k in range(steps):
        mujoco.mj_step(scale.model, d)
        if k >= steps - int(round(window / HOLD_STEP)):
            mujoco.mj_forward(scale.model, d)
            grf, _, flat, others, _ = _contact_state(scale, d)
            if not flat or others:
                raise ValueError("weighing: the robot did not stand still on its foot in the posture given")
            readings.append(grf[1])
    return float(np.mean(readings)) / robot.params.g


def estimated_parameters(params, mass: float):
    """The controller's model of a robot that weighed ``mass`` (kg): the difference from ``params``'
    total mass put on the torso (the payload link), its inertia scaled with its mass (a uniform bar,
    I3 = m3 l3^2 / 12). Raises ValueError if the torso would weigh nothing."""
    torso = params.m3 + mass - params.total_mass
    if not (np.isfinite(torso) and torso > 0):
        raise ValueError(f"weighed mass: {mass!r} kg leaves the torso {torso!r} kg; the legs alone weigh "
                         f"{params.total_mass - params.m3:g} kg")
    return params.replace(m3=torso, I3=params.I3 * torso / params.m3)


def closed_loop_landing(trajectory: Trajectory, plan: LandingPlan | None, *, torque_limit=None,
                        feedback: Gains = CLOSED_LOOP_TRACKING,
                        hold_time: float = HOLD_TIME, hold: Gains = HOLD, torso_mass_factor: float = 1.0,
                        initial_angle_error=(0.0, 0.0, 0.0), delay: float = 0.0, mu: float | None = None,
                        floor_shift: float = 0.0, balance: float = BALANCE, weighed: bool = True,
                        measured_momentum: bool = True, place_foot: bool = True,
                        rescale_flight: bool = True, cop_margin: float | None = COP_MARGIN) -> tuple[Landing, dict]:
    """The jump ``trajectory`` (a landing-aware one, planned with ``plan``) in MuJoCo with the closed loop
    of the module docstring, under the perturbations given (as :func:`biped.mujoco.replay.replay`'s).

    ``feedback``: the joint PD gains (:data:`CLOSED_LOOP_TRACKING`); ``balance``: the balance gain, rad/m
    (0: none); ``weighed``: weigh the robot first (False: the
    controller's model is the plan's); ``measured_momentum``: the re-planned flight keeps the measured
    H_cm (False: H_cm = 0, the paper's flight); ``cop_margin``: m, the ankle's torque bound with the foot
    flat on the floor (:func:`ankle_torque_bound`; None: the preset's limit only). The four are the module
    docstring's additions 0, 1, 4 and 5, each switchable to measure what it gives (docs/safe-jump.md,
    docs/optimal.md).

    ``plan`` None: a jump with no landing plan to re-plan by (the collocation's optimum,
    :mod:`biped.analysis.optimal`): the flight is the jump's own, with the foot placed against the
    measured CoM (``place_foot``, :func:`placement_reference`; False: the plan's joint angles), and the
    landing keeps the plan's clock (module docstring), scaled at takeoff to the measured flight
    (``rescale_flight``; False: the plan's own clock); the weighing and the balance term act as with a
    plan. ``place_foot`` and ``rescale_flight`` act only without a plan (a plan's flight is re-planned
    from the measured state).

    Returns the :class:`biped.mujoco.replay.Landing` and what the controller re-planned: ``takeoff_replan``
    and ``touchdown_replan`` (bool), ``foot_x`` (m, where the re-planned landing put the foot),
    ``replan_error`` (the message of a re-plan the model could not make: a flight not re-planned keeps
    the plan's; a landing not re-solved follows the plan's landing from the measured touchdown on),
    ``weighed_mass`` (kg, or None: not weighed; ``weighing_error`` says why when the robot stood still in
    neither the landing's rest posture nor the start's), ``takeoff_angular_momentum`` (kg m^2/s, the measured H_cm the
    re-planned flight keeps) and ``flight_time_scale`` (without a plan: the scale of the flight's clock,
    :func:`flight_time_scale`; None where it was not scaled).
    """
    params = trajectory.params
    model_params = params.replace(m3=params.m3 * torso_mass_factor, I3=params.I3 * torso_mass_factor)
    robot = build(model_params, **({} if mu is None else {"mu": mu}))
    model, d = robot.model, robot.data()
    limit = None if torque_limit is None else np.asarray(torque_limit, dtype=float)
    t_plan, qpos_plan, qvel_plan, tau_plan, phase_plan, xi_plan = _plan_arrays(trajectory)

    start_q = trajectory.q[0].copy()
    start_q[[5, 8, 11]] += np.asarray(initial_angle_error, dtype=float)
    start = generalized(start_q)[0]
    # the controller's model: the plan's, or with the mass the foot's sensor weighs before the jump
    info_mass, plan_params, weighing_error = None, params, None
    if weighed:  # in the landing's rest posture, else in the start's (a robot that stands in neither is not weighed)
        for sample in (-1, 0):
            posture = generalized(trajectory.q[sample])[0]
            try:
                info_mass = weigh(robot, posture, static_torques(build(params), posture))
            except ValueError as error:
                weighing_error = str(error)
                continue
            plan_params, weighing_error = estimated_parameters(params, info_mass), None
            break
    controller = build(plan_params, **({} if mu is None else {"mu": mu}))  # its static torques: the model's
    own = trajectory if plan_params is params else replace(trajectory, params=plan_params)  # its feed-forward
    resting = static_torques(controller, start)
    first = _phase_aware_interpolation(t_plan, tau_plan, phase_plan, [0.0])[0] if delay == 0 else resting
    _preload(robot, d, start, first, trajectory.grf[0, 1] if delay == 0 else params.total_mass * params.g)

    log = {k: [] for k in ("t", "q", "qd", "torque", "grf", "cop", "foot", "other", "torso")}
    info = {"takeoff_replan": False, "touchdown_replan": False, "foot_x": None, "replan_error": None,
            "weighed_mass": info_mass, "weighing_error": weighing_error, "takeoff_angular_momentum": None,
            "flight_time_scale": None}
    issued = []
    takeoff_k = int(np.count_nonzero(phase_plan == STANCE)) - 1
    stance = PhaseMotion(trajectory.t[:takeoff_k + 1], trajectory.q[:takeoff_k + 1], trajectory.qd[:takeoff_k + 1],
                         trajectory.qdd[:takeoff_k + 1])
    t, k, lifted, landed_at, stage = 0.0, 0, False, None, "plan"
    flight_motion = None
    diverged = None
    half_way = 0.5 * float(trajectory.q[trajectory.touchdown_index, 0])
    # a contact in the first half of the planned flight is the foot leaving the takeoff floor (its toe
    # or heel brushing it), not a touchdown
    earliest_touchdown = 0.5 * float(trajectory.t[trajectory.takeoff_index] + trajectory.t[trajectory.touchdown_index])
    shifted = False
    plan_end_index = None
    while True:
        mujoco.mj_forward(model, d)
        q_now, qd_now = body_state(robot, d), _body_rates(robot, d)
        if floor_shift and not shifted and q_now[0] >= half_way:  # the step between the floors, foot in the air
            model.geom_pos[robot.floor_geom, 2] += floor_shift
            shifted = True
            mujoco.mj_forward(model, d)
        flat = _foot_flat(robot, _flat_contacts(robot, d))
        if not (np.all(np.isfinite(d.qvel)) and np.max(np.abs(d.qvel)) < 1e3):
            diverged = t
            break
        lifted = lifted or q_now[1] > LIFT_HEIGHT
        grf, cop, touching, others, _ = _contact_state(robot, d)
        # the events: re-plan the flight at the plan's takeoff, the landing at the measured touchdown
        if stage == "plan" and k == takeoff_k and plan is None:
            # no landing plan to re-plan the flight by: the trajectory's own flight and landing, with the
            # feed-forward torques of the controller's model from here on
            t_plan, qpos_plan, qvel_plan, tau_plan, phase_plan, xi_plan = _plan_arrays(own)
            info["takeoff_angular_momentum"] = float(centroidal_angular_momentum(q_now, qd_now, plan_params)[0])
            if rescale_flight:
                info["flight_time_scale"] = flight_time_scale(q_now, qd_now, own, plan_params)
                t_plan, qpos_plan, qvel_plan, tau_plan, phase_plan, xi_plan = _rescaled_flight(
                    (t_plan, qpos_plan, qvel_plan, tau_plan, phase_plan, xi_plan), t, info["flight_time_scale"])
            stage = "flight"
        if stage == "plan" and k == takeoff_k:
            try:
                measured = PhaseMotion(np.array([t]), q_now[None], qd_now[None], np.zeros((1, 12)))
                gap = landing_gap(q_now, qd_now, plan_params, plan)
                spin = float(centroidal_angular_momentum(q_now, qd_now, plan_params)[0]) if measured_momentum else 0.0
                flight_motion, gap = simulate_flight(plan_params, measured, "reduced", gap=gap, angular_momentum=spin)
                info["takeoff_angular_momentum"] = spin
                new = _compose(plan_params, gap, [(stance, STANCE), (flight_motion, FLIGHT)])
                t_plan, qpos_plan, qvel_plan, tau_plan, phase_plan, xi_plan = _plan_arrays(new)
                info["takeoff_replan"] = True
            except (JumpError, ValueError) as error:
                info["replan_error"] = str(error)
            stage = "flight"
        if stage in ("plan", "flight") and lifted and touching and landed_at is None and t >= earliest_touchdown:
            landed_at = k
            land = None
            if plan is not None:
                try:
                    measured = PhaseMotion(np.array([t]), q_now[None], qd_now[None], np.zeros((1, 12)))
                    land = simulate_landing(plan_params, measured, plan)
                except (JumpError, ValueError) as error:
                    info["replan_error"] = str(error)
            if land is not None:
                new = _compose(plan_params, trajectory.gap, [(stance, STANCE),
                               (PhaseMotion(np.array([stance.t[-1], t]), np.array([stance.q[-1], q_now]),
                                            np.array([stance.qd[-1], qd_now]), np.zeros((2, 12))), FLIGHT),
                               (land.motion, LANDING)], landing_info=land)
                lt, lq, lqd, ltau, lph, lxi = _plan_arrays(new)
                keep = lt >= t - 1e-12
                t_plan, qpos_plan, qvel_plan, tau_plan, phase_plan, xi_plan = (lt[keep], lq[keep], lqd[keep], ltau[keep],
                                                                               lph[keep], lxi[keep])
                info["touchdown_replan"], info["foot_x"] = True, land.foot_x
            elif plan is not None:
                # no landing from the measured state: the original plan's landing, from now
                ot, oq, oqd, otau, oph, oxi = _plan_arrays(own)
                keep = np.arange(len(ot)) >= trajectory.touchdown_index
                shift = t - float(ot[trajectory.touchdown_index])
                t_plan, qpos_plan, qvel_plan, tau_plan, phase_plan, xi_plan = (ot[keep] + shift, oq[keep], oqd[keep],
                                                                               otau[keep], oph[keep], oxi[keep])
            # without a plan the landing keeps the plan's clock (module docstring)
            stage = "landing"
        # the command: the current plan at this time (its last sample past its end), or the hold
        after = np.flatnonzero(t_plan > t + 1e-12)
        in_plan = len(after) > 0
        if stage == "landing" and not len(after):
            stage = "hold"
        if stage == "hold" and plan_end_index is None:
            plan_end_index = len(log["t"])
            final = qpos_plan[-1].copy()
            hold_ff = static_torques(controller, final)
            set_servo_gains(robot, hold.kp_support, hold.kd_support)
            model.opt.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
            d.ctrl[3:] = final[3:]
            hold_until = t + hold_time
        # the plan's sample at this time (its last past its end)
        j = max(0, int(after[0]) - 1) if in_plan else len(t_plan) - 1
        # the balance term: the ankle's reference leans the shank by the capture point's error against the
        # plan's (in the hold, against the plan's last: at rest over the foot)
        lean = balance * (capture_offset(q_now, qd_now, plan_params) - xi_plan[j]) \
            if balance and stage in ("landing", "hold") and flat else 0.0
        if stage == "hold":
            command = hold_ff
            step = HOLD_STEP
            steered = float(np.sum(final[2:6]))
            d.ctrl[3] = final[3] + lean
        else:
            step = float(t_plan[after[0]] - t) if in_plan else params.dt
            mid = t + step / 2
            ff = _phase_aware_interpolation(t_plan, tau_plan, phase_plan, [mid])[0] if in_plan else tau_plan[-1]
            reference = qpos_plan[j].copy()
            if place_foot and plan is None and stage == "flight" and not touching and phase_plan[j] == FLIGHT:
                reference = placement_reference(reference, d.qpos, plan_params)
            reference[3] += lean
            command = ff + feedback.torques(reference, qvel_plan[j], d.qpos, d.qvel, flight=not flat)
            steered = float(np.sum(qpos_plan[j, 2:6]))  # the torso angle phi3 of the plan's sample
            if delay > 0:
                issued.append((t, command))
                command = _delayed(issued, t - delay, resting)
        d.ctrl[:3] = command
        mujoco.mj_forward(model, d)
        bound = np.full(3, np.inf) if limit is None else limit.copy()
        if cop_margin is not None and stage in ("landing", "hold") and flat:  # (the force read before the command)
            bound[0] = min(bound[0], ankle_torque_bound(grf[1], params, cop_margin))
        if np.any(np.isfinite(bound)):
            total = d.actuator_force[:3] + d.actuator_force[3:]
            if np.any(np.abs(total) > bound):
                d.ctrl[:3] = np.clip(total, -bound, bound) - d.actuator_force[3:]
                mujoco.mj_forward(model, d)
        grf, cop, touching, others, _ = _contact_state(robot, d)
        for key, value in (("t", t), ("q", q_now), ("qd", qd_now), ("torque", d.actuator_force[:3] + d.actuator_force[3:]),
                           ("grf", grf), ("cop", cop), ("foot", touching), ("other", bool(others)),
                           ("torso", steered)):
            log[key].append(np.copy(value))
        if stage == "hold" and t >= hold_until - 1e-12:
            break
        model.opt.timestep = step
        if stage == "hold":
            mujoco.mj_step(model, d)
        else:
            mujoco.mj_RungeKutta(model, d, 4)
        t += step
        k += 1
        if t > float(trajectory.t[-1]) + 5.0:  # never touched down: stop
            break
    arrays = {key: np.array(v) for key, v in log.items()}
    n = len(arrays["t"])
    run = Replay(t=arrays["t"], q=arrays["q"], qd=arrays["qd"], torque=arrays["torque"], grf=arrays["grf"],
                 cop=arrays["cop"], foot_contact=arrays["foot"].astype(bool), other_contact=arrays["other"].astype(bool),
                 plan_end=plan_end_index if plan_end_index is not None else n - 1, params=model_params,
                 diverged_at=diverged, planned_torso=arrays["torso"])
    td = landed_at
    down = fallen(run)
    after = np.flatnonzero(down[td:]) if td is not None else np.array([], int)
    fall = int(td + after[0]) if len(after) else None
    end = n - 1
    over_foot = abs(run.com[end, 0] - run.q[end, 0]) <= params.l0 / 2
    at_rest = float(np.linalg.norm(run.com_velocity[end])) < REST_SPEED
    stands = (td is not None and fall is None and diverged is None and bool(run.foot_contact[end]) and over_foot
              and at_rest and plan_end_index is not None)
    return Landing(run=run, touchdown=td, fall=fall, stands=bool(stands)), info
