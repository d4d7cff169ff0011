"""The collocation's model: Lagrange's equations of the free chain in s, and the quantities its
constraints bound (joint rates, flexions, point heights, the CoM's x).

**Equations of motion.** Lagrange's equations of the free chain, derived in SymPy
(:func:`biped.model.equations.lagrange_system`, printed by :mod:`biped.model.codegen` into
``lagrange`` of :mod:`biped.model.generated.batched`), in s = (x0, y0, phi0, phi1, phi2, phi3) (m, rad):

    M(s) s_dd = Q - h(s, s_d),   Q = (R_x, R_y, M_z - tau1, tau1 - tau2, tau2 - tau3, tau3)

with joint torques tau (N m; ankle, knee, hip; link below on link above, CCW) and the ground's force R
(N) at the foot's CoM and its moment M_z (N m) about that point (the sole's centre in the paper's body,
where the centre of pressure is at M_z / R_y from it; in a general body the sole's centre is
:func:`~biped.model.kinematics.foot_centre_offset` from it, :func:`sole_moment`). The
same code object is evaluated on CasADi's symbols (its ``sin``/``cos`` swapped in, :func:`lagrange_with`),
so the collocation, the re-integration and the property tests use one definition.

The point and CoM functions take ``sin``/``cos`` too, so that they serve NumPy and CasADi alike.
"""

from __future__ import annotations

import types

import numpy as np

from ...model.generated import batched
from ...model.kinematics import PHI, X, Y, com_sum, foot_offset
from ...model.parameters import Parameters

#: indices in q (MODEL.md's order) of the generalised coordinates s = (x0, y0, phi0, phi1, phi2, phi3)
S_INDEX = tuple(int(i) for i in (X[0], Y[0], *PHI))


def lagrange_with(sin, cos):
    """``batched.lagrange`` (generated from :func:`biped.model.equations.lagrange_system`) with its
    ``sin`` and ``cos`` taken from the given functions (CasADi's, for symbols)."""
    f = batched.lagrange
    return types.FunctionType(f.__code__, {**f.__globals__, "sin": sin, "cos": cos}, f.__name__)


def mass_matrix_and_bias(s, s_d, params: Parameters):
    """M(s) (6, 6) and b = -h(s, s_d) (6,) of Lagrange's equations M s_dd = Q + b (NumPy floats)."""
    out = batched.lagrange(list(map(float, s)), list(map(float, s_d)), params.model_constants)
    values = np.array([float(v) for v in out])
    return values[:36].reshape(6, 6), values[36:]


def generalised_force(torque, force):
    """Q (6,) from joint torques (ankle, knee, hip; N m) and the ground's (R_x, R_y, M_z) (N, N, N m)."""
    t1, t2, t3 = torque
    rx, ry, mz = force
    return [rx, ry, mz - t1, t1 - t2, t2 - t3, t3]


def accelerations(s, s_d, torque, params: Parameters, support: bool, foot_flat: bool = True):
    """s_dd (6,) and the ground's (R_x, R_y, M_z) for given torques (forward dynamics, NumPy).

    Support (foot fixed): the foot's accelerations are zero, rows 3-5 give the joint angles' and rows
    0-2 the ground's force and moment. Flight with ``foot_flat`` (the collocation's flight, eq. 3): the
    foot held flat, phi0'' = 0, and the ankle torque is not the given one but what the foot's equation
    needs (:func:`flat_foot_flight`); without it, M s_dd = Q(tau, 0) + b over all six coordinates
    (the light foot then turns fast under any ankle-torque error: a stiff mode).
    """
    if not support and foot_flat:
        return flat_foot_flight(s, s_d, torque, params)[0], np.zeros(3)
    M, b = mass_matrix_and_bias(s, s_d, params)
    if not support:
        return np.linalg.solve(M, np.array(generalised_force(torque, (0.0, 0.0, 0.0))) + b), np.zeros(3)
    Q = np.array(generalised_force(torque, (0.0, 0.0, 0.0)))
    a = np.zeros(6)
    a[3:] = np.linalg.solve(M[3:, 3:], Q[3:] + b[3:])
    rest = M[:3] @ a - b[:3]  # = (R_x, R_y, M_z - tau1)
    return a, np.array([rest[0], rest[1], rest[2] + torque[0]])


