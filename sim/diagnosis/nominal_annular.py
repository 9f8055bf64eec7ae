"""Nominal loads of the annular-wing model for recorded states and inputs.

For each sample: air velocity in B from the recorded velocity, attitude and wind (1), the
wing loads (11)-(16), (19)-(22) with the compiled coefficient maps of
:mod:`sim.annular.wing`, and every rotor's loads (26)-(33) with
:func:`sim.annular.rotor.rotor_loads_B` at its hub velocity ``v_A/B - w x p_i`` and the
recorded rotor speed, split into the components of :mod:`sim.diagnosis.components`.
The aeroelastic noise (17) is not modelled (it is noise to the diagnosis).
"""

from __future__ import annotations

import math

import numpy as np

from sim.annular.rotor import rotor_loads_B
from sim.annular.wing import air_axes, drag_coeff, lift_coeff, lift_slope
from sim.diagnosis.components import NC
from sim.effects.kernel import SLIP_BLEND_MPS, ground_gain
from sim.jit import kernel
from sim.rotations import cross_t, quat_rotate_inv_t


@kernel
def annular_components(M, v_W, q_WB, w_B, omega, wind_W, height_m, out) -> None:
    """Fill ``out`` (N, NC, 6) with the load components (N, N m, body frame B)."""
    N = v_W.shape[0]
    n = omega.shape[1]
    A_disc = n * math.pi * M.R * M.R
    for k in range(N):
        for c in range(NC):
            for j in range(6):
                out[k, c, j] = 0.0
        q = (q_WB[k, 0], q_WB[k, 1], q_WB[k, 2], q_WB[k, 3])
        v_AB_B = quat_rotate_inv_t(
            q, (wind_W[k, 0] - v_W[k, 0], wind_W[k, 1] - v_W[k, 1], wind_W[k, 2] - v_W[k, 2])
        )
        w = (w_B[k, 0], w_B[k, 1], w_B[k, 2])
        vx, vy, vz = v_AB_B
        V = math.sqrt(vx * vx + vy * vy + vz * vz)
        CD = 0.0
        CL = 0.0
        i_A = (0.0, 0.0, 0.0)
        k_A = (0.0, 0.0, 0.0)
        if V > 1e-9:
            alpha, i_A, j_A, k_A = air_axes(v_AB_B, V)
            qS = 0.5 * M.rho * V * V * M.S
            CD = drag_coeff(M, alpha)
            CL = lift_coeff(M, alpha)
            FD = CD * qS
            FL = CL * qS
            Mu = math.sin(alpha) * qS * M.chord
            sl = lift_slope(M, alpha) * qS
            for j in range(3):
                out[k, 0, j] = FD * i_A[j]
                out[k, 1, j] = FL * k_A[j]
                out[k, 2, 3 + j] = Mu * j_A[j]
                out[k, 11, j] = sl * k_A[j]
            kb = 0.5 * M.rho * V
            out[k, 10, 0] = kb * vx
            out[k, 10, 1] = kb * vy
            out[k, 10, 2] = kb * vz
        T_sum = 0.0
        gg = ground_gain(M, height_m[k])
        for i in range(n):
            r = (M.rotor_pos[i, 0], M.rotor_pos[i, 1], M.rotor_pos[i, 2])
            wxr = cross_t(w, r)
            v_AP = (vx - wxr[0], vy - wxr[1], vz - wxr[2])
            om = omega[k, i]
            s = M.spin[i]
            F, _Mi, T, Q = rotor_loads_B(M, v_AP, om, s)
            T_sum += T
            sgn = 1.0 if om >= 0.0 else -1.0
            # thrust
            Ft = (0.0, 0.0, T)
            mt = cross_t(r, Ft)
            # H force
            Fh = (F[0], F[1], 0.0)
            mh = cross_t(r, Fh)
            # rolling / pitching moments: recompute the split of (31), (32)
            W = abs(om) * M.R
            vh = math.sqrt(v_AP[0] * v_AP[0] + v_AP[1] * v_AP[1])
            if vh > 1e-12:
                ix, iy = v_AP[0] / vh, v_AP[1] / vh
            else:
                ix, iy = 1.0, 0.0
            MR = M.k_rot * M.cRmu * vh * W * M.R * sgn * s
            MPv = M.k_rot * (M.cPmu * vh * W + M.cPlcmu * (-v_AP[2]) * vh) * M.R
            Frd = (abs(om) * v_AP[0], abs(om) * v_AP[1], 0.0)
            mrd = cross_t(r, Frd)
            Fg = (0.0, 0.0, T * gg)
            mg = cross_t(r, Fg)
            for j in range(3):
                out[k, 3, j] += Ft[j]
                out[k, 3, 3 + j] += mt[j]
                out[k, 4, j] += Fh[j]
                out[k, 4, 3 + j] += mh[j]
                out[k, 8, j] += Frd[j]
                out[k, 8, 3 + j] += mrd[j]
                out[k, 9, j] += Fg[j]
                out[k, 9, 3 + j] += mg[j]
            out[k, 5, 3] += MR * ix
            out[k, 5, 4] += MR * iy
            out[k, 6, 3] += -MPv * iy
            out[k, 6, 4] += MPv * ix
            out[k, 7, 5] += -s * sgn * Q
        if V > 1e-9:
            qs = T_sum / A_disc * M.S * V * V / (V * V + SLIP_BLEND_MPS**2)
            for j in range(3):
                out[k, 12, j] = qs * (CD * i_A[j] + CL * k_A[j])


def compute_components(M, v_W, q_WB, w_B, omega, wind_W, height_m) -> np.ndarray:
    """(N, NC, 6) components for recorded arrays (see :func:`annular_components`)."""
    out = np.empty((v_W.shape[0], NC, 6))
    annular_components(
        M,
        np.ascontiguousarray(v_W, dtype=np.float64),
        np.ascontiguousarray(q_WB, dtype=np.float64),
        np.ascontiguousarray(w_B, dtype=np.float64),
        np.ascontiguousarray(omega, dtype=np.float64),
        np.ascontiguousarray(wind_W, dtype=np.float64),
        np.ascontiguousarray(height_m, dtype=np.float64),
        out,
    )
    return out
