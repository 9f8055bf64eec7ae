"""Sensor suite parameters: the parts of seed 000 Table 1, with datasheet-based values.

Noise densities are one-sided amplitude spectral densities N (unit/sqrt(Hz)): a sensor
sampled at f_s has white noise of standard deviation ``N sqrt(f_s / 2)`` per sample, and the
one-sided Welch PSD of its samples is N^2 (what the tests check). Bias random walks are given
as the standard deviation growth per sqrt(s). Every value carries its source; estimates are
marked as such.

Faults (from the scenario's ``sensors`` block, :mod:`sim.sensors.scenario`): a list of
``SensorFault(sensor, kind, start_s, duration_s, magnitude)``, active for flight time
``start_s <= t < start_s + duration_s``, with kind ``dropout`` (no samples), ``frozen`` (the
last sample repeats) or ``bias_step`` (a constant offset of ``magnitude`` in the sensor's
unit added to every axis).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np


def _f(unit: str, source: str, default: Any) -> Any:
    return field(default=default, metadata={"unit": unit, "source": source})


SENSOR_IDS = {"gyro": 0, "accel": 1, "baro": 2, "mag": 3, "gps": 4, "esc": 5}
FAULT_KINDS = {"dropout": 0, "frozen": 1, "bias_step": 2}


@dataclass(frozen=True)
class SensorFault:
    """One timed fault of one sensor (see module docstring).

    Attributes
    ----------
    sensor : str
        A key of :data:`SENSOR_IDS`.
    kind : str
        ``dropout``, ``frozen`` or ``bias_step``.
    start_s, duration_s : float
        Active for flight time ``start_s <= t < start_s + duration_s``, s.
    magnitude : float
        Bias step in the sensor's unit (rad/s, m/s^2, m, uT, m, rad/s); 0 otherwise.
    """

    sensor: Literal["gyro", "accel", "baro", "mag", "gps", "esc"]
    kind: Literal["dropout", "frozen", "bias_step"]
    start_s: float
    duration_s: float
    magnitude: float = 0.0

    @property
    def end_s(self) -> float:
        """End of the fault, flight time s."""
        return self.start_s + self.duration_s


@dataclass(frozen=True)
class SensorSuite:
    """Noise, bias, range, rate and latency of each sensor (SI units)."""

    # Bosch BMI088 gyroscope
    gyro_noise_density_radps_rtHz: float = _f(
        "rad/s/sqrt(Hz)", "BMI088 datasheet: 0.014 deg/s/sqrt(Hz)", math.radians(0.014)
    )
    gyro_bias_sigma_radps: float = _f(
        "rad/s",
        "BMI088 zero-rate offset +-1 deg/s: 1 sigma 0.5 deg/s, drawn per flight",
        math.radians(0.5),
    )
    gyro_bias_rw_radps_rts: float = _f(
        "rad/s/sqrt(s)", "estimate from the BMI088 bias stability of 2 deg/h", 2e-5
    )
    gyro_range_radps: float = _f("rad/s", "BMI088: +-2000 deg/s", math.radians(2000.0))
    # Bosch BMI088 accelerometer
    accel_noise_density_mps2_rtHz: float = _f(
        "m/s^2/sqrt(Hz)", "BMI088 datasheet: 175 ug/sqrt(Hz)", 175e-6 * 9.80665
    )
    accel_bias_sigma_mps2: float = _f(
        "m/s^2", "BMI088 zero-g offset +-20 mg: 1 sigma 10 mg, drawn per flight", 0.010 * 9.80665
    )
    accel_bias_rw_mps2_rts: float = _f("m/s^2/sqrt(s)", "estimate", 1e-4)
    accel_range_mps2: float = _f("m/s^2", "BMI088: +-24 g", 24 * 9.80665)
    imu_rate_hz: float = _f("Hz", "sampled by the 500 Hz fast thread (Sec. 4)", 500.0)
    # Bosch BMP388 barometer, as altitude
    baro_noise_m: float = _f(
        "m",
        "estimate: BMP388 electrical noise is 0.02 Pa (2 mm) but propwash and body pressure "
        "disturbances dominate in flight; 0.1 m per sample",
        0.10,
    )
    baro_bias_rw_m_rts: float = _f(
        "m/sqrt(s)", "estimate: BMP388 relative accuracy drift (+-0.08 hPa over temperature)", 0.01
    )
    baro_rate_hz: float = _f("Hz", "BMP388 ODR 50 Hz with x8 oversampling", 50.0)
    # Bosch BMM150-class magnetometer (Table 1 names a BMM 155)
    mag_noise_uT: float = _f("uT", "BMM150 datasheet: 0.3 uT (x, y); 0.6 uT (z) -> 0.5 uT", 0.5)
    mag_rate_hz: float = _f("Hz", "BMM150 regular preset 20 Hz", 20.0)
    mag_field_W_uT: tuple[float, float, float] = _f(
        "uT", "Earth field at Zurich (WMM): 48 uT, inclination 63 deg, declination 3 deg, ENU",
        (48 * math.cos(math.radians(63)) * math.sin(math.radians(3)),
         48 * math.cos(math.radians(63)) * math.cos(math.radians(3)),
         -48 * math.sin(math.radians(63))),
    )  # fmt: skip
    # u-blox M8P GPS
    gps_mode: str = _f("-", "rtk (M8P with base station) or standard", "rtk")
    gps_rtk_sigma_h_m: float = _f("m", "M8P: RTK 0.025 m + 1 ppm CEP -> 0.021 m per axis", 0.021)
    gps_rtk_sigma_v_m: float = _f("m", "M8P: vertical about twice horizontal", 0.04)
    gps_std_sigma_h_m: float = _f("m", "M8P: 2.5 m CEP without RTK -> 2.1 m per axis", 2.1)
    gps_std_sigma_v_m: float = _f("m", "estimate: vertical 2x horizontal", 4.0)
    gps_vel_sigma_mps: float = _f("m/s", "M8P: velocity accuracy 0.05 m/s", 0.05)
    gps_rate_hz: float = _f("Hz", "M8P RTK navigation rate (up to 8 Hz); 5 Hz", 5.0)
    gps_latency_s: float = _f("s", "estimate: M8P solution latency ~100 ms (Sec. 3.1)", 0.10)
    # ESC zero-crossing rotor speed (SimonK, Sec. 3.1)
    esc_noise_frac: float = _f(
        "-", "estimate: timer quantisation of the zero-crossing period", 0.005
    )
    esc_noise_radps: float = _f("rad/s", "estimate: jitter floor", 1.0)

    enabled: tuple[str, ...] = ("gyro", "accel", "baro", "mag", "gps", "esc")
    faults: tuple[SensorFault, ...] = ()

    def gps_sigmas(self) -> tuple[float, float]:
        if self.gps_mode == "rtk":
            return self.gps_rtk_sigma_h_m, self.gps_rtk_sigma_v_m
        return self.gps_std_sigma_h_m, self.gps_std_sigma_v_m


def per_sample_sigma(density: float, rate_hz: float) -> float:
    """White-noise std per sample of a one-sided density ``density`` sampled at ``rate_hz``."""
    return density * math.sqrt(0.5 * rate_hz)


# layout of the packed float array read by the kernels
S_GYRO_SD = 0
S_ACC_SD = 1
S_GYRO_BRW = 2
S_ACC_BRW = 3
S_BARO_SD = 4
S_BARO_BRW = 5
S_MAG_SD = 6
S_GPS_SD_H = 7
S_GPS_SD_V = 8
S_GPS_SD_VEL = 9
S_ESC_FRAC = 10
S_ESC_SD = 11
S_GYRO_RANGE = 12
S_ACC_RANGE = 13
S_MAG_W = 14  # 14:17
S_EVERY_BARO = 17
S_EVERY_MAG = 18
S_EVERY_GPS = 19
S_GPS_LAT_STEPS = 20
S_ENABLED = 21  # 21:27 one flag per SENSOR_IDS
N_S = 27

N_NORMALS_BASE = 23  # per control step: gyro 3, acc 3, baro 1, mag 3, gps 6, bias walks 7


def pack_sensors(s: SensorSuite, control_rate_hz: float) -> tuple[np.ndarray, np.ndarray]:
    """(params array, fault table (n, 5): sensor id, kind, start_s, end_s, magnitude)."""
    a = np.zeros(N_S)
    dt = 1.0 / control_rate_hz
    a[S_GYRO_SD] = per_sample_sigma(s.gyro_noise_density_radps_rtHz, s.imu_rate_hz)
    a[S_ACC_SD] = per_sample_sigma(s.accel_noise_density_mps2_rtHz, s.imu_rate_hz)
    a[S_GYRO_BRW] = s.gyro_bias_rw_radps_rts * math.sqrt(dt)
    a[S_ACC_BRW] = s.accel_bias_rw_mps2_rts * math.sqrt(dt)
    a[S_BARO_SD] = s.baro_noise_m
    a[S_BARO_BRW] = s.baro_bias_rw_m_rts * math.sqrt(dt)
    a[S_MAG_SD] = s.mag_noise_uT
    sh, sv = s.gps_sigmas()
    a[S_GPS_SD_H] = sh
    a[S_GPS_SD_V] = sv
    a[S_GPS_SD_VEL] = s.gps_vel_sigma_mps
    a[S_ESC_FRAC] = s.esc_noise_frac
    a[S_ESC_SD] = s.esc_noise_radps
    a[S_GYRO_RANGE] = s.gyro_range_radps
    a[S_ACC_RANGE] = s.accel_range_mps2
    a[S_MAG_W : S_MAG_W + 3] = s.mag_field_W_uT
    a[S_EVERY_BARO] = max(1, round(control_rate_hz / s.baro_rate_hz))
    a[S_EVERY_MAG] = max(1, round(control_rate_hz / s.mag_rate_hz))
    a[S_EVERY_GPS] = max(1, round(control_rate_hz / s.gps_rate_hz))
    a[S_GPS_LAT_STEPS] = round(s.gps_latency_s * control_rate_hz)
    for name, i in SENSOR_IDS.items():
        a[S_ENABLED + i] = 1.0 if name in s.enabled else 0.0
    faults = np.zeros((max(1, len(s.faults)), 5))
    faults[:, 0] = -1.0  # no fault
    for j, fl in enumerate(s.faults):
        faults[j] = (SENSOR_IDS[fl.sensor], FAULT_KINDS[fl.kind], fl.start_s, fl.end_s,
                     fl.magnitude)  # fmt: skip
    return a, faults
