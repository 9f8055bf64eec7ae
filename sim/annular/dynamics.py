"""Rigid-body and motor dynamics of the annular-wing vehicle, seed 000 eqs. (5)-(9).

State ``x`` (length ``13 + n``): ``p_WB_W`` (0:3, m), ``v_WB_W`` (3:6, m/s), ``q_WB``
(6:10, Hamilton wxyz), ``w_WB_B`` (10:13, rad/s), rotor speeds ``Omega`` (13:13+n, rad/s,
positive in each rotor's spin direction).

- (5) ``p' = v``; (6) ``m v' = R (F_W + sum F_P) - m g e_z`` (+ ground contact);
- (7) as quaternion kinematics ``q' = q ⊗ (0, w) / 2``;
- (8) ``J w' = M_W + sum(M_P + p_i x F_P - J_P Omega_i' ) - w x (J w + sum J_P w_Pi)``;
- (9) the motor: the printed ``(u - K_m Omega)/R_m`` is the winding current, so the motor
  torque is ``K_m (u - K_m Omega) / R_m`` (K_m is both back-EMF and torque constant in SI);
  ``J_P Omega' = K_m i - sign(Omega) Q`` with Q the drag-torque map (33).
- Each rotor sees the air at its hub, ``v_A/Pi = v_A/B - (w - w_air) x p_Pi`` (the exact form
  before approximation (10), which the controller uses), ``w_air`` the rotational turbulence.

Integration: classical RK4 at the physics step (1 kHz by default) with inputs (motor
voltages, wind, aeroelastic noise) held over the step; the quaternion is renormalised
after each step.
"""

from __future__ import annotations

import numpy as np

from sim.annular.contact import contact_loads
from sim.annular.rotor import rotor_loads_B
from sim.annular.wing import wing_loads_B
from sim.effects.kernel import (
    aero_rotor_speed,
    body_effect,
    rotor_effect,
    slipstream_force,
    terminal_voltage,
    wing_effect,
)
from sim.effects.layout import FX_INERTIA, FX_MASS
from sim.jit import kernel
from sim.rotations import cross_t, quat_mul_t, quat_normalize_t, quat_rotate_inv_t, quat_rotate_t

N_BASE = 13  # p, v, q, w


