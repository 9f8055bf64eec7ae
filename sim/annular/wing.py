"""Annular-wing aerodynamics, seed 000 Section 2.2.1.

- Coefficient maps: lift (19) (odd in alpha), drag (20) (even), pitching moment (22),
  each also with its slope for the Newton solve of the outer allocation (42).
- Wing loads (11)-(16) in body frame B from the air velocity ``v_A/B`` in B, with the
  aeroelastic noise of (17) added to the three coefficients.
- The AR(1) noise (17), (18), (23). (18) is printed as ``eta' = tau eta + eta_u`` and (23)
  as ``eta[k+1] = a eta[k] + eta_u[k] / Ts``; both are typos. The consistent reading
  (DESIGN.md §4) is ``eta' = -eta / tau + eta_u``, discretised by Euler as
  ``eta[k+1] = (1 - Ts/tau) eta[k] + Ts eta_u[k]`` with ``Ts = 1 ms``, ``tau = 0.02 s`` and
  ``Var[eta_u] = 100`` (Table 2): stationary variance ``Ts^2 100 / (1 - a^2)``, a standard
  deviation of 0.032 on each coefficient (a few percent of C_L at cruise).
"""

from __future__ import annotations

import math

from sim.jit import kernel
from sim.rotations import Vec3, cross_t

PI = math.pi


@kernel
def lift_coeff(M, alpha: float) -> float:
    """Eq. (19) extended as an odd function to alpha in [-pi, pi] (rad)."""
    sgn = 1.0
    a = alpha
    if a < 0.0:
        a = -a
        sgn = -1.0
    if a > PI:
        a = PI
    if a <= M.al0:
        c = M.cl_a0 * a
    elif a <= M.al1:
        c = M.cl_a1 * a + M.cl_01
    elif a <= PI - M.al1:
        c = M.cl_a2 * a + M.cl_02
    elif a <= PI - M.al0:
        c = -(M.cl_a1 * (PI - a) + M.cl_01)
    else:
        c = -M.cl_a0 * (PI - a)
    return sgn * c


@kernel
def lift_slope(M, alpha: float) -> float:
    """d C_WL / d alpha of (19) (1/rad); at a knot the slope of the segment above it."""
    a = abs(alpha)
    if a < M.al0:
        s = M.cl_a0
    elif a < M.al1:
        s = M.cl_a1
    elif a < PI - M.al1:
        s = M.cl_a2
    elif a < PI - M.al0:
        s = M.cl_a1
    else:
        s = M.cl_a0
    return s  # odd function: the slope is even


@kernel
def drag_coeff(M, alpha: float) -> float:
    """Eq. (20) extended as an even function to alpha in [-pi, pi] (rad)."""
    a = abs(alpha)
    if a > PI:
        a = PI
    if a <= M.ad0:
        return M.cd_a0 * a + M.cd_0
    if a <= 0.5 * PI:
        return M.cd_a1 * a + M.cd_1
    if a <= PI - M.ad0:
        return M.cd_a1 * (PI - a) + M.cd_1
    return M.cd_a0 * (PI - a) + M.cd_0


@kernel
def drag_slope(M, alpha: float) -> float:
    """d C_WD / d alpha of (20) (1/rad); odd because the map is even."""
    a = abs(alpha)
    if a < M.ad0:
        s = M.cd_a0
    elif a < 0.5 * PI:
        s = M.cd_a1
    elif a < PI - M.ad0:
        s = -M.cd_a1
    else:
        s = -M.cd_a0
    return s if alpha >= 0.0 else -s


@kernel
def moment_coeff(M, alpha: float) -> float:
    """Eq. (22): C_WP = c_p,alpha sin(alpha)."""
    return M.cp_a * math.sin(alpha)


@kernel
def air_axes(v_AB_B: Vec3, V: float):
    """Angle of attack (16) and the air frame of (2), (11)-(12) for an air velocity
    ``v_AB_B`` (in B) of norm ``V > 0``: returns (alpha (rad), i_A, j_A, k_A) in B.

    ``j_A = n(k_B x i_A)``, arbitrary (the loads vanish) when i_A is parallel to k_B."""
    vx, vy, vz = v_AB_B
    c = -vz / V
    if c > 1.0:
        c = 1.0
    elif c < -1.0:
        c = -1.0
    alpha = math.acos(c)  # (16)
    i_A = (vx / V, vy / V, vz / V)  # (2)
    s = math.sqrt(i_A[0] * i_A[0] + i_A[1] * i_A[1])
    if s > 1e-12:
        j_A = (-i_A[1] / s, i_A[0] / s, 0.0)
    else:
        j_A = (0.0, 1.0, 0.0)
    return alpha, i_A, j_A, cross_t(i_A, j_A)


@kernel
def wing_loads_B(M, v_AB_B: Vec3, eta_L: float, eta_D: float, eta_P: float):
    """Wing force and moment in B, eqs. (11)-(17).

    Parameters
    ----------
    v_AB_B : velocity of the air relative to the body, in B (m/s), eq. (1).
    eta_L, eta_D, eta_P : aeroelastic coefficient noise (17) (pass 0 for the mean map).

    Returns
    -------
    (F_W_B (N), M_W_B (N m), alpha (rad), V_inf (m/s))
    """
    vx, vy, vz = v_AB_B
    V = math.sqrt(vx * vx + vy * vy + vz * vz)
    if V < 1e-9:
        return (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 0.0, 0.0
    alpha, i_A, j_A, k_A = air_axes(v_AB_B, V)
    qS = 0.5 * M.rho * V * V * M.S
    F_D = (drag_coeff(M, alpha) + eta_D) * qS  # (14)
    F_L = (lift_coeff(M, alpha) + eta_L) * qS  # (13)
    M_P = (moment_coeff(M, alpha) + eta_P) * qS * M.chord  # (15)
    F = (F_D * i_A[0] + F_L * k_A[0], F_D * i_A[1] + F_L * k_A[1], F_D * i_A[2] + F_L * k_A[2])
    Mw = (M_P * j_A[0], M_P * j_A[1], M_P * j_A[2])  # (12)
    return F, Mw, alpha, V


@kernel
def eta_step(M, eta: float, eta_u: float, Ts: float) -> float:
    """One Euler step of the AR(1) aeroelastic noise, corrected (18)/(23) (see module doc).

    ``eta_u`` is a sample of N(0, Var[eta_u]) (Table 2).
    """
    return (1.0 - Ts / M.eta_tau) * eta + Ts * eta_u
