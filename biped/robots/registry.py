"""The robots a command or a notebook names (``--robot NAME``): :data:`ROBOTS`, :func:`robot_parameters`.

``paper``: this project's own body (MODEL.md: 29 kg, every CoM at mid-link, the ankle at the sole's centre),
judged by default by the ``paper_scale`` limits. ``h1``: the Unitree H1 of MuJoCo Menagerie lumped from its
vendored MJCF (:mod:`biped.robots.h1`, :func:`biped.robots.lump.lump`; docs/robots.md), judged by default by
the ``h1`` limits (its own ranges and motors), starting from :data:`H1_CROUCH`, a crouch it can stand in.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ..model.parameters import BODY, Parameters


@dataclass(frozen=True)
class Robot:
    """One robot a command can name: its ``name``, the limit preset it is judged by unless told
    (``limits``, a name of :data:`biped.analysis.limits.PRESETS`) and a line saying what it is."""

    name: str
    limits: str
    about: str


#: The robots by name (module docstring).
ROBOTS = {
    "paper": Robot("paper", "paper_scale", "this project's body (MODEL.md), two H1 legs' motors"),
    "h1": Robot("h1", "h1", "the Unitree H1 of MuJoCo Menagerie, lumped from robots/unitree_h1 (docs/robots.md)"),
}

#: The fields a lumped robot's file fixes (lengths, masses, inertias and the general body's CoMs and sole);
#: every other field of Parameters (g, dt, the initial angles, Ts, the profile, ...) is the caller's.
BODY_FIELDS = tuple(f"{kind}{i}" for kind in ("l", "m", "I") for i in range(4)) + BODY

#: A crouch the lumped H1 stands in, rad (phi1, phi2, phi3: shank, thigh, torso): knee flexion 1.2 rad, the
#: torso leaning 0.27 rad forward of upright (phi3 = 1.3), the shank's angle such that the whole-body CoM
#: is over the sole's centre (to 1e-12 m; ankle angle 0.965, hip flexion 0.865 rad: inside the ``h1``
#: ranges).
H1_CROUCH = (0.9653638223074341, 2.165363822307434, 1.3)


def robot(name: str) -> Robot:
    """The :class:`Robot` ``name``; a ValueError naming the known ones otherwise."""
    try:
        return ROBOTS[name]
    except (KeyError, TypeError):
        raise ValueError(f"robot: unknown robot {name!r}; expected one of {', '.join(ROBOTS)}") from None


@lru_cache(maxsize=1)
def _h1_body():
    from . import h1
    from .lump import lump

    return lump(h1.MJCF, h1.MAPPING)


def robot_parameters(name: str, base: Parameters | None = None, **changes) -> Parameters:
    """``base`` (default ``Parameters()``) with robot ``name``'s body, then ``changes``: ``paper`` keeps
    ``base``'s body; ``h1`` takes :data:`BODY_FIELDS` from the lumped H1 and, unless ``changes`` give them,
    the initial angles of :data:`H1_CROUCH`. ValueError for an unknown robot or a bad change."""
    robot(name)
    base = Parameters() if base is None else base
    if name == "paper":
        return base.replace(**changes) if changes else base
    lumped = _h1_body().parameters().as_dict()
    values = {**base.as_dict(), **{k: lumped[k] for k in BODY_FIELDS},
              **dict(zip(("phi1", "phi2", "phi3"), H1_CROUCH))}
    return Parameters.from_dict({**values, **changes})


def crouch_com_offset(params: Parameters) -> float:
    """m: the whole-body CoM's x from the sole's centre in ``params``' initial posture, the foot flat
    (0 for :data:`H1_CROUCH` on the H1, to 1e-12 m)."""
    from ..model.kinematics import com_offset

    theta = np.array([params.initial_angles])
    return float(com_offset(theta, params)[0, 0] - (params.toe - params.heel) / 2)
