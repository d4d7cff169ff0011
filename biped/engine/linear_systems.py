"""Solving the phases' linear systems A x = b, with a condition-number check.

The generated functions (:mod:`biped.model.generated`) return A and b as a flat tuple. Rows carry different
units (N, N m, m/s^2, ...), so the condition number is that of the row-equilibrated matrix (each row
divided by its largest entry), in the 1-norm. Above :data:`MAX_CONDITION` the system counts as singular:
a straightened leg, say, where the constraints stop fixing the motion.
"""

from __future__ import annotations

import math

import numpy as np
from numba.extending import register_jitable

#: Largest accepted condition number. The paper's configurations stay below 1e4 through the whole jump
#: (tests/test_linear_systems.py checks it); a leg stretched in line gives 1e16 or inf.
MAX_CONDITION = 1e8


@register_jitable  # callable from Python as it is, and from solve3 compiled by biped.engine.kernel
def _adjugate3(a, b, c, d, e, f, g, h, i):
    """Cofactors of [[a, b, c], [d, e, f], [g, h, i]] as the adjugate, row by row, and the determinant."""
    c00, c01, c02 = e * i - f * h, f * g - d * i, d * h - e * g
    c10, c11, c12 = c * h - b * i, a * i - c * g, b * g - a * h
    c20, c21, c22 = b * f - c * e, c * d - a * f, a * e - b * d
    det = a * c00 + b * c01 + c * c02
    return (c00, c10, c20, c01, c11, c21, c02, c12, c22), det


def solve3(entries):
    """Solve a 3x3 system from its flat tuple (A row by row, then b), Python floats.

    Returns ``(x0, x1, x2, condition)``; ``x`` is NaN (and the condition inf) when the matrix is exactly
    singular. Plain float arithmetic: :mod:`biped.engine.kernel` compiles it.
    """
    a, b, c, d, e, f, g, h, i, r0, r1, r2 = entries
    s0 = max(abs(a), abs(b), abs(c))
    s1 = max(abs(d), abs(e), abs(f))
    s2 = max(abs(g), abs(h), abs(i))
    if s0 == 0.0 or s1 == 0.0 or s2 == 0.0:
        return math.nan, math.nan, math.nan, math.inf
    a, b, c, r0 = a / s0, b / s0, c / s0, r0 / s0
    d, e, f, r1 = d / s1, e / s1, f / s1, r1 / s1
    g, h, i, r2 = g / s2, h / s2, i / s2, r2 / s2
    adj, det = _adjugate3(a, b, c, d, e, f, g, h, i)
    if det == 0.0:
        return math.nan, math.nan, math.nan, math.inf
    norm_a = max(abs(a) + abs(d) + abs(g), abs(b) + abs(e) + abs(h), abs(c) + abs(f) + abs(i))
    norm_adj = max(abs(adj[0]) + abs(adj[3]) + abs(adj[6]), abs(adj[1]) + abs(adj[4]) + abs(adj[7]),
                   abs(adj[2]) + abs(adj[5]) + abs(adj[8]))
    condition = norm_a * norm_adj / abs(det)
    x0 = (adj[0] * r0 + adj[1] * r1 + adj[2] * r2) / det
    x1 = (adj[3] * r0 + adj[4] * r1 + adj[5] * r2) / det
    x2 = (adj[6] * r0 + adj[7] * r1 + adj[8] * r2) / det
    return x0, x1, x2, condition


def solve3_batched(entries):
    """:func:`solve3` for arrays: every entry broadcasts to shape (N,).

    Returns ``(x, condition)`` with ``x`` of shape (N, 3); where the matrix is singular the row of ``x``
    is NaN and the condition is inf. The caller masks on ``condition``.
    """
    entries = np.broadcast_arrays(*[np.asarray(e, dtype=float) for e in entries])
    A = np.stack(entries[:9]).reshape(3, 3, -1)
    r = np.stack(entries[9:]).reshape(3, -1)
    scale = np.max(np.abs(A), axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        A = A / scale[:, None, :]
        r = r / scale
        adj, det = _adjugate3(*A.reshape(9, -1))
        adj = np.stack(adj).reshape(3, 3, -1)
        norm_a = np.max(np.sum(np.abs(A), axis=0), axis=0)
        norm_adj = np.max(np.sum(np.abs(adj), axis=0), axis=0)
        condition = norm_a * norm_adj / np.abs(det)
        x = np.einsum("jkn,kn->nj", adj, r) / det[:, None]
    condition = np.where(np.isfinite(condition), condition, np.inf)
    return x, condition


def _inverse(A):
    """Inverses of a stack of matrices; a singular one becomes all inf (so its condition is inf)."""
    try:
        return np.linalg.inv(A)
    except np.linalg.LinAlgError:
        if A.ndim == 2:
            return np.full_like(A, np.inf)
        return np.stack([_inverse(a) for a in A])


def solve_dense(entries, n: int):
    """Solve an n x n system from its flat tuple (the body formulation, n = 12).

    Entries may be floats or broadcast to shape (N,). Returns ``(x, condition)``: x of shape (n,) or
    (N, n), condition a float or (N,).
    """
    arrays = np.broadcast_arrays(*[np.asarray(e, dtype=float) for e in entries])
    batch = arrays[0].shape
    A = np.stack(arrays[: n * n], axis=-1).reshape(batch + (n, n))
    b = np.stack(arrays[n * n:], axis=-1).reshape(batch + (n,))
    scale = np.max(np.abs(A), axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        A = A / scale[..., None]
        b = b / scale
        inverse = _inverse(A)
        condition = np.linalg.norm(A, 1, axis=(-2, -1)) * np.linalg.norm(inverse, 1, axis=(-2, -1))
        x = np.einsum("...jk,...k->...j", inverse, b)
    condition = np.where(np.isfinite(condition), condition, np.inf)
    return x, (float(condition) if not batch else condition)
