"""The classical fourth-order Runge-Kutta method with fixed steps (the paper's integrator).

A pure :func:`rk4_step` and a thin driver :func:`integrate`; fixed steps, so runs repeat exactly.
The state may be any array (also a batch of shape (N, n) advanced at once).

The method itself is two formulas, :func:`stage` (where the next slope is taken) and :func:`update` (the
weighted sum of the four slopes). Every RK4 of the project is made of them: :func:`rk4_step`,
:func:`rk4_step_floats`, and the compiled kernel (:mod:`biped.engine.kernel`), which calls them per coordinate
so that it can compute each stage's sines and cosines once.
"""

from __future__ import annotations

import numpy as np
from numba.extending import register_jitable


@register_jitable  # plain arithmetic (floats or arrays), and compiled into biped.engine.kernel as it is
def stage(x, h, k):
    """x + h k: the state at which RK4 takes its next slope (h half the step for k2 and k3, the step for k4)."""
    return x + h * k


@register_jitable
def update(x, h, k1, k2, k3, k4):
    """x + h/6 (k1 + 2 k2 + 2 k3 + k4): the state one step h later from the four slopes."""
    return x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


def rk4_step(f, t, x, h):
    """One RK4 step of x' = f(t, x) from t to t + h; returns x(t + h). ``h`` may be an array."""
    k1 = f(t, x)
    k2 = f(t + 0.5 * h, stage(x, 0.5 * h, k1))
    k3 = f(t + 0.5 * h, stage(x, 0.5 * h, k2))
    k4 = f(t + h, stage(x, h, k3))
    return update(x, h, k1, k2, k3, k4)


def rk4_step_floats(f, t, x, h):
    """:func:`rk4_step` for a state that is a list of Python floats (``f`` takes and returns lists).

    The same operations in the same order, so the same numbers to the last bit; for a state of a few
    numbers it avoids NumPy's overhead per operation on tiny arrays (a third of the single jump's time).
    """
    half = 0.5 * h
    k1 = f(t, x)
    k2 = f(t + half, [stage(a, half, b) for a, b in zip(x, k1)])
    k3 = f(t + half, [stage(a, half, b) for a, b in zip(x, k2)])
    k4 = f(t + h, [stage(a, h, b) for a, b in zip(x, k3)])
    return [update(a, h, b1, b2, b3, b4) for a, b1, b2, b3, b4 in zip(x, k1, k2, k3, k4)]


def integrate(f, times, x0, check=None, project=None, floats: bool = False):
    """States at every time of ``times`` (shape (n,)), starting from ``x0`` at ``times[0]``.

    ``project(t, x)``, if given, returns the state after each step moved back onto known invariants
    (a correction of the size of the step's error, so the order stays 4). ``check(t, x)`` is called
    after each step (to stop on non-finite values, say). With ``floats`` the state handed to ``f``,
    ``project`` and ``check`` is a list of floats (:func:`rk4_step_floats`). Returns an array of shape
    (n,) + x0.shape.
    """
    x = np.asarray(x0, dtype=float)
    out = np.empty((len(times),) + x.shape)
    out[0] = x
    step = rk4_step
    if floats:
        x, step = x.tolist(), rk4_step_floats
    for k in range(len(times) - 1):
        t, h = float(times[k]), float(times[k + 1] - times[k])
        x = step(f, t, x, h)
        if project is not None:
            x = project(times[k + 1], x)
        if check is not None:
            check(times[k + 1], x)
        out[k + 1] = x
    return out
