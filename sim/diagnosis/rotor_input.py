"""Rotor speeds the nominal twin model predicts from logged commands, not measured speeds.

A log without rotor-speed telemetry carries what the flight controller asked for: a
speed command (``rotor_cmd_radps_<i>``) or a duty (``rotor_cmd_<i>``, the voltage fraction
``u / V_0`` of the ESC). The nominal model turns it into the speed its own motor would run at:

- **speed command**: the speed loop of seed 000 (69) as :mod:`sim.annular.motor` runs it
  (feedforward ``K_m Omega_cmd + R_m Q / K_m``, PI on ``Omega_cmd - Omega``, voltage limited
  to [0, V_batt] and the ESC current band) at the control rate, driving the motor (9)
  ``J_P Omega' = K_m (u - K_m Omega) / R_m - Q``;
- **duty**: the motor (9) driven by ``u = d V_0``.

The drag torque ``Q`` is the map (33) at the recorded air velocity along and across the
thrust axis (the hub's rotation-induced velocity is neglected here). Commands are linearly
interpolated between log samples; the motor is integrated with RK2 at 1 ms. With these the
nominal model has the same command-to-speed lag as the twin, so a ``motor_lag`` finding is
lag beyond the model's own.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from sim.jit import kernel

MOTOR_STEP_S = 1e-3
CONTROL_STEP_S = 2e-3  # the 500 Hz controller of seed 000 Sec. 4


@kernel
def _q(M, om: float, vz: float, vh: float) -> float:
    W = abs(om) * M.R
    lc = -vz
    return M.k_rot * (M.cQ0 * W * W + M.cQlc * lc * W + M.cQlc2 * lc * lc + M.cQmu2 * vh * vh) * M.R


@kernel
def _om_dot(M, om: float, u: float, vz: float, vh: float) -> float:
    return (M.K_m * (u - M.K_m * om) / M.R_m - _q(M, om, vz, vh)) / M.J_P


@kernel
def _steady_speed(M, u: float, vz: float, vh: float) -> float:
    """Speed at which voltage ``u`` holds the rotor (Newton on (9) with Omega' = 0)."""
    om = max(u / M.K_m, 0.0)
    for _ in range(30):
        f = _om_dot(M, om, u, vz, vh)
        h = 1e-3 * max(om, 1.0)
        d = (_om_dot(M, om + h, u, vz, vh) - f) / h
        if d == 0.0:
            break
        step = f / d
        om -= step
        if abs(step) < 1e-9:
            break
    return max(om, 0.0)


@kernel
def speed_from_duty(M, duty, v_air_B, dt_s: float, out) -> None:
    """Nominal rotor speeds (rad/s) for duties ``duty`` (N, n), see module docstring."""
    N, n = duty.shape
    sub = max(1, int(round(dt_s / MOTOR_STEP_S)))  # noqa: RUF046 (numba typing)
    h = dt_s / sub
    for i in range(n):
        vz0 = v_air_B[0, 2]
        vh0 = math.sqrt(v_air_B[0, 0] ** 2 + v_air_B[0, 1] ** 2)
        om = _steady_speed(M, duty[0, i] * M.V_batt, vz0, vh0)
        out[0, i] = om
        for k in range(N - 1):
            vz = v_air_B[k, 2]
            vh = math.sqrt(v_air_B[k, 0] ** 2 + v_air_B[k, 1] ** 2)
            for s in range(sub):
                f0 = s / sub
                f1 = (s + 0.5) / sub
                u0 = (duty[k, i] + f0 * (duty[k + 1, i] - duty[k, i])) * M.V_batt
                u1 = (duty[k, i] + f1 * (duty[k + 1, i] - duty[k, i])) * M.V_batt
                k1 = _om_dot(M, om, u0, vz, vh)
                om_mid = om + 0.5 * h * k1
                om += h * _om_dot(M, om_mid, u1, vz, vh)
            out[k + 1, i] = om


@kernel
def speed_from_command(M, k_p: float, k_i: float, cmd, v_air_B, dt_s: float, out) -> None:
    """Nominal rotor speeds (rad/s) for speed commands ``cmd`` (N, n) through the speed
    loop (69) and the motor (9), see module docstring."""
    N, n = cmd.shape
    n_ctrl = max(1, int(round(dt_s / CONTROL_STEP_S)))  # noqa: RUF046
    dtc = dt_s / n_ctrl
    sub = max(1, int(round(dtc / MOTOR_STEP_S)))  # noqa: RUF046
    h = dtc / sub
    for i in range(n):
        om = cmd[0, i]  # start on the command with an empty integrator
        integ = 0.0
        out[0, i] = om
        for k in range(N - 1):
            vz = v_air_B[k, 2]
            vh = math.sqrt(v_air_B[k, 0] ** 2 + v_air_B[k, 1] ** 2)
            for c in range(n_ctrl):
                oc = cmd[k, i] + (c / n_ctrl) * (cmd[k + 1, i] - cmd[k, i])
                e = oc - om
                u = M.K_m * oc + (M.R_m / M.K_m) * _q(M, oc, vz, vh) + k_p * e + k_i * integ
                u_hi = min(M.V_batt, M.K_m * om + M.i_max * M.R_m)
                u_lo = max(0.0, M.K_m * om - M.i_max * M.R_m)
                if u_lo > u_hi:
                    u_lo = u_hi
                if u > u_hi:
                    u = u_hi
                    if e < 0.0:
                        integ += e * dtc
                elif u < u_lo:
                    u = u_lo
                    if e > 0.0:
                        integ += e * dtc
                else:
                    integ += e * dtc
                for _s in range(sub):
                    k1 = _om_dot(M, om, u, vz, vh)
                    om_mid = om + 0.5 * h * k1
                    om += h * _om_dot(M, om_mid, u, vz, vh)
            out[k + 1, i] = om


def nominal_speeds(
    M,
    k_p: float,
    k_i: float,
    x: NDArray[np.float64],
    group: str,
    v_air_B: NDArray[np.float64],
    dt_s: float,
) -> NDArray[np.float64]:
    """(N, n) rotor speeds for the logged group ``group`` (``rotor_radps`` passes through)."""
    x = np.ascontiguousarray(x, dtype=np.float64)
    if group == "rotor_radps":
        return x
    out = np.empty_like(x)
    va = np.ascontiguousarray(v_air_B, dtype=np.float64)
    if group == "rotor_cmd_radps":
        speed_from_command(M, k_p, k_i, x, va, dt_s, out)
    elif group == "rotor_cmd":
        speed_from_duty(M, x, va, dt_s, out)
    else:
        raise ValueError(f"field 'rotor group': value {group!r} is not a rotor input group")
    return out
