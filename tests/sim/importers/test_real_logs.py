"""Importers on the real logs in ../shared/data/real-logs (PX4 ULog, ArduPilot dataflash).

The frame check: while the vehicle sits still, an accelerometer reads the reaction to
gravity, f_B = R_WB^T (0, 0, +g) in the twin's ENU/FLU convention (docs/recording-format.md),
so the imported specific force must agree with the imported attitude to a few percent of g.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from sim.importers import check_contract, load_any
from sim.recording import read_recording, write_recording
from sim.rotations import quat_to_rotmat

LOGS = Path(__file__).resolve().parents[4] / "shared" / "data" / "real-logs"
AIRFRAMES = Path(__file__).resolve().parents[3] / "missions" / "airframes"
ULG = LOGS / "sample_log_small.ulg"
BIN = LOGS / "00000081.BIN"

pytestmark = pytest.mark.skipif(not LOGS.exists(), reason="real logs not available")


def _gravity_consistency(rec) -> float:
    """Median |f_B - R^T (0,0,g)| over the quietest 10 % of samples (by |w|), m/s^2."""
    w = np.linalg.norm(rec.vec("w_B_radps"), axis=1)
    calm = w <= np.quantile(w, 0.1)
    R = quat_to_rotmat(rec.quat("q_WB")[calm])
    g_B = np.einsum("nji,j->ni", R, np.array([0.0, 0.0, 9.81]))
    return float(np.median(np.linalg.norm(rec.vec("acc_B_mps2")[calm] - g_B, axis=1)))


@pytest.mark.parametrize("path", [ULG, BIN], ids=["ulog", "dataflash"])
def test_real_log_imports_in_contract_and_frames(path: Path, tmp_path: Path) -> None:
    rec = load_any(path)
    assert check_contract(rec) == "rotor_cmd"
    assert rec.n_samples > 100
    q = rec.quat("q_WB")
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-9)
    # attitude and accelerometer agree about where "up" is: ENU/FLU conversion is right
    assert _gravity_consistency(rec) < 0.6  # 6 % of g (vibration, bias)
    cmd = rec.per_rotor("rotor_cmd") if rec.has_per_rotor("rotor_cmd") else None
    assert cmd is None or (cmd.min() >= 0.0 and cmd.max() <= 1.0)
    # over 1 s windows, position moves by the integral of velocity (same frame, same
    # signs, same clock); EKF position corrections make longer spans drift apart
    p = rec.vec("p_W_m")
    v = rec.vec("v_W_mps")
    t = rec.t_s
    k = round(1.0 / np.median(np.diff(t)))
    from scipy.integrate import cumulative_trapezoid

    integ = cumulative_trapezoid(v, t, axis=0, initial=0.0)
    err = (p[k:] - p[:-k]) - (integ[k:] - integ[:-k])
    moved = np.abs(p[k:] - p[:-k])
    assert np.median(np.abs(err)) < 0.25
    if moved.max() > 0.5:  # a sign error would make the error as large as the motion
        assert np.median(np.abs(err[moved > 0.3])) < 0.5 * np.median(moved[moved > 0.3])
    # round trip through the CSV contract
    out = write_recording(tmp_path / "imported.csv", rec.meta, rec.columns)
    back = read_recording(out)
    np.testing.assert_allclose(back.vec("p_W_m"), p, rtol=1e-8, atol=1e-9)


def test_ulog_z_drifts_on_the_ground_and_dataflash_flies() -> None:
    """The ULog's local z spans about a metre (estimator drift: the vehicle sits on the
    ground, see the land-state test); the ArduCopter log climbs several metres in AltHold
    (its NED 'PD' went negative)."""
    u = load_any(ULG)
    z = u.vec("p_W_m")[:, 2]
    assert 0.7 < np.ptp(z) < 1.8
    a = load_any(BIN)
    za = a.vec("p_W_m")[:, 2]
    assert za.max() - za.min() > 3.0
    assert a.n_rotors == 4


def _bin_messages(types: list[str]) -> dict[str, list[dict]]:
    from pymavlink import mavutil

    c = mavutil.mavlink_connection(str(BIN))
    out: dict[str, list[dict]] = {t: [] for t in types}
    while (m := c.recv_match(type=types)) is not None:
        out[m.get_type()].append(m.to_dict())
    return out


def test_dataflash_airborne_time_is_the_logs_own_land_state() -> None:
    """ArduCopter's own events: NOT_LANDED (EV 28) .. LAND_COMPLETE_MAYBE (EV 17), ids from
    AP_Logger LogStructure.h. The imported contact column is airborne exactly then, and
    locate uses only airborne samples (ground time excluded)."""
    from sim.diagnosis.locate import locate
    from sim.diagnosis.models import load_model

    ev = {int(e["Id"]): e["TimeUS"] * 1e-6 for e in _bin_messages(["EV"])["EV"]}
    t_up, t_down = ev[28], ev[17]
    rec = load_any(BIN)
    t_boot = rec.t_s + rec.meta["extra"]["t0_s"]
    air = rec.columns["contact"] < 0.5
    dt = float(np.median(np.diff(rec.t_s)))
    assert abs(air.sum() * dt - (t_down - t_up)) <= 2 * dt
    assert t_boot[air].min() >= t_up - dt and t_boot[air].max() <= t_down + dt
    model, _ = load_model(str(AIRFRAMES / "arducopter-quad-x.yaml"))
    L = locate(rec, model)
    assert L.used.sum() > 0 and not np.any(L.used & ~air)
    assert L.ground["dropped_ground"] == int((~air).sum())


def test_ulog_airborne_time_is_the_logs_own_land_detector() -> None:
    """PX4's vehicle_land_detected and actuator_armed, read here with pyulog: airborne only
    while none of landed / maybe_landed / ground_contact is set and the vehicle is armed.
    In this log that is 22.73 .. 23.27 s of boot time (a spin-up), not the 6 s "hop" that
    the estimator's drifting z suggests."""
    from pyulog import ULog

    u = ULog(str(ULG))
    land = next(d.data for d in u.data_list if d.name == "vehicle_land_detected")
    t_l = land["timestamp"] * 1e-6
    free = (land["landed"] == 0) & (land["maybe_landed"] == 0) & (land["ground_contact"] == 0)
    i = int(np.flatnonzero(free)[0])
    t_up, t_down = t_l[i], t_l[i + 1]  # the one airborne spell: until the next message
    rec = load_any(ULG)
    t_boot = rec.t_s + rec.meta["extra"]["t0_boot_s"]
    air = rec.columns["contact"] < 0.5
    dt = float(np.median(np.diff(rec.t_s)))
    assert abs(air.sum() * dt - (t_down - t_up)) <= 2 * dt
    assert t_boot[air].min() >= t_up - dt and t_boot[air].max() <= t_down + dt


