"""Wind observer for the allocation: the air velocity the paper's cascade assumes known.

Seed 000 writes the outer allocation (37)-(43) and Algorithm 1 with the air velocity of the
reference, ``v_A = v_ref`` (Sec. 3.3: still air); its outdoor flights saw about 2 m/s of
wind with gusts to 5 m/s (Sec. 5) and it names wind estimation as future work (Sec. 6). In
gusty air that assumption puts the wing at the wrong angle of attack: on the circle a 3 m/s
cross-gust changes the lift by a third and can roll the vehicle past 150 deg. This module
estimates the wind so the allocation can use ``v_A = v_ref - w_hat``.

Model (the controller's own nominal model, no new physics): the total aerodynamic force on
the vehicle is the mean wing force (11)-(16) plus the rotor forces (26)-(29), evaluated on
the estimated state with the measured rotor speeds (ESC zero crossings, Sec. 3.1) and the air
velocity ``v_A/B = w_hat - v``; Newton's law gives the measured counterpart
``m (a + g e_z)``. Because differentiating the velocity amplifies noise, both sides go through
the same first-order low-pass ``1 / (tau_f s + 1)`` (the acceleration as the filtered
derivative ``(v - v_f) / tau_f``), so the residual

    r = m (a_f + g e_z) - F_f(w_hat)                                           (N, in W)

has no lag mismatch. The wind follows a regularised Gauss-Newton step (Levenberg-Marquardt)

    w_hat += (dt / tau_w) (J^T J + lambda^2 I)^-1 J^T r,   J = dF / dw_hat    (N s/m)

with ``J`` by forward differences. Where the force does not depend on the wind (low airspeed
directions) ``lambda`` holds the estimate instead of amplifying noise. The observer is frozen
on the ground and near it (contact forces are not in the model).

Whatever force the nominal model lacks (e.g. a mass error) is absorbed as an "effective
wind"; the position PID integral still removes the rest. The state lives in the controller
memory (:mod:`sim.annular.controller`), so the step is a pure function.
"""

from __future__ import annotations

import math

from sim.annular.rotor import rotor_loads_B
from sim.annular.wing import wing_loads_B
from sim.jit import kernel
from sim.rotations import Quat, Vec3, cross_t, quat_rotate_inv_t, quat_rotate_t

_FD_STEP_MPS = 0.05  # forward-difference step of J (m/s); the maps are piecewise linear


@kernel
def aero_force_W(M, q_WB: Quat, v_WB_W: Vec3, w_WB_B: Vec3, omega, wind_W: Vec3) -> Vec3:
    """Aerodynamic force (wing (11) + rotors (26)) in W for a wind ``wind_W`` (N).

    Nominal model, aeroelastic noise (17) at its mean (zero)."""
    v_AB_W = (wind_W[0] - v_WB_W[0], wind_W[1] - v_WB_W[1], wind_W[2] - v_WB_W[2])
    v_AB_B = quat_rotate_inv_t(q_WB, v_AB_W)
    F, _Mw, _al, _V = wing_loads_B(M, v_AB_B, 0.0, 0.0, 0.0)
    fx, fy, fz = F
    n = omega.shape[0]
    for i in range(n):
        r = (M.rotor_pos[i, 0], M.rotor_pos[i, 1], M.rotor_pos[i, 2])
        wr = cross_t(w_WB_B, r)
        v_AP_B = (v_AB_B[0] - wr[0], v_AB_B[1] - wr[1], v_AB_B[2] - wr[2])
        Fi, _Mi, _T, _Q = rotor_loads_B(M, v_AP_B, omega[i], M.spin[i])
        fx += Fi[0]
        fy += Fi[1]
        fz += Fi[2]
    return quat_rotate_t(q_WB, (fx, fy, fz))


@kernel
def _dot3(a: Vec3, b: Vec3) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@kernel
def _solve3(A, b):
    """Solve the 3x3 system ``A x = b`` by Cramer's rule (A symmetric positive definite)."""
    a, bb, c = A[0][0], A[0][1], A[0][2]
    d, e, f = A[1][0], A[1][1], A[1][2]
    g, h, i = A[2][0], A[2][1], A[2][2]
    det = a * (e * i - f * h) - bb * (d * i - f * g) + c * (d * h - e * g)
    x0 = (b[0] * (e * i - f * h) - bb * (b[1] * i - f * b[2]) + c * (b[1] * h - e * b[2])) / det
    x1 = (a * (b[1] * i - f * b[2]) - b[0] * (d * i - f * g) + c * (d * b[2] - b[1] * g)) / det
    x2 = (a * (e * b[2] - b[1] * h) - bb * (d * b[2] - b[1] * g) + b[0] * (d * h - e * g)) / det
    return x0, x1, x2


