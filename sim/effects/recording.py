"""What the vehicle records: recording-level effects and sensor noise.

- ``thrust_axis_misalignment``: the log's body frame is the logging board's frame L, rotated
  from the thrust-axis frame B by ``R_BL = R_x(roll) R_y(pitch)`` (a board mounted askew):
  ``q_WL = q_WB (x) q_BL``, and the body-frame vectors ``w_B_radps``, ``acc_B_mps2`` become
  ``R_BL^T w_B``, ``R_BL^T f_B`` (applied first: the bias below is the board's own);
- ``imu_bias`` (and its one-axis forms ``imu_bias_x/_y/_z``): a constant ``b`` added to
  the specific force ``acc_B_mps2``;
- ``sensor_latency``: state and IMU columns (p, v, q, w, acc) delayed by ``tau`` relative to
  the rotor columns, ``y_rec(t) = y(t - tau)`` (linear interpolation, held at the start);
- ``steady_wind``: the wind columns are removed (the vehicle flew in wind nobody measured),
  together with the airspeed/alpha columns derived from them.

Sensor noise (docs/estimation.md, ``sim/sensors/params.py`` values) for truth-state flights:
white noise on accelerometer (175 ug/sqrt(Hz)), gyro (0.014 deg/s/sqrt(Hz)), rotor speed
(0.5 % + 1 rad/s), GPS-grade velocity (0.05 m/s) and position (0.02 m), attitude
(0.2 deg, an EKF's level), at the recording rate (std = density sqrt(f_s / 2)). With the
EKF (``ekf_columns``) the recording instead carries what the estimator produced.
"""

from __future__ import annotations

import math

import numpy as np

from sim.rotations import quat_mul

ROTOR_LOGS = ("speed", "command", "duty")
"""What a log carries about the rotors: measured speeds (``rotor_radps``, with the
commands), only the speed commands (``rotor_cmd_radps``, no ESC telemetry), or only the
duty the flight controller sent (``rotor_cmd`` = ``motor_V / V_0``) with the battery's
terminal voltage ``battery_V`` and current ``battery_A``."""

ACC_DENSITY = 175e-6 * 9.81  # m/s^2/sqrt(Hz), BMI088
GYRO_DENSITY = math.radians(0.014)  # rad/s/sqrt(Hz), BMI088
ROTOR_REL = 0.005
ROTOR_ABS = 1.0  # rad/s
VEL_STD = 0.05  # m/s
POS_STD = 0.02  # m
ATT_STD = math.radians(0.2)  # rad

_STATE_GROUPS = (("p_W_m", "xyz"), ("v_W_mps", "xyz"), ("q_WB", "wxyz"), ("w_B_radps", "xyz"),
                 ("acc_B_mps2", "xyz"))  # fmt: skip


def apply_recording_effects(
    cols: dict[str, np.ndarray], effects: dict[str, dict[str, float]]
) -> dict[str, np.ndarray]:
    """Columns with the recording effects of an airframe file applied (a new dict)."""
    out = dict(cols)
    if "thrust_axis_misalignment" in effects:
        m = effects["thrust_axis_misalignment"]
        out = misaligned_board(out, m.get("roll_rad", 0.0), m.get("pitch_rad", 0.0))
    for eid in ("imu_bias", "imu_bias_x", "imu_bias_y", "imu_bias_z"):
        b = effects.get(eid)
        if b is None:
            continue
        for c in "xyz":
            out[f"acc_B_mps2_{c}"] = out[f"acc_B_mps2_{c}"] + b.get(f"b_{c}_mps2", 0.0)
    if "sensor_latency" in effects:
        tau = effects["sensor_latency"].get("tau_s", 0.0)
        t = out["t_s"]
        for g, comps in _STATE_GROUPS:
            for c in comps:
                name = f"{g}_{c}"
                if name in out:
                    out[name] = np.interp(t - tau, t, out[name])
        qn = np.stack([out[f"q_WB_{c}"] for c in "wxyz"], 1)
        qn /= np.linalg.norm(qn, axis=1, keepdims=True)
        for j, c in enumerate("wxyz"):
            out[f"q_WB_{c}"] = qn[:, j]
    if "steady_wind" in effects:
        for name in [n for n in out if n.startswith("wind_W_mps_")] + ["airspeed_mps", "alpha_rad"]:
            out.pop(name, None)
    return out


