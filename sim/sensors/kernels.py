"""Compiled sensor sampling: IMU, barometer, magnetometer, GPS (with latency), ESC speed.

Called once per control period with the true state at the end of the period and at its
start. The IMU reports the *average* over the period (what an integrating MEMS sensor
with a decimation filter delivers): the specific force ``R^T (v1 - v0) / T + R^T g e_z``
and the rotation rate ``log(q0^-1 q1) / T``, plus bias and white noise. Noise comes from
pre-drawn standard normals (one row per control step, drawn by the caller from a seeded
Generator); biases start from per-flight draws and random-walk.

Measurement vector layout (``MEAS_*``) is shared with the estimator and the recording.
"""

from __future__ import annotations

from sim.grid import TIME_TOL_S
from sim.jit import kernel
from sim.rotations import quat_conj_t, quat_mul_t, quat_rotate_inv_t, quat_to_rotvec_t
from sim.sensors.params import (
    S_ACC_BRW,
    S_ACC_RANGE,
    S_ACC_SD,
    S_BARO_BRW,
    S_BARO_SD,
    S_ENABLED,
    S_ESC_FRAC,
    S_ESC_SD,
    S_EVERY_BARO,
    S_EVERY_GPS,
    S_EVERY_MAG,
    S_GPS_LAT_STEPS,
    S_GPS_SD_H,
    S_GPS_SD_V,
    S_GPS_SD_VEL,
    S_GYRO_BRW,
    S_GYRO_RANGE,
    S_GYRO_SD,
    S_MAG_SD,
    S_MAG_W,
)

MEAS_GYRO = 0  # 0:3 rad/s, body
MEAS_ACC = 3  # 3:6 m/s^2, body specific force
MEAS_BARO = 6  # altitude, m
MEAS_MAG = 7  # 7:10 uT, body
MEAS_GPS_P = 10  # 10:13 m, W
MEAS_GPS_V = 13  # 13:16 m/s, W
MEAS_NEW_BARO = 16
MEAS_NEW_MAG = 17
MEAS_NEW_GPS = 18
MEAS_GPS_EPOCH = 19  # control step of the GPS measurement epoch
MEAS_IMU_OK = 20
MEAS_ESC = 21  # 21:21+n rad/s
N_MEAS_BASE = 21

# persistent sensor state layout
SS_BG = 0  # 0:3 gyro bias
SS_BA = 3  # 3:6 accel bias
SS_BBARO = 6
SS_LAST = 7  # 7:7+N_MEAS_BASE+n last outputs (for frozen faults)
HIST = 128  # ring buffer of true (p, v) for the GPS latency, control steps


def sensor_state_size(n_rotors: int) -> int:
    return SS_LAST + N_MEAS_BASE + n_rotors


def meas_size(n_rotors: int) -> int:
    return N_MEAS_BASE + n_rotors


@kernel
def active_fault(faults, sensor: int, t: float):
    """(kind, magnitude) of the active fault of ``sensor`` at ``t``; kind -1 if none.

    ``faults`` is the table of :func:`sim.sensors.params.pack_sensors`. A fault is active
    for ``start_s <= t < end_s`` with both edges moved down by :data:`sim.grid.TIME_TOL_S`:
    a control step ``t = k dt`` on an edge up to rounding is on the edge's later side (a
    fault from 20 s covers the step at 20 s and ends before the step at its end), whatever
    the last bit of ``k dt`` or of ``start_s + duration_s``.
    """
    for j in range(faults.shape[0]):
        if int(faults[j, 0]) == sensor and (
            faults[j, 2] - TIME_TOL_S <= t < faults[j, 3] - TIME_TOL_S
        ):
            return int(faults[j, 1]), faults[j, 4]
    return -1, 0.0


@kernel
def _clip(v: float, lim: float) -> float:
    return max(-lim, min(lim, v))


