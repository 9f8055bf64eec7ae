"""Importer rules on hand-made inputs: PWM limits, CA_ROTOR geometry, land-state events,
held states, quaternion norms, the airborne rule, unit labels, airframe resolution."""

from __future__ import annotations

import json
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from sim.diagnosis.locate import airborne_mask, envelope_label
from sim.importers.actuators import pwm_to_command
from sim.importers.csv_contract import ContractError, ContractWarning, check_quaternion
from sim.importers.mavlog import contact_events
from sim.importers.mavlog import pwm_limits as ap_pwm_limits
from sim.importers.resample import interp_hold, topic_rate_hz
from sim.importers.ulog import ca_rotors
from sim.importers.ulog import pwm_limits as px4_pwm_limits
from sim.recording import Recording, make_metadata


def _rec(z: np.ndarray, extra: dict | None = None, contact: np.ndarray | None = None,
         q_scale: float = 1.0) -> Recording:  # fmt: skip
    n = len(z)
    cols: dict[str, np.ndarray] = {"t_s": np.arange(n) * 0.01}
    for g in ("p_W_m", "v_W_mps", "w_B_radps"):
        for c in "xyz":
            cols[f"{g}_{c}"] = np.zeros(n)
    cols["p_W_m_z"] = np.asarray(z, dtype=float)
    for c in "wxyz":
        cols[f"q_WB_{c}"] = np.full(n, q_scale) if c == "w" else np.zeros(n)
    cols["rotor_cmd_0"] = np.full(n, 0.5)
    if contact is not None:
        cols["contact"] = contact
    meta = make_metadata(airframe="x", n_rotors=1, software_version="t", record_rate_hz=100,
                         extra=extra or {})  # fmt: skip
    return Recording.from_columns(meta, cols)


def test_px4_pwm_limits_per_output_then_global_then_default() -> None:
    # PX4: PWM_MAIN_MIN<n> = -1 means "not set", then PWM_MAIN_MIN, then PWM_MIN
    params = {"PWM_MAIN_MIN1": -1, "PWM_MAIN_MIN": 1075, "PWM_MIN": 1000,
              "PWM_MAIN_MAX2": 1900, "PWM_MAX": 2000}  # fmt: skip
    lo, hi = px4_pwm_limits(params, [0, 1])
    assert lo.tolist() == [1075.0, 1075.0] and hi.tolist() == [2000.0, 1900.0]
    lo, hi = px4_pwm_limits({}, [0])
    assert (lo[0], hi[0]) == (1000.0, 2000.0)
    # 1487.5 us on 1075..1900 is halfway: (1487.5 - 1075) / 825 = 0.5
    assert pwm_to_command(np.array([[1487.5]]), np.array([1075.0]), np.array([1900.0]))[0, 0] == 0.5


def test_ardupilot_pwm_limits_mot_then_throttle_channel() -> None:
    lo, hi, src = ap_pwm_limits({"MOT_PWM_MIN": 1100, "MOT_PWM_MAX": 1900}, 4)
    assert (lo[0], hi[0], src) == (1100, 1900, "MOT_PWM_MIN/MAX")
    lo, hi, src = ap_pwm_limits({"MOT_PWM_MIN": 0, "MOT_PWM_MAX": 0, "RC3_MIN": 982,
                                 "RC3_MAX": 2006}, 4)  # fmt: skip
    assert (lo[0], hi[0], src) == (982, 2006, "RC3_MIN/MAX")


def test_ca_rotor_geometry_frd_to_flu_and_spin_from_km() -> None:
    # PX4 SITL quad X (sample_px4_events.ulg): rotor 0 front-right (FRD y > 0), KM > 0
    # = counter-clockwise seen from above = +1 about FLU z; axis FRD (0, 0, -1) = FLU +z
    p = {"CA_ROTOR_COUNT": 2, "CA_ROTOR0_PX": 0.1515, "CA_ROTOR0_PY": 0.245, "CA_ROTOR0_KM": 0.05,
         "CA_ROTOR0_AZ": -1.0, "CA_ROTOR1_PX": 0.1515, "CA_ROTOR1_PY": -0.245,
         "CA_ROTOR1_KM": -0.05, "CA_ROTOR1_AZ": -1.0}  # fmt: skip
    ca = ca_rotors(p)
    assert ca is not None and ca["count"] == 2
    r0, r1 = ca["rotors"]
    assert r0["position_B_m"] == pytest.approx([0.1515, -0.245, 0.0])
    assert r0["axis_B"] == pytest.approx([0.0, 0.0, 1.0])
    assert (r0["spin"], r1["spin"]) == (1, -1)
    assert ca_rotors({}) is None


