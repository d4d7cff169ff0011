"""The collocation's warm start (:class:`Guess`): dense samples of a motion with its phases, from any
jump of this project (:func:`guess_from_trajectory`) or from an earlier answer (:func:`guess_from_solution`)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...engine.trajectory import FLIGHT, LANDING, STANCE, Trajectory
from ...model.kinematics import foot_centre_offset
from ..inverse_dynamics import joint_loads
from .dynamics import S_INDEX
from .problem import PHASE_CODES
from .reading import phase_nodes, sample
from .solution import Solution


@dataclass(frozen=True, eq=False)
class Guess:
    """A warm start: dense samples of a motion with its phases.

    t : (n,) s; s, s_d, s_dd : (n, 6) generalised coordinates, rates, accelerations;
    torque : (n, 3) N m; force : (n, 3) ground (R_x, R_y, M_z), N and N m; phase : (n,) 0/1/2.
    A jump without a landing phase gets one that holds its touchdown posture for ``hold`` s.
    """

    t: np.ndarray
    s: np.ndarray
    s_d: np.ndarray
    s_dd: np.ndarray
    torque: np.ndarray
    force: np.ndarray
    phase: np.ndarray
    label: str = ""

    def durations(self) -> tuple:
        out = []
        for code in PHASE_CODES:
            idx = np.flatnonzero(self.phase == code)
            start = idx[0] - 1 if code != STANCE and idx[0] > 0 else idx[0]
            out.append(float(self.t[idx[-1]] - self.t[start]))
        return tuple(out)

    def at(self, code: int, fractions) -> dict:
        """The guess's values at the given fractions (0..1) of phase ``code``'s duration."""
        idx = np.flatnonzero(self.phase == code)
        if code != STANCE and idx[0] > 0:
            idx = np.concatenate([[idx[0] - 1], idx])
        t = self.t[idx]
        query = t[0] + np.asarray(fractions) * (t[-1] - t[0])
        pick = lambda a: np.stack([np.interp(query, t, a[idx, j]) for j in range(a.shape[1])], axis=1)  # noqa: E731
        return {"s": pick(self.s), "s_d": pick(self.s_d), "s_dd": pick(self.s_dd), "torque": pick(self.torque),
                "force": pick(self.force)}


def guess_from_trajectory(trajectory: Trajectory, hold: float = 0.6, label: str = "") -> Guess:
    """A :class:`Guess` from any jump of this project (the landing-aware runs, or issue 17's safe jump):
    its samples, its Newton-Euler torques and ground force (:mod:`biped.analysis.inverse_dynamics`) and
    the moment of R about the foot's CoM (the sole's centre in the paper's body). Without a landing phase, the touchdown posture is held
    ``hold`` s."""
    r = trajectory
    loads = joint_loads(r)
    s, s_d, s_dd = r.q[:, S_INDEX], r.qd[:, S_INDEX], r.qdd[:, S_INDEX]
    moment = np.zeros(len(r.t))  # about the sole's centre, then about the foot's CoM (the collocation's M_z)
    moment[r.zmp_mask] = r.zmp * loads.grf[r.zmp_mask, 1]
    fx, fy = foot_centre_offset(r.params)  # (0, 0) in the paper's body: the moment unchanged
    moment[r.support] += -fx * loads.grf[r.support, 1] + fy * loads.grf[r.support, 0]
    force = np.column_stack([loads.grf, moment])
    t, phase, torque = np.asarray(r.t), np.asarray(r.phase), loads.torque
    if not np.any(phase == LANDING):
        n = 10
        extra = t[-1] + hold * np.arange(1, n + 1) / n
        weight = r.params.total_mass * r.params.g
        t = np.concatenate([t, extra])
        s = np.vstack([s, np.repeat(s[-1:], n, 0)])
        s_d = np.vstack([s_d, np.zeros((n, 6))])
        s_dd = np.vstack([s_dd, np.zeros((n, 6))])
        torque = np.vstack([torque, np.repeat(torque[-1:], n, 0)])
        force = np.vstack([force, np.repeat([[0.0, weight, 0.0]], n, 0)])
        phase = np.concatenate([phase, np.full(n, LANDING, dtype=phase.dtype)])
    return Guess(t=t, s=s, s_d=s_d, s_dd=s_dd, torque=torque, force=force, phase=phase, label=label)


def guess_from_solution(solution: Solution, label: str = "") -> Guess:
    """A :class:`Guess` from a :class:`Solution`'s nodes (to continue from one problem to another)."""
    x = sample(solution, min(solution.durations) / 200)  # midpoints too, through the interpolation
    force = np.zeros((len(x["t"]), 3))
    for code in (STANCE, LANDING):
        idx = phase_nodes(solution, code)
        sel = x["phase"] == code
        for j in range(3):
            force[sel, j] = np.interp(x["t"][sel], solution.t[idx], solution.force[idx, j])
    return Guess(t=x["t"], s=x["s"], s_d=x["s_d"], s_dd=x["s_dd"], torque=x["torque"], force=force,
                 phase=x["phase"], label=label)


def posture_guess(params, theta, travel: float, durations=(0.4, 0.3, 0.6), hop: float = 0.05,
                  samples: int = 40, label: str = "") -> Guess:
    """A crude warm start for a robot without a jump of its own (the lumped H1): the posture ``theta``
    (phi1, phi2, phi3, rad) held throughout, the foot flat with its sole's centre at the origin in the
    stance, carried ``travel`` m forward along a parabola ``hop`` m high in the flight, set down at
    x_L = ``travel`` for the landing; the ground carries the weight at the sole's centre in support, the
    torques are zero. Not a motion (the flight does not fly): a start for a solve that begins within
    wide limits (:func:`biped.analysis.collocation.solve.solve_staged`). ``durations``: s per phase,
    ``samples`` per phase."""
    fx, fy = foot_centre_offset(params)
    times, phases, offset = [], [], 0.0
    for code, duration in zip(PHASE_CODES, durations):
        times.append(offset + duration * np.arange(0 if code == STANCE else 1, samples + 1) / samples)
        phases.append(np.full(len(times[-1]), code, dtype=np.int8))
        offset += duration
    t, phase = np.concatenate(times), np.concatenate(phases)
    s = np.tile([fx, fy, 0.0, *theta], (len(t), 1))
    flight = phase == FLIGHT
    u = (t[flight] - durations[0]) / durations[1]
    s[flight, 0] += travel * u
    s[flight, 1] += 4 * hop * u * (1 - u)
    s[phase == LANDING, 0] += travel
    weight = params.total_mass * params.g
    force = np.zeros((len(t), 3))
    force[~flight] = (0.0, weight, -fx * weight)  # the weight at the sole's centre, about the foot's CoM
    return Guess(t=t, s=s, s_d=np.gradient(s, t, axis=0), s_dd=np.zeros_like(s), torque=np.zeros((len(t), 3)),
                 force=force, phase=phase, label=label)
