"""PX4 ULog importer (pyulog): attitude, local position, angular velocity, accelerometer,
actuator outputs and battery voltage onto one grid, converted to ENU / FLU.

Topics: ``vehicle_attitude.q`` (NED<-FRD), ``vehicle_local_position`` (x, y, z, vx, vy, vz in
NED), ``vehicle_angular_velocity.xyz`` (FRD, rad/s), ``sensor_combined.accelerometer_m_s2``
(FRD specific force), ``actuator_outputs`` (PWM, us) -> ``rotor_cmd_<i>`` = (pwm - 1000) /
1000 clipped to [0, 1] for the first ``n_rotors`` outputs, ``battery_status.voltage_v``.
Times are ``timestamp`` in microseconds since boot; ``t_s`` starts at 0.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

import sim
from sim.importers.actuators import add_actuator_columns
from sim.importers.frames import frd_to_flu, ned_to_enu, quat_ned_frd_to_enu_flu
from sim.importers.resample import interp, interp_quat, time_grid
from sim.recording import Recording, make_metadata


def _topic(ulog: Any, name: str, multi_id: int = 0) -> dict[str, np.ndarray] | None:
    for d in ulog.data_list:
        if d.name == name and d.multi_id == multi_id:
            return dict(d.data)
    return None


def _stack(d: dict[str, np.ndarray], fields: list[str]) -> np.ndarray:
    return np.stack([np.asarray(d[f], dtype=np.float64) for f in fields], axis=1)


def import_ulog(path: str | Path, rate_hz: float = 100.0, n_rotors: int | None = None) -> Recording:
    """Read a PX4 ULog into a recording (see module docstring).

    Parameters
    ----------
    path : ULog file.
    rate_hz : output grid rate, Hz.
    n_rotors : rotors to export from ``actuator_outputs`` (default: outputs that move,
        at most 8).
    """
    from pyulog import ULog

    ulog = ULog(str(path))
    att = _topic(ulog, "vehicle_attitude")
    pos = _topic(ulog, "vehicle_local_position")
    if att is None or pos is None:
        raise ValueError(f"{path}: ULog has no vehicle_attitude / vehicle_local_position")
    rates = _topic(ulog, "vehicle_angular_velocity")
    comb = _topic(ulog, "sensor_combined")
    act = _topic(ulog, "actuator_outputs")
    bat = _topic(ulog, "battery_status")
    sig: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    sig["q"] = (att["timestamp"] * 1e-6, _stack(att, [f"q[{i}]" for i in range(4)]))
    sig["p"] = (pos["timestamp"] * 1e-6, _stack(pos, ["x", "y", "z"]))
    sig["v"] = (pos["timestamp"] * 1e-6, _stack(pos, ["vx", "vy", "vz"]))
    if rates is not None:
        sig["w"] = (rates["timestamp"] * 1e-6, _stack(rates, [f"xyz[{i}]" for i in range(3)]))
    elif comb is not None:
        sig["w"] = (comb["timestamp"] * 1e-6, _stack(comb, [f"gyro_rad[{i}]" for i in range(3)]))
    else:
        raise ValueError(f"{path}: ULog has no angular velocity")
    if comb is not None:
        sig["acc"] = (
            comb["timestamp"] * 1e-6,
            _stack(comb, [f"accelerometer_m_s2[{i}]" for i in range(3)]),
        )
    if act is not None:
        n_out = int(np.max(act["noutputs"]))
        outs = _stack(act, [f"output[{i}]" for i in range(min(n_out, 16))])
        if n_rotors is None:
            moving = [i for i in range(outs.shape[1]) if np.ptp(outs[:, i]) > 1.0]
            n_rotors = max(1, min(8, len(moving) if moving else outs.shape[1]))
            cols = moving[:n_rotors] if moving else list(range(n_rotors))
        else:
            cols = list(range(n_rotors))
        sig["cmd"] = (act["timestamp"] * 1e-6, outs[:, cols])
    if bat is not None:
        sig["bat"] = (bat["timestamp"] * 1e-6, np.asarray(bat["voltage_v"], dtype=np.float64))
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
    meta = make_metadata(
        airframe="px4-ulog",
        n_rotors=max(n, 1),
        software_version=sim.__version__,
        record_rate_hz=rate_hz,
        extra={
            "importer": "sim.importers.ulog",
            "source_file": Path(path).name,
            "sys_name": str(ulog.msg_info_dict.get("sys_name", "")),
            "frames": "converted from NED/FRD to ENU/FLU",
            "rotor_cmd": "(PWM - 1000 us) / 1000 us, clipped to [0, 1]",
            "t0_boot_s": float(t[0]),
        },
    )
    return Recording.from_columns(meta, cols_out, source=str(path))
