"""Compiled closed loop of the delta wing: 500 Hz controller + 1 kHz RK4 physics.

Controller (per control step k, reading row k of the precomputed reference ``ref``):

1. feedforward inputs ``u_ff`` (flatness, Sec. 3.3/3.4, or the unified longitudinal map);
2. optional outer position loop (missions only): ``a = k_p e_p + k_d e_v`` (NED, limited to
   0.5 g) tilts the reference attitude by body-axis increments: pitch ``-a_z^B / n_theta``
   (``n_theta`` the normal-acceleration sensitivity of the reference point), and the
   lateral ``a_y^B / g`` as roll (forward flight) or yaw about z_B (hover), blended by the
   scheduled weight ``s`` (1 in hover, 0 in forward flight);
3. four PIDs with the real derivative (5.9) on the errors ``(c_pos x_B^T e_p + c_va e_va,
   body-axis attitude error)``, through the scheduled SVD decoupler ``K_raw`` (Sec. 5.1);
4. actuator limits: elevon deflection and rate, propeller command range, and a floor
   under each propeller command at ``R_TFLOOR`` times its feedforward (the twin's mission
   plans on the hover branch, :func:`sim.delta.mission.twin_feedback`: the feedback may not
   take away the slipstream the elevons need, PX4's ``MPC_THR_MIN`` idea; 0 elsewhere),
   raised to :data:`PROP_FLOOR_SATURATED_OF_FF` times the feedforward in a step whose
   elevon demand reaches the deflection limit (attitude first, as PX4's mixer gives the
   attitude priority over the collective: a wing too high after a flare keeps the
   slipstream its saturated elevons act in);
5. weathervane on the measured air (rows with ``R_WV > 0``, the hover-mode line of
   :mod:`sim.delta.line_hover`): the reference attitude is turned about its nose axis x_B
   by ``d`` (controller memory), ``R_ref <- R_ref R_x(d)``; the thrust axis and so the
   translational feedforward of the hover flatness (3.60)-(3.62) are unchanged, only the
   wing's heading moves (in hover the nose is vertical: the phi of (3.52)). With the air
   the vehicle meets ``a = w_hat - v`` (the wind estimate minus the velocity) in the turned
   reference axes, the span y_B and normal z_B components ``a_y, a_z`` give the angle off
   edge-on ``e = atan(a_z / a_y)`` (the nearer of the two edge-on headings; turning by
   ``e`` makes ``a_z = 0``; a turn under way keeps its direction near the fold,
   :data:`WV_HYSTERESIS_RAD`), and the rate of ``d`` follows
   ``clip(R_WV w_q e, +-WV_RATE_RADPS)`` (a first-order follower of gain ``R_WV`` 1/s,
   weighted by the dynamic pressure of the air across the nose,
   ``w_q = min(1, |a|^2 / WV_FULL_AIR_MPS^2)``) with at most :data:`WV_ACCEL_RADPS2` of
   angular acceleration; the target rate is 0 where ``R_WV = 0`` or the air across the
   nose is below :data:`WV_MIN_AIR_MPS` (``d`` then comes to rest and is held). The delta
   session has no wind observer yet: ``w_hat`` is the wind at the vehicle through a
   first-order lag of :data:`WV_TAU_S` (slower than the 0.3 s convergence time constant of
   the annular wing's force-residual observer, :mod:`sim.annular.wind_observer`), an
   idealised measurement: no noise, no model error.

Physics: RK4 on (2.63)-(2.66) with the wind of :func:`sim.wind.kernel.wind_at`, ground
contact springs at the trailing-edge feet, MRP shadow switch after every step (2.73).
"""

from __future__ import annotations

import math

import numpy as np

from sim.delta.attitude import expm9, matmul9, rot_log_body
from sim.delta.model import Model, derivative, loads, mrp_dcm
from sim.delta.mrp import switch_if_needed
from sim.jit import kernel
from sim.wind.kernel import wind_at

