"""ArduPilot dataflash (``.bin``) and MAVLink telemetry (``.tlog``) importer (pymavlink).

Dataflash messages: ``XKQ`` (EKF3 quaternion NED<-FRD; falls back to ``ATT`` Euler angles
in deg), ``XKF1`` (PN, PE, PD, VN, VE, VD; falls back to ``NKF1``), ``IMU`` (GyrX..Z rad/s,
AccX..Z m/s^2, FRD, instance 0), ``RCOU`` (C1..Cn PWM), ``BAT`` (Volt, Curr -> ``battery_V``,
``battery_A``), ``PARM`` (parameters), ``EV`` / ``ARM`` (land state and arming -> ``contact``).

Rotor outputs: the ``RCOU`` channels whose ``SERVO<n>_FUNCTION`` is 33..40 (Motor 1..8), in
motor order (else the channels that carry a PWM). Command = (PWM - MOT_PWM_MIN) /
(MOT_PWM_MAX - MOT_PWM_MIN) (ArduCopter AP_MotorsMulticopter; when those are 0 the throttle
channel's ``RC<n>_MIN/MAX``, n = ``RCMAP_THROTTLE``, default 3; else 1000-2000 us).
``contact`` = 1 while disarmed or landed: ``EV`` ids (AP_Logger LogStructure.h ``LogEvent``)
ARMED 10, DISARMED 11, LAND_COMPLETE_MAYBE 17 and LAND_COMPLETE 18 (landed), NOT_LANDED 28
(airborne), and ``ARM.ArmState``; the state before the first event is the opposite of it
(a log that starts with DISARMED started armed; one whose first land event is LAND_COMPLETE
started airborne).
``AHRS_TRIM_X/Y`` (rad; the AHRS attitude is trimmed by them, the logged IMU is not) and
``INS_POS*``, ``FRAME_CLASS/TYPE``, ``MOT_THST_HOVER/EXPO`` go into metadata, not applied.
Telemetry (``.tlog``): ``ATTITUDE_QUATERNION`` (or ``ATTITUDE``), ``LOCAL_POSITION_NED``,
``ATTITUDE.roll/pitch/yawspeed`` for rates, ``RAW_IMU``/``SCALED_IMU`` (mg -> m/s^2),
``SERVO_OUTPUT_RAW``, ``SYS_STATUS.voltage_battery`` (mV) and ``current_battery`` (cA, -1 =
unknown), ``PARAM_VALUE`` (the same PWM limits and motor functions as the dataflash
parameters), ``contact`` from the vehicle's ``HEARTBEAT.base_mode`` (armed flag 128) and
``EXTENDED_SYS_STATE.landed_state`` (1 on ground; 2 in air, 3 taking off, 4 landing).
Everything goes onto one grid at ``rate_hz`` over the span the core signals share, in
ENU / FLU (:mod:`sim.importers.frames`).
"""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path
from typing import Any

import numpy as np

import sim
from sim.importers.actuators import (
    PWM_MAX_US,
    PWM_MIN_US,
    add_actuator_columns,
    contact_from_states,
)
from sim.importers.checks import check_conversion
from sim.importers.frames import (
    euler_ned_to_quat_enu_flu,
    frd_to_flu,
    ned_to_enu,
    quat_ned_frd_to_enu_flu,
)
from sim.importers.resample import interp, interp_quat, time_grid, topic_rate_hz
from sim.recording import Recording, make_metadata

G0 = 9.80665
EV_ARMED, EV_DISARMED = 10, 11
EV_LANDED = (17, 18)  # LAND_COMPLETE_MAYBE, LAND_COMPLETE
EV_NOT_LANDED = 28
MOTOR_FUNCTION_FIRST = 33  # SERVO<n>_FUNCTION 33..40 = Motor 1..8
RECORDED_PARAMS = ("FRAME_CLASS", "FRAME_TYPE", "MOT_THST_HOVER", "MOT_THST_EXPO",
                   "MOT_PWM_MIN", "MOT_PWM_MAX", "MOT_SPIN_MIN", "MOT_SPIN_MAX", "BATT_CAPACITY",
                   "AHRS_TRIM_X", "AHRS_TRIM_Y", "AHRS_TRIM_Z", "AHRS_ORIENTATION")  # fmt: skip

_WANT_BIN = {"XKQ", "XKF1", "NKF1", "ATT", "IMU", "RCOU", "BAT", "NKQ", "PARM", "EV", "ARM"}
_WANT_TLOG = {
    "ATTITUDE_QUATERNION", "ATTITUDE", "LOCAL_POSITION_NED", "RAW_IMU", "SCALED_IMU",
    "SCALED_IMU2", "HIGHRES_IMU", "SERVO_OUTPUT_RAW", "SYS_STATUS", "PARAM_VALUE", "HEARTBEAT",
    "EXTENDED_SYS_STATE",
}  # fmt: skip
MAV_MODE_FLAG_SAFETY_ARMED = 128
MAV_LANDED_STATE_ON_GROUND = 1
MAV_TYPE_GCS = 6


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


