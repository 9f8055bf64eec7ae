"""Sensor models against their stated noise densities, latency and faults."""

import math

import numpy as np
import pytest
from scipy.signal import welch

from sim.sensors.kernels import (
    HIST,
    MEAS_ACC,
    MEAS_BARO,
    MEAS_GPS_EPOCH,
    MEAS_GPS_P,
    MEAS_GYRO,
    MEAS_MAG,
    MEAS_NEW_GPS,
    SS_BA,
    SS_BG,
    meas_size,
    sample_sensors,
    sensor_state_size,
)
from sim.sensors.params import N_NORMALS_BASE, SensorFault, SensorSuite, pack_sensors

RATE = 500.0
DT = 1.0 / RATE


def static_state():
    x = np.zeros(17)
    x[2] = 10.0
    x[6] = 1.0
    return x


def run_static(suite, n_steps, seed=0, truth=None):
    S, faults = pack_sensors(suite, RATE)
    rng = np.random.default_rng(seed)
    z = rng.standard_normal((n_steps, N_NORMALS_BASE + 4))
    ss = np.zeros(sensor_state_size(4))
    hist = np.zeros((HIST, 6))
    meas = np.zeros(meas_size(4))
    out = np.zeros((n_steps, meas.size))
    x0 = static_state()
    for k in range(n_steps):
        x1 = x0 if truth is None else truth(k)
        xp = x0 if truth is None else truth(max(k - 1, 0))
        sample_sensors(S, faults, ss, hist, xp, x1, k, k * DT, DT, z[k], meas)
        out[k] = meas
    return out, ss


def test_gyro_and_accel_white_noise_match_their_densities():
    # GIVEN the BMI088 densities N_g = 0.014 deg/s/sqrt(Hz), N_a = 175 ug/sqrt(Hz), no bias walk
    suite = SensorSuite(gyro_bias_rw_radps_rts=0.0, accel_bias_rw_mps2_rts=0.0)
    out, _ = run_static(suite, 60_000)
    # WHEN the one-sided Welch PSD of 120 s of samples at 500 Hz is taken
    for base, dens in ((MEAS_GYRO, suite.gyro_noise_density_radps_rtHz),
                       (MEAS_ACC, suite.accel_noise_density_mps2_rtHz)):  # fmt: skip
        for c in range(3):
            sig = out[:, base + c] - out[:, base + c].mean()
            f, pxx = welch(sig, fs=RATE, nperseg=2048)
            band = (f > 5) & (f < 200)
            # THEN it equals N^2 (flat) within 10 %: 23 segments x ~400 bins averaged
            assert np.mean(pxx[band]) == pytest.approx(dens**2, rel=0.10)
            # and the per-sample std is N sqrt(fs/2)
            assert np.std(sig) == pytest.approx(dens * math.sqrt(RATE / 2), rel=0.02)


def test_static_accelerometer_reads_plus_g_up():
    suite = SensorSuite(accel_bias_sigma_mps2=0.0)
    out, ss = run_static(suite, 2000)
    # at rest the specific force is +g along body z (k up), plus the drawn bias (zero here)
    assert np.mean(out[:, MEAS_ACC + 2]) == pytest.approx(9.81 + ss[SS_BA + 2], abs=2e-3)


def test_slow_sensors_rates_and_std():
    suite = SensorSuite()
    out, _ = run_static(suite, 50_000)
    baro = out[::10, MEAS_BARO]  # 50 Hz
    assert np.std(np.diff(baro)) / math.sqrt(2) == pytest.approx(suite.baro_noise_m, rel=0.05)
    mag = out[::25, MEAS_MAG]
    assert np.std(np.diff(mag)) / math.sqrt(2) == pytest.approx(suite.mag_noise_uT, rel=0.08)
    new_gps = out[:, MEAS_NEW_GPS] > 0
    assert new_gps.sum() == pytest.approx(50_000 / 100, abs=1)  # 5 Hz
    gx = out[new_gps, MEAS_GPS_P]
    assert np.std(gx) == pytest.approx(suite.gps_rtk_sigma_h_m, rel=0.1)


def test_gps_reports_the_position_of_its_epoch():
    # GIVEN a vehicle moving at 10 m/s along x and a GPS with 100 ms latency, no noise
    suite = SensorSuite(gps_rtk_sigma_h_m=0.0, gps_rtk_sigma_v_m=0.0, gps_vel_sigma_mps=0.0)

    def truth(k):
        x = static_state()
        x[0] = 10.0 * k * DT
        x[3] = 10.0
        return x

    out, _ = run_static(suite, 2000, truth=truth)
    idx = np.flatnonzero(out[:, MEAS_NEW_GPS] > 0)
    # THEN each solution arriving at step k holds the position of step k - 50 (1 m behind)
    for k in idx:
        assert out[k, MEAS_GPS_EPOCH] == k - 50
        assert out[k, MEAS_GPS_P] == pytest.approx(10.0 * (k - 50) * DT, abs=1e-12)


def test_faults_dropout_frozen_bias_step():
    suite = SensorSuite(
        faults=(
            SensorFault("gps", "dropout", 1.0, 1.0),
            SensorFault("baro", "frozen", 1.0, 1.0),
            SensorFault("mag", "bias_step", 1.0, 1.0, 5.0),
        )
    )
    out, _ = run_static(suite, 1500)
    # steps 500 .. 999 (t = k dt in [1, 2) s at 500 Hz), counted on integers, not on k dt
    k = np.arange(1500)
    inside = (k >= 500) & (k < 1000)
    assert not np.any(out[inside, MEAS_NEW_GPS] > 0)
    assert np.any(out[~inside, MEAS_NEW_GPS] > 0)
    b = out[inside, MEAS_BARO]
    assert np.all(b == b[0])
    mag_in = out[inside][::25, MEAS_MAG].mean()
    mag_out = out[k < 500][::25, MEAS_MAG].mean()
    assert mag_in - mag_out == pytest.approx(5.0, abs=0.5)


def test_biases_random_walk_at_the_stated_rate():
    suite = SensorSuite(gyro_bias_sigma_radps=0.0)
    finals = []
    for seed in range(40):
        _, ss = run_static(suite, 5000, seed=seed)  # 10 s
        finals.append(ss[SS_BG])
    # std after T = 10 s is rw * sqrt(T)
    assert np.std(finals) == pytest.approx(suite.gyro_bias_rw_radps_rts * math.sqrt(10.0), rel=0.35)
