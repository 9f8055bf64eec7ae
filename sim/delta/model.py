"""Delta-wing forces, moments and state derivative (seed 001 Ch. 2 as coded in listing A.2).

State (thesis form, eq. (2.63)-(2.66) and the state vector below (2.76)), 12 floats::

    x = [xi_N, xi_E, xi_D,  v_x, v_y, v_z,  sigma_1..3,  p, q, r]

position in the NED inertial frame I, velocity of the CG w.r.t. the ground in the body
frame B (x nose, y right wing, z belly), MRP sigma of R_o^b (2.72)-(2.76), body rates.
Inputs ``u = (delta_el, delta_er, w_l, w_r)`` (2.2): elevon deflections (rad, trailing edge
down positive) and propeller commands (PWM units, V_out = k_motor w (2.44)).

Loads, as listing A.2 (equation numbers of the prose in brackets):

- air data: ``v_a = |v_air|``, ``alpha = atan2(v_z, v_x)`` (2.16), ``beta = atan2(v_y, v_a)``
  (listing l.19), ``R_a^b = R_y(-alpha) R_z(beta)`` (2.12). With wind (not in the thesis,
  which assumes calm air) ``v_air_B = v_B - R_o^b w_I``.
- lift: Reynolds-scaled sigmoid blend (2.26)-(2.30) with ``c1 = 4.9781`` (listing A.1).
  Listing A.1 evaluates ``sin(2|alpha|)`` and is cut off before coeffL is assembled; we take
  the odd extension ``sign(alpha) C_L(|alpha|)`` of the symmetric airfoil (Fig. 2.2).
  Plus ``C_Lq c q v_a / 2`` and ``C_Lde (d_el + d_er) v_a^2`` (2.32)-(2.33), l.107.
- drag ``C_Da |alpha| + C_Dde (|d_el| + |d_er|)`` (l.103, l.106; prose (2.31), (2.34) differ).
- beyond the listing: with ``alpha = atan2(v_z, v_x)`` the linear ``C_ma alpha`` (l.104) jumps by
  ``2 pi C_ma`` where the flow comes from the tail (alpha = +-pi, every vertical descent
  nose up, which the thesis never simulated) and the vehicle limit-cycles on it. For
  ``|alpha| > pi/2`` the moment and drag terms use :func:`moment_angle`, a C^1 cubic that
  returns to 0 at |alpha| = pi like the mirrored angle ``sign(alpha) (pi - |alpha|)`` of
  tail-first flow over the symmetric section; identical to the listing for
  ``|alpha| <= pi/2`` (all the thesis's cases: hover, climb and forward flight).
- beyond the listing (wind): the longitudinal terms (lift, drag, pitching moment and their
  q and elevon parts) use the dynamic pressure of the flow in the symmetry plane,
  ``v_x^2 + v_z^2``, instead of ``v_a^2``. Identical to the listing when ``v_y = 0`` (every
  case of the thesis, and to first order at any trim); without it a wind along the span
  (a weathervaned hover) gives ``alpha = atan2(v_z, v_x)`` of two near-zero components at
  the full spanwise dynamic pressure, and ``C_m_alpha alpha`` flips sign with the turbulence.
  Likewise the propeller's axial inflow in the slipstream (2.52) is ``v_x`` (the listing's
  ``v_a cos(alpha)``, equal when ``v_y = 0``; with spanwise flow it jumps between
  ``+-v_a`` as v_x changes sign).
- beyond the listing (wind): the side force ``Fy_a`` (full ``v_a^2``) is carried into the
  body x and z axes by ``R_a^b`` with ``cos(alpha) sin(beta)`` and ``sin(alpha) sin(beta)``;
  in spanwise flow alpha is the direction of two near-zero components, so that share of the
  side force flipped direction with every gust (measured: a hover moving edge-on to the
  relative wind diverged at exactly the edge-on heading, held 0.5 deg either side). Its
  ``(cos alpha, sin alpha)`` is ``(v_x, v_z) / sqrt(v_x^2 + v_z^2 + v_f^2)``, ``v_f =``
  :data:`SPANWISE_FADE_MPS`: zero in pure spanwise flow, the listing's within
  ``(v_f / v_l)^2 / 2`` (0.1 % at 20 m/s) otherwise, and identical whenever ``v_y = 0``
  (then ``sin(beta) = 0``: every case of the thesis).
- side force (2.39), l.108; moments (2.35), (2.40), (2.41) as l.129-134 (reference length c
  for all three, C_nr multiplying p as printed in both (2.41) and l.131).
- thrust per propeller ``0.5 rho S_prop C_prop ((k_motor w)^2 - v_a^2)`` along x_B (2.46)-(2.47).
- propeller torque ``k_Tp k_omega^2 (w_l^2 - w_r^2)`` about x_B (l.136; prose (2.48)-(2.49)
  gives one term per propeller), thrust-differential yaw ``b/4 (T_l - T_r)`` (2.51).
- slipstream (2.52)-(2.53) from the *total* thrust (l.114-118), acting on the wet area
  S_w = S/2: drag (2.55), lift (2.54), pitching moment (2.56), rolling moment (2.57) (l.120-142).
- total force in B ``F = F_w + R_a^b F_a + [T_l + T_r, 0, 0] + R_o^b [0, 0, m g]`` (2.58), l.126.

Dynamics (2.63)-(2.66): ``xi' = (R_o^b)^T v``, ``m v' + w x m v = F``, MRP kinematics
``sigma' = B(sigma) w / 4`` with ``B = (1 - s^2) I + 2 [s]x + 2 s s^T`` (Schaub & Junkins,
the thesis's ref. [26]), ``I w' + w x I w = tau``. Shadow switching lives in
:mod:`sim.delta.mrp`. All kernels are numba-compiled and allocation-free (tuples).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from sim.delta.params import DeltaParams
from sim.jit import kernel


class Model(NamedTuple):
    m: float
    g: float
    Ixx: float
    Iyy: float
    Izz: float
    Ixz: float
    rho: float
    nu: float
    S: float
    S_w: float
    c: float
    b: float
    l_motor: float
    S_prop: float
    k_motor: float
    k_T_p: float
    k_omega: float
    C_prop: float
    c1: float
    c2: float
    alpha0_ref_deg: float
    Re_ref: float
    Re_exp: float
    C_L_0: float
    C_D_0: float
    C_m_0: float
    C_D_alpha: float
    C_m_alpha: float
    C_L_q: float
    C_D_q: float
    C_m_q: float
    C_L_de: float
    C_D_de: float
    C_m_de: float
    C_Y_0: float
    C_l_0: float
    C_n_0: float
    C_Y_beta: float
    C_l_beta: float
    C_n_beta: float
    C_Y_p: float
    C_l_p: float
    C_n_p: float
    C_Y_r: float
    C_l_r: float
    C_n_r: float
    C_Y_da: float
    C_l_da: float
    C_n_da: float
    de_max: float
    de_rate: float
    w_min: float
    w_max: float
    V_batt: float
    eta_drive: float
    rest_height: float
    k_c: float
    c_c: float


def pack(p: DeltaParams) -> Model:
    """Plain-float view of ``p`` for the compiled kernels (no new values)."""
    return Model(
        m=p.mass_kg, g=p.g_mps2, Ixx=p.Ixx_kgm2, Iyy=p.Iyy_kgm2, Izz=p.Izz_kgm2, Ixz=p.Ixz_kgm2,
        rho=p.rho_kgpm3, nu=p.nu_air_m2ps, S=p.S_m2, S_w=p.S_w_m2, c=p.chord_m, b=p.span_m,
        l_motor=p.l_motor_m, S_prop=p.S_prop_m2, k_motor=p.k_motor_mps, k_T_p=p.k_T_p_Nms2,
        k_omega=p.k_omega_radps, C_prop=p.C_prop, c1=p.c1_lift, c2=p.c2_lift,
        alpha0_ref_deg=p.alpha0_ref_deg, Re_ref=p.Re_ref, Re_exp=p.Re_exp,
        C_L_0=p.C_L_0, C_D_0=p.C_D_0, C_m_0=p.C_m_0, C_D_alpha=p.C_D_alpha,
        C_m_alpha=p.C_m_alpha, C_L_q=p.C_L_q, C_D_q=p.C_D_q, C_m_q=p.C_m_q,
        C_L_de=p.C_L_delta_e, C_D_de=p.C_D_delta_e, C_m_de=p.C_m_delta_e,
        C_Y_0=p.C_Y_0, C_l_0=p.C_l_0, C_n_0=p.C_n_0, C_Y_beta=p.C_Y_beta,
        C_l_beta=p.C_l_beta, C_n_beta=p.C_n_beta, C_Y_p=p.C_Y_p, C_l_p=p.C_l_p,
        C_n_p=p.C_n_p, C_Y_r=p.C_Y_r, C_l_r=p.C_l_r, C_n_r=p.C_n_r,
        C_Y_da=p.C_Y_delta_a, C_l_da=p.C_l_delta_a, C_n_da=p.C_n_delta_a,
        de_max=p.elevon_max_rad, de_rate=p.elevon_rate_radps, w_min=p.prop_cmd_min,
        w_max=p.prop_cmd_max, V_batt=p.battery_V, eta_drive=p.drive_efficiency,
        rest_height=p.rest_height_m, k_c=p.contact_stiffness_Npm, c_c=p.contact_damping_Nspm,
    )  # fmt: skip


@kernel
def mrp_dcm(s1: float, s2: float, s3: float):
    """R_o^b of eq. (2.76) (listing A.2 l.33), row-major 9-tuple: maps I (NED) to B."""
    n2 = s1 * s1 + s2 * s2 + s3 * s3
    d = 1.0 / ((1.0 + n2) * (1.0 + n2))
    k = 4.0 * (1.0 - n2)
    # S = [[0,-s3,s2],[s3,0,-s1],[-s2,s1,0]]; S^2 = s s^T - n2 I
    r00 = 1.0 + d * (8.0 * (s1 * s1 - n2))
    r01 = d * (8.0 * s1 * s2 + k * s3)
    r02 = d * (8.0 * s1 * s3 - k * s2)
    r10 = d * (8.0 * s2 * s1 - k * s3)
    r11 = 1.0 + d * (8.0 * (s2 * s2 - n2))
    r12 = d * (8.0 * s2 * s3 + k * s1)
    r20 = d * (8.0 * s3 * s1 + k * s2)
    r21 = d * (8.0 * s3 * s2 - k * s1)
    r22 = 1.0 + d * (8.0 * (s3 * s3 - n2))
    return (r00, r01, r02, r10, r11, r12, r20, r21, r22)


SPANWISE_FADE_MPS = 1.0
"""Symmetry-plane airspeed (m/s) below which the side force's x/z share fades out (see the
module docstring); of the order of the turbulence (sigma_u ~ 0.3-0.4 m/s in paper-outdoor),
far below the cruise."""


@kernel
def lift_coefficient(M: Model, alpha: float, va: float) -> float:
    """C_L(alpha, Re) of (2.26)-(2.30): sigmoid blend with alpha_0 Reynolds-scaled (2.29).

    The sigmoid (2.28) takes alpha and alpha_0 in degrees (as printed and in listing A.1).
    """
    a = abs(alpha)
    a_deg = a * 180.0 / math.pi
    Re = va * M.c / M.nu
    a0 = M.alpha0_ref_deg * (Re / M.Re_ref) ** M.Re_exp if Re > 0.0 else 0.0
    e1 = a_deg - a0
    e2 = 180.0 - a_deg - a0
    sig = 1.0 / (1.0 + math.exp(min(e1, 700.0))) + 1.0 / (1.0 + math.exp(min(e2, 700.0)))
    s2a = math.sin(2.0 * a)
    cl = M.c1 * s2a * sig + M.c2 * s2a * (1.0 - sig)
    return cl if alpha >= 0.0 else -cl


@kernel
def moment_angle(alpha: float) -> float:
    """Angle used by the C_m and C_D terms: alpha for |alpha| <= pi/2 (listing A.2), then a
    C^1 cubic ``L + s - 4 s^2 / L + 2 s^3 / L^2`` (``L = pi/2``, ``s = |alpha| - L``) that falls
    to 0 at |alpha| = pi with slope -1 (tail-first flow over the symmetric section), odd."""
    a = abs(alpha)
    L = 0.5 * math.pi
    if a <= L:
        return alpha
    s = a - L
    return math.copysign(L + s - 4.0 * s * s / L + 2.0 * s * s * s / (L * L), alpha)


@kernel
def air_data(vx: float, vy: float, vz: float):
    """(v_a, alpha, beta) from the air-relative body velocity (2.15), (2.16), listing l.19."""
    va = math.sqrt(vx * vx + vy * vy + vz * vz)
    return va, math.atan2(vz, vx), math.atan2(vy, va)


@kernel
def loads(M: Model, R, va_b, w_b, u):
    """Total force (incl. gravity) and torque in B, listing A.2 (see module docstring).

    Parameters
    ----------
    R : 9-tuple
        R_o^b (I to B).
    va_b : 3-tuple
        Air-relative velocity in B, m/s.
    w_b : 3-tuple
        Body rates p, q, r, rad/s.
    u : 4-tuple
        (delta_el, delta_er, w_l, w_r).

    Returns
    -------
    F : 3-tuple (N), tau : 3-tuple (N m), aux : (v_a, alpha, beta, v_i, T_l, T_r)
    """
    d_el, d_er, w_l, w_r = u[0], u[1], u[2], u[3]
    p, q, r = w_b[0], w_b[1], w_b[2]
    va, alpha, beta = air_data(va_b[0], va_b[1], va_b[2])
    # longitudinal terms on the flow in the symmetry plane (see module docstring)
    vl = math.sqrt(va_b[0] * va_b[0] + va_b[2] * va_b[2])
    vl2 = vl * vl
    qs = 0.5 * M.rho * M.S
    cl = lift_coefficient(M, alpha, vl) + M.C_L_0
    # tail-first flow (|alpha| > pi/2, e.g. a vertical descent): mirrored angle, see docstring
    alpha_m = moment_angle(alpha)
    cd = M.C_D_0 + M.C_D_alpha * abs(alpha_m)
    cm = M.C_m_0 + M.C_m_alpha * alpha_m
    de_sum = d_el + d_er
    de_abs = abs(d_el) + abs(d_er)
    da = d_el - d_er
    va2 = va * va
    Fx_a = qs * (cd * vl2 + M.C_D_q * M.c * q * vl / 2.0 + M.C_D_de * de_abs * vl2)
    Fz_a = qs * (cl * vl2 + M.C_L_q * M.c * q * vl / 2.0 + M.C_L_de * de_sum * vl2)
    Fy_a = qs * (
        M.C_Y_0 * va2
        + M.C_Y_beta * beta * va2
        + M.C_Y_p * M.b * p * va / 2.0
        + M.C_Y_r * M.b * r * va / 2.0
        + M.C_Y_da * da * va2
    )
    kp = 0.5 * M.rho * M.S_prop * M.C_prop
    T_l = kp * ((M.k_motor * w_l) ** 2 - va2)
    T_r = kp * ((M.k_motor * w_r) ** 2 - va2)
    T = T_l + T_r
    vac = va_b[0]  # axial inflow; = v_a cos(alpha) of l.114 when v_y = 0 (see docstring)
    disc = vac * vac + 2.0 * T / (M.rho * M.S_prop)
    vi = 0.5 * (math.sqrt(disc) - vac) if disc >= 0.0 else 0.0
    vi2 = vi * vi
    qw = 0.5 * M.rho * M.S_w
    Fx_w = qw * M.C_D_de * de_abs * vi2
    Fz_w = qw * M.C_L_de * de_sum * vi2
    # R_a^b = R_y(-alpha) R_z(beta), applied to F_a = (-Fx_a, Fy_a, -Fz_a)
    ca, sa = math.cos(alpha), math.sin(alpha)
    cb, sb = math.cos(beta), math.sin(beta)
    ax, ay, az = -Fx_a, Fy_a, -Fz_a
    # the side force's share in the symmetry plane turns with alpha, undefined in spanwise
    # flow: its (cos, sin) alpha fade out below SPANWISE_FADE_MPS of symmetry-plane flow
    rl = 1.0 / math.sqrt(vl2 + SPANWISE_FADE_MPS * SPANWISE_FADE_MPS)
    cy, sy = va_b[0] * rl, va_b[2] * rl
    Fbx = ca * cb * ax - cy * sb * ay - sa * az
    Fby = sb * ax + cb * ay
    Fbz = sa * cb * ax - sy * sb * ay + ca * az
    mg = M.m * M.g
    Fx = -Fx_w + Fbx + T + R[2] * mg
    Fy = Fby + R[5] * mg
    Fz = -Fz_w + Fbz + R[8] * mg
    # moments, listing l.129-144
    cL = (
        M.C_l_0 * va2
        + M.C_l_beta * beta * va2
        + M.C_l_p * M.b * p * va / 2.0
        + M.C_l_r * M.b * r * va / 2.0
        + M.C_l_da * da * va2
    )
    cM = cm * vl2 + M.C_m_q * M.c * q * vl / 2.0 + M.C_m_de * de_sum * vl2
    cN = (
        M.C_n_0 * va2
        + M.C_n_beta * beta * va2
        + M.C_n_p * M.b * va / 2.0 * p
        + M.C_n_r * M.b * va / 2.0 * p
        + M.C_n_da * da * va2
    )
    k_tau = 0.5 * M.rho * M.S * M.c
    ko2 = M.k_T_p * M.k_omega * M.k_omega
    L = k_tau * cL + ko2 * (w_l * w_l - w_r * w_r) + M.b / 4.0 * qw * M.C_L_de * da * vi2
    Mm = k_tau * cM + 0.5 * M.rho * M.S_w * M.c * M.C_m_de * de_sum * vi2
    N = k_tau * cN + M.l_motor * (T_l - T_r)
    return (Fx, Fy, Fz), (L, Mm, N), (va, alpha, beta, vi, T_l, T_r)


@kernel
def rigid_body(M: Model, R, v, w, F, tau):
    """v' and w' of (2.64), (2.66) for a total body force F and torque tau."""
    p, q, r = w[0], w[1], w[2]
    ax = F[0] / M.m - (q * v[2] - r * v[1])
    ay = F[1] / M.m - (r * v[0] - p * v[2])
    az = F[2] / M.m - (p * v[1] - q * v[0])
    # I w
    hx = M.Ixx * p - M.Ixz * r
    hy = M.Iyy * q
    hz = -M.Ixz * p + M.Izz * r
    gx = tau[0] - (q * hz - r * hy)
    gy = tau[1] - (r * hx - p * hz)
    gz = tau[2] - (p * hy - q * hx)
    det = M.Ixx * M.Izz - M.Ixz * M.Ixz
    pd = (M.Izz * gx + M.Ixz * gz) / det
    qd = gy / M.Iyy
    rd = (M.Ixz * gx + M.Ixx * gz) / det
    return (ax, ay, az), (pd, qd, rd)


@kernel
def mrp_rate(s1: float, s2: float, s3: float, p: float, q: float, r: float):
    """sigma' = B(sigma) w / 4 (Schaub & Junkins)."""
    n2 = s1 * s1 + s2 * s2 + s3 * s3
    sw = s1 * p + s2 * q + s3 * r
    a = 1.0 - n2
    d1 = 0.25 * (a * p + 2.0 * (s2 * r - s3 * q) + 2.0 * s1 * sw)
    d2 = 0.25 * (a * q + 2.0 * (s3 * p - s1 * r) + 2.0 * s2 * sw)
    d3 = 0.25 * (a * r + 2.0 * (s1 * q - s2 * p) + 2.0 * s3 * sw)
    return d1, d2, d3


