"""The reduced (joint-angle) systems in a compact closed form, for the batched engine.

The systems of :func:`biped.equations.reduced_stance_system` and
:func:`biped.equations.reduced_flight_system`, rows and units unchanged, restated in terms of the
angle differences. With u_j = (cos phi_j, sin phi_j) and link i's centre of mass at
sum_j CHAIN[i, j] l_j u_j from the ankle (:data:`biped.kinematics.CHAIN`):

- K_j = l_j sum_i m_i CHAIN[i, j] (kg m): m (x_cm - x0, y_cm - y0) = sum_j K_j u_j;
- E_jk = l_j l_k sum_i m_i CHAIN[i, j] CHAIN[i, k] (kg m^2): sum_i m_i r_i x r_i' = sum_jk E_jk C_jk phi_k';
- G_jk = E_jk - K_j K_k / m: the same about the CoM, so H_cm = sum_k (I_k + sum_j G_jk C_jk) phi_k';

where C_jk = cos(phi_j - phi_k) and S_jk = sin(phi_k - phi_j). Each entry costs a handful of array
operations instead of the hundreds of the expanded generated source; ``tests/test_reduced_systems.py``
checks both against :mod:`biped.generated.batched` to round-off.

Arrays are of shape (N,) (or anything that broadcasts); constants come from a :class:`Parameters`.
"""

from __future__ import annotations

import numpy as np

from .kinematics import CHAIN
from .parameters import Parameters


#: Largest angle step (rad) for which :meth:`ReducedSystems.shifted_trig` uses its Taylor polynomials.
SHIFT_LIMIT = 0.05


