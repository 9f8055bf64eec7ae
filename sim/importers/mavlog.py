"""ArduPilot dataflash (``.bin``) and MAVLink telemetry (``.tlog``) importer (pymavlink).

Dataflash messages: ``XKQ`` (EKF3 quaternion NED<-FRD; falls back to ``ATT`` Euler angles
in deg), ``XKF1`` (PN, PE, PD, VN, VE, VD; falls back to ``NKF1``), ``IMU`` (GyrX..Z rad/s,
AccX..Z m/s^2, FRD, instance 0), ``RCOU`` (C1..Cn PWM), ``BAT`` (Volt).
Telemetry (``.tlog``): ``ATTITUDE_QUATERNION`` (or ``ATTITUDE``), ``LOCAL_POSITION_NED``,
``ATTITUDE.roll/pitch/yawspeed`` for rates, ``RAW_IMU``/``SCALED_IMU`` (mg -> m/s^2),
``SERVO_OUTPUT_RAW``, ``SYS_STATUS.voltage_battery`` (mV).
Everything goes onto one grid at ``rate_hz`` over the span the core signals share, in
ENU / FLU (:mod:`sim.importers.frames`). ``rotor_cmd_<i>`` = (PWM - 1000) / 1000 in [0, 1].
"""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path
from typing import Any

import numpy as np

import sim
from sim.importers.actuators import add_actuator_columns
from sim.importers.frames import (
    euler_ned_to_quat_enu_flu,
    frd_to_flu,
    ned_to_enu,
    quat_ned_frd_to_enu_flu,
)
from sim.importers.resample import interp, interp_quat, time_grid
from sim.recording import Recording, make_metadata

G0 = 9.80665

_WANT_BIN = {"XKQ", "XKF1", "NKF1", "ATT", "IMU", "RCOU", "BAT", "NKQ"}
_WANT_TLOG = {
    "ATTITUDE_QUATERNION", "ATTITUDE", "LOCAL_POSITION_NED", "RAW_IMU", "SCALED_IMU",
    "SCALED_IMU2", "HIGHRES_IMU", "SERVO_OUTPUT_RAW", "SYS_STATUS",
}  # fmt: skip


def _collect(path: Path, want: set[str]) -> dict[str, list[dict[str, Any]]]:
    from pymavlink import mavutil

    conn = mavutil.mavlink_connection(str(path), dialect="ardupilotmega")
    out: dict[str, list[dict[str, Any]]] = defaultdict(list)
    try:
        while True:
            msg = conn.recv_match(type=list(want))
            if msg is None:
                break
            d = msg.to_dict()
            if path.suffix.lower() == ".tlog":
                d["_t"] = float(getattr(msg, "_timestamp", 0.0))
            out[msg.get_type()].append(d)
    finally:
        conn.close()
    return out


def _arr(rows: list[dict[str, Any]], keys: list[str]) -> np.ndarray:
    return np.array([[float(r[k]) for k in keys] for r in rows], dtype=np.float64)


def _instance0(rows: list[dict[str, Any]], key: str) -> list[dict[str, Any]]:
    return [r for r in rows if int(r.get(key, 0)) == 0]


def _from_bin(m: dict[str, list[dict[str, Any]]]) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    s: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    kq = _instance0(m.get("XKQ", []) or m.get("NKQ", []), "C")
    if kq:
        t = _arr(kq, ["TimeUS"])[:, 0] * 1e-6
        s["q"] = (t, quat_ned_frd_to_enu_flu(_arr(kq, ["Q1", "Q2", "Q3", "Q4"])))
    elif m.get("ATT"):
        a = m["ATT"]
        t = _arr(a, ["TimeUS"])[:, 0] * 1e-6
        e = np.radians(_arr(a, ["Roll", "Pitch", "Yaw"]))
        s["q"] = (t, euler_ned_to_quat_enu_flu(e[:, 0], e[:, 1], e[:, 2]))
    kf = _instance0(m.get("XKF1", []) or m.get("NKF1", []), "C")
    if kf:
        t = _arr(kf, ["TimeUS"])[:, 0] * 1e-6
        s["p"] = (t, ned_to_enu(_arr(kf, ["PN", "PE", "PD"])))
        s["v"] = (t, ned_to_enu(_arr(kf, ["VN", "VE", "VD"])))
    imu = _instance0(m.get("IMU", []), "I")
    if imu:
        t = _arr(imu, ["TimeUS"])[:, 0] * 1e-6
        s["w"] = (t, frd_to_flu(_arr(imu, ["GyrX", "GyrY", "GyrZ"])))
        s["acc"] = (t, frd_to_flu(_arr(imu, ["AccX", "AccY", "AccZ"])))
    rc = m.get("RCOU", [])
    if rc:
        t = _arr(rc, ["TimeUS"])[:, 0] * 1e-6
        ch = [k for k in (f"C{i}" for i in range(1, 17)) if k in rc[0]]
        pwm = _arr(rc, ch)
        used = [j for j in range(pwm.shape[1]) if np.max(pwm[:, j]) >= 900.0]
        s["cmd"] = (t, pwm[:, used] if used else pwm[:, :1])
    bat = _instance0(m.get("BAT", []), "Inst")
    if bat:
        s["bat"] = (_arr(bat, ["TimeUS"])[:, 0] * 1e-6, _arr(bat, ["Volt"])[:, 0])
    return s