def test_ardupilot_land_events_and_state_before_the_first() -> None:
    # a log that starts armed on the ground (logging begins at arming): NOT_LANDED at 10 s,
    # LAND_COMPLETE_MAYBE at 30 s, DISARMED at 33 s
    ev = {"EV": [{"TimeUS": 10e6, "Id": 28}, {"TimeUS": 30e6, "Id": 17},
                 {"TimeUS": 33e6, "Id": 11}]}  # fmt: skip
    c = contact_events(ev)
    assert c is not None
    t = np.array([5.0, 10.5, 29.0, 31.0, 34.0])
    on = interp_hold(t, c[0], c[1], c[2])
    assert on.tolist() == [1.0, 0.0, 0.0, 1.0, 1.0]
    # a log that starts in the air: its first land event is LAND_COMPLETE
    c2 = contact_events({"EV": [{"TimeUS": 4e6, "Id": 18}]})
    assert c2 is not None
    assert interp_hold(np.array([1.0, 5.0]), c2[0], c2[1], c2[2]).tolist() == [0.0, 1.0]


def test_interp_hold_and_topic_rate() -> None:
    y = interp_hold(
        np.array([0.0, 1.0, 1.5, 3.0]), np.array([1.0, 2.0]), np.array([5.0, 7.0]), -1.0
    )
    assert y.tolist() == [-1.0, 5.0, 5.0, 7.0]
    assert topic_rate_hz(np.arange(11) * 0.1) == pytest.approx(10.0)


def test_quaternion_norm_renormalised_with_warning_or_refused() -> None:
    rec = _rec(np.full(60, 2.0), q_scale=1.013)
    with pytest.warns(ContractWarning, match="norm up to 1.0130"):
        check_quaternion(rec)
    assert np.allclose(rec.columns["q_WB_w"], 1.0)
    assert "1.0130" in rec.meta["extra"]["import_warnings"][0]
    bad = _rec(np.full(60, 2.0), q_scale=1.06)
    with pytest.raises(ContractError, match=r"field 'q_WB_w': quaternion norm 1\.0600"):
        check_quaternion(bad)


def test_airborne_rule_never_drops_flight_at_altitude() -> None:
    # a flight that never goes below 0.92 m: with the ground at z = 0 nothing is dropped
    # (the old rule dropped everything within 0.3 m of the lowest point)
    z = 0.92 + 1.0 * np.sin(np.linspace(0, 3, 300)) ** 2
    air, gz, info = airborne_mask(_rec(z))
    assert air.all() and gz == 0.0 and info["dropped_ground"] == 0
    # metadata ground height: 1.0 m ground -> the samples below 1.3 m are on the ground
    _, gz2, info2 = airborne_mask(_rec(z, extra={"ground_height_m": 1.0}))
    assert gz2 == 1.0 and info2["dropped_ground"] == int(np.sum(z - 1.0 <= 0.3))
    assert "dropped" in info2["message"] and "ground_height_m" in info2["message"]
    # a contact column wins: ground height = median z while in contact
    contact = (np.arange(300) < 100).astype(float)
    air3, gz3, _ = airborne_mask(_rec(z, contact=contact))
    assert air3.sum() == 200 and gz3 == pytest.approx(np.median(z[:100]))


def test_statement_units_follow_the_input_kind() -> None:
    cmd = SimpleNamespace(rotor_source="rotor_cmd", envelope={"rotor_radps": np.array([0.2, 0.6])})
    assert envelope_label(cmd, "rotor_radps") == ("rotor command", "")
    assert envelope_label(cmd, "advance_ratio") == ("horizontal airspeed", "m/s")
    spd = SimpleNamespace(rotor_source="rotor_radps", envelope={"rotor_radps": np.array([300.0])})
    assert envelope_label(spd, "rotor_radps") == ("rotor", "rad/s")
    assert envelope_label(spd, "advance_ratio") == ("advance_ratio", "")


def test_wing_block_missing_key_is_one_line() -> None:
    from sim.diagnosis.nominal_generic import GenericFileError, parse_generic

    d = {"mass_kg": 1.0, "J_B_kgm2": [0.01, 0.01, 0.02], "rotor_radius_m": 0.1,
         "rotors": [{"position_B_m": [0.1, 0.0, 0.0], "spin": 1}],
         "thrust": {"input": "rotor_cmd", "k_N": 10.0},
         "wing": {"area_m2": 0.1, "cd0": 0.05, "cd_alpha2": 1.0}}  # fmt: skip
    with pytest.raises(GenericFileError, match=r"field 'wing\.cl_alpha_per_rad': missing"):
        parse_generic(d, "f.yaml")


