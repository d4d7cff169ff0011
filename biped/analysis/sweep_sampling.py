"""The sweep's configurations: which parameters it samples, their default ranges and the seeded draw.

Row k of a sweep of seed S is the same whatever the sweep's size, chunks or start (:func:`sample`), so a
sweep's parts (``--start``) concatenate to the whole (:mod:`biped.analysis.sweep`).
"""

from __future__ import annotations

import math

import numpy as np

from ..model.parameters import PROFILES

#: Sampled parameters, in the order their random numbers are drawn.
SAMPLED = ("phi1", "phi2", "phi3", "Ts", "kappa_y", "kappa_x")

#: Random numbers drawn per configuration: one per sampled parameter and one for the profile.
DRAWS_PER_SAMPLE = len(SAMPLED) + 1

#: Default ranges, uniform: around the paper's two configurations (phi1 = pi/3 - 0.1 and pi/3 + 0.02,
#: phi2 = pi, phi3 = 0), rad, and stance times up to 0.2 s (the default is 0.203 s): above about 0.2 s
#: a growing share of stances come close to singular and their jumps need link rates of hundreds of rad/s
#: that even refined steps do not resolve (failure ``unresolved``); kappa_y, kappa_x fixed.
DEFAULT_RANGES = {
    "phi1": (math.pi / 3 - 0.15, math.pi / 3 + 0.05),  # config1 - 0.05 .. config2 + 0.03
    "phi2": (math.pi - 0.1, math.pi + 0.1),
    "phi3": (-0.1, 0.1),
    "Ts": (0.15, 0.20),
    "kappa_y": (0.8, 0.8),
    "kappa_x": (1.0, 1.0),
}


def sample(n: int, seed: int, ranges: dict | None = None, profile: str = "paper",
           start: int = 0) -> dict[str, np.ndarray]:
    """Configurations ``start`` to ``start + n - 1`` drawn uniformly from ``ranges`` (name -> (lo, hi)).

    The random numbers are drawn row by row (one row of :data:`DRAWS_PER_SAMPLE` per configuration) from
    ``numpy.random.default_rng(seed)``, so a larger ``n`` extends the same sequence and rows from
    ``start`` on are those of a sample from 0 (the generator is advanced, not run, over the first rows).
    ``profile`` is a profile name or ``"mixed"`` (each configuration draws paper or zero-force with equal
    chances). Each array has shape (n,).
    """
    ranges = {**DEFAULT_RANGES, **(ranges or {})}
    rng = np.random.default_rng(seed)
    rng.bit_generator.advance(start * DRAWS_PER_SAMPLE)  # one 64-bit draw per double
    uniform = rng.random((n, DRAWS_PER_SAMPLE))
    values = {}
    for j, name in enumerate(SAMPLED):
        lo, hi = ranges[name]
        values[name] = lo + (hi - lo) * uniform[:, j]
    if profile == "mixed":
        values["profile"] = np.where(uniform[:, -1] < 0.5, PROFILES[0], PROFILES[1])
    else:
        values["profile"] = np.full(n, profile)
    return values