# reference row layout
R_P = 0
R_V = 3
R_RBO = 6
R_W = 15
R_UFF = 18
R_VA = 22
R_CPOS = 23
R_CVA = 24
R_KPO = 25
R_KDO = 26
R_INVN = 27
R_BLEND = 28
R_KRAW = 29
R_KP = 45
R_KI = 49
R_KD = 53
R_TL = 57
R_FB = 58
R_PHASE = 59
R_WV = 60
R_TFLOOR = 61
N_REF = 62

PROP_FLOOR_SATURATED_OF_FF = 1.0
"""Propeller floor (times the feedforward) in a control step whose elevon demand reaches the
deflection limit, on rows with a floor (``R_TFLOOR > 0``; item 4). Measured on
``missions/turbine_inspection.json`` in ``turbine-kaimal`` (10 seeds, the twin's plan): the
two crashes left with the 0.8 floor alone (seeds 5, 6: the flare's top 3.5 m too high, the
thrust loop at the floor, the elevons saturated, then the turn edge-on) both land
(docs/turbine-inspection.md)."""

# record row layout
C_T = 0
C_X = 1
C_U = 13
C_UFF = 17
C_E = 21
C_WIND = 25
C_VA = 28
C_ALPHA = 29
C_VI = 30
C_TOUCH = 31
C_SF = 32
C_RCMD = 35
N_REC = 44

# controller memory
M_I = 0
M_D = 4
M_EP = 8
M_UP = 12
M_INIT = 16
M_WV = 17
M_WVR = 18
M_WHAT = 19
N_MEM = 22

FL_CRASHED = 0
FL_CRASH_T = 1
FL_CRASH_CODE = 2
FL_MAX_IMPACT = 3
FL_PREV_TOUCH = 4
N_FLAGS = 5

IMPACT_LIMIT_MPS = 2.5
TILTED_CONTACT_RAD = math.radians(45.0)
DIVERGED_M = 50.0
INT_LIMIT = 0.5
OUTER_ACC_LIMIT_G = 0.5
DELTA_ATT_LIMIT_RAD = 0.35
WV_RATE_RADPS = 0.3
"""Largest rate of the weathervane's roll about the nose, rad/s (below the turbine's
planned 0.5 rad/s edge-on turns: the weathervane has no rate feedforward)."""
WV_ACCEL_RADPS2 = 0.5
"""Largest angular acceleration of the weathervane, rad/s^2 (the re-plan's phi stop,
:data:`sim.delta.replan.PHI_ACCEL_RADPS2`: a step in the commanded rate saturated both
elevons through the attitude PID's derivative and diverged, light seed 1 at 95.5 s)."""
WV_TAU_S = 0.5
"""Time constant of the wind estimate the weathervane reads, s (module docstring, 5)."""
WV_MIN_AIR_MPS = 0.3
"""Air slower than this across the nose (span and normal plane) brings the weathervane's
rate to zero, m/s (:data:`sim.delta.turbine.EDGE_MIN_AIR_MPS`)."""
WV_HYSTERESIS_RAD = math.pi / 4
"""A turn under way keeps its direction while the other edge-on heading is less than this
farther (rad): air straight on the belly has both at +-pi/2, and choosing by the sign of a
vanishing span component flipped the turn every few steps (no progress, crash)."""
WV_FULL_AIR_MPS = 2.0
"""Air speed across the nose from which the weathervane has its full gain, m/s; below it
the gain falls with the dynamic pressure, ``(|a| / WV_FULL_AIR_MPS)^2`` (the face load it
avoids grows with it, and the direction of slow air is mostly turbulence)."""