def bin_params(m: dict[str, list[dict[str, Any]]]) -> dict[str, float]:
    """Parameters of a dataflash log (``PARM`` Name -> Value, last value wins)."""
    return {str(r["Name"]): float(r["Value"]) for r in m.get("PARM", [])}


def pwm_limits(params: dict[str, float], n: int) -> tuple[np.ndarray, np.ndarray, str]:
    """Motor PWM (min, max) in us for ``n`` outputs and where they came from."""
    lo, hi = params.get("MOT_PWM_MIN", 0.0), params.get("MOT_PWM_MAX", 0.0)
    src = "MOT_PWM_MIN/MAX"
    if not (lo > 0 and hi > lo):
        ch = int(params.get("RCMAP_THROTTLE", 3))
        lo, hi = params.get(f"RC{ch}_MIN", 0.0), params.get(f"RC{ch}_MAX", 0.0)
        src = f"RC{ch}_MIN/MAX"
    if not (lo > 0 and hi > lo):
        lo, hi, src = PWM_MIN_US, PWM_MAX_US, "default 1000-2000 us"
    return np.full(n, lo), np.full(n, hi), src


def contact_events(
    m: dict[str, list[dict[str, Any]]],
) -> tuple[np.ndarray, np.ndarray, float] | None:
    """``contact`` events from ``EV`` and ``ARM`` (see module docstring), or None."""
    ev = [(float(r["TimeUS"]) * 1e-6, int(r["Id"])) for r in m.get("EV", [])]
    arm = [(t, 1.0 - float(i == EV_ARMED)) for t, i in ev if i in (EV_ARMED, EV_DISARMED)]
    arm += [(float(r["TimeUS"]) * 1e-6, 1.0 - float(r["ArmState"])) for r in m.get("ARM", [])]
    land = [(t, 1.0 if i in EV_LANDED else 0.0) for t, i in ev if i in (*EV_LANDED, EV_NOT_LANDED)]
    states: dict[str, tuple[np.ndarray, np.ndarray, float]] = {}
    for name, evs in (("disarmed", sorted(arm)), ("landed", sorted(land))):
        if evs:
            t = np.array([e[0] for e in evs])
            y = np.array([e[1] for e in evs])
            before = 1.0 - y[0] if name == "disarmed" else (0.0 if y[0] > 0.5 else 1.0)
            states[name] = (t, y, before)
    if not states:
        return None
    return contact_from_states(np.zeros(0), states)


def _from_bin(m: dict[str, list[dict[str, Any]]]) -> dict[str, Any]:
    s: dict[str, Any] = {}
    params = bin_params(m)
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
        motors = sorted((int(params[f"SERVO{j + 1}_FUNCTION"]), j) for j in range(len(ch))
                        if MOTOR_FUNCTION_FIRST <= params.get(f"SERVO{j + 1}_FUNCTION", 0)
                        < MOTOR_FUNCTION_FIRST + 8)  # fmt: skip
        used = (
            [j for _, j in motors]
            or [j for j in range(pwm.shape[1]) if np.max(pwm[:, j]) >= 900.0]
            or [0]
        )
        s["cmd"] = (t, pwm[:, used])
        lo, hi, src = pwm_limits(params, len(used))
        s["pwm_limits"] = (lo, hi)
        s["_outputs"] = used
        s["_pwm_source"] = src
    bat = _instance0(m.get("BAT", []), "Inst")
    if bat:
        tb = _arr(bat, ["TimeUS"])[:, 0] * 1e-6
        s["bat"] = (tb, _arr(bat, ["Volt"])[:, 0])
        if "Curr" in bat[0]:
            s["bat_A"] = (tb, _arr(bat, ["Curr"])[:, 0])
    c = contact_events(m)
    if c is not None:
        s["contact"] = c
    s["_params"] = params
    s["_rates"] = {k: topic_rate_hz(_arr(_instance0(m[k], "C" if k[0] in "XN" else "I")
                                          if k in ("XKQ", "XKF1", "NKF1", "NKQ", "IMU")
                                          else (_instance0(m[k], "Inst") if k == "BAT" else m[k]),
                                          ["TimeUS"])[:, 0] * 1e-6)
                   for k in ("XKQ", "NKQ", "ATT", "XKF1", "NKF1", "IMU", "RCOU", "BAT")
                   if m.get(k)}  # fmt: skip
    return s