class ReducedSystems:
    """The constants of the compact form for one set of lengths, masses and inertias.

    Parameters
    ----------
    params : Parameters
        Only l1..l3, m0..m3, I1..I3 and g are used.
    """

    def __init__(self, params: Parameters):
        lengths = np.asarray(params.lengths[1:])  # m
        masses = np.asarray(params.masses[1:])  # kg
        weights = CHAIN * lengths  # m, row i: link i's centre from the ankle, per unit vector
        self.m = params.total_mass  # kg
        self.g = params.g  # m/s^2
        self.K = tuple(float(k) for k in masses @ weights)  # kg m
        E = np.einsum("i,ij,ik->jk", masses, weights, weights)  # kg m^2
        G = E - np.outer(self.K, self.K) / self.m
        self.E = E.tolist()
        self.G = G.tolist()
        self.I = tuple(float(i) for i in params.inertias[1:])  # kg m^2
        # link lengths for the joints' heights (knee, hip, head above the ankle)
        self.l = tuple(float(v) for v in lengths)

    @staticmethod
    def trig(th):
        """Rows (sin phi1, sin phi2, sin phi3, cos phi1, cos phi2, cos phi3), shape (6, N), of ``th`` (3, N), rad."""
        return np.concatenate([np.sin(th), np.cos(th)])

    @staticmethod
    def shifted_trig(trig, th, delta, limit: float = SHIFT_LIMIT):
        """:meth:`trig` of ``th + delta`` from ``trig`` of ``th``, by the angle-addition formulas.

        sin and cos of ``delta`` (3, N) come from their Taylor polynomials (to delta^7 and delta^8: the
        first terms left out are below 1e-17 for |delta| <= ``limit`` = 0.05 rad), a fraction of the
        cost of ``np.sin`` and ``np.cos``; entries with a larger |delta| are computed with those. RK4's
        stages 2-4 are such small shifts of the sample's angles (delta = h/2 k1, h/2 k2, h k3).
        """
        # Horner's scheme in place (fewer temporaries: a quarter faster than the plain expressions)
        d2 = delta * delta
        sin_d = d2 * (-1 / 5040)
        sin_d += 1 / 120
        sin_d *= d2
        sin_d -= 1 / 6
        sin_d *= d2
        sin_d += 1.0
        sin_d *= delta  # delta (1 - d2/6 + d2^2/120 - d2^3/5040)
        cos_d = d2 * (1 / 40320)
        cos_d -= 1 / 720
        cos_d *= d2
        cos_d += 1 / 24
        cos_d *= d2
        cos_d -= 0.5
        cos_d *= d2
        cos_d += 1.0  # 1 - d2/2 + d2^2/24 - d2^3/720 + d2^4/40320
        sin, cos = trig[:3], trig[3:]
        out = np.empty(trig.shape)
        np.multiply(sin, cos_d, out=out[:3])
        out[:3] += np.multiply(cos, sin_d, out=d2)  # sin(a + d) = sin a cos d + cos a sin d
        np.multiply(cos, cos_d, out=out[3:])
        out[3:] -= np.multiply(sin, sin_d, out=d2)  # cos(a + d) = cos a cos d - sin a sin d
        far = ~(np.abs(delta) <= limit)
        if far.any():  # masks, not reshape(-1): that would copy an array that is not C-ordered
            angle = (th + delta)[far]
            out[:3][far] = np.sin(angle)
            out[3:][far] = np.cos(angle)
        return out

    @staticmethod
    def differences(trig, sines: bool = True):
        """(C12, C13, C23, S12, S13, S23): C_jk = cos(phi_j - phi_k), S_jk = sin(phi_k - phi_j).

        Without ``sines`` only the cosines (all that the flight system and eq. (21) need).
        """
        s1, s2, s3, c1, c2, c3 = trig
        C = (c1 * c2 + s1 * s2, c1 * c3 + s1 * s3, c2 * c3 + s2 * s3)
        return C + (s2 * c1 - c2 * s1, s3 * c1 - c3 * s1, s3 * c2 - c3 * s2) if sines else C

    def momentum_row(self, C):
        """Row of eq. (21): H_cm = sum_k row_k phi_k', kg m^2 (3 arrays)."""
        (G11, G12, G13), (_, G22, G23), (_, _, G33) = self.G
        I1, I2, I3 = self.I
        C12, C13, C23 = C[:3]
        return (I1 + G11 + G12 * C12 + G13 * C13,
                I2 + G22 + G12 * C12 + G23 * C23,
                I3 + G33 + G13 * C13 + G23 * C23)

    def stance(self, trig, thd, a_cm, C=None):
        """Eqs. (12), (13), (14) as M(th) thdd = c: the flat tuple (M row by row, then c).

        Same rows, signs and units as ``generated.batched.stance_reduced``: N, N m, N m.

        Parameters
        ----------
        trig : tuple of 6 arrays
            :meth:`trig` of the angles.
        thd : sequence of 3 arrays
            Angle rates, rad/s.
        a_cm : array
            Prescribed vertical CoM acceleration of eq. (12), m/s^2.
        C : tuple of 6 arrays, optional
            :meth:`differences` of ``trig``, if already computed.
        """
        s1, s2, s3, c1, c2, c3 = trig
        C12, C13, C23, S12, S13, S23 = self.differences(trig) if C is None else C
        K1, K2, K3 = self.K
        (E11, E12, E13), (_, E22, E23), (_, _, E33) = self.E
        m, g = self.m, self.g
        I1, I2, I3 = self.I
        q1, q2, q3 = thd[0] * thd[0], thd[1] * thd[1], thd[2] * thd[2]
        Kc1, Kc2, Kc3 = K1 * c1, K2 * c2, K3 * c3
        weight_moment = g * (Kc1 + Kc2 + Kc3)  # m g x_cm, N m
        P12, P13, P23 = S12 * (q2 - q1), S13 * (q3 - q1), S23 * (q3 - q2)
        Km = (K1 / m, K2 / m, K3 / m)
        return (
            Kc1, Kc2, Kc3,
            Km[0] * K1 + (Km[0] * K2) * C12 + (Km[0] * K3) * C13,
            Km[1] * K2 + (Km[1] * K1) * C12 + (Km[1] * K3) * C23,
            Km[2] * K3 + (Km[2] * K1) * C13 + (Km[2] * K2) * C23,
            I1 + E11 + E12 * C12 + E13 * C13,
            I2 + E22 + E12 * C12 + E23 * C23,
            I3 + E33 + E13 * C13 + E23 * C23,
            m * a_cm + (K1 * s1) * q1 + (K2 * s2) * q2 + (K3 * s3) * q3,
            (Km[0] * K2) * P12 + (Km[0] * K3) * P13 + (Km[1] * K3) * P23 - weight_moment,
            E12 * P12 + E13 * P13 + E23 * P23 - weight_moment,
        )

    def flight(self, trig, gx_d, gy_d, C=None):
        """Eqs. (17)-(21) in the angles as M(th) thd = c: rows d(x_cm - x0)/dt = gx_d, the same in
        y, and H_cm = 0 (eq. 21); the flat tuple of ``generated.batched.flight_reduced``.

        ``gx_d``, ``gy_d`` are the gap rates of eqs. (19)-(20), m/s.
        """
        s1, s2, s3, c1, c2, c3 = trig
        C = self.differences(trig, sines=False) if C is None else C
        K1, K2, K3 = (k / self.m for k in self.K)
        return (-K1 * s1, -K2 * s2, -K3 * s3, K1 * c1, K2 * c2, K3 * c3) + self.momentum_row(C) + (gx_d, gy_d, 0.0)

    def com_offset(self, trig):
        """(x_cm - x0, y_cm - y0), m: the CoM seen from the ankle."""
        s1, s2, s3, c1, c2, c3 = trig
        K1, K2, K3 = self.K
        return (K1 * c1 + K2 * c2 + K3 * c3) / self.m, (K1 * s1 + K2 * s2 + K3 * s3) / self.m

    def com_rates(self, trig, thd, thdd=None):
        """CoM velocity relative to the ankle (m/s), and its acceleration (m/s^2) if ``thdd`` is given."""
        s1, s2, s3, c1, c2, c3 = trig
        K1, K2, K3 = self.K
        w1, w2, w3 = thd
        v = (-(K1 * s1 * w1 + K2 * s2 * w2 + K3 * s3 * w3) / self.m,
             (K1 * c1 * w1 + K2 * c2 * w2 + K3 * c3 * w3) / self.m)
        if thdd is None:
            return v
        q1, q2, q3 = w1 * w1, w2 * w2, w3 * w3
        a1, a2, a3 = thdd
        ax = -(K1 * (s1 * a1 + c1 * q1) + K2 * (s2 * a2 + c2 * q2) + K3 * (s3 * a3 + c3 * q3)) / self.m
        ay = (K1 * (c1 * a1 - s1 * q1) + K2 * (c2 * a2 - s2 * q2) + K3 * (c3 * a3 - s3 * q3)) / self.m
        return v, (ax, ay)
