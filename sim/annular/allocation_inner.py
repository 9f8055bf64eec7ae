"""Inner control allocation, seed 000 Section 3.6, eqs. (49)-(68) and Algorithm 1.

Find rotor speeds Omega such that the rotor thrusts (28) and torques give the commanded
body torque and collective thrust at the commanded flight condition (49), with the
approximations F_PH = M_PR = M_PP = 0 (50)-(51). Per rotor, thrust is
``k_T0 W^2 + k_Tlc W + k_Tlc2 + k_Tmu2`` in Omega (55)-(58) and drag torque
``k_tau0 W^2 + k_taulc W + const`` (59)-(60), so (49) becomes (52):
``C Omega^2 + D Omega = [tau - M_W; T - n (k_Tlc2 + k_Tmu2)]``.

Sign note: (52) as printed adds ``[M_W; n (k_Tlc2 + k_Tmu2)]`` on the right; deriving it
from (49) gives a subtraction (the wing moment and the constant thrust terms are already
provided, the rotors supply the rest). We implement the derived form. The constant
torque terms cancel between the counter-rotating pairs and drop out of the tau_z row.

``C = K0 G`` and ``D = Klc G`` with G the rotor geometry (rows tau_x, tau_y, tau_z, T)
and K0, Klc diagonal, so ``C^-1 D = G^-1 diag(k_lc / k_0) G``. Algorithm 1 iterates the
fixed point (63) ``Omega <- sqrt(C^-1 (b - D Omega))``, a contraction when (68)
``max(|c_PT,lc/c_PT,0|, |c_PQ,lc/c_PQ,0|) max lambda_c / 2 < 1``, i.e. lambda_c < 0.688
with Table 3. The hover allocation (61) is the same with D = 0 and no inflow terms.

Saturation (not treated in the paper): when the squared speeds leave
[Omega_min^2, Omega_max^2], all of them are first shifted by one common amount (which
changes only the collective thrust, the fourth row of (52)) so that the body torques are
kept, then clamped. Torque has priority over thrust, as in PX4's mixer; the square root's
argument is never negative, so saturation never yields NaN.
"""

from __future__ import annotations

import math

from sim.annular.wing import wing_loads_B
from sim.jit import kernel
from sim.rotations import Quat, Vec3, quat_rotate_inv_t

ALLOC_ALGORITHM1 = 0
ALLOC_HOVER = 1


@kernel
def inflow_coefficients(M, speed_mps: float, alpha_rad: float):
    """(55)-(60): k_T0, k_Tlc, k_Tlc2 + k_Tmu2, k_tau0, k_taulc."""
    R = M.R
    k = M.k_rot
    Vc = speed_mps * math.cos(alpha_rad)
    Vs = speed_mps * math.sin(alpha_rad)
    kT0 = M.cT0 * k * R * R
    kTlc = M.cTlc * k * R * Vc
    kTconst = M.cTlc2 * k * Vc * Vc + M.cTmu2 * k * Vs * Vs
    kt0 = M.cQ0 * k * R * R * R
    ktlc = M.cQlc * k * R * R * Vc
    return kT0, kTlc, kTconst, kt0, ktlc


@kernel
def desaturate(arg, lo: float, hi: float) -> None:
    """Shift squared speeds ``arg`` by one common amount into [lo, hi] if their spread
    allows (torque kept, thrust given up), then clamp. In place."""
    n = arg.shape[0]
    a_min = arg[0]
    a_max = arg[0]
    for i in range(1, n):
        a_min = min(a_min, arg[i])
        a_max = max(a_max, arg[i])
    shift = 0.0
    if a_max > hi:
        shift = hi - a_max
        if a_min + shift < lo:  # cannot keep every torque: split the violation evenly
            shift = 0.5 * ((hi - a_max) + (lo - a_min))
    elif a_min < lo:
        shift = lo - a_min
        if a_max + shift > hi:
            shift = 0.5 * ((hi - a_max) + (lo - a_min))
    for i in range(n):
        arg[i] = min(max(arg[i] + shift, lo), hi)


