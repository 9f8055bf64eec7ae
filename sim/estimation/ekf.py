"""Error-state (multiplicative) extended Kalman filter, seed 000 Section 3.1.

Nominal state ``xe``: position p (W), velocity v (W), attitude q_WB, gyro bias b_g,
accelerometer bias b_a (both in B), barometer bias b_baro. Error state (16): dp, dv,
dtheta (body-frame rotation vector, ``q = q^ ⊗ exp(dtheta)``), db_g, db_a, db_baro.

- Prediction at the IMU rate (the 500 Hz control rate): strapdown mechanisation with the
  bias-corrected IMU, error dynamics ``dv' = -R [f]x dtheta - R db_a``,
  ``dtheta' = -[w]x dtheta - db_g``, ``dp' = dv``, biases random walks; ``P <- F P F^T + Q``
  with ``F = I + A dt``.
- Updates, each as sequential scalar updates (diagonal measurement noise): GPS position and
  velocity, barometric altitude (with its bias), three-axis magnetometer.
- GPS latency: as the paper does, the innovation is formed against the estimate captured at
  the measurement epoch (a ring buffer of past estimates), ``y = z - h(x^(t_epoch))``, and
  the correction is applied to the current estimate.
- Attitude reset (ref. [74] of seed 000, Gill, Mueller & D'Andrea; Mueller, Hehn &
  D'Andrea 2017): after moving the attitude error ``delta`` into the reference quaternion
  the covariance is re-expressed in the new reference frame, ``P <- T P T^T`` with the
  attitude block ``T = exp(-[delta/2]x)`` (the rotation whose first-order form is the
  ``I - [delta/2]x`` of the covariance-correction step).

Tuning is the sensor suite's own noise (consistent by construction); ``E`` holds the
variances (layout ``E_*``).
"""

from __future__ import annotations

import math

import numpy as np

from sim.jit import kernel
from sim.rotations import quat_from_rotvec_t, quat_mul_t, quat_normalize_t, quat_rotate_t

NE = 16  # error-state dimension
NXE = 17  # nominal-state length: p 3, v 3, q 4, bg 3, ba 3, bbaro 1
XE_P, XE_V, XE_Q, XE_BG, XE_BA, XE_BBARO = 0, 3, 6, 10, 13, 16
D_P, D_V, D_TH, D_BG, D_BA, D_BBARO = 0, 3, 6, 9, 12, 15

# tuning layout
E_Q_TH = 0  # per-step variance of the attitude error from gyro noise
E_Q_V = 1  # per-step variance of the velocity error from accel noise
E_Q_BG = 2
E_Q_BA = 3
E_Q_BBARO = 4
E_R_GPS_H = 5
E_R_GPS_V = 6
E_R_GPS_VEL = 7
E_R_BARO = 8
E_R_MAG = 9
E_MAG_W = 10  # 10:13
E_GATE = 13  # innovation gate (sigma), <= 0 to disable
N_E = 14

HIST_E = 128  # ring buffer of past estimates (p, v) for the GPS latency


@kernel
def _rotmat(q):
    w, x, y, z = q
    R = np.empty((3, 3))
    R[0, 0] = w * w + x * x - y * y - z * z
    R[0, 1] = 2 * (x * y - w * z)
    R[0, 2] = 2 * (x * z + w * y)
    R[1, 0] = 2 * (x * y + w * z)
    R[1, 1] = w * w - x * x + y * y - z * z
    R[1, 2] = 2 * (y * z - w * x)
    R[2, 0] = 2 * (x * z - w * y)
    R[2, 1] = 2 * (y * z + w * x)
    R[2, 2] = w * w - x * x - y * y + z * z
    return R