@kernel(inline="always")
def derivative_row(M, W, src: int, dst: int, u_V, wind_W, wrot_W, eta) -> None:
    """Write dx/dt of the state in row ``src`` of ``W`` into row ``dst`` (see module
    docstring); :func:`derivative` on two rows of one array.

    ``wind_W``: air velocity (m/s); ``wrot_W``: rotation rate of the air (rad/s,
    rotational turbulence), both in W at the vehicle.

    This is the form :func:`rk4_step` calls: one array for the four stages and the stage
    state instead of five views of it, each of which numba would reference-count at each
    of the four calls; and inlined (``inline="always"``), so the four evaluations are one
    function (docs/performance.md, "Reference counting and division checks").
    """
    n = M.rotor_pos.shape[0]
    p = (W[src, 0], W[src, 1], W[src, 2])
    v = (W[src, 3], W[src, 4], W[src, 5])
    q = (W[src, 6], W[src, 7], W[src, 8], W[src, 9])
    w = (W[src, 10], W[src, 11], W[src, 12])
    # (1): air velocity relative to the body, in B
    v_AB_W = (wind_W[0] - v[0], wind_W[1] - v[1], wind_W[2] - v[2])
    v_AB_B = quat_rotate_inv_t(q, v_AB_W)
    wa_B = quat_rotate_inv_t(q, wrot_W)
    w_rel = (w[0] - wa_B[0], w[1] - wa_B[1], w[2] - wa_B[2])  # body rate relative to the air
    Fw, Mw, _alpha, _V = wing_loads_B(M, v_AB_B, eta[0], eta[1], eta[2])
    v_scale = 1.0  # battery_sag: ESC output = asked voltage x terminal / nominal voltage
    if M.fx_on:  # concealable plant effects (sim.effects); skipped for the nominal model
        Fw, Mw = wing_effect(M, v_AB_B, Fw, Mw, eta)
        v_scale = terminal_voltage(M, u_V, W[src, N_BASE : N_BASE + n]) / M.V_batt
    Fx, Fy, Fz = Fw
    Mx, My, Mz = Mw
    hx = 0.0
    hy = 0.0
    hz = 0.0
    T_sum = 0.0
    for i in range(n):
        r = (M.rotor_pos[i, 0], M.rotor_pos[i, 1], M.rotor_pos[i, 2])
        wxr = cross_t(w_rel, r)
        v_AP = (v_AB_B[0] - wxr[0], v_AB_B[1] - wxr[1], v_AB_B[2] - wxr[2])
        om = W[src, N_BASE + i]
        s = M.spin[i]
        if M.fx_on:
            om_a = aero_rotor_speed(M, W[src], eta, i)  # motor_lag: the lagged speed
            F, Mi, _T, Q = rotor_loads_B(M, v_AP, om_a, s)
            F, Mi, Q = rotor_effect(M, i, v_AP, om_a, s, F, Mi, Q, p[2])
            T_sum += F[2]
        else:
            F, Mi, _T, Q = rotor_loads_B(M, v_AP, om, s)
        sgn = 1.0 if om >= 0.0 else -1.0
        i_mot = (u_V[i] * v_scale - M.K_m * om) / M.R_m
        tau_mot = M.K_m * i_mot
        dom = (tau_mot - sgn * Q) / M.J_P  # (9)
        W[dst, N_BASE + i] = dom
        rxF = cross_t(r, F)
        Fx += F[0]
        Fy += F[1]
        Fz += F[2]
        # M_P (in-plane) + p x F - J_P Omega' e_z (+ aero torque on the prop, which the
        # rotor equation already contains): the body feels minus the motor torque about k.
        Mx += Mi[0] + rxF[0]
        My += Mi[1] + rxF[1]
        Mz += Mi[2] + rxF[2] - s * tau_mot
        hz += M.J_P * s * om
    Jx = M.Jxx
    Jy = M.Jyy
    Jz = M.Jzz
    inv_m = 1.0 / M.m
    if M.fx_on:
        Fs = slipstream_force(M, v_AB_B, T_sum)
        Fx += Fs[0]
        Fy += Fs[1]
        Fz += Fs[2]
        Fb, Mb = body_effect(M, v_AB_B, (Fx, Fy, Fz))
        Fx += Fb[0]
        Fy += Fb[1]
        Fz += Fb[2]
        Mx += Mb[0]
        My += Mb[1]
        Mz += Mb[2]
        inv_m = 1.0 / (M.m * (1.0 + M.fx[FX_MASS]))
        Jx = M.Jxx * (1.0 + M.fx[FX_INERTIA])
        Jy = M.Jyy * (1.0 + M.fx[FX_INERTIA + 1])
        Jz = M.Jzz * (1.0 + M.fx[FX_INERTIA + 2])
    Fc_W, Mc_B, _n_touch = contact_loads(M, p, v, q, w)
    Mx += Mc_B[0]
    My += Mc_B[1]
    Mz += Mc_B[2]
    F_W = quat_rotate_t(q, (Fx, Fy, Fz))
    W[dst, 0] = v[0]
    W[dst, 1] = v[1]
    W[dst, 2] = v[2]
    W[dst, 3] = (F_W[0] + Fc_W[0]) * inv_m
    W[dst, 4] = (F_W[1] + Fc_W[1]) * inv_m
    W[dst, 5] = (F_W[2] + Fc_W[2]) * inv_m - M.g
    dq = quat_mul_t(q, (0.0, w[0], w[1], w[2]))
    W[dst, 6] = 0.5 * dq[0]
    W[dst, 7] = 0.5 * dq[1]
    W[dst, 8] = 0.5 * dq[2]
    W[dst, 9] = 0.5 * dq[3]
    # (8): J w' = M - w x (J w + h_P)
    Lx = Jx * w[0] + hx
    Ly = Jy * w[1] + hy
    Lz = Jz * w[2] + hz
    gx, gy, gz = cross_t(w, (Lx, Ly, Lz))
    W[dst, 10] = (Mx - gx) / Jx
    W[dst, 11] = (My - gy) / Jy
    W[dst, 12] = (Mz - gz) / Jz