@kernel
def _apply_ginv(M, b0: float, b1: float, b2: float, b3: float, out) -> None:
    n = M.G_inv.shape[0]
    for i in range(n):
        out[i] = M.G_inv[i, 0] * b0 + M.G_inv[i, 1] * b1 + M.G_inv[i, 2] * b2 + M.G_inv[i, 3] * b3


@kernel
def inner_allocation(
    M,
    tau_cmd: Vec3,
    T_cmd: float,
    v_ref_W: Vec3,
    q_cmd: Quat,
    mode: int,
    iters: int,
    tol: float,
    omega,
    scratch,
) -> int:
    """Solve (52) for the rotor speeds, in place in ``omega`` (warm start on entry).

    Parameters
    ----------
    tau_cmd : commanded body torque (N m) of (48).  T_cmd : collective thrust (N).
    v_ref_W : reference velocity (m/s).  q_cmd : commanded attitude q_WB.
    mode : ALLOC_ALGORITHM1 or ALLOC_HOVER (61).
    omega : (n,) rotor speeds (rad/s): the initial guess Omega^(0) on entry, the
        solution on return.  scratch : (3, n) work array.

    Returns
    -------
    Number of fixed-point iterations performed.
    """
    n = omega.shape[0]
    v_air_B = quat_rotate_inv_t(q_cmd, (-v_ref_W[0], -v_ref_W[1], -v_ref_W[2]))
    V = math.sqrt(v_air_B[0] ** 2 + v_air_B[1] ** 2 + v_air_B[2] ** 2)
    alpha = math.acos(max(-1.0, min(1.0, -v_air_B[2] / V))) if V > 1e-9 else 0.0
    kT0, kTlc, kTc, kt0, ktlc = inflow_coefficients(M, V, alpha)
    om2_lo = M.om_min * M.om_min
    om2_hi = M.om_max * M.om_max
    hover = scratch[0]
    if mode == ALLOC_HOVER or V < 1e-9:
        # (61): Omega_H^2 = C^-1 [tau; T]
        _apply_ginv(M, tau_cmd[0] / kT0, tau_cmd[1] / kT0, tau_cmd[2] / kt0, T_cmd / kT0, hover)
        desaturate(hover, om2_lo, om2_hi)
        for i in range(n):
            omega[i] = math.sqrt(hover[i])
        return 0
    _Fw, Mw, _a_w, _V_w = wing_loads_B(M, v_air_B, 0.0, 0.0, 0.0)  # mean wing moment
    b0 = (tau_cmd[0] - Mw[0]) / kT0
    b1 = (tau_cmd[1] - Mw[1]) / kT0
    b2 = (tau_cmd[2] - Mw[2]) / kt0
    b3 = (T_cmd - n * kTc) / kT0
    base = scratch[0]
    _apply_ginv(M, b0, b1, b2, b3, base)  # C^-1 b
    rT = kTlc / kT0
    rt = ktlc / kt0
    GO = scratch[1]
    corr = scratch[2]
    it = 0
    while it < iters:
        it += 1
        # C^-1 D Omega = G^-1 diag(rT, rT, rt, rT) G Omega
        g0 = 0.0
        g1 = 0.0
        g2 = 0.0
        g3 = 0.0
        for i in range(n):
            g0 += M.rotor_pos[i, 1] * omega[i]
            g1 += -M.rotor_pos[i, 0] * omega[i]
            g2 += -M.spin[i] * omega[i]
            g3 += omega[i]
        _apply_ginv(M, rT * g0, rT * g1, rt * g2, rT * g3, corr)
        for i in range(n):
            GO[i] = base[i] - corr[i]  # argument of the square root in (63)
        desaturate(GO, om2_lo, om2_hi)
        dmax = 0.0
        for i in range(n):
            new = math.sqrt(GO[i])  # (63)
            d = abs(new - omega[i])
            if d > dmax:
                dmax = d
            omega[i] = new
        if dmax < tol:
            break
    return it