@kernel
def ekf_predict(E, xe, P, gyro, acc, dt: float, F, tmp) -> None:
    """Propagate nominal state and covariance over ``dt`` with the IMU sample."""
    q = (xe[XE_Q], xe[XE_Q + 1], xe[XE_Q + 2], xe[XE_Q + 3])
    w = (gyro[0] - xe[XE_BG], gyro[1] - xe[XE_BG + 1], gyro[2] - xe[XE_BG + 2])
    f = (acc[0] - xe[XE_BA], acc[1] - xe[XE_BA + 1], acc[2] - xe[XE_BA + 2])
    R = _rotmat(q)
    # the IMU reports period averages: rotate the specific force at mid-period attitude
    q_mid = quat_mul_t(q, quat_from_rotvec_t((0.5 * w[0] * dt, 0.5 * w[1] * dt, 0.5 * w[2] * dt)))
    a_W = quat_rotate_t(q_mid, f)
    a = (a_W[0], a_W[1], a_W[2] - 9.81)
    for c in range(3):
        xe[XE_P + c] += xe[XE_V + c] * dt + 0.5 * a[c] * dt * dt
        xe[XE_V + c] += a[c] * dt
    qn = quat_normalize_t(quat_mul_t(q, quat_from_rotvec_t((w[0] * dt, w[1] * dt, w[2] * dt))))
    for c in range(4):
        xe[XE_Q + c] = qn[c]
    # F = I + A dt
    for i in range(NE):
        for j in range(NE):
            F[i, j] = 0.0
        F[i, i] = 1.0
    for c in range(3):
        F[D_P + c, D_V + c] = dt
    # dv' = -R [f]x dth - R dba
    fx = np.array([[0.0, -f[2], f[1]], [f[2], 0.0, -f[0]], [-f[1], f[0], 0.0]])
    RF = R @ fx
    for i in range(3):
        for j in range(3):
            F[D_V + i, D_TH + j] = -RF[i, j] * dt
            F[D_V + i, D_BA + j] = -R[i, j] * dt
    # dth' = -[w]x dth - dbg
    F[D_TH + 0, D_TH + 1] += w[2] * dt
    F[D_TH + 0, D_TH + 2] += -w[1] * dt
    F[D_TH + 1, D_TH + 0] += -w[2] * dt
    F[D_TH + 1, D_TH + 2] += w[0] * dt
    F[D_TH + 2, D_TH + 0] += w[1] * dt
    F[D_TH + 2, D_TH + 1] += -w[0] * dt
    for c in range(3):
        F[D_TH + c, D_BG + c] = -dt
    # P = F P F^T + Q
    np.dot(F, P, tmp)
    np.dot(tmp, F.T, P)
    for c in range(3):
        P[D_TH + c, D_TH + c] += E[E_Q_TH]
        P[D_V + c, D_V + c] += E[E_Q_V]
        P[D_BG + c, D_BG + c] += E[E_Q_BG]
        P[D_BA + c, D_BA + c] += E[E_Q_BA]
    P[D_BBARO, D_BBARO] += E[E_Q_BBARO]


@kernel
def scalar_update(P, dx, H, y: float, r: float, gate: float, Ph) -> float:
    """One scalar Kalman update of the error state ``dx`` with row ``H``; returns the
    normalised innovation squared (or -1 if the gate rejected it)."""
    n = P.shape[0]
    # innovation corrected for the error already estimated in this update sweep
    yc = y
    for i in range(n):
        yc -= H[i] * dx[i]
    for i in range(n):
        s = 0.0
        for j in range(n):
            s += P[i, j] * H[j]
        Ph[i] = s
    S = r
    for i in range(n):
        S += H[i] * Ph[i]
    nis = yc * yc / S
    if gate > 0.0 and nis > gate * gate:
        return -1.0
    for i in range(n):
        dx[i] += Ph[i] * yc / S
    for i in range(n):
        for j in range(n):
            P[i, j] -= Ph[i] * Ph[j] / S
    return nis


@kernel
def inject_and_reset(xe, P, dx) -> None:
    """Move the error state into the nominal state and reset it (ref. [74])."""
    for c in range(3):
        xe[XE_P + c] += dx[D_P + c]
        xe[XE_V + c] += dx[D_V + c]
        xe[XE_BG + c] += dx[D_BG + c]
        xe[XE_BA + c] += dx[D_BA + c]
    xe[XE_BBARO] += dx[D_BBARO]
    q = (xe[XE_Q], xe[XE_Q + 1], xe[XE_Q + 2], xe[XE_Q + 3])
    d = (dx[D_TH], dx[D_TH + 1], dx[D_TH + 2])
    qn = quat_normalize_t(quat_mul_t(q, quat_from_rotvec_t(d)))
    for c in range(4):
        xe[XE_Q + c] = qn[c]
    # covariance reset: T = blockdiag(I, I, exp(-[d/2]x), I, I, 1)
    Tq = quat_from_rotvec_t((-0.5 * d[0], -0.5 * d[1], -0.5 * d[2]))
    Tm = _rotmat(Tq)
    n = P.shape[0]
    # rows
    tmp = np.empty((3, n))
    for i in range(3):
        for j in range(n):
            s = 0.0
            for m in range(3):
                s += Tm[i, m] * P[D_TH + m, j]
            tmp[i, j] = s
    for i in range(3):
        for j in range(n):
            P[D_TH + i, j] = tmp[i, j]
    # columns
    tmp2 = np.empty((n, 3))
    for i in range(n):
        for j in range(3):
            s = 0.0
            for m in range(3):
                s += P[i, D_TH + m] * Tm[j, m]
            tmp2[i, j] = s
    for i in range(n):
        for j in range(3):
            P[i, D_TH + j] = tmp2[i, j]
    for i in range(n):
        dx[i] = 0.0


