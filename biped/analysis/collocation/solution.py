"""The collocation's answer at its nodes and interval midpoints (:class:`Solution`), with its solver's
record; a solve that does not converge is kept, flagged, and :func:`require_converged` refuses it."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


class NotConvergedError(RuntimeError):
    """The collocation's solver stopped without an optimum (its status is in the message)."""


#: The arrays of a :class:`Solution`, in the order they are stored.
ARRAYS = ("t", "phase", "s", "s_d", "s_dd", "s_dd_mid", "torque", "torque_mid", "force", "force_mid")


@dataclass(frozen=True, eq=False)
class Solution:
    """The collocation's answer at its nodes and interval midpoints.

    durations : (Ts, Tf, Tl) s.  t : (n,) node times, s.  phase : (n,) 0/1/2; each phase's nodes, so a
    junction's time appears twice (state and torque equal, the accelerations differ).
    s, s_d, s_dd : (n, 6) m, rad and rates.  torque : (n, 3) N m.  force : (n, 3) (R_x, R_y, M_z), N, N m.
    s_dd_mid, torque_mid, force_mid : the same at the midpoint of the interval that starts at each node
    (zero after a phase's last node, which starts none).  travel : m, x_L.  effort : s (the integral of
    sum (tau/tau_max)^2).  solver : name, version, converged, status, iterations, objective, seconds.
    """

    durations: tuple
    t: np.ndarray
    phase: np.ndarray
    s: np.ndarray
    s_d: np.ndarray
    s_dd: np.ndarray
    s_dd_mid: np.ndarray
    torque: np.ndarray
    torque_mid: np.ndarray
    force: np.ndarray
    force_mid: np.ndarray
    travel: float
    effort: float
    solver: dict

    @property
    def converged(self) -> bool:
        return bool(self.solver["converged"])

    def as_dict(self) -> dict:
        return {"durations": list(self.durations), **{k: getattr(self, k).tolist() for k in ARRAYS},
                "travel": self.travel, "effort": self.effort, "solver": dict(self.solver)}

    @classmethod
    def from_dict(cls, d: dict) -> "Solution":
        arrays = {k: np.asarray(d[k], dtype=float) for k in ARRAYS}
        arrays["phase"] = arrays["phase"].astype(np.int8)
        return cls(durations=tuple(d["durations"]), travel=float(d["travel"]), effort=float(d["effort"]),
                   solver=dict(d["solver"]), **arrays)


def require_converged(solution: Solution) -> Solution:
    """``solution`` if its solver converged; otherwise :class:`NotConvergedError` (never drawn as a result)."""
    if not solution.converged:
        raise NotConvergedError(f"the collocation did not converge: {solution.solver.get('status')} "
                                f"after {solution.solver.get('iterations')} iterations")
    return solution
