"""What the support and flight phases share: the stance projection, the ballistic CoM and planned
foot, the step counts and their bound, and the causes a jump can fail with.

Plain float arithmetic (NumPy arrays work too), compiled into :mod:`biped.engine.kernel`; each formula is
written here once.
"""

from __future__ import annotations

import math

#: Causes of a failed jump, as the batch writes them (``""`` for a jump that succeeded); the kernel's
#: status codes are their index + 1.
FAILURES = ("singular-stance", "non-finite-stance", "no-flight", "singular-flight", "non-finite-flight",
            "unreachable-stance", "unresolved", "too-many-steps")

#: Most RK4 steps one jump may take, refinement included (stance and flight at dt and dt/2 are 3 times
#: the steps at dt; each halving after doubles the last). A jump that would need more at dt fails as
#: ``too-many-steps`` before any step is taken: at 1e6 steps one jump takes about a second.
MAX_STEPS = 1_000_000


def over_step_bound(steps):
    """Whether a jump of ``steps`` RK4 steps at dt (``biped.engine.kernel.planned_steps``) is beyond
    :data:`MAX_STEPS`: its first pass, at dt and at dt/2, alone takes 3 x ``steps``. Such a jump fails as
    ``too-many-steps`` before any step; a sweep whose longest jump is one is refused before any work."""
    return 3 * steps > MAX_STEPS


#: Largest residual of the joint constraints (eqs. 1-9) a jump may have, m (MODEL.md: 1e-9 at every step).
RESIDUAL_TOLERANCE = 1e-9

#: Halvings of dt the error control may try after the first dt/2 (the floor is dt / 2**(1 + REFINEMENTS)).
REFINEMENTS = 3


def flight_steps(Tf, dt):
    """RK4 steps of the flight: [0, Tf] in ceil(Tf / dt) equal steps (MODEL.md)."""
    return max(1, int(math.ceil(Tf / dt - 1e-9)))


def project_rates(w0, w1, w2, u0, u1, u2, v0, v1, v2, vy):
    """The stance projection: theta_d moved (least change) onto u . theta_d = vy and v . theta_d = 0.

    u = d(y_cm - y0)/d theta and v = eq. (21)'s H_cm row (rows 2-3 of the reduced flight matrix); vy the
    integral of eq. (12) at this time (m/s). RK4 does not keep these two invariants of the stance
    exactly (eq. 12 is not linear in the reduced accelerations); the correction is of the size of the
    step's error, so RK4 stays fourth order (tests/test_jump.py).
    """
    miss_u = vy - (u0 * w0 + u1 * w1 + u2 * w2)
    miss_v = -(v0 * w0 + v1 * w1 + v2 * w2)
    uu = u0 * u0 + u1 * u1 + u2 * u2
    uv = u0 * v0 + u1 * v1 + u2 * v2
    vv = v0 * v0 + v1 * v1 + v2 * v2
    det = uu * vv - uv * uv
    a, b = (vv * miss_u - uv * miss_v) / det, (uu * miss_v - uv * miss_u) / det
    return w0 + a * u0 + b * v0, w1 + a * u1 + b * v1, w2 + a * u2 + b * v2


def ballistic_com(tau, x0, y0, vx0, vy0, g):
    """Eqs. (15)-(16) as corrected (MODEL.md): CoM position (m) and velocity (m/s) tau s after takeoff."""
    return x0 + vx0 * tau, y0 + vy0 * tau - 0.5 * g * tau * tau, vx0 + 0.0 * tau, vy0 - g * tau


def planned_foot(com_x, com_y, gap_x, gap_y):
    """The planned ankle (= foot centre) position: the CoM minus the gap of eqs. (19)-(20), m."""
    return com_x - gap_x, com_y - gap_y


#: Factor on RK4's asymptotic error estimate 16/15 |y_dt - y_dt/2|: where a jump is not quite in the
#: asymptotic regime (near the edge of what dt resolves) the true error of y_dt can exceed it (by 0.5 % on
#: tests/test_error_control.py's near-edge jumps); with the factor the estimate still bounds it, and stays
#: within a factor 3 of the true error on smooth jumps (the same test file checks both).
SAFETY = 1.5


def step_doubling(coarse, fine, estimated, tol, error):
    """Compare the outcomes of a jump at dt (``coarse``) and dt/2 (``fine``), arrays over OUTCOMES.

    Writes SAFETY * 16/15 |coarse - fine| (16/15 |coarse - fine| is the error of ``coarse`` when it
    falls as dt^4, RK4's order) into ``error`` at the ``estimated`` indices and returns ``(worst, where, at_takeoff)``: the largest error scaled by
    max(1, |coarse|) (so absolute, in m or rad, for outcomes below 1 and relative above), the index it is
    largest for, and whether an outcome of the takeoff state (indices below 8) is already beyond ``tol``.
    """
    worst, where, at_takeoff = 0.0, -1, False
    for i in estimated:
        e = abs(coarse[i] - fine[i]) * (SAFETY * 16.0 / 15.0)
        error[i] = e
        scaled = e / max(1.0, abs(coarse[i]))
        if not scaled <= worst:
            worst, where = scaled, i
        if i < 8 and not scaled <= tol:
            at_takeoff = True
    return worst, where, at_takeoff


def out_of_reach(worst, tol, halvings_left):
    """Whether an estimate ``worst`` cannot come within ``tol`` in the halvings left: RK4's error falls
    at best 16-fold per halving (dt^4), so refining is stopped (the jump fails as unresolved at once)
    when worst / 16**halvings_left > tol."""
    return worst > tol * 16.0 ** halvings_left
