"""PX4 ULog importer (pyulog): what the vehicle knew, onto one grid in ENU / FLU.

Topics (instance 0): ``vehicle_attitude.q`` (NED<-FRD), ``vehicle_local_position`` (x, y, z,
vx, vy, vz in NED; z = 0 at the EKF origin, normally the take-off point),
``vehicle_angular_velocity.xyz`` (FRD, rad/s; else ``sensor_combined.gyro_rad``),
``sensor_combined.accelerometer_m_s2`` (FRD specific force), ``actuator_outputs`` (PWM, us),
``battery_status.voltage_v`` / ``current_a``, ``vehicle_land_detected`` (``landed``,
``maybe_landed``, ``ground_contact``) and ``actuator_armed.armed`` (else
``vehicle_status.arming_state`` == 2, ARMED).

Columns: the contract's state columns; ``rotor_cmd_<i>`` = (pwm - min_i) / (max_i - min_i) in
[0, 1] with each output's limits from the log's parameters (``PWM_MAIN_MIN<n>`` /
``PWM_MAIN_MAX<n>`` when > 0, else ``PWM_MAIN_MIN``/``MAX``, else ``PWM_MIN``/``MAX``, else
1000/2000 us; :mod:`sim.importers.actuators`); ``battery_V``, ``battery_A``; ``contact``
= 1 while landed, maybe landed, in ground contact or disarmed (held between the
event-driven messages).

Which outputs are rotors: with control-allocation parameters (``PWM_MAIN_FUNC<n>`` = 101..112,
motor 1..12) the motor outputs in motor order; otherwise the outputs that move (at most 8).

Metadata (``extra``): ``pwm_limits_us``, ``rotor_cmd_outputs`` (output index of each
``rotor_cmd_<i>``), ``ca_rotors`` (``CA_ROTOR_COUNT`` and per rotor ``CA_ROTOR<i>_P{X,Y,Z}``
converted to body FLU, axis ``A{X,Y,Z}`` in FLU, ``KM`` and the spin it implies: KM > 0 is a
counter-clockwise rotor seen from above, +1 about FLU z), ``board_offsets_deg``
(``SENS_BOARD_{X,Y,Z}_OFF``: PX4 has already rotated the logged sensor data by them, so
they are recorded, not applied again; a thrust axis still tilted from the logged body frame
is a misalignment the diagnosis has to find), ``topic_rates_hz`` (mean logging rate of every
topic used), ``actuator_rate_hz``, ``params`` (hover throttle and airframe identifiers).
Times are ``timestamp`` in microseconds since boot; ``t_s`` starts at 0 (``t0_boot_s``).
"""

from __future__ import annotations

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
from sim.importers.frames import frd_to_flu, ned_to_enu, quat_ned_frd_to_enu_flu
from sim.importers.resample import interp, interp_quat, time_grid, topic_rate_hz
from sim.recording import Recording, make_metadata

ARMING_STATE_ARMED = 2  # vehicle_status.arming_state (PX4 msg/VehicleStatus.msg)
MOTOR_FUNC_FIRST = 101  # PWM_MAIN_FUNC<n>: 101 = Motor 1 ... 112 = Motor 12
RECORDED_PARAMS = ("SYS_AUTOSTART", "MAV_TYPE", "VT_TYPE", "CA_AIRFRAME", "MPC_THR_HOVER",
                   "THR_MDL_FAC", "CA_ROTOR_COUNT", "BAT_N_CELLS", "SENS_BOARD_ROT")  # fmt: skip


def _topic(ulog: Any, name: str, multi_id: int = 0) -> dict[str, np.ndarray] | None:
    for d in ulog.data_list:
        if d.name == name and d.multi_id == multi_id:
            return dict(d.data)
    return None


def _stack(d: dict[str, np.ndarray], fields: list[str]) -> np.ndarray:
    return np.stack([np.asarray(d[f], dtype=np.float64) for f in fields], axis=1)


def pwm_limits(params: dict[str, Any], outputs: list[int]) -> tuple[np.ndarray, np.ndarray]:
    """Per-output PWM (min, max) in us for 0-based ``outputs`` (see module docstring)."""

    def one(kind: str, ch: int) -> float:
        for key in (f"PWM_MAIN_{kind}{ch + 1}", f"PWM_MAIN_{kind}", f"PWM_{kind}"):
            v = params.get(key)
            if v is not None and float(v) > 0:
                return float(v)
        return PWM_MIN_US if kind == "MIN" else PWM_MAX_US

    return (np.array([one("MIN", c) for c in outputs]), np.array([one("MAX", c) for c in outputs]))


