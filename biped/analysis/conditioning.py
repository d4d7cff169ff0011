"""How well the stance system A(q) qdd = b is conditioned over postures: the straight-leg singularity.

The condition number is the one the integrator checks (:mod:`biped.engine.linear_systems`: rows equilibrated,
1-norm; above ``MAX_CONDITION`` a jump stops with ``SingularSystemError``). The stance matrix depends
on the posture only (not on the rates, nor on the profile's value), so a posture is three joint angles.
"""

from __future__ import annotations

import numpy as np

from ..engine.linear_systems import solve3_batched, solve_dense
from ..model.generated import batched
from ..model.kinematics import body_coordinates, stance_ankle
from ..model.parameters import Parameters


def stance_condition(theta, params: Parameters, formulation: str = "body") -> np.ndarray:
    """Condition number of the stance system at postures ``theta`` (N, 3), rad (phi1, phi2, phi3).

    ``formulation``: ``"body"`` (the paper's 12 x 12 system, eqs. 1-9 twice differentiated, 12-14) or
    ``"reduced"`` (eqs. 12-14 in the three angles, 3 x 3). Returns shape (N,); inf where singular.
    """
    theta = np.atleast_2d(np.asarray(theta, dtype=float))
    a = 2.0 * params.g  # any value: A does not depend on it
    if formulation == "body":
        q = body_coordinates(theta, stance_ankle(params), params)  # in stance: the sole on the ground
        entries = batched.stance_body(q.T, np.zeros_like(q).T, a, params.model_constants)
        return np.asarray(solve_dense(entries, 12)[1], dtype=float).reshape(-1)
    if formulation == "reduced":
        zero = np.zeros_like(theta)
        return solve3_batched(batched.stance_reduced(theta.T, zero.T, a, params.model_constants))[1]
    raise ValueError(f"formulation: unknown formulation {formulation!r}; expected 'body' or 'reduced'")