@kernel
def contact_loads(M: Model, x, feet):
    """Ground springs (NED ground at D = 0) at the feet (body FRD points, m).

    Returns the force in I, the torque in B and the number of touching feet.
    """
    R = mrp_dcm(x[6], x[7], x[8])
    FI0, FI1, FI2 = 0.0, 0.0, 0.0
    tx, ty, tz = 0.0, 0.0, 0.0
    n = 0
    w0, w1, w2 = x[9], x[10], x[11]
    for i in range(feet.shape[0]):
        r0, r1, r2 = feet[i, 0], feet[i, 1], feet[i, 2]
        # position in I: p + R^T r
        pD = x[2] + R[2] * r0 + R[5] * r1 + R[8] * r2
        if pD <= 0.0:
            continue
        n += 1
        # velocity of the point in B: v + w x r, then in I
        vb0 = x[3] + w1 * r2 - w2 * r1
        vb1 = x[4] + w2 * r0 - w0 * r2
        vb2 = x[5] + w0 * r1 - w1 * r0
        vN = R[0] * vb0 + R[3] * vb1 + R[6] * vb2
        vE = R[1] * vb0 + R[4] * vb1 + R[7] * vb2
        vD = R[2] * vb0 + R[5] * vb1 + R[8] * vb2
        N = M.k_c * pD + M.c_c * vD
        if N < 0.0:
            N = 0.0
        vh = math.sqrt(vN * vN + vE * vE)
        mu = 0.8 * N / max(vh, 0.05)
        f0, f1, f2 = -mu * vN, -mu * vE, -N
        FI0 += f0
        FI1 += f1
        FI2 += f2
        fb0 = R[0] * f0 + R[1] * f1 + R[2] * f2
        fb1 = R[3] * f0 + R[4] * f1 + R[5] * f2
        fb2 = R[6] * f0 + R[7] * f1 + R[8] * f2
        tx += r1 * fb2 - r2 * fb1
        ty += r2 * fb0 - r0 * fb2
        tz += r0 * fb1 - r1 * fb0
    return (FI0, FI1, FI2), (tx, ty, tz), n


@kernel
def rk4_step(M: Model, x, u, wind_I, feet, h: float, work) -> None:
    """One RK4 step of the model with ground contact; MRP shadow switch afterwards."""
    nx = x.shape[0]
    k1, k2, k3, k4, xt = work[0], work[1], work[2], work[3], work[4]
    F, T, _n = contact_loads(M, x, feet)
    derivative(M, x, u, wind_I, F, T, k1)
    for i in range(nx):
        xt[i] = x[i] + 0.5 * h * k1[i]
    F, T, _n = contact_loads(M, xt, feet)
    derivative(M, xt, u, wind_I, F, T, k2)
    for i in range(nx):
        xt[i] = x[i] + 0.5 * h * k2[i]
    F, T, _n = contact_loads(M, xt, feet)
    derivative(M, xt, u, wind_I, F, T, k3)
    for i in range(nx):
        xt[i] = x[i] + h * k3[i]
    F, T, _n = contact_loads(M, xt, feet)
    derivative(M, xt, u, wind_I, F, T, k4)
    for i in range(nx):
        x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
    switch_if_needed(x)


@kernel
def weathervane(Rr, gain: float, cs, v_N, wind_N, dt: float):
    """Item 5 of the module docstring: update the wind estimate, the roll about the nose
    ``d`` and its rate in ``cs``; returns the reference attitude turned by the ``d`` before
    this step, ``Rr R_x(d)``."""
    k = dt / (WV_TAU_S + dt)
    for i in range(3):
        cs[M_WHAT + i] += k * (wind_N[i] - cs[M_WHAT + i])
    d = cs[M_WV]
    rate = cs[M_WVR]
    if gain <= 0.0 and d == 0.0 and rate == 0.0:
        return Rr
    Rt = matmul9(Rr, expm9(d, 0.0, 0.0))
    target = 0.0
    if gain > 0.0:
        a0 = cs[M_WHAT] - v_N[0]
        a1 = cs[M_WHAT + 1] - v_N[1]
        a2 = cs[M_WHAT + 2] - v_N[2]
        ay = Rt[1] * a0 + Rt[4] * a1 + Rt[7] * a2
        az = Rt[2] * a0 + Rt[5] * a1 + Rt[8] * a2
        a_sq = ay * ay + az * az
        if a_sq > WV_MIN_AIR_MPS * WV_MIN_AIR_MPS:
            err = math.atan2(az, ay)
            if err > 0.5 * math.pi:
                err -= math.pi
            elif err <= -0.5 * math.pi:
                err += math.pi
            # air near the belly normal: keep turning the way the turn already goes
            other = err - math.pi if err > 0.0 else err + math.pi
            if rate * err < 0.0 and abs(other) < abs(err) + WV_HYSTERESIS_RAD:
                err = other
            w_q = min(1.0, a_sq / (WV_FULL_AIR_MPS * WV_FULL_AIR_MPS))
            target = max(-WV_RATE_RADPS, min(WV_RATE_RADPS, gain * w_q * err))
    step = WV_ACCEL_RADPS2 * dt
    rate += max(-step, min(step, target - rate))
    cs[M_WVR] = rate
    cs[M_WV] = d + rate * dt
    return Rt