def ca_rotors(params: dict[str, Any]) -> dict[str, Any] | None:
    """``CA_ROTOR*`` geometry in body FLU (positions m, unit axes, KM, spin), or None."""
    n = params.get("CA_ROTOR_COUNT")
    if n is None or int(n) < 1:
        return None
    rotors = []
    for i in range(int(n)):
        g = [float(params.get(f"CA_ROTOR{i}_{k}", 0.0)) for k in ("PX", "PY", "PZ")]
        a = [float(params.get(f"CA_ROTOR{i}_{k}", d)) for k, d in (("AX", 0.0), ("AY", 0.0),
                                                                 ("AZ", -1.0))]  # fmt: skip
        km = float(params.get(f"CA_ROTOR{i}_KM", 0.05))
        na = float(np.linalg.norm(a)) or 1.0
        rotors.append({
            "position_B_m": [g[0], -g[1], -g[2]],  # FRD -> FLU
            "axis_B": [a[0] / na, -a[1] / na, -a[2] / na],
            "km": km,
            "spin": 1 if km >= 0 else -1,
            "ct": float(params.get(f"CA_ROTOR{i}_CT", 0.0)),
        })  # fmt: skip
    return {"count": int(n), "rotors": rotors}


def _rotor_outputs(params: dict[str, Any], outs: np.ndarray, n_rotors: int | None) -> list[int]:
    funcs = {c: int(params[f"PWM_MAIN_FUNC{c + 1}"]) for c in range(outs.shape[1])
             if f"PWM_MAIN_FUNC{c + 1}" in params}  # fmt: skip
    motors = sorted(
        (f, c) for c, f in funcs.items() if MOTOR_FUNC_FIRST <= f < MOTOR_FUNC_FIRST + 12
    )
    if motors and n_rotors is None:
        return [c for _, c in motors]
    if n_rotors is not None:
        return list(range(n_rotors))
    moving = [i for i in range(outs.shape[1]) if np.ptp(outs[:, i]) > 1.0]
    n = max(1, min(8, len(moving) if moving else outs.shape[1]))
    return moving[:n] if moving else list(range(n))


def _contact(ulog: Any, rates: dict[str, float]) -> tuple[np.ndarray, np.ndarray, float] | None:
    states: dict[str, tuple[np.ndarray, np.ndarray, float]] = {}
    land = _topic(ulog, "vehicle_land_detected")
    if land is not None:
        tl = land["timestamp"] * 1e-6
        rates["vehicle_land_detected"] = topic_rate_hz(tl)
        for k in ("landed", "maybe_landed", "ground_contact"):
            if k in land:
                states[k] = (tl, np.asarray(land[k], dtype=np.float64), 1.0)
    armed = _topic(ulog, "actuator_armed")
    st = _topic(ulog, "vehicle_status")
    if armed is not None and "armed" in armed:
        ta = armed["timestamp"] * 1e-6
        rates["actuator_armed"] = topic_rate_hz(ta)
        states["disarmed"] = (ta, 1.0 - np.asarray(armed["armed"], dtype=np.float64), 1.0)
    elif st is not None and "arming_state" in st:
        ts = st["timestamp"] * 1e-6
        rates["vehicle_status"] = topic_rate_hz(ts)
        dis = (np.asarray(st["arming_state"]) != ARMING_STATE_ARMED).astype(np.float64)
        states["disarmed"] = (ts, dis, 1.0)
    if not states:
        return None
    return contact_from_states(np.zeros(0), states)


