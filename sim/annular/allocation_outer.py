"""Outer control allocation, seed 000 Section 3.3, eqs. (37)-(43).

Given the commanded acceleration and the reference velocity, find the collective thrust
``T`` and the attitude (body k axis) such that the mean wing force (11) plus the thrust
equals ``m (a + g)`` (37). With the air frame A^cmd of (38)-(40) the problem is the 2-D
root solve (42) of the map (41) in ``(T, alpha)``, done by Newton's method.

Safeguards (the maps (19)-(20) are continuous but not differentiable at their knots):
the slope at a knot is the one of the segment above it, each Newton step is limited to
0.3 rad in alpha, and a step that does not reduce the residual is halved (backtracking);
``T`` is kept non-negative and alpha in [-pi, 0]. Sign convention: i_A^cmd points along
the *velocity* (38), opposite to the air-frame i_A of (2), and (39)-(40) make k_A^cmd point
*against* the commanded force, so the target always has ``f_z <= 0`` and a vehicle in
normal flight has a negative alpha^cmd (k_B above the velocity), with the odd extension of
C_WL giving the upward lift; |alpha^cmd| is the angle of attack of (16). A second branch
with alpha > 0 (the vehicle pointing backwards and down, held up by the wing's reversed
lift) also solves (42); confining alpha keeps Newton from jumping onto it. The solver is
warm-started from the previous solution.
"""

from __future__ import annotations

import math

import numpy as np

from sim.annular.wing import drag_coeff, drag_slope, lift_coeff, lift_slope
from sim.jit import kernel
from sim.rotations import Vec3, cross_t, dot_t, norm_t

_MAX_DALPHA = 0.3
_PI = math.pi
_FALLBACK_RES_N = 1e-3  # residual of the warm-started solve above which (42) is restarted
_N_SCAN = 90  # grid of the restart scan: 2 deg steps over [-pi, 0]
_SCAN_SLACK = 0.05  # restart candidates: residual within 5 % of |f| of the scan's best


@kernel
def air_frame(v_ref_W: Vec3, f_W: Vec3):
    """Frame A^cmd of (38)-(40): returns (i_A, j_A, k_A, speed)."""
    V = norm_t(v_ref_W)
    if V > 1e-9:
        i_A = (v_ref_W[0] / V, v_ref_W[1] / V, v_ref_W[2] / V)
    else:
        # (38) arbitrary: take the world axis least aligned with the force
        if abs(f_W[0]) < abs(f_W[1]):
            i_A = (1.0, 0.0, 0.0)
        else:
            i_A = (0.0, 1.0, 0.0)
    jv = cross_t(i_A, f_W)
    nj = norm_t(jv)
    if nj > 1e-12:
        j_A = (jv[0] / nj, jv[1] / nj, jv[2] / nj)
    else:
        # (39) arbitrary but perpendicular to i_A
        t = (0.0, 0.0, 1.0) if abs(i_A[2]) < 0.9 else (1.0, 0.0, 0.0)
        jv = cross_t(i_A, t)
        nj = norm_t(jv)
        j_A = (jv[0] / nj, jv[1] / nj, jv[2] / nj)
    k_A = cross_t(i_A, j_A)  # (40)
    return i_A, j_A, k_A, V


@kernel
def planar_force(M, T: float, alpha: float, qS: float):
    """Map (41): (f_x, f_z) of thrust T at angle alpha with dynamic pressure x area qS."""
    ca = math.cos(alpha)
    sa = math.sin(alpha)
    fx = -drag_coeff(M, alpha) * qS + T * ca
    fz = lift_coeff(M, alpha) * qS + T * sa
    return fx, fz


@kernel
def solve_planar(
    M, fx_t: float, fz_t: float, qS: float, T0: float, a0: float, iters: int, tol: float
):
    """Newton solve of (42) from the guess (T0, alpha0). Returns (T, alpha, residual_N, n_iter)."""
    if qS < 1e-12:
        return math.hypot(fx_t, fz_t), math.atan2(fz_t, fx_t), 0.0, 0
    T = T0 if T0 > 0.0 else 0.0
    a = a0
    fx, fz = planar_force(M, T, a, qS)
    rx = fx - fx_t
    rz = fz - fz_t
    res = math.hypot(rx, rz)
    it = 0
    while it < iters and res > tol:
        it += 1
        ca = math.cos(a)
        sa = math.sin(a)
        # Jacobian of (41)
        j11 = ca
        j12 = -drag_slope(M, a) * qS - T * sa
        j21 = sa
        j22 = lift_slope(M, a) * qS + T * ca
        det = j11 * j22 - j12 * j21
        if abs(det) < 1e-12:
            # singular (e.g. T = 0 at an extremum of the polar): nudge thrust
            dT = -rx * ca - rz * sa
            da = 0.05
        else:
            dT = -(j22 * rx - j12 * rz) / det
            da = -(-j21 * rx + j11 * rz) / det
        if da > _MAX_DALPHA:
            scale = _MAX_DALPHA / da
            da *= scale
            dT *= scale
        elif da < -_MAX_DALPHA:
            scale = -_MAX_DALPHA / da
            da *= scale
            dT *= scale
        step = 1.0
        accepted = False
        for _ in range(8):
            Tn = T + step * dT
            if Tn < 0.0:
                Tn = 0.0
            an = min(max(a + step * da, -_PI), 0.0)
            fxn, fzn = planar_force(M, Tn, an, qS)
            rn = math.hypot(fxn - fx_t, fzn - fz_t)
            if rn < res:
                T, a, rx, rz, res = Tn, an, fxn - fx_t, fzn - fz_t, rn
                accepted = True
                break
            step *= 0.5
        if not accepted:
            break
    return T, a, res, it