@kernel
def control_step(M: Model, x, r, dt: float, cs, u, e, Rc, v0, wind_N) -> None:
    """Controller of the module docstring; writes u (4), errors e (4), R_cmd (9) and the
    four PID outputs v0 (4, scratch). ``wind_N``: the wind at the vehicle (NED, m/s), read
    only through the weathervane's lagged estimate (item 5)."""
    R = mrp_dcm(x[6], x[7], x[8])  # R_o^b
    R_bo = (R[0], R[3], R[6], R[1], R[4], R[7], R[2], R[5], R[8])
    vI0 = R[0] * x[3] + R[3] * x[4] + R[6] * x[5]
    vI1 = R[1] * x[3] + R[4] * x[4] + R[7] * x[5]
    vI2 = R[2] * x[3] + R[5] * x[4] + R[8] * x[5]
    ep0, ep1, ep2 = r[R_P] - x[0], r[R_P + 1] - x[1], r[R_P + 2] - x[2]
    ev0, ev1, ev2 = r[R_V] - vI0, r[R_V + 1] - vI1, r[R_V + 2] - vI2
    Rr = (r[R_RBO], r[R_RBO + 1], r[R_RBO + 2], r[R_RBO + 3], r[R_RBO + 4], r[R_RBO + 5],
          r[R_RBO + 6], r[R_RBO + 7], r[R_RBO + 8])  # fmt: skip
    if cs[M_INIT] == 0.0:
        cs[M_WV] = 0.0
        cs[M_WVR] = 0.0
        for i in range(3):
            cs[M_WHAT + i] = wind_N[i]
    Rr = weathervane(Rr, r[R_WV], cs, (vI0, vI1, vI2), wind_N, dt)
    d0, d1, d2 = 0.0, 0.0, 0.0
    if r[R_KPO] > 0.0:
        a0 = r[R_KPO] * ep0 + r[R_KDO] * ev0
        a1 = r[R_KPO] * ep1 + r[R_KDO] * ev1
        a2 = r[R_KPO] * ep2 + r[R_KDO] * ev2
        an = math.sqrt(a0 * a0 + a1 * a1 + a2 * a2)
        amax = OUTER_ACC_LIMIT_G * M.g
        if an > amax:
            a0, a1, a2 = a0 * amax / an, a1 * amax / an, a2 * amax / an
        # in the reference body axes
        ab1 = Rr[1] * a0 + Rr[4] * a1 + Rr[7] * a2
        ab2 = Rr[2] * a0 + Rr[5] * a1 + Rr[8] * a2
        s = r[R_BLEND]
        d1 = -ab2 * r[R_INVN]
        d0 = (1.0 - s) * ab1 / M.g
        d2 = s * ab1 / M.g
        d0 = max(-DELTA_ATT_LIMIT_RAD, min(DELTA_ATT_LIMIT_RAD, d0))
        d1 = max(-DELTA_ATT_LIMIT_RAD, min(DELTA_ATT_LIMIT_RAD, d1))
        d2 = max(-DELTA_ATT_LIMIT_RAD, min(DELTA_ATT_LIMIT_RAD, d2))
    Rcmd = matmul9(Rr, expm9(d0, d1, d2))
    for i in range(9):
        Rc[i] = Rcmd[i]
    att = rot_log_body(R_bo, Rcmd)
    va = math.sqrt(x[3] * x[3] + x[4] * x[4] + x[5] * x[5])
    e[0] = r[R_CPOS] * (R[0] * ep0 + R[1] * ep1 + R[2] * ep2) + r[R_CVA] * (r[R_VA] - va)
    e[1], e[2], e[3] = att[0], att[1], att[2]
    if cs[M_INIT] == 0.0:
        for i in range(4):
            cs[M_EP + i] = e[i]
            cs[M_I + i] = 0.0
            cs[M_D + i] = 0.0
            cs[M_UP + i] = r[R_UFF + i]
        cs[M_INIT] = 1.0
    fb = r[R_FB] > 0.0
    TL = r[R_TL]
    for i in range(4):
        if fb:
            cs[M_I + i] += r[R_KI + i] * e[i] * dt
            cs[M_I + i] = max(-INT_LIMIT, min(INT_LIMIT, cs[M_I + i]))
            cs[M_D + i] = (TL * cs[M_D + i] + r[R_KD + i] * (e[i] - cs[M_EP + i])) / (TL + dt)
            v0[i] = r[R_KP + i] * e[i] + cs[M_I + i] + cs[M_D + i]
        else:
            v0[i] = 0.0
        cs[M_EP + i] = e[i]
    for i in range(4):
        acc = r[R_UFF + i]
        if fb:
            for j in range(4):
                acc += r[R_KRAW + 4 * i + j] * v0[j]
        u[i] = acc
    sat = False
    for i in range(2):
        if abs(u[i]) >= M.de_max:
            sat = True
        lo = cs[M_UP + i] - M.de_rate * dt
        hi = cs[M_UP + i] + M.de_rate * dt
        u[i] = max(-M.de_max, min(M.de_max, max(lo, min(hi, u[i]))))
    ffl = r[R_TFLOOR]
    if sat and ffl > 0.0:
        ffl = max(ffl, PROP_FLOOR_SATURATED_OF_FF)
    for i in range(2, 4):  # the propeller floor (item 4) holds back the feedback only
        floor = ffl * r[R_UFF + i]
        u[i] = max(M.w_min, min(M.w_max, max(u[i], floor)))
    for i in range(4):
        cs[M_UP + i] = u[i]


