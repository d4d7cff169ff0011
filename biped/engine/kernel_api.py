"""The compiled kernel seen from Python: its constant arguments from :class:`Parameters`, and its status
codes (:data:`biped.engine.kernel.INFO`) as the exceptions of :mod:`biped.errors`.

Shared by the single jump (:mod:`biped.engine.jump`), the support phase's reduced formulation
(:mod:`biped.engine.stance`) and the batch (:mod:`biped.analysis.batch`).
"""

from __future__ import annotations

import numpy as np

from ..errors import (
    JumpError,
    SingularSystemError,
    UnreachableMotionError,
    UnresolvedMotionError,
)
from ..model.kinematics import chain, geometry
from ..model.parameters import Parameters
from . import kernel, phases
from .outcomes import ESTIMATED, OUTCOMES


def kernel_constants(params: Parameters) -> tuple:
    """The shared arguments of :func:`biped.engine.kernel.solve` after the per-jump ones: (tol, c, chain,
    body, masses, inertias, estimated) (``chain``, ``body``: :func:`biped.model.kinematics.chain`, :func:`~biped.model.kinematics.geometry`)."""
    return (params.tol, tuple(float(v) for v in params.model_constants), chain(params), geometry(params),
            np.asarray(params.masses, dtype=float),
            np.asarray(params.inertias, dtype=float), ESTIMATED)


def raise_failure(info, params: Parameters, formulation: str = "reduced") -> None:
    """Raise the exception that the kernel's ``info`` row (:data:`biped.engine.kernel.INFO`) describes, if any."""
    status, t, condition, dt, estimate, where = (info[0], float(info[1]), float(info[2]), float(info[3]),
                                                 float(info[4]), int(info[5]) if info[5] == info[5] else -1)
    status = int(status)
    if status == kernel.OK:
        return
    phase = "stance" if t <= params.Ts else "flight"
    if status in (kernel.SINGULAR_STANCE, kernel.SINGULAR_FLIGHT):
        raise SingularSystemError(phase, t, condition, formulation)
    if status in (kernel.NONFINITE_STANCE, kernel.NONFINITE_FLIGHT):
        raise JumpError(f"{phase} phase: the state became non-finite at t = {t:.6f} s", phase, t)
    if status == kernel.NO_FLIGHT:
        raise UnreachableMotionError(
            "flight phase: the CoM leaves the stance with vertical velocity <= 0, so there is no flight "
            "(try a larger Ts or the other profile)", "flight", params.Ts)
    if status == kernel.UNREACHABLE_STANCE:
        raise UnreachableMotionError(
            "stance phase: the CoM leaves with another vertical velocity than eq. (12) prescribes; the "
            f"{formulation} system is too close to singular for the RK4 steps", "stance", t)
    if status == kernel.TOO_MANY_STEPS:
        raise JumpError(f"the jump would take more than {phases.MAX_STEPS} RK4 steps with its error control "
                        f"(Ts = {params.Ts} s, dt = {params.dt} s): too long a jump or too small a dt", "stance", 0.0)
    outcome = OUTCOMES[where] if where >= 0 else "max_constraint_residual"
    raise UnresolvedMotionError(phase, t, estimate, dt, params.tol, outcome)