@kernel
def _best_thrust(M, fx_t: float, fz_t: float, qS: float, a: float):
    """For fixed alpha the map (41) is linear in T: the T >= 0 nearest the target, and the
    residual left (N)."""
    ca = math.cos(a)
    sa = math.sin(a)
    ex = fx_t + drag_coeff(M, a) * qS  # T cos(a) must equal ex and T sin(a) must equal ez
    ez = fz_t - lift_coeff(M, a) * qS
    T = ex * ca + ez * sa
    if T < 0.0:
        T = 0.0
    return T, math.hypot(ex - T * ca, ez - T * sa)


@kernel
def scan_planar(M, fx_t: float, fz_t: float, qS: float, a0: float):
    """Global start for (42): alpha on a grid of [-pi, 0], each with its best ``T >= 0``
    (the map (41) is linear in T).

    Of the grid points whose residual is within ``_SCAN_SLACK`` x |f| of the least one, the
    one nearest the previous alpha ``a0`` is returned, so a restart does not flip the
    vehicle onto a far branch when a near one also works. Returns (T, alpha)."""
    Ts = np.empty(_N_SCAN + 1)
    rs = np.empty(_N_SCAN + 1)
    best_r = math.inf
    for j in range(_N_SCAN + 1):
        Ts[j], rs[j] = _best_thrust(M, fx_t, fz_t, qS, -_PI * j / _N_SCAN)
        if rs[j] < best_r:
            best_r = rs[j]
    accept = best_r + _SCAN_SLACK * math.hypot(fx_t, fz_t)
    best_d = math.inf
    best_T = 0.0
    best_a = 0.0
    for j in range(_N_SCAN + 1):
        a = -_PI * j / _N_SCAN
        d = abs(a - a0)
        if rs[j] <= accept and d < best_d:
            best_d, best_T, best_a = d, Ts[j], a
    return best_T, best_a


@kernel
def outer_allocation(M, a_W: Vec3, v_ref_W: Vec3, T0: float, a0: float, iters: int, tol: float):
    """Eqs. (37)-(43): thrust and body k axis that realise acceleration ``a_W``.

    ``(T0, a0)`` warm-starts Newton; pass ``T0 < 0`` for a cold start. If the warm-started
    Newton does not converge (residual above ``_FALLBACK_RES_N``: the warm start sits in
    another basin, e.g. a gust asks for more braking than the drag gives and the solution is
    on the pitched-back part alpha < -pi/2), Newton restarts from :func:`scan_planar`. Where
    (42) has no exact solution (T >= 0 cannot cancel the lift) the result is the Newton
    point of least residual found, and the residual is reported.

    Returns (T_cmd (N), k_B_cmd in W (unit), alpha_cmd (rad), residual (N)).
    """
    f = (M.m * a_W[0], M.m * a_W[1], M.m * (a_W[2] + M.g))  # m (a + g^I)
    i_A, _j_A, k_A, V = air_frame(v_ref_W, f)
    fx_t = dot_t(f, i_A)
    fz_t = dot_t(f, k_A)
    qS = 0.5 * M.rho * V * V * M.S
    if T0 < 0.0:  # cold start (T0 < 0): the no-wing solution
        T0 = math.hypot(fx_t, fz_t)
        a0 = math.atan2(fz_t, fx_t)
    T, alpha, res, _it = solve_planar(M, fx_t, fz_t, qS, T0, a0, iters, tol)
    if res > _FALLBACK_RES_N:
        Tn, an = scan_planar(M, fx_t, fz_t, qS, a0)
        T2, a2, res2, _it2 = solve_planar(M, fx_t, fz_t, qS, Tn, an, iters, tol)
        if res2 < res:
            T, alpha, res = T2, a2, res2
    ca = math.cos(alpha)
    sa = math.sin(alpha)
    k_B = (ca * i_A[0] + sa * k_A[0], ca * i_A[1] + sa * k_A[1], ca * i_A[2] + sa * k_A[2])  # (43)
    return T, k_B, alpha, res
