"""A simulated jump: samples of both phases and every quantity derived from them."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..model.gap import GapPolynomials
from ..model.kinematics import (
    X,
    CentreOfMassSamples,
    ankle_position,
    centre_of_mass,
    foot_centre_offset,
    geometry,
    joint_constraint_residuals,
    joint_points,
)
from ..model.momentum import centroidal_angular_momentum
from ..model.parameters import Parameters
from ..model.zmp import ground_reaction_force, zmp_moment, zmp_x
from . import outcomes as _summary
from .outcomes import LOADED_FRACTION  # noqa: F401  (the loaded samples: defined with the outcomes)
from .phases import ballistic_com, planned_foot

STANCE, FLIGHT = 0, 1
LANDING = 2  # the landing phase of biped.engine.landing, after touchdown


@dataclass(frozen=True, eq=False)
class Trajectory(CentreOfMassSamples):
    """One jump, stance then flight, sampled at every RK4 step.

    Attributes
    ----------
    t : ndarray, shape (N,)
        Time, s; the stance is 0 <= t <= Ts, the flight Ts < t <= Ts + Tf.
    q, qd, qdd : ndarray, shape (N, 12)
        Body coordinates (MODEL.md order; m, rad) and their first and second time derivatives.
    phase : ndarray of int8, shape (N,)
        0 in stance (the takeoff sample t = Ts included), 1 in flight (the touchdown sample included),
        2 in the landing phase after touchdown, if there is one (:mod:`biped.engine.landing`).
    params : Parameters
    gap : GapPolynomials
        The flight's CoM-to-ankle gap (eqs. 19-20).
    formulation : str
        ``"reduced"`` or ``"body"``, the formulation that was integrated.
    integration_error : dict, optional
        The step-doubling estimate (:mod:`biped.engine.jump`): ``estimate`` (the largest, scaled by
        max(1, |outcome|)), ``largest_in``, ``dt`` (s) the jump was accepted at, ``tol``,
        ``rk4_steps`` and ``by_outcome`` (each outcome's own estimate, in its unit).
    landing_info : biped.engine.landing.LandingMotion or None
        How the landing phase was planned (profile, plan, where the foot landed); None without one.
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    phase: np.ndarray
    params: Parameters
    gap: GapPolynomials
    formulation: str = "reduced"
    integration_error: dict | None = None
    landing_info: object = None

    def __post_init__(self):
        for name in ("t", "q", "qd", "qdd", "phase"):
            getattr(self, name).setflags(write=False)

    # -- samples ------------------------------------------------------------------------------
    @property
    def stance(self) -> np.ndarray:
        """Boolean mask of the stance samples, (N,)."""
        return self.phase == STANCE

    @property
    def flight(self) -> np.ndarray:
        return self.phase == FLIGHT

    @property
    def landing(self) -> np.ndarray:
        """Boolean mask of the landing phase's samples (after touchdown), (N,)."""
        return self.phase == LANDING

    @property
    def support(self) -> np.ndarray:
        """Samples with the foot on the ground: stance and landing, (N,)."""
        return self.phase != FLIGHT

    @property
    def touchdown_index(self) -> int:
        """Index of the touchdown sample (the last flight sample)."""
        return self.takeoff_index + int(np.count_nonzero(self.flight))

    @cached_property
    def support_frame_q(self) -> np.ndarray:
        """q (N, 12) with x measured from the supporting sole's centre: as q in stance and flight (whose
        origin it is), minus the landing sole's centre in the landing phase, the foot's CoM x0 less the
        sole's centre-to-CoM offset (eqs. 13-14 hold about the sole's centre; in the paper's body the foot's
        CoM is that centre)."""
        q = np.array(self.q)
        to_com = foot_centre_offset(self.params)[0]  # the sole's centre to the foot's CoM, m
        shift = np.where(self.landing, self.q[self.touchdown_index, 0] - to_com, 0.0)
        q[:, X] -= shift[:, None]
        return q

    @property
    def takeoff_index(self) -> int:
        """Index of the takeoff sample t = Ts (the last stance sample)."""
        return int(np.count_nonzero(self.stance)) - 1

    @property
    def tau(self) -> np.ndarray:
        """Time since takeoff for the takeoff sample and every flight sample, s."""
        return self.t[self.takeoff_index:self.touchdown_index + 1] - self.t[self.takeoff_index]

    # -- derived quantities -------------------------------------------------------------------
    # com, com_velocity: CentreOfMassSamples
    @cached_property
    def com_acceleration(self) -> np.ndarray:
        """CoM acceleration, m/s^2, (N, 2)."""
        return centre_of_mass(self.qdd, self.params)

    @cached_property
    def angular_momentum(self) -> np.ndarray:
        """Centroidal angular momentum H_cm, kg m^2/s, (N,): zero by eqs. (13)-(14) and (21)."""
        return centroidal_angular_momentum(self.q, self.qd, self.params)

    @cached_property
    def grf(self) -> np.ndarray:
        """Ground reaction force (R_x, R_y), N, (N, 2): eq. (11) in stance, zero in flight."""
        force = ground_reaction_force(self.qdd, self.params)
        force[self.flight] = 0.0
        return force

    @cached_property
    def loaded(self) -> np.ndarray:
        """Stance samples with R_y > :data:`LOADED_FRACTION` m g, (N,): where R's ratios are defined."""
        weight = self.params.total_mass * self.params.g
        return self.support & (self.grf[:, 1] > LOADED_FRACTION * weight)

    @property
    def zmp_mask(self) -> np.ndarray:
        """Samples where the ZMP is defined, (N,): the :attr:`loaded` ones.

        The ZMP is the moment of eq. (14) over R_y; with the ``zero-force`` profile R_y reaches 0 at
        takeoff, where the ZMP is undefined (0/0) and is left out.
        """
        return self.loaded

    @cached_property
    def zmp(self) -> np.ndarray:
        """ZMP abscissa, m, at the samples of :attr:`zmp_mask`: shape (n,), times ``t[zmp_mask]``."""
        return zmp_x(self.support_frame_q[self.zmp_mask], self.qdd[self.zmp_mask], self.params)

    @cached_property
    def zmp_moment(self) -> np.ndarray:
        """Left side of eq. (14) at every support sample (stance, landing), N m: zero with the ZMP at the
        foot centre."""
        return zmp_moment(self.support_frame_q[self.support], self.qdd[self.support], self.params)

    @property
    def foot(self) -> np.ndarray:
        """The foot's CoM (x0, y0), m, (N, 2): the ankle and the sole's centre in the paper's body."""
        return self.q[:, :2]

    @cached_property
    def ankle(self) -> np.ndarray:
        """The ankle, m, (N, 2) (:func:`biped.model.kinematics.ankle_position`)."""
        return ankle_position(self.q, self.params)

    @property
    def foot_velocity(self) -> np.ndarray:
        """Foot velocity, m/s, (N, 2)."""
        return self.qd[:, :2]

    @cached_property
    def joints(self) -> dict[str, np.ndarray]:
        """Ankle, knee, hip and head positions, m, each (N, 2)."""
        return joint_points(self.q, self.params)

    @cached_property
    def constraint_residuals(self) -> np.ndarray:
        """Residuals of eqs. (1)-(9), (N, 9), m or rad; (1)-(2) only bind in stance."""
        return joint_constraint_residuals(self.support_frame_q, self.params, np.where(self.landing, STANCE, self.phase))

    @cached_property
    def planned_com(self) -> np.ndarray:
        """The ballistic CoM of eqs. (15)-(16) from the takeoff state, m, at the takeoff and flight samples, (n_f, 2)."""
        k, tau, g = self.takeoff_index, self.tau, self.params.g
        c0, v0 = self.com[k], self.com_velocity[k]
        x, y, _, _ = ballistic_com(tau, c0[0], c0[1], v0[0], v0[1], g)
        return np.stack([x, y], axis=1)

    @cached_property
    def planned_foot(self) -> np.ndarray:
        """The planned ankle: :attr:`planned_com` minus the gap polynomials (eqs. 19-20), m, (n_f, 2)."""
        x, y = planned_foot(self.planned_com[:, 0], self.planned_com[:, 1], self.gap.x(self.tau), self.gap.y(self.tau))
        return np.stack([x, y], axis=1)

    @cached_property
    def gap_residual(self) -> np.ndarray:
        """Ankle minus :attr:`planned_foot`, m, at the takeoff and flight samples, (n_f, 2) (the CoM
        taken on its ballistic path, so that this measures the gap alone: see :attr:`ballistic_residual`)."""
        k, n = self.takeoff_index, len(self.tau)
        return (self.com[k:k + n] - self.planned_com) - (self.ankle[k:k + n] - self.planned_foot)

    @cached_property
    def ballistic_residual(self) -> np.ndarray:
        """CoM minus :attr:`planned_com` (eqs. 15-16), m, at the takeoff and flight samples, (n_f, 2)."""
        k = self.takeoff_index
        return self.com[k:k + len(self.tau)] - self.planned_com

    # -- outcomes -----------------------------------------------------------------------------
    @cached_property
    def summary_array(self) -> np.ndarray:
        """:func:`biped.engine.outcomes.summarize` of this jump: every outcome of :data:`biped.engine.outcomes.OUTCOMES`."""
        p, end = self.params, self.touchdown_index + 1  # the jump: stance and flight (a landing phase has its own)
        arrays = [np.ascontiguousarray(a[:end], dtype=float) for a in (self.t, self.q, self.qd, self.qdd)]
        return _summary.summarize(*arrays, self.takeoff_index, geometry(p),
                                  np.asarray(p.masses, dtype=float), np.asarray(p.inertias, dtype=float), p.g)

    @cached_property
    def summary(self) -> dict[str, float]:
        """The outcomes by name (:data:`biped.engine.outcomes.OUTCOMES`; units there)."""
        return _summary.as_dict(self.summary_array)

    @property
    def flight_time(self) -> float:
        """Tf, s."""
        return self.summary["flight_time"]

    @property
    def foot_horizontal_distance(self) -> float:
        """x0 at landing minus x0 at takeoff, m (the paper: 1.22 m for configuration 1)."""
        return self.summary["foot_horizontal_distance"]

    @property
    def foot_max_height(self) -> float:
        """Largest foot height y0 over the jump, m (the paper: 0.9-0.97 m)."""
        return self.summary["foot_max_height"]

    @property
    def com_max_height(self) -> float:
        """Largest CoM height, m."""
        return self.summary["com_max_height"]

    @property
    def max_constraint_residual(self) -> float:
        """Largest |residual| of eqs. (1)-(9) over the jump, m."""
        return self.summary["max_constraint_residual"]

    @property
    def max_abs_angular_momentum(self) -> float:
        """Largest |H_cm| over the jump, kg m^2/s."""
        return self.summary["max_abs_angular_momentum"]

    @property
    def max_abs_zmp(self) -> float:
        """Largest |ZMP x| over the stance, m."""
        return self.summary["max_abs_zmp"]

    @property
    def peak_joint_speed(self) -> dict[str, float]:
        """Largest |joint rate| over the jump, rad/s, keyed ankle, knee, hip (phi1' - phi0', phi2' - phi1', phi3' - phi2')."""
        return {j: self.summary[f"peak_joint_speed_{j}"] for j in _summary.JOINTS}

    @property
    def takeoff(self) -> dict:
        """Takeoff state: ``t`` (s), ``com`` [x, y] (m), ``com_velocity`` [vx, vy] (m/s), ``angles``
        [phi1, phi2, phi3] (rad)."""
        s = self.summary
        return {"t": s["takeoff_t"], "com": [s["takeoff_com_x"], s["takeoff_com_y"]],
                "com_velocity": [s["takeoff_com_velocity_x"], s["takeoff_com_velocity_y"]],
                "angles": [s["takeoff_phi1"], s["takeoff_phi2"], s["takeoff_phi3"]]}

    def outcomes(self) -> dict:
        """The jump's outcomes by their ``results.json`` names."""
        return {
            "takeoff": self.takeoff,
            "flight_time": self.flight_time,
            "foot_horizontal_distance": self.foot_horizontal_distance,
            "foot_max_height": self.foot_max_height,
            "com_max_height": self.com_max_height,
            "max_constraint_residual": self.max_constraint_residual,
            "max_abs_angular_momentum": self.max_abs_angular_momentum,
            "max_abs_zmp": self.max_abs_zmp,
            "peak_joint_speed": self.peak_joint_speed,
            "integration_error": self.integration_error,
        }

    def arrays(self) -> dict[str, np.ndarray]:
        """The arrays written to ``<name>.npz``: ``t``, ``q``, ``qd``, ``phase``."""
        return {"t": np.asarray(self.t), "q": np.asarray(self.q), "qd": np.asarray(self.qd),
                "phase": np.asarray(self.phase)}
