"""Many jumps at once: the kernel of the single-jump path (:func:`biped.engine.kernel.solve`) on N configurations.

:func:`simulate_batch` runs :func:`biped.engine.kernel.solve_many` (the same compiled function as
:func:`biped.engine.jump.simulate`, with its step-doubling error control, in ``numba.prange`` threads) one
chunk of ``chunk_size`` configurations at a time, and keeps for each jump its outcomes
(:data:`biped.engine.outcomes.OUTCOMES`), its error estimate (``integration_error``, the dt it was accepted at,
``dt_used``), the flags of :func:`biped.analysis.checks.evaluate` and, for a failed jump, the cause
(:data:`FAILURES`) and the time. A failed jump stops where it fails (no further steps, no refinement);
a jump whose steps (with refinement) would exceed :data:`biped.engine.phases.MAX_STEPS` fails as
``too-many-steps`` before any step. Parallelism across processes or machines is the sweep's
(:mod:`biped.analysis.sweep`, Dask), each task one call of :func:`simulate_batch`.

Memory: the results, about 70 numbers per configuration, plus per thread the samples of the jump it
runs (its planned steps x 37 floats).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..engine import kernel
from ..engine.kernel_api import kernel_constants
from ..engine.outcomes import OUTCOMES
from ..engine.phases import FAILURES
from ..model.kinematics import sole_length
from ..model.parameters import PROFILES, Parameters
from ..model.profiles import END_VALUE
from .checks import EXTREMES, CheckLimits, evaluate

#: Parameters that may differ from one configuration to the next (the rest are shared).
VARYING = ("phi1", "phi2", "phi3", "Ts", "kappa_y", "kappa_x", "profile")


@dataclass(frozen=True)
class BatchResult:
    """Summaries of N jumps.

    Attributes
    ----------
    params : Parameters
        The shared parameters (lengths, masses, inertias, g, dt); its own values of the varying ones
        are not used.
    parameters : dict of str to ndarray, shape (N,)
        Every varying parameter (:data:`VARYING`) per configuration; ``profile`` as strings.
    outcomes : dict of str to ndarray of float, shape (N,)
        :data:`biped.engine.outcomes.OUTCOMES`, NaN where the jump failed; units there (m, s, m/s, kg m^2/s,
        N, rad, rad/s).
    integration_error : ndarray of float, shape (N,)
        The step-doubling estimate (scaled by max(1, |outcome|), as :mod:`biped.engine.jump`), NaN where the
        jump failed before an estimate (``unresolved`` keeps its last one).
    dt_used : ndarray of float, shape (N,)
        The step the outcomes were computed with, s (``params.dt`` or a halving of it).
    checks : dict of str to ndarray, shape (N,)
        :func:`biped.analysis.checks.evaluate` of the extremes (flags False where the jump failed). The
        ankle's range is not among them: the kernel's outcomes (:data:`biped.engine.outcomes.OUTCOMES`)
        hold no ankle angle, so ``ok`` here is judged without ``ankle_range_ok``.
    failure : ndarray of str, shape (N,)
        The cause (:data:`FAILURES`), ``""`` where the jump succeeded.
    failure_time : ndarray of float, shape (N,)
        When it failed, s (NaN for a success): the RK4 stage or sample time, as the single-jump path's
        exceptions report it.
    """

    params: Parameters
    parameters: dict
    outcomes: dict
    checks: dict
    failure: np.ndarray
    failure_time: np.ndarray
    integration_error: np.ndarray
    dt_used: np.ndarray

    def __len__(self) -> int:
        return len(self.failure)

    @property
    def ok(self) -> np.ndarray:
        """Mask of the jumps that succeeded, (N,)."""
        return self.failure == ""

    def arrays(self) -> dict[str, np.ndarray]:
        """Flat name -> array mapping: parameters, outcomes, boolean check flags, integration_error,
        dt_used, failure, failure_time."""
        flags = {k: v for k, v in self.checks.items() if v.dtype == bool}
        return {**self.parameters, **self.outcomes, **flags, "integration_error": self.integration_error,
                "dt_used": self.dt_used, "failure": self.failure, "failure_time": self.failure_time}


def configurations(params: Parameters | None = None, n: int | None = None, **varying) -> dict[str, np.ndarray]:
    """Per-configuration values of :data:`VARYING`, checked, each of shape (N,).

    A missing one takes its value from ``params``. Raises ``ValueError`` naming the parameter (and the
    first bad configuration) for an unknown name, a non-finite value, Ts <= 0, dt > Ts or an unknown
    profile.
    """
    params = Parameters() if params is None else params
    unknown = sorted(set(varying) - set(VARYING))
    if unknown:
        raise ValueError(f"{unknown[0]}: not a parameter that can vary per configuration "
                         f"(those are: {' '.join(VARYING)})")
    values = {}
    for name in VARYING:
        value = varying.get(name)
        value = getattr(params, name) if value is None else value
        values[name] = np.asarray(value, dtype=str if name == "profile" else float)
        if values[name].ndim > 1:
            raise ValueError(f"{name}: expected a number or a 1-d array, got shape {values[name].shape}")
    sizes = {len(v) for v in values.values() if v.ndim == 1}
    if n is None:
        n = sizes.pop() if len(sizes) == 1 else (1 if not sizes else None)
    if n is None or any(s != n for s in sizes):
        raise ValueError("configurations: the varying parameters have different lengths "
                         + ", ".join(f"{k} {len(v)}" for k, v in values.items() if v.ndim == 1))
    values = {k: np.array(np.broadcast_to(v, (n,))) for k, v in values.items()}
    for name in VARYING[:-1]:
        bad = ~np.isfinite(values[name])
        if name == "Ts":
            bad |= ~(values[name] > 0.0)
        _raise_first(name, bad, values[name], "must be finite" + (" and positive" if name == "Ts" else ""))
    _raise_first("Ts", values["Ts"] < params.dt, values["Ts"], f"is smaller than dt = {params.dt!r} s")
    _raise_first("profile", ~np.isin(values["profile"], PROFILES), values["profile"],
                 f"is not a profile ({', '.join(PROFILES)})")
    return values


def _raise_first(name, bad, values, message):
    if np.any(bad):
        k = int(np.argmax(bad))
        raise ValueError(f"{name}: {values[k].item()!r} (configuration {k}) {message}")


def simulate_batch(params: Parameters | None = None, *, chunk_size: int = 10_000,
                   limits: CheckLimits = CheckLimits(), progress=None, **varying) -> BatchResult:
    """Simulate N jumps: :func:`biped.engine.kernel.solve` on each configuration, with error control.

    Parameters
    ----------
    params : Parameters, optional
        Shared parameters (lengths, masses, inertias, g, dt, tol) and defaults of the varying ones.
    chunk_size : int
        Configurations per call of the kernel (results do not depend on it).
    limits : CheckLimits
        Thresholds of the physical checks.
    progress : callable, optional
        Called with the number of configurations done after each chunk (e.g. a tqdm bar's ``update``).
    **varying : float or array_like, shape (N,)
        Any of :data:`VARYING`: phi1, phi2, phi3 (rad), Ts (s), kappa_y, kappa_x, profile (str).

    Returns
    -------
    BatchResult
    """
    params = Parameters() if params is None else params
    if not (isinstance(chunk_size, (int, np.integer)) and chunk_size >= 1):
        raise ValueError(f"chunk_size: {chunk_size!r} must be a positive integer")
    config = configurations(params, **varying)
    n = len(config["Ts"])
    constants = kernel_constants(params)
    phi = np.stack([config["phi1"], config["phi2"], config["phi3"]], axis=1)
    end = np.zeros(n)
    for name, value in END_VALUE.items():
        end[config["profile"] == name] = value
    info = np.empty((n, len(kernel.INFO)))
    values = np.empty((n, len(OUTCOMES)))
    for start in range(0, n, chunk_size):
        part = slice(start, min(n, start + chunk_size))
        info[part], values[part], _ = kernel.solve_many(
            phi[part], config["Ts"][part], config["kappa_x"][part], config["kappa_y"][part], end[part], params.dt,
            *constants)
        if progress is not None:
            progress(part.stop - part.start)
    status = info[:, 0].astype(np.int64)
    outcomes = {name: values[:, k].copy() for k, name in enumerate(OUTCOMES)}
    checks = evaluate({k: outcomes[k] for k in EXTREMES}, sole_length(params), params.total_mass * params.g, limits)
    names = np.array([""] + list(FAILURES))
    failed = status != kernel.OK
    return BatchResult(params=params, parameters=config, outcomes=outcomes, checks=checks, failure=names[status],
                       failure_time=np.where(failed, info[:, 1], np.nan), integration_error=info[:, 4].copy(),
                       dt_used=info[:, 3].copy())