@kernel
def derivative(M: Model, x, u, wind_I, F_ext_I, tau_ext_B, out) -> None:
    """xdot = f(x, u) of (2.63)-(2.66) into ``out`` (12,).

    ``wind_I`` is the air velocity w.r.t. ground in I (NED); ``F_ext_I`` an extra force in
    I (ground contact), ``tau_ext_B`` an extra torque in B.
    """
    R = mrp_dcm(x[6], x[7], x[8])
    v = (x[3], x[4], x[5])
    w = (x[9], x[10], x[11])
    wb0 = R[0] * wind_I[0] + R[1] * wind_I[1] + R[2] * wind_I[2]
    wb1 = R[3] * wind_I[0] + R[4] * wind_I[1] + R[5] * wind_I[2]
    wb2 = R[6] * wind_I[0] + R[7] * wind_I[1] + R[8] * wind_I[2]
    F, tau, _aux = loads(M, R, (v[0] - wb0, v[1] - wb1, v[2] - wb2), w, u)
    Fe0 = R[0] * F_ext_I[0] + R[1] * F_ext_I[1] + R[2] * F_ext_I[2]
    Fe1 = R[3] * F_ext_I[0] + R[4] * F_ext_I[1] + R[5] * F_ext_I[2]
    Fe2 = R[6] * F_ext_I[0] + R[7] * F_ext_I[1] + R[8] * F_ext_I[2]
    Ft = (F[0] + Fe0, F[1] + Fe1, F[2] + Fe2)
    tt = (tau[0] + tau_ext_B[0], tau[1] + tau_ext_B[1], tau[2] + tau_ext_B[2])
    a, wd = rigid_body(M, R, v, w, Ft, tt)
    # xi' = R^T v
    out[0] = R[0] * v[0] + R[3] * v[1] + R[6] * v[2]
    out[1] = R[1] * v[0] + R[4] * v[1] + R[7] * v[2]
    out[2] = R[2] * v[0] + R[5] * v[1] + R[8] * v[2]
    out[3], out[4], out[5] = a[0], a[1], a[2]
    d1, d2, d3 = mrp_rate(x[6], x[7], x[8], w[0], w[1], w[2])
    out[6], out[7], out[8] = d1, d2, d3
    out[9], out[10], out[11] = wd[0], wd[1], wd[2]