def _from_tlog(m: dict[str, list[dict[str, Any]]]) -> dict[str, Any]:
    s: dict[str, Any] = {}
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
    params = {str(r["param_id"]).strip("\x00"): float(r["param_value"])
              for r in m.get("PARAM_VALUE", [])}  # fmt: skip
    if m.get("SERVO_OUTPUT_RAW"):
        r = m["SERVO_OUTPUT_RAW"]
        ch = [f"servo{i}_raw" for i in range(1, 9)]
        pwm = _arr(r, ch)
        motors = sorted((int(params[f"SERVO{j + 1}_FUNCTION"]), j) for j in range(8)
                        if MOTOR_FUNCTION_FIRST <= params.get(f"SERVO{j + 1}_FUNCTION", 0)
                        < MOTOR_FUNCTION_FIRST + 8)  # fmt: skip
        used = [j for _, j in motors] or [j for j in range(8) if np.max(pwm[:, j]) >= 900.0] or [0]
        s["cmd"] = (_arr(r, ["_t"])[:, 0], pwm[:, used])
        lo, hi, src = pwm_limits(params, len(used))
        s["pwm_limits"] = (lo, hi)
        s["_outputs"] = used
        s["_pwm_source"] = src
    if m.get("SYS_STATUS"):
        r = m["SYS_STATUS"]
        tb = _arr(r, ["_t"])[:, 0]
        s["bat"] = (tb, _arr(r, ["voltage_battery"])[:, 0] / 1000.0)
        cur = _arr(r, ["current_battery"])[:, 0]
        if np.any(cur >= 0):
            s["bat_A"] = (tb[cur >= 0], cur[cur >= 0] / 100.0)  # cA -> A
    hb = [r for r in m.get("HEARTBEAT", []) if int(r.get("type", 0)) != MAV_TYPE_GCS]
    states: dict[str, tuple[np.ndarray, np.ndarray, float]] = {}
    if hb:
        th = _arr(hb, ["_t"])[:, 0]
        dis = np.array([0.0 if int(r["base_mode"]) & MAV_MODE_FLAG_SAFETY_ARMED else 1.0
                        for r in hb])  # fmt: skip
        states["disarmed"] = (th, dis, float(dis[0]))
    es = m.get("EXTENDED_SYS_STATE", [])
    if es:
        te = _arr(es, ["_t"])[:, 0]
        ground = np.array([float(int(r["landed_state"]) == MAV_LANDED_STATE_ON_GROUND) for r in es])
        states["landed"] = (te, ground, float(ground[0]))
    if states:
        s["contact"] = contact_from_states(np.zeros(0), states)
    s["_params"] = params
    s["_rates"] = {k: topic_rate_hz(_arr(m[k], ["_t"])[:, 0])
                   for k in ("ATTITUDE_QUATERNION", "ATTITUDE", "LOCAL_POSITION_NED",
                             "HIGHRES_IMU", "SCALED_IMU", "RAW_IMU", "SERVO_OUTPUT_RAW",
                             "SYS_STATUS") if m.get(k)}  # fmt: skip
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
    params = s.get("_params", {})
    rates = s.get("_rates", {})
    lim = s.get("pwm_limits", (np.full(n, 1000.0), np.full(n, 2000.0)))
    contact_src = (
        "HEARTBEAT armed flag and EXTENDED_SYS_STATE landed_state"
        if is_tlog
        else "EV/ARM land state and arming"
    )
    meta = make_metadata(
        airframe="ardupilot" if not is_tlog else "mavlink-tlog",
        n_rotors=n,
        software_version=sim.__version__,
        record_rate_hz=rate_hz,
        extra={
            "importer": "sim.importers.mavlog",
            "source_file": p.name,
            "frames": "converted from NED/FRD to ENU/FLU",
            "log_format": "ardupilot-tlog" if is_tlog else "ardupilot-dataflash",
            "rotor_cmd": "(PWM - min) / (max - min), clipped to [0, 1]",
            "rotor_cmd_outputs": s.get("_outputs"),
            "pwm_limits_us": {
                "min": np.asarray(lim[0]).tolist(),
                "max": np.asarray(lim[1]).tolist(),
                "source": s.get("_pwm_source", "default 1000-2000 us"),
            },
            "board_trim_rad": {
                "x": params.get("AHRS_TRIM_X", 0.0),
                "y": params.get("AHRS_TRIM_Y", 0.0),
            },
            "board_trim": "recorded, not applied: the AHRS attitude is trimmed, the IMU is not",
            "contact": contact_src if "contact" in s else None,
            "ground_height_m": 0.0,
            "topic_rates_hz": rates,
            "actuator_rate_hz": rates.get("RCOU", rates.get("SERVO_OUTPUT_RAW")),
            "params": {k: params[k] for k in RECORDED_PARAMS if k in params},
            "t0_s": float(t[0]),
        },
    )
    rec = Recording.from_columns(meta, cols, source=str(p))
    check_conversion(rec)
    return rec
