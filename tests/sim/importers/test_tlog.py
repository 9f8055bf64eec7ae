"""MAVLink telemetry (.tlog) import on a synthetic log written with pymavlink: the
vehicle's HEARTBEAT armed flag and EXTENDED_SYS_STATE landed state become ``contact``,
SYS_STATUS current becomes ``battery_A``, PARAM_VALUE's MOT_PWM_MIN/MAX scale the commands."""

from __future__ import annotations

import struct
from pathlib import Path

import numpy as np
import pytest

from sim.importers import load_any


def _write_tlog(path: Path) -> None:
    from pymavlink.dialects.v20 import ardupilotmega as mavlink

    mav = mavlink.MAVLink(None, srcSystem=1, srcComponent=1)
    gcs = mavlink.MAVLink(None, srcSystem=255, srcComponent=190)
    out = bytearray()

    def put(t_s: float, msg, enc=mav) -> None:
        out.extend(struct.pack(">Q", int(t_s * 1e6)) + msg.pack(enc))

    for name, val in (("MOT_PWM_MIN", 1100.0), ("MOT_PWM_MAX", 1900.0)):
        put(0.0, mavlink.MAVLink_param_value_message(name.encode(), val, 9, 2, 0))
    for k in range(400):  # 20 s at 20 Hz; climb at 0.5 m/s from 4 s to 8 s, hover, descend
        t = k * 0.05
        vz_up = 0.5 if 4.0 <= t < 8.0 else (-0.5 if 12.0 <= t < 16.0 else 0.0)
        z_up = 0.5 * (min(max(t, 4.0), 8.0) - 4.0) - 0.5 * (min(max(t, 12.0), 16.0) - 12.0)
        ms = int(t * 1000)
        put(t, mavlink.MAVLink_attitude_quaternion_message(ms, 1.0, 0.0, 0.0, 0.0, 0, 0, 0))
        put(t, mavlink.MAVLink_attitude_message(ms, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0))
        put(t, mavlink.MAVLink_local_position_ned_message(ms, 0.0, 0.0, -z_up, 0.0, 0.0, -vz_up))
        put(t, mavlink.MAVLink_highres_imu_message(int(t * 1e6), 0.0, 0.0, -9.81, 0, 0, 0, 0, 0,
                                                   0, 0, 0, 0, 0, 0))  # fmt: skip
        pwm = 1500 if 2.0 <= t < 18.0 else 1100
        put(t, mavlink.MAVLink_servo_output_raw_message(int(t * 1e6), 0, pwm, pwm, pwm, pwm,
                                                        0, 0, 0, 0))  # fmt: skip
        if k % 10 == 0:  # 2 Hz status
            armed = 128 if 2.0 <= t < 18.0 else 0
            put(t, mavlink.MAVLink_heartbeat_message(2, 3, armed | 1, 0, 4, 3))
            put(t, mavlink.MAVLink_heartbeat_message(6, 8, 0, 0, 0, 3), gcs)  # the GCS
            landed = 2 if 4.0 <= t < 16.0 else 1
            put(t, mavlink.MAVLink_extended_sys_state_message(0, landed))
            put(t, mavlink.MAVLink_sys_status_message(0, 0, 0, 500, 16000, 1234, 80, 0, 0, 0,
                                                      0, 0, 0))  # fmt: skip
    path.write_bytes(bytes(out))


def test_tlog_contact_current_and_pwm_limits(tmp_path: Path) -> None:
    f = tmp_path / "flight.tlog"
    _write_tlog(f)
    rec = load_any(f)
    t = rec.t_s + rec.meta["extra"]["t0_s"]
    air = rec.columns["contact"] < 0.5
    # airborne = armed and landed_state IN_AIR: 4 .. 16 s (the 2 Hz status messages)
    assert t[air].min() == pytest.approx(4.0, abs=0.05) and t[air].max() < 16.0
    assert air.sum() / 25.0 == pytest.approx(12.0, abs=0.1)
    np.testing.assert_allclose(rec.columns["battery_A"], 12.34)  # 1234 cA
    # 1500 us on MOT_PWM 1100..1900 is command 0.5 (hand: 400 / 800)
    mid = (t > 3.0) & (t < 17.0)
    np.testing.assert_allclose(rec.indexed("rotor_cmd")[mid], 0.5, atol=1e-9)
    assert rec.meta["extra"]["pwm_limits_us"]["source"] == "MOT_PWM_MIN/MAX"
    assert rec.meta["extra"]["actuator_rate_hz"] == pytest.approx(20.0, rel=0.01)
