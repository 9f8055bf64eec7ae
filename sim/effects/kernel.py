"""Concealable plant effects inside the compiled dynamics (layout: :mod:`sim.effects.layout`).

Called by :func:`sim.annular.dynamics.derivative` only when ``M.fx_on`` is set, so the
nominal model runs unchanged (bit-identical) when no effect is enabled. Everything is on
tuples: no allocation per step. Equations: rotor maps (28)-(33) and wing maps (13)-(16),
(19)-(22) of seed 000; the additive effects are written in :mod:`sim.effects.layout`.

The states of ``motor_lag`` (``Omega_a``) and ``aero_hysteresis`` (``alpha_e``) follow the
three aeroelastic-noise entries of the closed loop's ``eta`` array; :func:`advance_states`
moves them by one physics step (exact first-order discretisation, held over the RK4 step
like the noise) and :func:`initial_eta` makes the array.
"""

from __future__ import annotations

import math

import numpy as np

from sim.annular.wing import air_axes, drag_coeff, lift_coeff
from sim.effects.layout import (
    FX_BATTERY,
    FX_BODY_DRAG,
    FX_COM,
    FX_CP,
    FX_DRAG,
    FX_GROUND,
    FX_HFORCE,
    FX_HYST,
    FX_LIFT,
    FX_MOTOR_LAG,
    FX_PITCH,
    FX_ROLL,
    FX_ROTOR_DRAG,
    FX_SLIP,
    FX_THRUST,
    FX_TILT,
    FX_TORQUE,
    N_ETA_NOISE,
    state_size,
)
from sim.jit import kernel
from sim.rotations import Vec3, cross_t, quat_rotate_inv_t

SLIP_BLEND_MPS = 2.0
"""Airspeed at which the slipstream force of ``slipstream_on_wing`` reaches half its
forward-flight value (m/s)."""


def initial_eta(x: np.ndarray, n_rotors: int) -> np.ndarray:
    """The closed loop's ``eta`` array: zero noise, ``Omega_a`` = the initial rotor speeds,
    ``alpha_e`` = 0 (reset to the true angle while the airspeed is below 1 m/s)."""
    eta = np.zeros(state_size(n_rotors))
    eta[N_ETA_NOISE : N_ETA_NOISE + n_rotors] = x[13 : 13 + n_rotors]
    return eta


@kernel
def has_states(M, eta) -> bool:
    """True when ``eta`` carries the effect states (older callers pass 3 entries)."""
    return eta.shape[0] >= N_ETA_NOISE + M.rotor_pos.shape[0] + 1


@kernel
def air_angle(v_AB_B: Vec3) -> tuple[float, float]:
    """(alpha (16), |v_A/B|) of the air velocity in B."""
    vx, vy, vz = v_AB_B
    V = math.sqrt(vx * vx + vy * vy + vz * vz)
    if V < 1e-9:
        return 0.0, 0.0
    return math.acos(min(1.0, max(-1.0, -vz / V))), V


@kernel
def advance_states(M, x, wind_W, eta, h: float) -> None:
    """One physics step of ``Omega_a`` and ``alpha_e`` (``y += (1 - e^{-h/tau}) (u - y)``)."""
    if not has_states(M, eta):
        return
    fx = M.fx
    n = M.rotor_pos.shape[0]
    if fx[FX_MOTOR_LAG] > 0.0:
        a = 1.0 - math.exp(-h / fx[FX_MOTOR_LAG])
        for i in range(n):
            j = N_ETA_NOISE + i
            eta[j] += a * (x[13 + i] - eta[j])
    else:
        for i in range(n):
            eta[N_ETA_NOISE + i] = x[13 + i]
    if fx[FX_HYST] > 0.0:
        q = (x[6], x[7], x[8], x[9])
        v_AB_B = quat_rotate_inv_t(q, (wind_W[0] - x[3], wind_W[1] - x[4], wind_W[2] - x[5]))
        alpha, V = air_angle(v_AB_B)
        j = N_ETA_NOISE + n
        if V < 1.0:
            eta[j] = alpha
        else:
            eta[j] += (1.0 - math.exp(-h / fx[FX_HYST])) * (alpha - eta[j])


@kernel
def aero_rotor_speed(M, x, eta, i: int) -> float:
    """The rotor speed thrust and torque see: ``Omega_a`` with ``motor_lag``, else Omega."""
    if M.fx[FX_MOTOR_LAG] > 0.0 and has_states(M, eta):
        return eta[N_ETA_NOISE + i]
    return x[13 + i]


@kernel
def terminal_voltage(M, u_V, omega) -> float:
    """Battery terminal voltage with the ``battery_sag`` internal resistance (V).

    ``V = (V_0 + c sum d_i K_m Omega_i) / (1 + c sum d_i^2)``, ``d_i = u_i / V_0``,
    ``c = R_int / (eta R_m)`` (:mod:`sim.effects.layout`)."""
    R_int = M.fx[FX_BATTERY]
    if R_int <= 0.0:
        return M.V_batt
    c = R_int / (M.eta_esc * M.R_m)
    num = M.V_batt
    den = 1.0
    for i in range(u_V.shape[0]):
        d = u_V[i] / M.V_batt
        num += c * d * M.K_m * omega[i]
        den += c * d * d
    return num / den