def _from_tlog(m: dict[str, list[dict[str, Any]]]) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    s: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    if m.get("ATTITUDE_QUATERNION"):
        a = m["ATTITUDE_QUATERNION"]
        s["q"] = (_arr(a, ["_t"])[:, 0], quat_ned_frd_to_enu_flu(_arr(a, ["q1", "q2", "q3", "q4"])))
    if m.get("ATTITUDE"):
        a = m["ATTITUDE"]
        t = _arr(a, ["_t"])[:, 0]
        if "q" not in s:
            e = _arr(a, ["roll", "pitch", "yaw"])
            s["q"] = (t, euler_ned_to_quat_enu_flu(e[:, 0], e[:, 1], e[:, 2]))
        s["w"] = (t, frd_to_flu(_arr(a, ["rollspeed", "pitchspeed", "yawspeed"])))
    if m.get("LOCAL_POSITION_NED"):
        lp = m["LOCAL_POSITION_NED"]
        t = _arr(lp, ["_t"])[:, 0]
        s["p"] = (t, ned_to_enu(_arr(lp, ["x", "y", "z"])))
        s["v"] = (t, ned_to_enu(_arr(lp, ["vx", "vy", "vz"])))
    for name in ("HIGHRES_IMU", "SCALED_IMU", "RAW_IMU", "SCALED_IMU2"):
        if m.get(name):
            r = m[name]
            keys = ["xacc", "yacc", "zacc"]
            scale = 1.0 if name == "HIGHRES_IMU" else G0 / 1000.0  # mg -> m/s^2
            s["acc"] = (_arr(r, ["_t"])[:, 0], frd_to_flu(_arr(r, keys) * scale))
            break
    if m.get("SERVO_OUTPUT_RAW"):
        r = m["SERVO_OUTPUT_RAW"]
        ch = [f"servo{i}_raw" for i in range(1, 9)]
        pwm = _arr(r, ch)
        used = [j for j in range(8) if np.max(pwm[:, j]) >= 900.0]
        s["cmd"] = (_arr(r, ["_t"])[:, 0], pwm[:, used] if used else pwm[:, :1])
    if m.get("SYS_STATUS"):
        r = m["SYS_STATUS"]
        s["bat"] = (_arr(r, ["_t"])[:, 0], _arr(r, ["voltage_battery"])[:, 0] / 1000.0)
    return s


def import_mavlog(path: str | Path, rate_hz: float = 25.0) -> Recording:
    """Read an ArduPilot ``.bin`` or a MAVLink ``.tlog`` (see module docstring)."""
    p = Path(path)
    is_tlog = p.suffix.lower() == ".tlog"
    msgs = _collect(p, _WANT_TLOG if is_tlog else _WANT_BIN)
    s = _from_tlog(msgs) if is_tlog else _from_bin(msgs)
    missing = [k for k in ("q", "p", "v", "w") if k not in s]
    if missing:
        raise ValueError(f"{p}: log lacks {', '.join(missing)} (attitude/position/velocity/rates)")
    core = ["q", "p", "v", "w"]
    t = time_grid([s[k][0][0] for k in core], [s[k][0][-1] for k in core], rate_hz)
    cols: dict[str, np.ndarray] = {"t_s": t - t[0]}
    q = interp_quat(t, *s["q"])
    for name, key in (("p_W_m", "p"), ("v_W_mps", "v"), ("w_B_radps", "w"), ("acc_B_mps2", "acc")):
        if key in s:
            arr = interp(t, *s[key])
            for j, c in enumerate("xyz"):
                cols[f"{name}_{c}"] = arr[:, j]
    for j, c in enumerate("wxyz"):
        cols[f"q_WB_{c}"] = q[:, j]
    n = max(add_actuator_columns(t, s, cols), 1)
    meta = make_metadata(
        airframe="ardupilot" if not is_tlog else "mavlink-tlog",
        n_rotors=n,
        software_version=sim.__version__,
        record_rate_hz=rate_hz,
        extra={
            "importer": "sim.importers.mavlog",
            "source_file": p.name,
            "frames": "converted from NED/FRD to ENU/FLU",
            "rotor_cmd": "(PWM - 1000 us) / 1000 us, clipped to [0, 1]",
            "t0_s": float(t[0]),
        },
    )
    return Recording.from_columns(meta, cols, source=str(p))