@kernel
def sample_sensors(S, faults, ss, hist, x0, x1, k: int, t: float, dt: float, z, meas) -> None:
    """Write the sensor outputs of control step ``k`` into ``meas``.

    ``x0``, ``x1``: true states at the start and end of the period; ``z``: this step's
    standard normals (layout: gyro 3, acc 3, baro 1, mag 3, gps 6, bias walks 7, esc n);
    ``hist`` (HIST, 6): ring buffer of true (p, v), updated here.
    """
    n = meas.shape[0] - N_MEAS_BASE
    q0 = (x0[6], x0[7], x0[8], x0[9])
    q1 = (x1[6], x1[7], x1[8], x1[9])
    # bias random walks
    for c in range(3):
        ss[SS_BG + c] += S[S_GYRO_BRW] * z[16 + c]
        ss[SS_BA + c] += S[S_ACC_BRW] * z[19 + c]
    ss[SS_BBARO] += S[S_BARO_BRW] * z[22]
    # truth history for the GPS latency
    h = k % hist.shape[0]
    for c in range(3):
        hist[h, c] = x1[c]
        hist[h, 3 + c] = x1[3 + c]
    meas[MEAS_NEW_BARO] = 0.0
    meas[MEAS_NEW_MAG] = 0.0
    meas[MEAS_NEW_GPS] = 0.0
    meas[MEAS_IMU_OK] = 1.0
    # --- IMU: period averages
    rv = quat_to_rotvec_t(quat_mul_t(quat_conj_t(q0), q1))
    dv = ((x1[3] - x0[3]) / dt, (x1[4] - x0[4]) / dt, (x1[5] - x0[5]) / dt + 9.81)
    # mid-period attitude for the specific force
    qm = quat_mul_t(q0, (1.0, 0.25 * rv[0], 0.25 * rv[1], 0.25 * rv[2]))
    f_B = quat_rotate_inv_t(qm, dv)
    for c in range(3):
        g = rv[c] / dt + ss[SS_BG + c] + S[S_GYRO_SD] * z[c]
        a = f_B[c] + ss[SS_BA + c] + S[S_ACC_SD] * z[3 + c]
        meas[MEAS_GYRO + c] = _clip(g, S[S_GYRO_RANGE])
        meas[MEAS_ACC + c] = _clip(a, S[S_ACC_RANGE])
    for sid, base in ((0, MEAS_GYRO), (1, MEAS_ACC)):
        kind, mag = active_fault(faults, sid, t)
        if S[S_ENABLED + sid] == 0.0 or kind == 0 or kind == 1:
            for c in range(3):
                meas[base + c] = ss[SS_LAST + base + c]
            if S[S_ENABLED + sid] == 0.0 or kind == 0:
                meas[MEAS_IMU_OK] = 0.0
        elif kind == 2:
            for c in range(3):
                meas[base + c] += mag
    # --- barometer (altitude)
    if k % int(S[S_EVERY_BARO]) == 0:
        kind, mag = active_fault(faults, 2, t)
        if S[S_ENABLED + 2] != 0.0 and kind != 0:
            if kind == 1:
                meas[MEAS_BARO] = ss[SS_LAST + MEAS_BARO]
            else:
                meas[MEAS_BARO] = x1[2] + ss[SS_BBARO] + S[S_BARO_SD] * z[6]
                if kind == 2:
                    meas[MEAS_BARO] += mag
            meas[MEAS_NEW_BARO] = 1.0
    # --- magnetometer
    if k % int(S[S_EVERY_MAG]) == 0:
        kind, mag = active_fault(faults, 3, t)
        if S[S_ENABLED + 3] != 0.0 and kind != 0:
            m_B = quat_rotate_inv_t(q1, (S[S_MAG_W], S[S_MAG_W + 1], S[S_MAG_W + 2]))
            for c in range(3):
                if kind == 1:
                    meas[MEAS_MAG + c] = ss[SS_LAST + MEAS_MAG + c]
                else:
                    meas[MEAS_MAG + c] = m_B[c] + S[S_MAG_SD] * z[7 + c]
                    if kind == 2:
                        meas[MEAS_MAG + c] += mag
            meas[MEAS_NEW_MAG] = 1.0
    # --- GPS: the solution of epoch k - latency arrives now
    lat = int(S[S_GPS_LAT_STEPS])
    if k % int(S[S_EVERY_GPS]) == 0 and k - lat >= 0 and lat < hist.shape[0]:
        kind, mag = active_fault(faults, 4, t)
        if S[S_ENABLED + 4] != 0.0 and kind != 0:
            he = (k - lat) % hist.shape[0]
            sd = (S[S_GPS_SD_H], S[S_GPS_SD_H], S[S_GPS_SD_V])
            for c in range(3):
                if kind == 1:
                    meas[MEAS_GPS_P + c] = ss[SS_LAST + MEAS_GPS_P + c]
                    meas[MEAS_GPS_V + c] = ss[SS_LAST + MEAS_GPS_V + c]
                else:
                    meas[MEAS_GPS_P + c] = hist[he, c] + sd[c] * z[10 + c]
                    meas[MEAS_GPS_V + c] = hist[he, 3 + c] + S[S_GPS_SD_VEL] * z[13 + c]
                    if kind == 2:
                        meas[MEAS_GPS_P + c] += mag
            meas[MEAS_NEW_GPS] = 1.0
            meas[MEAS_GPS_EPOCH] = k - lat
    # --- ESC rotor speeds
    kind, mag = active_fault(faults, 5, t)
    for i in range(n):
        om = x1[13 + i]
        if S[S_ENABLED + 5] == 0.0 or kind == 0 or kind == 1:
            meas[MEAS_ESC + i] = ss[SS_LAST + MEAS_ESC + i]
        else:
            meas[MEAS_ESC + i] = om + (S[S_ESC_FRAC] * abs(om) + S[S_ESC_SD]) * z[23 + i]
            if kind == 2:
                meas[MEAS_ESC + i] += mag
    for j in range(meas.shape[0]):
        ss[SS_LAST + j] = meas[j]