def test_airframe_resolution_before_import(tmp_path: Path) -> None:
    from server.cli.diagnose import resolve_airframe

    # a flight log is refused before it is read (the file need not even exist)
    with pytest.raises(ValueError, match=r"twin airframe-from-log .*nothere\.ulg --out FILE"):
        resolve_airframe(tmp_path / "nothere.ulg", None)
    # a sidecar's airframe name resolves to a file next to the recording
    csv = tmp_path / "flight.csv"
    csv.write_text("t_s\n0\n")
    (tmp_path / "flight.meta.json").write_text(json.dumps({"airframe": "my-quad"}))
    with pytest.raises(ValueError, match="no file my-quad"):
        resolve_airframe(csv, None)
    (tmp_path / "my-quad.yaml").write_text("kind: multirotor\n")
    assert resolve_airframe(csv, None) == str(tmp_path / "my-quad.yaml")
    assert resolve_airframe(csv, "white") == "white"


def test_window_and_heldout_arguments() -> None:
    from server.cli.diagnose import parse_window, split_heldout

    assert parse_window("3:12.5") == (3.0, 12.5)
    assert parse_window(":5") == (float("-inf"), 5.0)
    with pytest.raises(ValueError, match="field 'window': value '5:3': T1 must be after T0"):
        parse_window("5:3")
    with pytest.raises(ValueError, match="field 'window': value 'abc'"):
        parse_window("abc")
    assert split_heldout("a/b.bin@20:40") == (Path("a/b.bin"), (20.0, 40.0))
    assert split_heldout("a/b@c.csv") == (Path("a/b@c.csv"), None)


def test_airframe_from_px4_ca_geometry_and_hover_calibration() -> None:
    """A PX4 log with CA_ROTOR* geometry: rotors, spins and |KM| go into the file; the
    hover at commands 0.5 with f_z = 9.81 m/s^2 gives (hand) k_N = 1.5 * 9.81 / (4 * 0.25)."""
    from sim.importers.airframe_from_log import airframe_from_recording

    n = 600
    cols: dict[str, np.ndarray] = {"t_s": np.arange(n) * 0.01}
    for g in ("p_W_m", "v_W_mps", "w_B_radps", "acc_B_mps2"):
        for c in "xyz":
            cols[f"{g}_{c}"] = np.zeros(n)
    cols["p_W_m_z"] = np.full(n, 2.0)
    cols["acc_B_mps2_z"] = np.full(n, 9.81)
    for c in "wxyz":
        cols[f"q_WB_{c}"] = np.ones(n) if c == "w" else np.zeros(n)
    for i in range(4):
        cols[f"rotor_cmd_{i}"] = np.full(n, 0.5)
    cols["contact"] = np.zeros(n)
    params = {"CA_ROTOR_COUNT": 4}
    for i, (px, py, km) in enumerate([(0.15, 0.25, 0.05), (-0.15, -0.25, 0.05),
                                      (0.15, -0.25, -0.05), (-0.15, 0.25, -0.05)]):  # fmt: skip
        params |= {f"CA_ROTOR{i}_PX": px, f"CA_ROTOR{i}_PY": py, f"CA_ROTOR{i}_KM": km}
    extra = {"log_format": "px4-ulog", "ca_rotors": ca_rotors(params)}
    meta = make_metadata(airframe="px4-ulog", n_rotors=4, software_version="t",
                         record_rate_hz=100, extra=extra)  # fmt: skip
    d, notes = airframe_from_recording(Recording.from_columns(meta, cols), mass_kg=1.5)
    assert d["rotors"][0] == {"position_B_m": [0.15, -0.25, 0.0], "axis_B": [0.0, 0.0, 1.0],
                              "spin": 1}  # fmt: skip
    assert [r["spin"] for r in d["rotors"]] == [1, 1, -1, -1]
    assert d["torque"]["k_m"] == pytest.approx(0.05)
    assert d["thrust"]["k_N"] == pytest.approx(1.5 * 9.81 / (4 * 0.25), rel=1e-4)
    assert any("ESTIMATE" in s for s in notes)


def test_airframe_from_log_bad_input_is_one_line(tmp_path: Path, capsys) -> None:
    from server.cli import main

    for argv, field in (
        (["airframe-from-log", str(tmp_path / "nothere.bin")], "field 'log'"),
        (["airframe-from-log", str(tmp_path / "x.csv")], "field 'log'"),
        (["diagnose", str(tmp_path / "x.csv"), "--window", "3"], "field 'window'"),
    ):
        (tmp_path / "x.csv").write_text("t_s\n0\n")
        with pytest.raises(SystemExit) as e:
            main(argv)
        assert e.value.code == 2
        err = capsys.readouterr().err.strip()
        assert field in err and "\n" not in err and "Traceback" not in err