def flat_foot_flight(s, s_d, torque, params: Parameters):
    """Flight with the foot held flat (phi0'' = 0, R = M_z = 0): the five free accelerations
    (x0, y0, phi1, phi2, phi3) and the ankle torque tau1 (N m) that holds the foot, from Lagrange's six
    equations M s_dd = Q + b with the knee and hip torques given (``torque[0]`` is not used).
    Returns s_dd (6,, phi0'' = 0) and tau1."""
    M, b = mass_matrix_and_bias(s, s_d, params)
    rhs = np.array(generalised_force((0.0, torque[1], torque[2]), (0.0, 0.0, 0.0))) + b
    free = [0, 1, 3, 4, 5]
    A = np.column_stack([M[:, free], -np.array([0.0, 0.0, -1.0, 1.0, 0.0, 0.0])])  # Q's dependence on tau1
    z = np.linalg.solve(A, rhs)
    a = np.zeros(6)
    a[free] = z[:5]
    return a, float(z[5])


def joint_rates(v):
    """The joint speeds (ankle, knee, hip; rad/s) from s_d: phi1' - phi0', phi2' - phi1', phi3' - phi2'."""
    return [v[3] - v[2], v[4] - v[3], v[5] - v[4]]


def flexion(s):
    """The knee flexion phi2 - phi1 and the hip flexion phi2 - phi3 (rad)."""
    return [s[4] - s[3], s[4] - s[5]]


def plus_term(value, coefficient, factor):
    """value + coefficient * factor, or value itself where the coefficient is 0 (the paper's body: its
    expressions stay the ones its program was built with, term for term)."""
    return value if coefficient == 0 else value + coefficient * factor


def sole_moment(force, foot):
    """The ground's moment about the sole's centre, from ``force`` = (R_x, R_y, M_z) with M_z about the
    foot's CoM (Lagrange's generalised force) and ``foot`` = (x, y), the foot's CoM from the sole's centre
    (:func:`~biped.model.kinematics.foot_centre_offset`): M_z + x R_y - y R_x, in ``force``'s units (the ZMP
    is it over R_y). Floats, arrays or CasADi symbols; M_z itself in the paper's body."""
    return plus_term(plus_term(force[2], foot[0], force[1]), -foot[1], force[0])


def ankle_position(s, params: Parameters, sin, cos):
    """The ankle (x, y), m, for s: the foot's CoM (x0, y0) less :func:`~biped.model.kinematics.foot_offset`
    turned by phi0 (the foot's CoM is the ankle in the paper's body)."""
    fx, fy = foot_offset(params)
    x0, y0, p0 = s[0], s[1], s[2]
    ax = plus_term(plus_term(x0, -fx, cos(p0)), fy, sin(p0))
    ay = plus_term(plus_term(y0, -fx, sin(p0)), -fy, cos(p0))
    return ax, ay


def point_heights(s, params: Parameters, sin, cos):
    """Heights (m) of the sole's ends (toe, heel), ankle, knee, hip and head for s (phi0 = 0 is a
    constraint): the sole ``toe`` ahead of and ``heel`` behind the ankle, ``ankle_height`` below it; the
    joints at the links' ends (eqs. (1)-(9) with the general body)."""
    l0, l1, l2, l3 = params.lengths
    p0, p1, p2, p3 = s[2], s[3], s[4], s[5]
    _, ankle = ankle_position(s, params, sin, cos)
    h = params.ankle_height
    toe = plus_term(ankle + params.toe * sin(p0), -h, cos(p0))
    heel = plus_term(ankle - params.heel * sin(p0), -h, cos(p0))
    knee = ankle + l1 * sin(p1)
    hip = knee + l2 * sin(p2)
    return [toe, heel, ankle, knee, hip, hip + l3 * sin(p3)]


def com_x(s, params: Parameters, sin, cos):
    """The whole-body CoM's x (m) for s (eqs. (3)-(9), the general body's CoMs ``com_i`` along and
    ``perp_i`` across each link), as the collocation states it: the links' CoMs up the chain from the
    ankle, then the mass-weighted sum over M."""
    l0, l1, l2, l3 = params.lengths
    x0, p1, p2, p3 = s[0], s[3], s[4], s[5]
    ankle, _ = ankle_position(s, params, sin, cos)
    c1, c2, c3 = params.com1 * l1, params.com2 * l2, params.com3 * l3
    e1, e2, e3 = params.perp1, params.perp2, params.perp3
    x1 = plus_term(ankle + c1 * cos(p1), -e1, sin(p1))
    x2 = plus_term(plus_term(x1 + (l1 - c1) * cos(p1) + c2 * cos(p2), e1, sin(p1)), -e2, sin(p2))
    x3 = plus_term(plus_term(x2 + (l2 - c2) * cos(p2) + c3 * cos(p3), e2, sin(p2)), -e3, sin(p3))
    return com_sum((x0, x1, x2, x3), params)