@kernel
def derivative(M, x, u_V, wind_W, wrot_W, eta, dx) -> None:
    """Write dx/dt of the state ``x`` into ``dx`` (see module docstring and
    :func:`derivative_row`, which this copies in and out of).

    ``wind_W``: air velocity (m/s); ``wrot_W``: rotation rate of the air (rad/s,
    rotational turbulence), both in W at the vehicle.
    """
    nx = x.shape[0]
    W = np.empty((2, nx))
    for j in range(nx):
        W[0, j] = x[j]
    derivative_row(M, W, 0, 1, u_V, wind_W, wrot_W, eta)
    for j in range(nx):
        dx[j] = W[1, j]


@kernel
def rk4_step(M, x, u_V, wind_W, wrot_W, eta, h, work) -> None:
    """Advance ``x`` in place by one classical RK4 step of ``h`` seconds.

    ``work`` is a (5, len(x)) scratch array (k1..k4 and the stage state).
    """
    nx = x.shape[0]
    for j in range(nx):  # rows 0-3: k1..k4; row 4: the stage state
        work[4, j] = x[j]
    derivative_row(M, work, 4, 0, u_V, wind_W, wrot_W, eta)
    for j in range(nx):
        work[4, j] = x[j] + 0.5 * h * work[0, j]
    derivative_row(M, work, 4, 1, u_V, wind_W, wrot_W, eta)
    for j in range(nx):
        work[4, j] = x[j] + 0.5 * h * work[1, j]
    derivative_row(M, work, 4, 2, u_V, wind_W, wrot_W, eta)
    for j in range(nx):
        work[4, j] = x[j] + h * work[2, j]
    derivative_row(M, work, 4, 3, u_V, wind_W, wrot_W, eta)
    for j in range(nx):
        x[j] += h / 6.0 * (work[0, j] + 2.0 * work[1, j] + 2.0 * work[2, j] + work[3, j])
    qn = quat_normalize_t((x[6], x[7], x[8], x[9]))
    x[6] = qn[0]
    x[7] = qn[1]
    x[8] = qn[2]
    x[9] = qn[3]


@kernel
def outputs(M, x, u_V, wind_W, wrot_W, eta, aux) -> None:
    """Quantities a recording carries beside the state, written into ``aux``:

    0:3 specific force in B (what an ideal accelerometer reads, m/s^2), 3 airspeed (m/s),
    4 angle of attack (rad), 5 electrical power from the battery (W), 6 number of ground
    contact points touching, 7..7+n motor currents (A).
    """
    n = M.rotor_pos.shape[0]
    W = np.empty((2, x.shape[0]))  # row 0: the state, row 1: its derivative
    for j in range(x.shape[0]):
        W[0, j] = x[j]
    derivative_row(M, W, 0, 1, u_V, wind_W, wrot_W, eta)
    q = (x[6], x[7], x[8], x[9])
    a_W = (W[1, 3], W[1, 4], W[1, 5] + M.g)
    f_B = quat_rotate_inv_t(q, a_W)
    aux[0] = f_B[0]
    aux[1] = f_B[1]
    aux[2] = f_B[2]
    v_AB_B = quat_rotate_inv_t(q, (wind_W[0] - x[3], wind_W[1] - x[4], wind_W[2] - x[5]))
    _Fw, _Mw, alpha, V = wing_loads_B(M, v_AB_B, 0.0, 0.0, 0.0)
    aux[3] = V
    aux[4] = alpha
    P = 0.0
    v_scale = 1.0
    if M.fx_on:
        v_scale = terminal_voltage(M, u_V, x[N_BASE : N_BASE + n]) / M.V_batt
    for i in range(n):
        u_i = u_V[i] * v_scale
        i_mot = (u_i - M.K_m * x[N_BASE + i]) / M.R_m
        aux[7 + i] = i_mot
        P += u_i * i_mot
    aux[5] = P / M.eta_esc
    p = (x[0], x[1], x[2])
    v = (x[3], x[4], x[5])
    w = (x[10], x[11], x[12])
    _Fc, _Mc, n_touch = contact_loads(M, p, v, q, w)
    aux[6] = n_touch
