"""Motor speed control, seed 000 Section 3.7, eq. (69).

``u = k_p (Omega_cmd - Omega^) + k_i int(Omega_cmd - Omega^) + u_ff``. Two corrections to
(69) as printed, both needed for the model (9) it controls:

- the printed feedback term ``(Omega^ - Omega_cmd)`` with positive gains would be
  positive feedback; we use ``Omega_cmd - Omega^``;
- the feedforward is the steady-state inverse of (9): ``K_m Omega_cmd`` (back-EMF, not in
  the printed equation, without it the integrator would carry almost the whole voltage)
  plus the printed ``(R_m / K_m) M_PQ``.

The voltage is limited to [0, V_batt] and to the band that keeps the winding current within
the ESC's rating, ``|u - K_m Omega^| <= i_max R_m`` (a SN20A, Table 1); the integrator stops
when the output saturates in the direction of the error (conditional integration), so there
is no wind-up.
"""

from __future__ import annotations

from sim.annular.rotor import rotor_loads_B
from sim.jit import kernel
from sim.rotations import Vec3


@kernel
def motor_control(M, G, omega_cmd, omega_hat, v_air_B: Vec3, integ, u_out, dt: float) -> int:
    """Write voltages into ``u_out``; update integrators ``integ``. Returns #saturated."""
    n = omega_cmd.shape[0]
    n_sat = 0
    for i in range(n):
        _F, _Mm, _T, Q = rotor_loads_B(M, v_air_B, omega_cmd[i], M.spin[i])
        e = omega_cmd[i] - omega_hat[i]
        u_ff = M.K_m * omega_cmd[i] + (M.R_m / M.K_m) * Q
        u = u_ff + G.k_p_om * e + G.k_i_om * integ[i]
        u_hi = min(M.V_batt, M.K_m * omega_hat[i] + M.i_max * M.R_m)
        u_lo = max(0.0, M.K_m * omega_hat[i] - M.i_max * M.R_m)
        if u_lo > u_hi:
            u_lo = u_hi
        if u > u_hi:
            u = u_hi
            n_sat += 1
            if e < 0.0:
                integ[i] += e * dt
        elif u < u_lo:
            u = u_lo
            n_sat += 1
            if e > 0.0:
                integ[i] += e * dt
        else:
            integ[i] += e * dt
        u_out[i] = u
    return n_sat
