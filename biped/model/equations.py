r"""The paper's equations in SymPy: derivation only, no numerics. Every name of the derivation, by the
module that states it:

- :mod:`biped.model.equations_symbols`: the symbols (coordinates, constants, prescribed quantities),
  ``link(i)``, ``time_derivative`` and the reader's LaTeX (:func:`latex`);
- :mod:`biped.model.equations_support`: the support phase, eqs. (1)-(14) (constraints (1)-(9), ground
  reaction (10)-(11), CoM height (12), angular momentum (13), ZMP (14)) and ``stance_system``;
- :mod:`biped.model.equations_flight`: the flight phase, eqs. (15)-(21) (ballistic CoM (15)-(16), CoM
  (17)-(18), foot velocity and gap polynomials (19)-(20), zero angular momentum (21)) and
  ``flight_system``;
- :mod:`biped.model.equations_reduced`: both phases in the three joint angles (the kernel's systems);
- :mod:`biped.model.equations_lagrange`: Lagrange's equations of the free chain (the inverse-dynamics
  check, the collocation's equations of motion).

Body coordinate formulation of the paper (Sec. III), coordinates in MODEL.md's order::

    q = (x0, y0, phi0, x1, y1, phi1, x2, y2, phi2, x3, y3, phi3)

(x_i, y_i) is the centre of mass of link i (0 foot, 1 shank, 2 thigh, 3 torso) in m, phi_i its angle
from +x, counter-clockwise, in rad; y is up and the ground is y = 0. Every function returns SymPy
expressions in the symbols defined here; :mod:`biped.model.codegen` turns the assembled systems into
numeric source. Where the paper misprints an equation, the function states the reading of MODEL.md and
``*_as_printed`` functions give the paper's text, so that the notebooks can show both.

Symbols carry short code names (``x0_dd``, ``Tf``: what :mod:`biped.model.codegen` prints); :func:`latex`
typesets an expression with the reader's names of :data:`LATEX_NAMES` (``\ddot{x}_0``, ``T_f``).

Prescribed quantities enter the systems as symbols, evaluated by the numeric modules:

- stance: ``a_cm``, the prescribed vertical CoM acceleration of eq. (12), m/s^2;
- flight: ``vx_cm``, ``vy_cm``, the ballistic CoM velocity of eqs. (15)-(16), m/s; ``gx_d``, ``gy_d``,
  the gap rates d_x'(tau), d_y'(tau) of eqs. (19)-(20), m/s; and at acceleration level ``gx_dd``,
  ``gy_dd``, m/s^2 (the CoM acceleration in flight is (0, -g)).
"""

from __future__ import annotations

# Every name of the derivation, as ``equations.<name>`` (notebook 1, biped.model.codegen and the tests read them so)
from .equations_flight import (
    a_coef,
    b_coef,
    ballistic_com,
    ballistic_com_as_printed,
    eq17_18_com_position,
    eq19_20_foot_velocity,
    eq21_angular_momentum,
    flight_acceleration_system,
    flight_system,
    flight_time,
    gap_coefficients,
    gap_conditions,
    gap_polynomials,
    landing_gap_conditions,
)
from .equations_lagrange import lagrange_equations, lagrange_system
from .equations_reduced import (
    body_from_angles,
    com_offset_from_ankle,
    reduced_flight_acceleration_system,
    reduced_flight_system,
    reduced_stance_system,
    substitute_angles,
)
from .equations_support import (
    centre_of_mass,
    centroidal_angular_momentum,
    centroidal_momentum_rate,
    com_acceleration,
    eq12_com_height,
    eq12_profile,
    eq13_angular_momentum,
    eq14_zmp,
    foot_constraints,
    ground_reaction_force,
    ground_reaction_force_as_printed,
    holonomic_constraints,
    joint_constraints,
    joint_constraints_as_printed,
    stance_system,
    zmp_x,
)
from .equations_symbols import (
    CONSTANTS,
    COORDINATES,
    FOOT_OFFSET,
    LATEX_NAMES,
    M_TOTAL,
    PAPER_BODY,
    STANCE_ANKLE,
    I,
    T_f,
    Ts,
    a_cm,
    ankle_height,
    ankle_x,
    ankle_y,
    com,
    d_x0,
    d_y0,
    g,
    gx_d,
    gx_dd,
    gy_d,
    gy_dd,
    heel,
    kappa_x,
    kappa_y,
    l,
    latex,
    latex_line,
    link,
    link_acceleration,
    link_point,
    link_velocity,
    lower_joint,
    m,
    perp,
    q,
    qd,
    qdd,
    t,
    tau,
    theta,
    theta_d,
    theta_dd,
    time_derivative,
    toe,
    upper_joint,
    vx_cm,
    vx_cm0,
    vy_cm,
    vy_cm0,
    x_cm,
    x_cm0,
    y_cm,
    y_cm0,
)