def test_battery_current_and_pwm_limits_imported() -> None:
    """BAT.Curr becomes battery_A (same values at the BAT times), commands use the log's
    MOT_PWM_MIN/MAX = 1100/1900 (hand: (PWM - 1100) / 800), and the current rises with the
    commands (the motors draw it): correlation over the airborne samples."""
    m = _bin_messages(["BAT", "RCOU", "PARM"])
    par = {p["Name"]: p["Value"] for p in m["PARM"]}
    assert (par["MOT_PWM_MIN"], par["MOT_PWM_MAX"]) == (1100.0, 1900.0)
    rec = load_any(BIN)
    t_boot = rec.t_s + rec.meta["extra"]["t0_s"]
    bat = [b for b in m["BAT"] if b["Inst"] == 0]
    tb = np.array([b["TimeUS"] for b in bat]) * 1e-6
    cur = np.array([b["Curr"] for b in bat])
    k = (tb > t_boot[0]) & (tb < t_boot[-1])
    np.testing.assert_allclose(np.interp(tb[k], t_boot, rec.columns["battery_A"]), cur[k],
                               atol=0.05 * cur.max())  # fmt: skip
    assert rec.columns["battery_A"].max() > 10.0  # ~22 A peak in AltHold
    tr = np.array([r["TimeUS"] for r in m["RCOU"]]) * 1e-6
    c1 = np.array([r["C1"] for r in m["RCOU"]], dtype=float)
    pwm_on_grid = np.interp(t_boot, tr, c1)  # the grid's linear interpolation of RCOU.C1
    hand = np.clip((pwm_on_grid - 1100.0) / 800.0, 0, 1)
    np.testing.assert_allclose(rec.columns["rotor_cmd_0"], hand, atol=1e-9)
    air = rec.columns["contact"] < 0.5
    s = rec.indexed("rotor_cmd")[air].sum(axis=1)
    assert np.corrcoef(s, rec.columns["battery_A"][air])[0, 1] > 0.5
    assert rec.meta["extra"]["topic_rates_hz"]["RCOU"] == pytest.approx(
        (len(tr) - 1) / (tr[-1] - tr[0]), rel=1e-3
    )
    u = load_any(ULG)
    assert "battery_A" in u.columns and u.meta["extra"]["actuator_rate_hz"] == pytest.approx(
        10, abs=0.5
    )


def test_wrong_conversions_are_refused() -> None:
    """The checks every importer runs refuse the conversions a converter gets wrong: the
    accelerometer left in FRD (z down), velocity left in NED beside ENU position."""
    from sim.importers import ContractError
    from sim.importers.checks import check_conversion
    from sim.recording import Recording

    rec = load_any(BIN)
    check_conversion(rec)  # the importer's own output passes
    frd = dict(rec.columns)
    frd["acc_B_mps2_y"] = -frd["acc_B_mps2_y"]
    frd["acc_B_mps2_z"] = -frd["acc_B_mps2_z"]
    with pytest.raises(ContractError, match="field 'acc_B_mps2_z'"):
        check_conversion(Recording(rec.meta, frd, "frd"))
    ned = dict(rec.columns)
    ned["v_W_mps_x"], ned["v_W_mps_y"] = rec.columns["v_W_mps_y"], rec.columns["v_W_mps_x"]
    ned["v_W_mps_z"] = -rec.columns["v_W_mps_z"]
    with pytest.raises(ContractError, match="field 'v_W_mps_x'"):
        check_conversion(Recording(rec.meta, ned, "ned"))