@kernel
def slipstream_force(M, v_AB_B: Vec3, T_sum: float) -> Vec3:
    """``k T / (n pi R^2) b(V) S (C_WD i_A + C_WL k_A)`` (N, in B), with the blend
    ``b = V^2 / (V^2 + V_b^2)`` (``V_b`` = :data:`SLIP_BLEND_MPS`): the force directions of
    (13)-(14) need an airspeed, and the blend keeps the load continuous through hover."""
    k = M.fx[FX_SLIP]
    vx, vy, vz = v_AB_B
    V = math.sqrt(vx * vx + vy * vy + vz * vz)
    if k == 0.0 or V < 1e-9:
        return (0.0, 0.0, 0.0)
    alpha, i_A, _j_A, k_A = air_axes(v_AB_B, V)
    n = M.rotor_pos.shape[0]
    dq = k * T_sum / (n * math.pi * M.R * M.R) * V * V / (V * V + SLIP_BLEND_MPS**2)
    cd = drag_coeff(M, alpha) * dq * M.S
    cl = lift_coeff(M, alpha) * dq * M.S
    return (cd * i_A[0] + cl * k_A[0], cd * i_A[1] + cl * k_A[1], cd * i_A[2] + cl * k_A[2])


@kernel
def ground_gain(M, height_m: float) -> float:
    """Cheeseman-Bennett thrust ratio minus one, ``(R / 4 h)^2`` with ``h >= R`` (-)."""
    h = height_m if height_m > M.R else M.R
    a = M.R / (4.0 * h)
    return a * a


@kernel
def rotor_effect(
    M, i: int, v_AP_B: Vec3, om: float, s: float, F: Vec3, Mi: Vec3, Q: float, p_z: float
):
    """Rotor ``i``'s loads of (26)-(33) with the effect scalings and additive rotor drag.

    Returns (F_B, M_B, Q) in the form of :func:`sim.annular.rotor.rotor_loads_B`.
    """
    fx = M.fx
    vx, vy, vz = v_AP_B
    W = abs(om) * M.R
    vh = math.sqrt(vx * vx + vy * vy)
    if vh > 1e-12:
        ix, iy = vx / vh, vy / vh
    else:
        ix, iy = 1.0, 0.0
    k = M.k_rot
    sgn = 1.0 if om >= 0.0 else -1.0
    M_R = k * M.cRmu * vh * W * M.R * sgn * s
    M_P = k * (M.cPmu * vh * W + M.cPlcmu * (-vz) * vh) * M.R
    T = F[2] * (1.0 + fx[FX_THRUST]) * (1.0 + fx[FX_GROUND] * ground_gain(M, p_z))
    kd = fx[FX_ROTOR_DRAG] * abs(om)
    tx = 0.0
    if fx[FX_TILT] != 0.0 and i == int(fx[FX_TILT + 1]):
        tx = T * math.sin(fx[FX_TILT])
        T = T * math.cos(fx[FX_TILT])
    Fo = (
        F[0] * (1.0 + fx[FX_HFORCE]) + kd * vx + tx,
        F[1] * (1.0 + fx[FX_HFORCE]) + kd * vy,
        T,
    )
    dR = fx[FX_ROLL] * M_R
    dP = fx[FX_PITCH] * M_P
    Mo = (Mi[0] + dR * ix - dP * iy, Mi[1] + dR * iy + dP * ix, Mi[2])
    return Fo, Mo, Q * (1.0 + fx[FX_TORQUE])


@kernel
def wing_effect(M, v_AB_B: Vec3, Fw: Vec3, Mw: Vec3, eta):
    """Wing loads with lift/drag scaled, the pitching-moment slope shifted, (13)-(22), and
    lift at the lagged angle ``alpha_e`` (``aero_hysteresis``)."""
    fx = M.fx
    vx, vy, vz = v_AB_B
    V = math.sqrt(vx * vx + vy * vy + vz * vz)
    if V < 1e-9:
        return Fw, Mw
    alpha, i_A, j_A, k_A = air_axes(v_AB_B, V)
    qS = 0.5 * M.rho * V * V * M.S
    dD = fx[FX_DRAG] * drag_coeff(M, alpha) * qS
    dL = fx[FX_LIFT] * lift_coeff(M, alpha) * qS
    if fx[FX_HYST] > 0.0 and has_states(M, eta):
        dL += (lift_coeff(M, eta[N_ETA_NOISE + M.rotor_pos.shape[0]]) - lift_coeff(M, alpha)) * qS
    dM = fx[FX_CP] * math.sin(alpha) * qS * M.chord
    F = (
        Fw[0] + dD * i_A[0] + dL * k_A[0],
        Fw[1] + dD * i_A[1] + dL * k_A[1],
        Fw[2] + dD * i_A[2] + dL * k_A[2],
    )
    Mo = (Mw[0] + dM * j_A[0], Mw[1] + dM * j_A[1], Mw[2] + dM * j_A[2])
    return F, Mo


@kernel
def body_effect(M, v_AB_B: Vec3, F_aero_B: Vec3):
    """Body drag force and the moment of the aerodynamic force about an offset c.o.m."""
    fx = M.fx
    vx, vy, vz = v_AB_B
    V = math.sqrt(vx * vx + vy * vy + vz * vz)
    kb = 0.5 * M.rho * fx[FX_BODY_DRAG] * V
    Fb = (kb * vx, kb * vy, kb * vz)
    F = (F_aero_B[0] + Fb[0], F_aero_B[1] + Fb[1], F_aero_B[2] + Fb[2])
    r = (fx[FX_COM], fx[FX_COM + 1], fx[FX_COM + 2])
    Mc = cross_t(F, r)  # forces act at points -r from the true c.o.m.: (p - r) x F
    return Fb, Mc
