"""Fault-window metrics on hand-built columns with known answers."""

import math

import numpy as np
import pytest

from sim.estimation.fault_metrics import (
    FaultMetricOptions,
    fault_window_s,
    recovery_time_s,
    sensor_fault_metrics,
)
from sim.sensors.params import SensorFault, SensorSuite

DT = 0.01


def test_recovery_time_is_the_start_of_the_first_quiet_hold():
    # GIVEN an error that is high until t1 = 2 s, dips below the bound for 0.5 s at 2.2 s,
    # rises again and settles for good at 3.0 s
    t = np.arange(0.0, 6.0, DT)
    err = np.where(t < 3.0 - 1e-9, 1.0, 0.1)
    err[(t >= 2.2 - 1e-9) & (t < 2.7 - 1e-9)] = 0.1
    # WHEN the hold is 1 s, THEN the 0.5 s dip does not count: recovered 1.0 s after t1
    assert recovery_time_s(t, err, 2.0, 0.2, 1.0) == pytest.approx(1.0, abs=1e-9)
    # with a 0.3 s hold the dip counts
    assert recovery_time_s(t, err, 2.0, 0.2, 0.3) == pytest.approx(0.2, abs=1e-9)
    # never below the bound: NaN
    assert math.isnan(recovery_time_s(t, err, 2.0, 0.05, 1.0))
    # a NaN sample counts as not recovered
    err[(t >= 3.5 - 1e-9) & (t < 3.6 - 1e-9)] = np.nan
    assert recovery_time_s(t, err, 2.0, 0.2, 1.0) == pytest.approx(1.6, abs=1e-9)


def test_window_spans_the_faults_that_start_in_the_flight():
    suite = SensorSuite(
        faults=(
            SensorFault("gps", "dropout", 10.0, 5.0),
            SensorFault("mag", "frozen", 12.0, 8.0),
            SensorFault("baro", "dropout", 100.0, 1.0),  # after the end of a 50 s flight
        )
    )
    assert fault_window_s(suite, 50.0) == (10.0, 20.0)
    assert fault_window_s(suite, 5.0) is None


def _columns(t, e_x, s_x, d_x):
    z = np.zeros_like(t)
    c = {"t_s": t}
    for a, val in zip("xyz", (1.0, 2.0, 3.0), strict=True):
        c[f"p_W_m_{a}"] = z + val
        c[f"p_ref_W_m_{a}"] = z + val
        c[f"est_p_W_m_{a}"] = z + val
        c[f"est_p_std_m_{a}"] = z
    c["est_p_W_m_x"] = c["p_W_m_x"] - e_x
    c["p_ref_W_m_x"] = c["p_W_m_x"] - d_x
    c["est_p_std_m_x"] = s_x
    return c


def test_dead_reckoning_ramp_gives_the_hand_computed_numbers():
    # GIVEN a 20 s flight, GPS out over [8, 12): before it the estimation error is 0.02 m,
    # during it grows linearly at 0.1 m/s to 0.4 m, after it returns to 0.01 m; sigma grows
    # 0.03 -> 0.5 m; the tracking error is 0.1 m, 0.3 m during and 0.8 m for 2 s after
    t = np.round(np.arange(0.0, 20.0, DT), 6)
    during = (t >= 8.0) & (t < 12.0)
    e = np.where(during, 0.02 + 0.1 * (t - 8.0), np.where(t < 8.0, 0.02, 0.01))
    s = np.where(during, 0.03 + 0.1175 * (t - 8.0), 0.03)
    d = np.where(during, 0.3, np.where((t >= 12.0) & (t < 14.0), 0.8, 0.1))
    suite = SensorSuite(faults=(SensorFault("gps", "dropout", 8.0, 4.0),))
    m = sensor_fault_metrics(_columns(t, e, s, d), suite, FaultMetricOptions())
    # THEN
    assert m["sensor_faults_applied"] is True
    assert (m["sensor_fault_start_s"], m["sensor_fault_end_s"]) == (8.0, 12.0)
    assert m["estimation_error_before_fault_m"] == pytest.approx(0.02)
    assert m["max_estimation_error_during_fault_m"] == pytest.approx(0.02 + 0.1 * 3.99)
    assert m["position_std_before_fault_m"] == pytest.approx(0.03)
    assert m["max_position_std_during_fault_m"] == pytest.approx(0.03 + 0.1175 * 3.99)
    assert m["estimation_error_recovered_s"] == pytest.approx(0.0)
    assert m["position_error_before_fault_m"] == pytest.approx(0.1)
    assert m["max_position_error_during_fault_m"] == pytest.approx(0.3)
    assert m["max_position_error_after_fault_m"] == pytest.approx(0.8)
    assert m["position_error_recovered_s"] == pytest.approx(2.0)


def test_flight_on_truth_says_the_faults_were_not_applied():
    t = np.arange(0.0, 5.0, DT)
    c = {"t_s": t}
    suite = SensorSuite(faults=(SensorFault("gps", "dropout", 1.0, 1.0),))
    assert sensor_fault_metrics(c, suite) == {"sensor_faults_applied": False}
    assert sensor_fault_metrics(c, SensorSuite()) == {}
    assert sensor_fault_metrics(c, None) == {}


@pytest.mark.parametrize("n_ulps", [-3, -1, 0, 1, 3])
def test_recovery_hold_window_ending_on_a_sample_does_not_hang_on_its_last_bit(n_ulps):
    # GIVEN samples every 10 ms, an error quiet on [2.0, 3.0) and loud from the sample at
    # 3.0 s on; WHEN the hold is 1 s from t1 = 2 s, THEN the hold window [2.0, 3.0) ends just
    # before the loud sample: recovered at once (0 s), however t1 and the hold round
    t = np.arange(600) * DT
    err = np.ones(600)
    err[200:300] = 0.1
    step = math.inf if n_ulps > 0 else -math.inf
    t1, hold = 2.0, 1.0
    for _ in range(abs(n_ulps)):
        t1, hold = float(np.nextafter(t1, step)), float(np.nextafter(hold, step))
    assert recovery_time_s(t, err, t1, 0.2, hold) == pytest.approx(0.0, abs=1e-9)
    # and with the quiet span one sample short (ends at 2.99 s) a 1 s hold never completes
    err[299] = 1.0
    assert math.isnan(recovery_time_s(t, err, t1, 0.2, hold))
