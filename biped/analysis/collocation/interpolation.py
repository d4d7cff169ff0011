"""The transcription's motion within one interval: the acceleration quadratic through the node, the
midpoint and the next node (a0, am, a1 at 0, h/2, h), and the state it gives by exact integration.

With x = tau / h in [0, 1]:

    s_d(x h) = s_d0 + h V(x),   s(x h) = s0 + x h s_d0 + h^2 P(x)

where V and P are :func:`velocity_weights` and :func:`position_weights`; at x = 1 they are Simpson's
weights, h (a0 + 4 am + a1) / 6 and h^2 (a0 + 2 am) / 6. The functions take NumPy arrays or CasADi
symbols alike.
"""

from __future__ import annotations


def velocity_weights(x, a0, am, a1):
    """(v(x h) - v0) / h for the quadratic acceleration through a0, am, a1 at 0, h/2, h (x in [0, 1])."""
    c0, c1, c2 = a0, -3 * a0 + 4 * am - a1, 2 * a0 - 4 * am + 2 * a1
    return c0 * x + c1 * x ** 2 / 2 + c2 * x ** 3 / 3


def quadratic(x, a0, am, a1):
    """The quadratic through a0, am, a1 at 0, 1/2, 1, at x."""
    return a0 * (2 * x - 1) * (x - 1) + am * 4 * x * (1 - x) + a1 * x * (2 * x - 1)


def position_weights(x, a0, am, a1):
    """(s(x h) - s0 - x h v0) / h^2 for the same acceleration: at x = 1, (a0 + 2 am) / 6 (Simpson's)."""
    c0, c1, c2 = a0, -3 * a0 + 4 * am - a1, 2 * a0 - 4 * am + 2 * a1
    return c0 * x ** 2 / 2 + c1 * x ** 3 / 6 + c2 * x ** 4 / 12
