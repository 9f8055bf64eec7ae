"""The estimator as the closed loop runs it: sensors -> EKF -> the controller's estimate.

:class:`EstimatorArrays` bundles everything the compiled loop needs (sensor parameters,
faults, pre-drawn normals, EKF state/covariance, scratch) so the loop's signature stays
small; :func:`make_estimator` builds it from a sensor suite and seeded Generators.
The controller receives ``xhat`` in the state layout of the dynamics: EKF position,
velocity and attitude, the gyro reading minus the estimated bias as body rate (the paper
reads the angular velocity directly from the IMU, Sec. 3.1), and the ESC rotor speeds.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from sim.estimation.ekf import (
    HIST_E,
    NE,
    NXE,
    XE_BA,
    XE_BBARO,
    XE_BG,
    XE_P,
    XE_Q,
    XE_V,
    ekf_predict,
    ekf_update,
    nav_nees,
)
from sim.estimation.setup import ekf_tuning, initial_covariance, initial_estimate
from sim.jit import kernel
from sim.sensors.kernels import (
    HIST,
    MEAS_ACC,
    MEAS_ESC,
    MEAS_GYRO,
    MEAS_IMU_OK,
    SS_BA,
    SS_BG,
    meas_size,
    sample_sensors,
    sensor_state_size,
)
from sim.sensors.params import N_NORMALS_BASE, SensorSuite, pack_sensors


class EstimatorArrays(NamedTuple):
    on: bool
    S: np.ndarray
    faults: np.ndarray
    ss: np.ndarray
    shist: np.ndarray
    z: np.ndarray  # (n_ctrl, N_NORMALS_BASE + n) standard normals
    E: np.ndarray
    xe: np.ndarray
    P: np.ndarray
    ehist: np.ndarray
    meas: np.ndarray
    xhat: np.ndarray
    x_prev: np.ndarray
    F: np.ndarray
    tmp: np.ndarray
    dx: np.ndarray
    H: np.ndarray
    Ph: np.ndarray
    nis: np.ndarray
    rec: np.ndarray  # (n_rec, est_record_width)


def est_record_layout(n_rotors: int) -> list[tuple[str, int]]:
    """(group, width) of the estimator part of a record row."""
    n = n_rotors
    return [
        ("est_p_W_m", 3), ("est_v_W_mps", 3), ("est_q_WB", 4), ("est_gyro_bias_radps", 3),
        ("est_acc_bias_mps2", 3), ("est_baro_bias_m", 1), ("est_p_std_m", 3),
        ("est_v_std_mps", 3), ("est_att_std_rad", 3), ("est_gyro_bias_std_radps", 3),
        ("nees_nav", 1), ("nis_gps", 1), ("nis_baro", 1), ("nis_mag", 1),
        ("imu_gyro_radps", 3), ("imu_acc_mps2", 3), ("baro_alt_m", 1), ("mag_B_uT", 3),
        ("gps_p_W_m", 3), ("gps_v_W_mps", 3), ("baro_new", 1), ("mag_new", 1), ("gps_new", 1),
        ("gps_epoch_step", 1), ("imu_ok", 1), ("esc_radps", n),
    ]  # fmt: skip


def est_record_width(n_rotors: int) -> int:
    return sum(w for _, w in est_record_layout(n_rotors))


def disabled_estimator(n_rotors: int, nx: int) -> EstimatorArrays:
    """Placeholder arrays for flights on the true state (``on`` is False)."""
    z1 = np.zeros(1)
    return EstimatorArrays(
        False, z1, np.zeros((1, 5)), z1, np.zeros((1, 6)), np.zeros((1, 1)), z1, z1,
        np.zeros((1, 1)), np.zeros((1, 6)), z1, np.zeros(nx), np.zeros(nx), np.zeros((1, 1)),
        np.zeros((1, 1)), z1, z1, z1, np.zeros(3), np.zeros((1, 1)),
    )  # fmt: skip


def make_estimator(
    suite: SensorSuite,
    n_rotors: int,
    x0: np.ndarray,
    n_ctrl: int,
    n_rec: int,
    control_rate_hz: float,
    rng_sensors: np.random.Generator,
    rng_init: np.random.Generator,
) -> EstimatorArrays:
    """Sensors + EKF for one flight. ``rng_sensors`` draws every sensor noise sample and the
    per-flight biases; ``rng_init`` the initial estimation error."""
    S, faults = pack_sensors(suite, control_rate_hz)
    ss = np.zeros(sensor_state_size(n_rotors))
    ss[SS_BG : SS_BG + 3] = suite.gyro_bias_sigma_radps * rng_sensors.standard_normal(3)
    ss[SS_BA : SS_BA + 3] = suite.accel_bias_sigma_mps2 * rng_sensors.standard_normal(3)
    z = rng_sensors.standard_normal((n_ctrl, N_NORMALS_BASE + n_rotors))
    P = initial_covariance(suite)
    xe = initial_estimate(x0, P, rng_init)
    ehist = np.zeros((HIST_E, 6))
    ehist[:, 0:3] = xe[XE_P : XE_P + 3]
    shist = np.zeros((HIST, 6))
    shist[:, 0:3] = x0[0:3]
    return EstimatorArrays(
        on=True, S=S, faults=faults, ss=ss, shist=shist, z=z,
        E=ekf_tuning(suite, control_rate_hz), xe=xe, P=P, ehist=ehist,
        meas=np.zeros(meas_size(n_rotors)), xhat=np.array(x0, dtype=np.float64),
        x_prev=np.array(x0, dtype=np.float64), F=np.zeros((NE, NE)), tmp=np.zeros((NE, NE)),
        dx=np.zeros(NE), H=np.zeros(NE), Ph=np.zeros(NE), nis=np.zeros(3),
        rec=np.full((n_rec, est_record_width(n_rotors)), np.nan),
    )  # fmt: skip


@kernel
def estimator_step(est, x, k: int, t: float, dt: float) -> None:
    """Sample the sensors over the last control period, run the EKF, build ``est.xhat``."""
    sample_sensors(
        est.S, est.faults, est.ss, est.shist, est.x_prev, x, k, t, dt, est.z[k], est.meas
    )
    m = est.meas
    gyro = m[MEAS_GYRO : MEAS_GYRO + 3]
    acc = m[MEAS_ACC : MEAS_ACC + 3]
    if k > 0:
        ekf_predict(est.E, est.xe, est.P, gyro, acc, dt, est.F, est.tmp)
    ekf_update(est.E, est.xe, est.P, m, est.ehist, k, est.dx, est.H, est.Ph, est.nis)
    xh = est.xhat
    for c in range(3):
        xh[c] = est.xe[XE_P + c]
        xh[3 + c] = est.xe[XE_V + c]
        xh[10 + c] = gyro[c] - est.xe[XE_BG + c]
    for c in range(4):
        xh[6 + c] = est.xe[XE_Q + c]
    n = xh.shape[0] - 13
    for i in range(n):
        xh[13 + i] = m[MEAS_ESC + i]
    _ = m[MEAS_IMU_OK]


@kernel
def record_estimate(est, x, row: int) -> None:
    if row >= est.rec.shape[0]:
        return
    r = est.rec
    xe = est.xe
    P = est.P
    c = 0
    for j in range(3):
        r[row, c + j] = xe[XE_P + j]
        r[row, c + 3 + j] = xe[XE_V + j]
    c += 6
    for j in range(4):
        r[row, c + j] = xe[XE_Q + j]
    c += 4
    for j in range(3):
        r[row, c + j] = xe[XE_BG + j]
        r[row, c + 3 + j] = xe[XE_BA + j]
    c += 6
    r[row, c] = xe[XE_BBARO]
    c += 1
    for j in range(3):
        r[row, c + j] = math.sqrt(max(P[j, j], 0.0))
        r[row, c + 3 + j] = math.sqrt(max(P[3 + j, 3 + j], 0.0))
        r[row, c + 6 + j] = math.sqrt(max(P[6 + j, 6 + j], 0.0))
        r[row, c + 9 + j] = math.sqrt(max(P[9 + j, 9 + j], 0.0))
    c += 12
    r[row, c] = nav_nees(xe, P, x)
    r[row, c + 1] = est.nis[0]
    r[row, c + 2] = est.nis[1]
    r[row, c + 3] = est.nis[2]
    c += 4
    m = est.meas
    for j in range(m.shape[0]):
        r[row, c + j] = m[j]
    _ = NXE
