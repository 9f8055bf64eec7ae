"""Rotor aerodynamics in oblique flow, seed 000 Section 2.2.2, eqs. (26)-(35), Table 3.

All maps are written with the tip speed ``W = |Omega| R`` multiplied out, e.g.
``lambda_c (Omega R)^2 = -v_z (Omega R)`` and ``mu (Omega R)^2 = v_h (Omega R)``, so they are
finite at ``Omega = 0`` instead of dividing by it as (34)-(35) would.
"""

from __future__ import annotations

import math

from sim.jit import kernel
from sim.rotations import Vec3


@kernel
def rotor_loads_B(M, v_AP_B: Vec3, omega_radps: float, spin: float):
    """Loads of one rotor, in body frame B.

    Parameters
    ----------
    v_AP_B : air velocity relative to the rotor hub, in B (m/s).
    omega_radps : rotor speed (rad/s, positive in the rotor's spin direction).
    spin : +1 if the rotor turns about +k_B, -1 about -k_B.

    Returns
    -------
    F_B : (H i_R + T k_B), the force (26) with F_PS = 0 (30), N.
    M_B : (M_PR i_R + M_PP j_R), the in-plane aerodynamic moments (31), (32), N m.
    T : thrust (28), N.  Q : drag-torque polynomial of (33), N m; the aerodynamic torque
        on the propeller about k_B is ``-spin * sign(Omega) * Q``.
    """
    vx, vy, vz = v_AP_B
    W = abs(omega_radps) * M.R
    vh = math.sqrt(vx * vx + vy * vy)
    if vh > 1e-12:
        ix, iy = vx / vh, vy / vh  # i_R of (4)
    else:
        ix, iy = 1.0, 0.0
    lcW = -vz  # lambda_c * Omega R, (34)
    k = M.k_rot
    T = k * (M.cT0 * W * W + M.cTlc * lcW * W + M.cTlc2 * lcW * lcW + M.cTmu2 * vh * vh)  # (28)
    H = k * M.cHmu * vh * W  # (29)
    sgn = 1.0 if omega_radps >= 0.0 else -1.0
    M_R = k * M.cRmu * vh * W * M.R * sgn * spin  # (31), sign(Omega_i) of the signed rate
    M_P = k * (M.cPmu * vh * W + M.cPlcmu * lcW * vh) * M.R  # (32)
    Q = k * (M.cQ0 * W * W + M.cQlc * lcW * W + M.cQlc2 * lcW * lcW + M.cQmu2 * vh * vh) * M.R
    F = (H * ix, H * iy, T)
    Mm = (M_R * ix - M_P * iy, M_R * iy + M_P * ix, 0.0)  # j_R = k x i_R = (-iy, ix, 0)
    return F, Mm, T, Q


@kernel
def axial_thrust(M, omega_radps: float, climb_speed_mps: float) -> float:
    """Thrust (28) of one rotor in purely axial inflow ``v_z = -climb_speed`` (N)."""
    _F, _Mm, T, _Q = rotor_loads_B(M, (0.0, 0.0, -climb_speed_mps), omega_radps, 1.0)
    return T