@kernel
def wind_observer_step(M, G, xhat, st, frozen: bool, dt: float) -> None:
    """Advance the observer one control period, in place.

    Parameters
    ----------
    xhat : state estimate (layout of :mod:`sim.annular.dynamics`): p, v, q_WB, w_B, Omega.
    st : observer memory, 11 floats: w_hat_W (3, m/s), v_f (3, m/s), F_f (3, N), started,
        control periods since the last update.
    frozen : hold the estimate (on or near the ground); the filters restart afterwards.
    dt : control period (s). The observer updates every ``G.wo_every``-th call (its own
        rate, ``wind_obs_rate_hz``: the wind it must follow changes over tenths of a second).
    """
    v = (xhat[3], xhat[4], xhat[5])
    if frozen:
        st[9] = 0.0
        st[10] = 0.0
        return
    st[10] += 1.0
    if st[10] < G.wo_every:
        return
    st[10] = 0.0
    dt = dt * G.wo_every
    q = (xhat[6], xhat[7], xhat[8], xhat[9])
    w_B = (xhat[10], xhat[11], xhat[12])
    n = M.spin.shape[0]
    omega = xhat[13 : 13 + n]
    wh = (st[0], st[1], st[2])
    F0 = aero_force_W(M, q, v, w_B, omega, wh)
    if st[9] == 0.0:  # (re)start the filters at their steady state
        for j in range(3):
            st[3 + j] = v[j]
            st[6 + j] = F0[j]
        st[9] = 1.0
        return
    kf = dt / G.wo_tau_f
    # residual m a_f - F_f + m g e_z (tuples, not lists: this runs in the 500 Hz kernel)
    r0, r1, r2 = 0.0, 0.0, 0.0
    for j in range(3):
        a_f = (v[j] - st[3 + j]) / G.wo_tau_f
        st[3 + j] += kf * (v[j] - st[3 + j])
        st[6 + j] += kf * (F0[j] - st[6 + j])
        rj = M.m * a_f - st[6 + j]
        if j == 0:
            r0 = rj
        elif j == 1:
            r1 = rj
        else:
            r2 = rj + M.m * M.g
    # J = dF/dw by forward differences, column j from the wind stepped along axis j
    h = _FD_STEP_MPS
    Fx = aero_force_W(M, q, v, w_B, omega, (wh[0] + h, wh[1], wh[2]))
    Fy = aero_force_W(M, q, v, w_B, omega, (wh[0], wh[1] + h, wh[2]))
    Fz = aero_force_W(M, q, v, w_B, omega, (wh[0], wh[1], wh[2] + h))
    c0 = ((Fx[0] - F0[0]) / h, (Fx[1] - F0[1]) / h, (Fx[2] - F0[2]) / h)
    c1 = ((Fy[0] - F0[0]) / h, (Fy[1] - F0[1]) / h, (Fy[2] - F0[2]) / h)
    c2 = ((Fz[0] - F0[0]) / h, (Fz[1] - F0[1]) / h, (Fz[2] - F0[2]) / h)
    # damped normal equations (J^T J + lambda^2 I) dw = J^T r
    lam2 = G.wo_lambda * G.wo_lambda
    a01 = _dot3(c0, c1)
    a02 = _dot3(c0, c2)
    a12 = _dot3(c1, c2)
    A = (
        (_dot3(c0, c0) + lam2, a01, a02),
        (a01, _dot3(c1, c1) + lam2, a12),
        (a02, a12, _dot3(c2, c2) + lam2),
    )
    r = (r0, r1, r2)
    b = (_dot3(c0, r), _dot3(c1, r), _dot3(c2, r))
    dw = _solve3(A, b)
    kw = dt / G.wo_tau_w
    lim = G.wo_max_mps
    for j in range(3):
        st[j] += kw * dw[j]
    sp = math.sqrt(st[0] * st[0] + st[1] * st[1] + st[2] * st[2])
    if sp > lim:
        for j in range(3):
            st[j] *= lim / sp