@kernel
def run_segment(M: Model, x, cs, ref, feet, k0: int, k1: int, substeps: int, dt: float,
                wind_mean, wind_seq, u, rec, rec_every: int, flags,
                ref_k0: int = 0) -> int:  # fmt: skip
    """Advance control steps k0..k1-1 in place; returns the next step index.

    Row ``k - ref_k0`` of ``ref`` is the reference of step ``k`` (``ref_k0 > 0``: a
    re-planned remainder that starts at step ``ref_k0``, :mod:`sim.delta.replan`). Steps
    past the last row hold it (and steps before ``ref_k0`` the first): the kernel never
    reads outside ``ref``, whatever ``k1`` the caller passes. Every use of the reference in
    a step (control, recorded feedforward, the divergence check) reads that one row."""
    nx = x.shape[0]
    h = dt / substeps
    work = np.empty((5, nx))
    e = np.empty(4)
    Rc = np.empty(9)
    v0 = np.empty(4)
    windN = (0.0, 0.0, 0.0)
    last = ref.shape[0] - 1
    for k in range(k0, k1):
        r = ref[max(0, min(last, k - ref_k0))]
        wv, _wr = wind_at(wind_mean, wind_seq, k * substeps, -x[2])
        windN = (wv[1], wv[0], -wv[2])
        control_step(M, x, r, dt, cs, u, e, Rc, v0, windN)
        ut = (u[0], u[1], u[2], u[3])
        t = k * dt
        _F, _T, n_touch = contact_loads(M, x, feet)
        if k % rec_every == 0:
            row = k // rec_every
            if row < rec.shape[0]:
                R = mrp_dcm(x[6], x[7], x[8])
                wb0 = R[0] * windN[0] + R[1] * windN[1] + R[2] * windN[2]
                wb1 = R[3] * windN[0] + R[4] * windN[1] + R[5] * windN[2]
                wb2 = R[6] * windN[0] + R[7] * windN[1] + R[8] * windN[2]
                F, _tau, aux = loads(M, R, (x[3] - wb0, x[4] - wb1, x[5] - wb2),
                                     (x[9], x[10], x[11]), ut)  # fmt: skip
                rec[row, C_T] = t
                for i in range(nx):
                    rec[row, C_X + i] = x[i]
                for i in range(4):
                    rec[row, C_U + i] = u[i]
                    rec[row, C_UFF + i] = r[R_UFF + i]
                    rec[row, C_E + i] = e[i]
                for i in range(3):
                    rec[row, C_WIND + i] = windN[i]
                rec[row, C_VA] = aux[0]
                rec[row, C_ALPHA] = aux[1]
                rec[row, C_VI] = aux[3]
                rec[row, C_TOUCH] = n_touch
                mg = M.m * M.g
                Fc, _Tc, _nc = contact_loads(M, x, feet)
                fcb0 = R[0] * Fc[0] + R[1] * Fc[1] + R[2] * Fc[2]
                fcb1 = R[3] * Fc[0] + R[4] * Fc[1] + R[5] * Fc[2]
                fcb2 = R[6] * Fc[0] + R[7] * Fc[1] + R[8] * Fc[2]
                rec[row, C_SF] = (F[0] - R[2] * mg + fcb0) / M.m
                rec[row, C_SF + 1] = (F[1] - R[5] * mg + fcb1) / M.m
                rec[row, C_SF + 2] = (F[2] - R[8] * mg + fcb2) / M.m
                for i in range(9):
                    rec[row, C_RCMD + i] = Rc[i]
        for s in range(substeps):
            j = k * substeps + s
            wv, _wr = wind_at(wind_mean, wind_seq, j, -x[2])
            windN = (wv[1], wv[0], -wv[2])
            rk4_step(M, x, ut, windN, feet, h, work)
        t = (k + 1) * dt
        _F, _T, n_touch = contact_loads(M, x, feet)
        finite = True
        for i in range(nx):
            if not math.isfinite(x[i]):
                finite = False
        if not finite:
            flags[FL_CRASHED] = 1.0
            flags[FL_CRASH_T] = t
            flags[FL_CRASH_CODE] = 1.0
            return k + 1
        if n_touch > 0 and flags[FL_PREV_TOUCH] == 0.0:
            R = mrp_dcm(x[6], x[7], x[8])
            vD = R[2] * x[3] + R[5] * x[4] + R[8] * x[5]
            vN = R[0] * x[3] + R[3] * x[4] + R[6] * x[5]
            vE = R[1] * x[3] + R[4] * x[4] + R[7] * x[5]
            sp = math.sqrt(vN * vN + vE * vE + vD * vD)
            if sp > flags[FL_MAX_IMPACT]:
                flags[FL_MAX_IMPACT] = sp
            if sp > IMPACT_LIMIT_MPS:
                flags[FL_CRASHED] = 1.0
                flags[FL_CRASH_T] = t
                flags[FL_CRASH_CODE] = 2.0
                return k + 1
        flags[FL_PREV_TOUCH] = 1.0 if n_touch > 0 else 0.0
        if n_touch > 0:
            R = mrp_dcm(x[6], x[7], x[8])
            # nose axis x_B in I is (R[0], R[1], R[2]); up is -D
            if math.acos(max(-1.0, min(1.0, -R[2]))) > TILTED_CONTACT_RAD:
                flags[FL_CRASHED] = 1.0
                flags[FL_CRASH_T] = t
                flags[FL_CRASH_CODE] = 3.0
                return k + 1
        dxp = x[0] - r[R_P]
        dyp = x[1] - r[R_P + 1]
        dzp = x[2] - r[R_P + 2]
        if dxp * dxp + dyp * dyp + dzp * dzp > DIVERGED_M * DIVERGED_M:
            flags[FL_CRASHED] = 1.0
            flags[FL_CRASH_T] = t
            flags[FL_CRASH_CODE] = 4.0
            return k + 1
    return k1
