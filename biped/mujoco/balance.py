"""The closed loop's balance on the foot: the capture point and the ankle torque the foot can take.

Lengths in m, forces in N, torques in N m.
"""

from __future__ import annotations

import numpy as np

from ..model.kinematics import X, Y, com_weights, foot_centre_offset

#: The balance gain, rad per m of capture-point error (:func:`capture_offset`, measured less planned): how
#: far the ankle's reference leans the shank towards the capture point with the foot flat (landing and
#: hold; docs/safe-jump.md measures 2, 4 and 8).
BALANCE = 4.0
#: The pendulum height below which :func:`capture_offset` takes this one, m (a CoM at the ankle).
MIN_PENDULUM_HEIGHT = 0.05
#: m: with the foot flat on the floor the ankle's torque is held to the moment that puts the centre of
#: pressure this far inside the foot's end (:func:`ankle_torque_bound`).
COP_MARGIN = 0.01


def capture_offset(q, qd, params):
    """The capture point's offset from the sole's centre, m: xi = x + xdot / omega, omega = sqrt(g / y), with
    (x, y) the CoM minus the sole's centre (the foot flat: its CoM less :func:`foot_centre_offset`) and xdot
    its velocity against the foot's, from body coordinates q, qd ((12,) or (N, 12)) and the controller's
    masses ``params``; a float or (N,). A linear inverted pendulum on the foot comes to rest over it when
    xi = 0; xi < 0: it would fall back over the heel."""
    m = com_weights(params)
    cx, cy = foot_centre_offset(params)  # the foot's CoM from the sole's centre, the foot flat
    q, qd = np.asarray(q, dtype=float), np.asarray(qd, dtype=float)
    x = q[..., X] @ m - (q[..., 0] - cx)
    y = q[..., Y] @ m - (q[..., 1] - cy)
    xdot = qd[..., X] @ m - qd[..., 0]
    xi = x + xdot / np.sqrt(params.g / np.maximum(y, MIN_PENDULUM_HEIGHT))
    return float(xi) if np.ndim(xi) == 0 else xi


def ankle_torque_bound(vertical_force: float, params, margin: float = COP_MARGIN) -> float:
    """The largest ankle torque (N m, either way) the foot can take without tipping on an edge: the
    vertical floor force (N, measured; none pulls) times the distance along the sole from the ankle to a
    centre of pressure ``margin`` (m) inside the sole's nearer end, min(heel, toe) - margin (l0 / 2 -
    margin in the paper's body, its ankle over the sole's centre). The (light) foot's moment balance: the
    ankle's torque on it is the floor's moment about the ankle, R_y x_cop (the friction's moment arm, the
    ankle's height, left out)."""
    reach = min(params.heel, params.toe)
    if not 0 <= margin < reach:
        raise ValueError(f"margin: {margin!r} m must be in [0, {reach:g}) (the sole's nearer end from the ankle)")
    return max(float(vertical_force), 0.0) * (reach - margin)