@kernel
def ekf_update(E, xe, P, meas, hist, k: int, dx, H, Ph, nis_out) -> None:
    """All measurement updates available at control step ``k`` (see module docstring).

    ``meas`` uses the layout of :mod:`sim.sensors.kernels`; ``hist`` (HIST_E, 6) holds past
    estimates (p, v) and is written here after the updates. ``nis_out`` receives the NIS of
    the GPS (0), baro (1) and mag (2) updates made now (-1 when none).
    """
    n = P.shape[0]
    nis_out[0] = -1.0
    nis_out[1] = -1.0
    nis_out[2] = -1.0
    any_update = False
    gate = E[E_GATE]
    # GPS (innovation against the estimate at the epoch)
    if meas[18] != 0.0:  # MEAS_NEW_GPS
        ke = int(meas[19])
        if k - ke < hist.shape[0]:
            he = ke % hist.shape[0]
            if ke == k:  # no latency: the current estimate (hist holds posteriors up to k-1)
                for c in range(3):
                    hist[he, c] = xe[XE_P + c]
                    hist[he, 3 + c] = xe[XE_V + c]
            tot = 0.0
            for c in range(6):
                for j in range(n):
                    H[j] = 0.0
                H[c] = 1.0  # dp (0:3), dv (3:6)
                if c < 3:
                    r = E[E_R_GPS_H] if c < 2 else E[E_R_GPS_V]
                    y = meas[10 + c] - hist[he, c]
                else:
                    r = E[E_R_GPS_VEL]
                    y = meas[13 + c - 3] - hist[he, c]
                v = scalar_update(P, dx, H, y, r, gate, Ph)
                if v >= 0.0:
                    tot += v
            nis_out[0] = tot
            any_update = True
    # barometer: z = p_z + b_baro
    if meas[16] != 0.0:
        for j in range(n):
            H[j] = 0.0
        H[D_P + 2] = 1.0
        H[D_BBARO] = 1.0
        y = meas[6] - (xe[XE_P + 2] + xe[XE_BBARO])
        nis_out[1] = scalar_update(P, dx, H, y, E[E_R_BARO], gate, Ph)
        any_update = True
    # magnetometer: z = R^T m_W; H_theta = [R^T m_W]x
    if meas[17] != 0.0:
        q = (xe[XE_Q], xe[XE_Q + 1], xe[XE_Q + 2], xe[XE_Q + 3])
        R = _rotmat(q)
        mB = np.empty(3)
        for i in range(3):
            mB[i] = R[0, i] * E[E_MAG_W] + R[1, i] * E[E_MAG_W + 1] + R[2, i] * E[E_MAG_W + 2]
        sk = np.array([[0.0, -mB[2], mB[1]], [mB[2], 0.0, -mB[0]], [-mB[1], mB[0], 0.0]])
        tot = 0.0
        for c in range(3):
            for j in range(n):
                H[j] = 0.0
            for j in range(3):
                H[D_TH + j] = sk[c, j]
            y = meas[7 + c] - mB[c]
            v = scalar_update(P, dx, H, y, E[E_R_MAG], gate, Ph)
            if v >= 0.0:
                tot += v
        nis_out[2] = tot
        any_update = True
    if any_update:
        inject_and_reset(xe, P, dx)
    # symmetrise
    for i in range(n):
        for j in range(i + 1, n):
            s = 0.5 * (P[i, j] + P[j, i])
            P[i, j] = s
            P[j, i] = s
    h = k % hist.shape[0]
    for c in range(3):
        hist[h, c] = xe[XE_P + c]
        hist[h, 3 + c] = xe[XE_V + c]


@kernel
def nav_nees(xe, P, x_true) -> float:
    """NEES of the 9 navigation error states (p, v, attitude) against the truth."""
    e = np.empty(9)
    for c in range(3):
        e[c] = x_true[c] - xe[XE_P + c]
        e[3 + c] = x_true[3 + c] - xe[XE_V + c]
    q_hat = (xe[XE_Q], -xe[XE_Q + 1], -xe[XE_Q + 2], -xe[XE_Q + 3])
    dq = quat_mul_t(q_hat, (x_true[6], x_true[7], x_true[8], x_true[9]))
    if dq[0] < 0.0:
        dq = (-dq[0], -dq[1], -dq[2], -dq[3])
    s = math.sqrt(dq[1] ** 2 + dq[2] ** 2 + dq[3] ** 2)
    ang = 2.0 * math.atan2(s, dq[0])
    k = ang / s if s > 1e-12 else 2.0
    for c in range(3):
        e[6 + c] = k * dq[1 + c]
    P9 = P[:9, :9].copy()
    sol = np.linalg.solve(P9, e)
    return float(np.dot(e, sol))
