"""Unified longitudinal feedforward for hover <-> forward flight (beyond the thesis).

The thesis stops at two flat maps, one for hover (Sec. 3.4) and one for forward flight
(Sec. 3.3), and leaves the switch as future work (Ch. 6): the forward map neglects the
slipstream and is inaccurate at low airspeed, the hover map neglects the wing. For
missions whose path lies in a vertical plane of heading chi (take-off, line, landing,
transit), we use one map valid at every airspeed, on the full listing-A.2 model:

    R_b^o = R_z(chi) R_y(theta),   w_B = (0, q, 0),   symmetric inputs (delta, delta, w, w)

and at every reference sample (v_I, a_I in NED) solve the three longitudinal equations

    F_x^B(theta, delta, w) = m (R_o^b a_I)_x,  F_z^B(...) = m (R_o^b a_I)_z,  M^B = I_yy q'

for (theta, delta, w), F including gravity (2.64) and M (2.61), with q = theta' and
q' = theta'' from the previous pass (three passes; theta is smooth, differentiated on the
500 Hz grid). The flat outputs are x, y, z (and chi fixed by the path); theta follows from
them. With a = 0 it is the level trim family (4.7)-(4.9) extended below the stall speed
(thrust-supported, alpha up to 90 deg in hover); at 20 m/s it equals :func:`solve_level`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from sim.delta.model import Model, loads
from sim.jit import kernel

A = NDArray[np.float64]


@kernel
def R_ob_course_pitch(chi: float, theta: float):
    """R_o^b of R_b^o = R_z(chi) R_y(theta) (row-major)."""
    cc, sc, ct, st = math.cos(chi), math.sin(chi), math.cos(theta), math.sin(theta)
    # R_b^o = [[cc ct, -sc, cc st], [sc ct, cc, sc st], [-st, 0, ct]]
    return (cc * ct, sc * ct, -st, -sc, cc, 0.0, cc * st, sc * st, ct)


@kernel
def _res(M: Model, z, v_I, a_I, chi: float, q: float, qd: float, out) -> None:
    R = R_ob_course_pitch(chi, z[0])
    vb0 = R[0] * v_I[0] + R[1] * v_I[1] + R[2] * v_I[2]
    vb1 = R[3] * v_I[0] + R[4] * v_I[1] + R[5] * v_I[2]
    vb2 = R[6] * v_I[0] + R[7] * v_I[1] + R[8] * v_I[2]
    F, tau, _aux = loads(M, R, (vb0, vb1, vb2), (0.0, q, 0.0), (z[1], z[1], z[2], z[2]))
    ab0 = R[0] * a_I[0] + R[1] * a_I[1] + R[2] * a_I[2]
    ab2 = R[6] * a_I[0] + R[7] * a_I[1] + R[8] * a_I[2]
    out[0] = (F[0] - M.m * ab0) / (M.m * M.g)
    out[1] = (F[2] - M.m * ab2) / (M.m * M.g)
    out[2] = (tau[1] - M.Iyy * qd) / (M.m * M.g * M.c)


@kernel
def solve_longitudinal(M: Model, V, Aacc, chi, q, qd, z0, Z, res) -> None:
    """Per-sample Newton (warm start) for (theta, delta, w); see module docstring."""
    solve_longitudinal_fixed(M, V, Aacc, chi, q, qd, z0, Z, res, np.zeros(V.shape[0], np.bool_),
                             Z)  # fmt: skip


@kernel
def solve_longitudinal_fixed(M: Model, V, Aacc, chi, q, qd, z0, Z, res, fixed, Zfix) -> None:
    """As :func:`solve_longitudinal`, but samples with ``fixed[k]`` take ``Zfix[k]`` (a
    manoeuvre solved in another parametrisation, :mod:`sim.delta.maneuver`) and the warm
    start continues from them."""
    n = V.shape[0]
    z = z0.copy()
    r = np.empty(3)
    rp = np.empty(3)
    rm = np.empty(3)
    Jm = np.empty((3, 3))
    for k in range(n):
        if fixed[k]:
            for j in range(3):
                z[j] = Zfix[k, j]
                Z[k, j] = z[j]
            _res(M, z, V[k], Aacc[k], chi[k], q[k], qd[k], r)
            res[k] = math.sqrt(r[0] ** 2 + r[1] ** 2 + r[2] ** 2)
            continue
        for _it in range(40):
            _res(M, z, V[k], Aacc[k], chi[k], q[k], qd[k], r)
            nr = math.sqrt(r[0] ** 2 + r[1] ** 2 + r[2] ** 2)
            if nr < 1e-13:
                break
            for j in range(3):
                h = 1e-7
                zp = z.copy()
                zp[j] += h
                zm = z.copy()
                zm[j] -= h
                _res(M, zp, V[k], Aacc[k], chi[k], q[k], qd[k], rp)
                _res(M, zm, V[k], Aacc[k], chi[k], q[k], qd[k], rm)
                for i in range(3):
                    Jm[i, j] = (rp[i] - rm[i]) / (2.0 * h)
            dz = np.linalg.solve(Jm, r)
            # damped step for robustness across the stall
            sc = 1.0
            mx = max(abs(dz[0]) / 0.2, abs(dz[1]) / 0.2, abs(dz[2]) / 0.2)
            if mx > 1.0:
                sc = 1.0 / mx
            for j in range(3):
                z[j] -= sc * dz[j]
            z[2] = abs(z[2])  # loads depend on w^2 only: keep the physical (w >= 0) branch
        _res(M, z, V[k], Aacc[k], chi[k], q[k], qd[k], r)
        res[k] = math.sqrt(r[0] ** 2 + r[1] ** 2 + r[2] ** 2)
        for j in range(3):
            Z[k, j] = z[j]


@dataclass(frozen=True)
class LongitudinalFF:
    """Feedforward along a reference (thesis frames, NED)."""

    theta: A  # (n,) pitch of the nose above the horizontal, rad
    q: A  # (n,) pitch rate, rad/s
    delta: A  # (n,) symmetric elevon, rad
    w: A  # (n,) symmetric propeller command
    residual: A  # (n,) scaled residual norm
    R_bo: A  # (n, 3, 3)
    x: A  # (n, 12) thesis state
    u: A  # (n, 4)


def course_profile(v_I: A, dt: float, v_min_mps: float = 0.05) -> A:
    """Heading chi (rad, from north towards east) of the longitudinal plane per sample.

    The direction of the horizontal reference velocity where it exceeds ``v_min_mps``;
    across each stop (hover hold) it turns smoothly (quintic smooth step over the whole
    stop) from the previous course to the next, i.e. the nose-up vehicle rotates about the
    vertical while hovering; before the first and after the last move it is held.
    """
    n = v_I.shape[0]
    vh = np.hypot(v_I[:, 0], v_I[:, 1])
    moving = vh > v_min_mps
    chi = np.zeros(n)
    if not moving.any():
        return chi
    raw = np.arctan2(v_I[:, 1], v_I[:, 0])
    idx = np.flatnonzero(moving)
    chi[idx] = np.unwrap(raw[idx])
    # fill gaps
    chi[: idx[0]] = chi[idx[0]]
    chi[idx[-1] + 1 :] = chi[idx[-1]]
    gaps = np.flatnonzero(np.diff(idx) > 1)
    for g in gaps:
        a, b = idx[g], idx[g + 1]
        c0, c1 = chi[a], chi[b]
        c1 = c0 + (c1 - c0 + math.pi) % (2.0 * math.pi) - math.pi
        s = (np.arange(a, b + 1) - a) / (b - a)
        chi[a : b + 1] = c0 + (c1 - c0) * s**3 * (10.0 - 15.0 * s + 6.0 * s * s)
        chi[b:] += c1 - chi[b] if False else 0.0
    return np.unwrap(chi)


def hover_guess(M: Model) -> A:
    return np.array([math.pi / 2.0, 0.0, math.sqrt(M.m * M.g / (M.rho * M.S_prop)) / M.k_motor])


def longitudinal_feedforward(
    M: Model, p_I: A, v_I: A, a_I: A, chi: A, dt: float, z0: A | None = None, passes: int = 3,
    fixed: NDArray[np.bool_] | None = None, Z_fixed: A | None = None,
) -> LongitudinalFF:  # fmt: skip
    """Unified feedforward along sampled NED position/velocity/acceleration (n, 3).

    ``fixed`` (n,) and ``Z_fixed`` (n, 3): samples whose (theta, delta, w) are given (a
    manoeuvre of :mod:`sim.delta.maneuver`); their residual is still reported.
    """
    n = p_I.shape[0]
    q = np.zeros(n)
    qd = np.zeros(n)
    Z = np.zeros((n, 3))
    res = np.zeros(n)
    g0 = hover_guess(M) if z0 is None else np.asarray(z0, dtype=np.float64)
    V = np.ascontiguousarray(v_I, dtype=np.float64)
    Aa = np.ascontiguousarray(a_I, dtype=np.float64)
    ch = np.ascontiguousarray(chi, dtype=np.float64)
    fx = np.zeros(n, np.bool_) if fixed is None else np.ascontiguousarray(fixed, np.bool_)
    Zf = Z if Z_fixed is None else np.ascontiguousarray(Z_fixed, dtype=np.float64)
    for _ in range(passes):
        solve_longitudinal_fixed(M, V, Aa, ch, q, qd, g0, Z, res, fx, Zf)
        q = np.gradient(Z[:, 0], dt)
        qd = np.gradient(q, dt)
    th = Z[:, 0]
    cc, sc, ct, st = np.cos(ch), np.sin(ch), np.cos(th), np.sin(th)
    R_bo = np.zeros((n, 3, 3))
    R_bo[:, 0, 0], R_bo[:, 0, 1], R_bo[:, 0, 2] = cc * ct, -sc, cc * st
    R_bo[:, 1, 0], R_bo[:, 1, 1], R_bo[:, 1, 2] = sc * ct, cc, sc * st
    R_bo[:, 2, 0], R_bo[:, 2, 1], R_bo[:, 2, 2] = -st, 0.0, ct
    x = np.zeros((n, 12))
    x[:, 0:3] = p_I
    x[:, 3:6] = np.einsum("nji,nj->ni", R_bo, V)
    # MRP of a yaw-then-pitch rotation via quaternions
    from sim.delta.flatness import mrp_batch

    x[:, 6:9] = mrp_batch(R_bo)
    x[:, 10] = q
    u = np.stack([Z[:, 1], Z[:, 1], Z[:, 2], Z[:, 2]], 1)
    return LongitudinalFF(th, q, Z[:, 1], Z[:, 2], res, R_bo, x, u)


def trim_family(M: Model, speeds_mps: A) -> LongitudinalFF:
    """Level trims (a = 0, heading north) at increasing speeds, by continuation from hover."""
    s = np.asarray(speeds_mps, dtype=np.float64)
    # fine continuation grid through the requested speeds
    fine = np.unique(np.concatenate([np.linspace(0.0, float(s.max()), 301), s]))
    n = fine.size
    V = np.zeros((n, 3))
    V[:, 0] = fine
    Z = np.zeros((n, 3))
    res = np.zeros(n)
    zeros = np.zeros(n)
    solve_longitudinal(M, V, np.zeros((n, 3)), zeros, zeros, zeros, hover_guess(M), Z, res)
    idx = np.searchsorted(fine, s)
    p = np.zeros((s.size, 3))
    v = np.zeros((s.size, 3))
    v[:, 0] = s
    ff = longitudinal_feedforward(M, p, v, np.zeros((s.size, 3)), np.zeros(s.size), 1.0,
                                  z0=Z[idx[0]], passes=1)  # fmt: skip
    # re-solve each point from its own continuation guess (exact, q = 0)
    Zs = np.zeros((s.size, 3))
    rs = np.zeros(s.size)
    for i, j in enumerate(idx):
        solve_longitudinal(M, v[i : i + 1], np.zeros((1, 3)), np.zeros(1), np.zeros(1),
                           np.zeros(1), Z[j], Zs[i : i + 1], rs[i : i + 1])  # fmt: skip
    th = Zs[:, 0]
    R_bo = ff.R_bo.copy()
    ct, st = np.cos(th), np.sin(th)
    R_bo[:] = 0.0
    R_bo[:, 0, 0], R_bo[:, 0, 2], R_bo[:, 1, 1] = ct, st, 1.0
    R_bo[:, 2, 0], R_bo[:, 2, 2] = -st, ct
    from sim.delta.flatness import mrp_batch

    x = np.zeros((s.size, 12))
    x[:, 3:6] = np.einsum("nji,nj->ni", R_bo, v)
    x[:, 6:9] = mrp_batch(R_bo)
    u = np.stack([Zs[:, 1], Zs[:, 1], Zs[:, 2], Zs[:, 2]], 1)
    return LongitudinalFF(th, np.zeros(s.size), Zs[:, 1], Zs[:, 2], rs, R_bo, x, u)


@kernel
def normal_sensitivity_R(M: Model, R_ob, V_air, u, out) -> None:
    """n_theta (see :func:`normal_sensitivity`) for any attitude (the hover flatness's 3-D
    references): the pitch is perturbed about the body y axis, ``R_b^o R_y(+-h)``.

    ``R_ob`` (n, 9) row-major R_o^b, ``V_air`` (n, 3) air-relative velocity (NED), ``u``
    (n, 4) the inputs; writes ``out`` (n,), m/s^2 per rad."""
    h = 1e-5
    ch, sh = math.cos(h), math.sin(h)
    for k in range(V_air.shape[0]):
        R0 = R_ob[k]
        acc = 0.0
        for sgn in (-1.0, 1.0):
            s = sgn * sh
            # R_o^b' = R_y(s)^T R_o^b: rows 0 and 2 rotate about the body y axis
            R = (
                ch * R0[0] - s * R0[6], ch * R0[1] - s * R0[7], ch * R0[2] - s * R0[8],
                R0[3], R0[4], R0[5],
                s * R0[0] + ch * R0[6], s * R0[1] + ch * R0[7], s * R0[2] + ch * R0[8],
            )  # fmt: skip
            v = V_air[k]
            vb = (R[0] * v[0] + R[1] * v[1] + R[2] * v[2],
                  R[3] * v[0] + R[4] * v[1] + R[5] * v[2],
                  R[6] * v[0] + R[7] * v[1] + R[8] * v[2])  # fmt: skip
            F, _t, _a = loads(M, R, vb, (0.0, 0.0, 0.0), (u[k, 0], u[k, 1], u[k, 2], u[k, 3]))
            FI0 = R[0] * F[0] + R[3] * F[1] + R[6] * F[2]
            FI1 = R[1] * F[0] + R[4] * F[1] + R[7] * F[2]
            FI2 = R[2] * F[0] + R[5] * F[1] + R[8] * F[2]
            acc += sgn * (R0[6] * FI0 + R0[7] * FI1 + R0[8] * FI2)
        out[k] = -acc / (2.0 * h * M.m)


@kernel
def normal_sensitivity(M: Model, V, chi, theta, u, out) -> None:
    """n_theta per sample: -d(F . z_b,ref)/d(theta) / m, the acceleration along the reference
    body z axis per radian of pitch (thrust tilt in hover: ~g; lift slope in forward flight:
    q S C_L_alpha / m; negative on the post-stall negative-lift-slope part). Used by the
    outer position loop of :mod:`sim.delta.closed_loop` to turn a normal-acceleration demand
    into a pitch increment. Attitudes ``R_b^o = R_z(chi) R_y(theta)``."""
    R_ob = np.empty((V.shape[0], 9))
    for k in range(V.shape[0]):
        R = R_ob_course_pitch(chi[k], theta[k])
        for i in range(9):
            R_ob[k, i] = R[i]
    # theta + h of R_z(chi) R_y(theta) is R_b^o R_y(h), the general body-y perturbation
    normal_sensitivity_R(M, R_ob, V, u, out)