def board_rotation(roll_rad: float, pitch_rad: float) -> np.ndarray:
    """``R_BL = R_x(roll_rad) R_y(pitch_rad)`` (3, 3): board frame L in the thrust frame B."""
    cr, sr = math.cos(roll_rad), math.sin(roll_rad)
    cp, sp = math.cos(pitch_rad), math.sin(pitch_rad)
    Rx = np.array([[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]])
    Ry = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
    return Rx @ Ry


def misaligned_board(
    cols: dict[str, np.ndarray], roll_rad: float, pitch_rad: float
) -> dict[str, np.ndarray]:
    """Columns as a board rotated by ``R_BL`` (:func:`board_rotation`) from the thrust
    frame records them: attitude ``q_WL = q_WB (x) q_BL``, rates and specific force
    ``R_BL^T x_B`` (a new dict)."""
    out = dict(cols)
    R = board_rotation(roll_rad, pitch_rad)
    hr, hp = 0.5 * roll_rad, 0.5 * pitch_rad
    q_x = np.array([math.cos(hr), math.sin(hr), 0.0, 0.0])
    q_y = np.array([math.cos(hp), 0.0, math.sin(hp), 0.0])
    q_BL = quat_mul(q_x[None, :], q_y[None, :])
    q = np.stack([cols[f"q_WB_{c}"] for c in "wxyz"], 1)
    qL = quat_mul(q, np.repeat(q_BL, q.shape[0], axis=0))
    for j, c in enumerate("wxyz"):
        out[f"q_WB_{c}"] = qL[:, j]
    for g in ("w_B_radps", "acc_B_mps2"):
        if f"{g}_x" not in cols:
            continue
        v = np.stack([cols[f"{g}_{c}"] for c in "xyz"], 1) @ R  # rows: (R^T v)^T
        for j, c in enumerate("xyz"):
            out[f"{g}_{c}"] = v[:, j]
    return out


def realigned_board(
    cols: dict[str, np.ndarray], roll_rad: float, pitch_rad: float
) -> dict[str, np.ndarray]:
    """The exact inverse of :func:`misaligned_board`: board-frame columns rotated back into
    the thrust frame, ``q_WB = q_WL (x) q_BL^-1``, ``x_B = R_BL x_L`` (a new dict)."""
    out = dict(cols)
    R = board_rotation(roll_rad, pitch_rad)
    hr, hp = 0.5 * roll_rad, 0.5 * pitch_rad
    q_BL = quat_mul(np.array([math.cos(hr), math.sin(hr), 0.0, 0.0]),
                    np.array([math.cos(hp), 0.0, math.sin(hp), 0.0]))  # fmt: skip
    q_LB = q_BL * np.array([1.0, -1.0, -1.0, -1.0])
    q = np.stack([cols[f"q_WB_{c}"] for c in "wxyz"], 1)
    qB = quat_mul(q, q_LB[None, :])
    for j, c in enumerate("wxyz"):
        out[f"q_WB_{c}"] = qB[:, j]
    for g in ("w_B_radps", "acc_B_mps2"):
        if f"{g}_x" not in cols:
            continue
        v = np.stack([cols[f"{g}_{c}"] for c in "xyz"], 1) @ R.T  # rows: (R v)^T
        for j, c in enumerate("xyz"):
            out[f"{g}_{c}"] = v[:, j]
    return out


def realigned_recording(rec, roll_rad: float, pitch_rad: float):
    """A :class:`~sim.recording.Recording` re-expressed in the thrust frame for a board
    misalignment of (``roll_rad``, ``pitch_rad``) (:func:`realigned_board`)."""
    from sim.recording import Recording

    cols = realigned_board(dict(rec.columns), roll_rad, pitch_rad)
    return Recording.from_columns(rec.meta, cols, source=rec.source)