_ZERO3 = (0.0, 0.0, 0.0)


def f(
    M: Model, x: np.ndarray, u: np.ndarray, wind_I: tuple[float, float, float] = _ZERO3
) -> np.ndarray:
    """Python wrapper: xdot = f(x, u) (12,), calm air unless ``wind_I`` (NED, m/s)."""
    out = np.empty(12)
    derivative(
        M, np.asarray(x, dtype=np.float64), (float(u[0]), float(u[1]), float(u[2]), float(u[3])),
        (float(wind_I[0]), float(wind_I[1]), float(wind_I[2])), _ZERO3, _ZERO3, out,
    )  # fmt: skip
    return out


def body_loads(
    M: Model, x: np.ndarray, u: np.ndarray
) -> tuple[np.ndarray, np.ndarray, tuple[float, ...]]:
    """Python wrapper: total body force, torque and aux (v_a, alpha, beta, v_i, T_l, T_r)."""
    R = mrp_dcm(float(x[6]), float(x[7]), float(x[8]))
    F, tau, aux = loads(
        M, R, (float(x[3]), float(x[4]), float(x[5])), (float(x[9]), float(x[10]), float(x[11])),
        (float(u[0]), float(u[1]), float(u[2]), float(u[3])),
    )  # fmt: skip
    return np.array(F), np.array(tau), aux