def import_ulog(path: str | Path, rate_hz: float = 100.0, n_rotors: int | None = None) -> Recording:
    """Read a PX4 ULog into a recording (see module docstring).

    Parameters
    ----------
    path : ULog file.
    rate_hz : output grid rate, Hz.
    n_rotors : outputs to export as ``rotor_cmd_<i>`` (default: the motor outputs of the
        control allocation, else the outputs that move, at most 8).
    """
    from pyulog import ULog

    ulog = ULog(str(path))
    params = dict(ulog.initial_parameters)
    att = _topic(ulog, "vehicle_attitude")
    pos = _topic(ulog, "vehicle_local_position")
    if att is None or pos is None:
        raise ValueError(f"{path}: ULog has no vehicle_attitude / vehicle_local_position")
    wrate = _topic(ulog, "vehicle_angular_velocity")
    comb = _topic(ulog, "sensor_combined")
    act = _topic(ulog, "actuator_outputs")
    bat = _topic(ulog, "battery_status")
    rates: dict[str, float] = {}
    sig: dict[str, Any] = {}
    sig["q"] = (att["timestamp"] * 1e-6, _stack(att, [f"q[{i}]" for i in range(4)]))
    sig["p"] = (pos["timestamp"] * 1e-6, _stack(pos, ["x", "y", "z"]))
    sig["v"] = (pos["timestamp"] * 1e-6, _stack(pos, ["vx", "vy", "vz"]))
    rates["vehicle_attitude"] = topic_rate_hz(sig["q"][0])
    rates["vehicle_local_position"] = topic_rate_hz(sig["p"][0])
    if wrate is not None:
        sig["w"] = (wrate["timestamp"] * 1e-6, _stack(wrate, [f"xyz[{i}]" for i in range(3)]))
        rates["vehicle_angular_velocity"] = topic_rate_hz(sig["w"][0])
    elif comb is not None:
        sig["w"] = (comb["timestamp"] * 1e-6, _stack(comb, [f"gyro_rad[{i}]" for i in range(3)]))
    else:
        raise ValueError(f"{path}: ULog has no angular velocity")
    if comb is not None:
        sig["acc"] = (
            comb["timestamp"] * 1e-6,
            _stack(comb, [f"accelerometer_m_s2[{i}]" for i in range(3)]),
        )
        rates["sensor_combined"] = topic_rate_hz(sig["acc"][0])
    outputs: list[int] = []
    if act is not None:
        n_out = int(np.max(act["noutputs"]))
        outs = _stack(act, [f"output[{i}]" for i in range(min(max(n_out, 1), 16))])
        outputs = _rotor_outputs(params, outs, n_rotors)
        sig["cmd"] = (act["timestamp"] * 1e-6, outs[:, outputs])
        sig["pwm_limits"] = pwm_limits(params, outputs)
        rates["actuator_outputs"] = topic_rate_hz(sig["cmd"][0])
    if bat is not None:
        tb = bat["timestamp"] * 1e-6
        sig["bat"] = (tb, np.asarray(bat["voltage_v"], dtype=np.float64))
        if "current_a" in bat:
            sig["bat_A"] = (tb, np.asarray(bat["current_a"], dtype=np.float64))
        rates["battery_status"] = topic_rate_hz(tb)
    contact = _contact(ulog, rates)
    if contact is not None:
        sig["contact"] = contact
    core = ["q", "p", "v", "w"]
    t = time_grid([sig[k][0][0] for k in core], [sig[k][0][-1] for k in core], rate_hz)
    cols_out: dict[str, np.ndarray] = {"t_s": t - t[0]}
    p = ned_to_enu(interp(t, *sig["p"]))
    v = ned_to_enu(interp(t, *sig["v"]))
    q = quat_ned_frd_to_enu_flu(interp_quat(t, *sig["q"]))
    w = frd_to_flu(interp(t, *sig["w"]))
    for name, arr in (("p_W_m", p), ("v_W_mps", v), ("w_B_radps", w)):
        for j, c in enumerate("xyz"):
            cols_out[f"{name}_{c}"] = arr[:, j]
    for j, c in enumerate("wxyz"):
        cols_out[f"q_WB_{c}"] = q[:, j]
    if "acc" in sig:
        a = frd_to_flu(interp(t, *sig["acc"]))
        for j, c in enumerate("xyz"):
            cols_out[f"acc_B_mps2_{c}"] = a[:, j]
    n = add_actuator_columns(t, sig, cols_out)
    lim = sig.get("pwm_limits", (np.zeros(0), np.zeros(0)))
    board = {c: float(params.get(f"SENS_BOARD_{c.upper()}_OFF", 0.0)) for c in "xyz"}
    meta = make_metadata(
        airframe="px4-ulog",
        n_rotors=max(n, 1),
        software_version=sim.__version__,
        record_rate_hz=rate_hz,
        extra={
            "importer": "sim.importers.ulog",
            "source_file": Path(path).name,
            "log_format": "px4-ulog",
            "sys_name": str(ulog.msg_info_dict.get("sys_name", "")),
            "ver_hw": str(ulog.msg_info_dict.get("ver_hw", "")),
            "frames": "converted from NED/FRD to ENU/FLU",
            "rotor_cmd": "(PWM - min) / (max - min) per output, clipped to [0, 1]",
            "rotor_cmd_outputs": outputs,
            "pwm_limits_us": {"min": lim[0].tolist(), "max": lim[1].tolist()},
            "ca_rotors": ca_rotors(params),
            "board_offsets_deg": board,
            "board_offsets": "recorded, not applied: PX4 already rotated the logged sensor data",
            "contact": "landed | maybe_landed | ground_contact | disarmed" if contact else None,
            "ground_height_m": 0.0,
            "topic_rates_hz": rates,
            "actuator_rate_hz": rates.get("actuator_outputs"),
            "params": {k: params[k] for k in RECORDED_PARAMS if k in params},
            "t0_boot_s": float(t[0]),
        },
    )
    rec = Recording.from_columns(meta, cols_out, source=str(path))
    check_conversion(rec)
    return rec