def add_sensor_noise(
    cols: dict[str, np.ndarray], rng: np.random.Generator, rate_hz: float
) -> dict[str, np.ndarray]:
    """Columns as a noisy sensor suite would record them (see module docstring)."""
    out = dict(cols)
    n = len(out["t_s"])
    k = math.sqrt(rate_hz / 2.0)
    for c in "xyz":
        out[f"acc_B_mps2_{c}"] = out[f"acc_B_mps2_{c}"] + ACC_DENSITY * k * rng.standard_normal(n)
        out[f"w_B_radps_{c}"] = out[f"w_B_radps_{c}"] + GYRO_DENSITY * k * rng.standard_normal(n)
        out[f"v_W_mps_{c}"] = out[f"v_W_mps_{c}"] + VEL_STD * rng.standard_normal(n)
        out[f"p_W_m_{c}"] = out[f"p_W_m_{c}"] + POS_STD * rng.standard_normal(n)
    i = 0
    while f"rotor_radps_{i}" in out:
        om = out[f"rotor_radps_{i}"]
        out[f"rotor_radps_{i}"] = om + (ROTOR_REL * np.abs(om) + ROTOR_ABS) * rng.standard_normal(n)
        i += 1
    q = np.stack([out[f"q_WB_{c}"] for c in "wxyz"], 1)
    dth = ATT_STD * rng.standard_normal((n, 3))
    dq = np.concatenate([np.ones((n, 1)), 0.5 * dth], axis=1)
    dq /= np.linalg.norm(dq, axis=1, keepdims=True)
    qn = quat_mul(q, dq)
    for j, c in enumerate("wxyz"):
        out[f"q_WB_{c}"] = qn[:, j]
    return out


def ekf_columns(cols: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Replace truth columns by what the EKF flight logged: estimated p, v, q, the gyro and
    accelerometer samples minus the estimated biases, the ESC rotor speeds."""
    out = dict(cols)
    for c in "xyz":
        out[f"p_W_m_{c}"] = cols[f"est_p_W_m_{c}"]
        out[f"v_W_mps_{c}"] = cols[f"est_v_W_mps_{c}"]
        out[f"w_B_radps_{c}"] = cols[f"imu_gyro_radps_{c}"] - cols[f"est_gyro_bias_radps_{c}"]
        out[f"acc_B_mps2_{c}"] = cols[f"imu_acc_mps2_{c}"] - cols[f"est_acc_bias_mps2_{c}"]
    for c in "wxyz":
        out[f"q_WB_{c}"] = cols[f"est_q_WB_{c}"]
    i = 0
    while f"esc_radps_{i}" in cols:
        out[f"rotor_radps_{i}"] = cols[f"esc_radps_{i}"]
        i += 1
    return {k: v for k, v in out.items() if not (k.startswith("est_") or k.startswith("imu_"))}


def rotor_log_columns(
    cols: dict[str, np.ndarray], mode: str, M, n_rotors: int
) -> dict[str, np.ndarray]:
    """Columns reduced to what a log of kind ``mode`` (:data:`ROTOR_LOGS`) carries.

    For ``duty`` the terminal voltage is recomputed per row from the recorded motor
    voltages and rotor speeds with the plant's battery model
    (:func:`sim.effects.kernel.terminal_voltage`; the nominal 12 V without ``battery_sag``)
    and the current is the battery power over it (``power_W`` is the battery's output).
    """
    if mode not in ROTOR_LOGS:
        raise ValueError(f"field 'rotor_log': value {mode!r} (known: {', '.join(ROTOR_LOGS)})")
    out = dict(cols)
    if mode == "speed":
        return out
    n = n_rotors
    omega = np.stack([cols[f"rotor_radps_{i}"] for i in range(n)], 1)
    for i in range(n):
        out.pop(f"rotor_radps_{i}", None)
    if mode == "command":
        return out
    from sim.effects.kernel import terminal_voltage

    u = np.stack([cols[f"motor_V_{i}"] for i in range(n)], 1)
    V = np.array([terminal_voltage(M, u[k], omega[k]) for k in range(u.shape[0])])
    for i in range(n):
        out.pop(f"rotor_cmd_radps_{i}", None)
        out[f"rotor_cmd_{i}"] = u[:, i] / M.V_batt
    out["battery_V"] = V
    out["battery_A"] = cols["power_W"] / V
    return out
