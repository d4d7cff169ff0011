"""One whole jump: the support phase from rest, then the flight from its last sample."""

from __future__ import annotations

import numpy as np

from .flight import simulate_flight
from .parameters import Parameters
from .stance import simulate_stance
from .trajectory import FLIGHT, STANCE, Trajectory


def simulate(params: Parameters | None = None, formulation: str = "reduced") -> Trajectory:
    """Simulate a jump with RK4 (MODEL.md's stepping rule).

    Parameters
    ----------
    params : Parameters, optional
        Defaults to configuration 1 with MODEL.md's defaults.
    formulation : {"reduced", "body"}
        ``"body"`` integrates the paper's 12 body coordinates; ``"reduced"`` the three joint angles
        (the same jump to 1e-9, several times faster).

    Raises
    ------
    SingularSystemError
        If a phase's linear system becomes singular or ill-conditioned (names phase, time, condition).
    UnreachableMotionError
        If the stance ends without upward CoM velocity.
    """
    params = Parameters() if params is None else params
    stance = simulate_stance(params, formulation)
    flight, gap = simulate_flight(params, stance, formulation)
    phase = np.concatenate([np.full(len(stance.t), STANCE), np.full(len(flight.t) - 1, FLIGHT)]).astype(np.int8)
    join = lambda a, b: np.concatenate([a, b[1:]])  # noqa: E731  (the takeoff sample is the stance's)
    return Trajectory(t=join(stance.t, flight.t), q=join(stance.q, flight.q), qd=join(stance.qd, flight.qd),
                      qdd=join(stance.qdd, flight.qdd), phase=phase, params=params, gap=gap,
                      formulation=formulation)
