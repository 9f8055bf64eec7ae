"""``twin diagnose`` end to end: output files, JSON contract, bad input (one line, exit 2)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from server.cli import main
from sim.diagnosis.proof import _mission
from sim.effects.fly import fly_spec
from sim.effects.override import parse_airframe
from sim.recording import write_recording
from tests.cli_calls import twin_bad_input
from tests.tools import skip_absent_data

LOGS = Path(__file__).resolve().parents[4] / "shared" / "data" / "real-logs"


def test_diagnose_writes_report_correction_and_json(tmp_path: Path, capsys) -> None:
    spec = parse_airframe({"format": "twin-airframe", "version": 1, "base": "blue",
                           "effects": {"com_offset": {"r_x_m": 0.012}}})  # fmt: skip
    f = fly_spec(_mission("line"), spec, seed=4)
    rec = write_recording(tmp_path / "flight.csv", f.recording.meta, f.recording.columns)
    assert main(["diagnose", str(rec), "--out", str(tmp_path / "d"), "--json"]) == 0
    r = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert r["findings"][0]["effect"] == "com_offset"
    assert r["findings"][0]["parameters"]["r_x_m"] == pytest.approx(0.012, rel=0.1)
    assert (tmp_path / "d" / "report.html").read_text().count("data:image/png;base64") >= 3
    corr = json.loads((tmp_path / "d" / "correction.json").read_text())
    assert corr["kind"] == "correction" and "com_offset" in corr["effects"]
    # the corrected airframe explains the recording: diagnosing against it finds nothing
    assert main(["diagnose", str(rec), "--airframe", str(tmp_path / "d" / "correction.json"),
                 "--out", str(tmp_path / "d2"), "--json", "--no-resim"]) == 0  # fmt: skip
    r2 = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert r2["findings"] == []
    assert (
        r["resimulation"]["position_rms_corrected_m"] <= r["resimulation"]["position_rms_nominal_m"]
    )


def test_a_real_px4_log_without_airframe_is_one_line_exit_2(capsys) -> None:
    ulg = LOGS / "sample_log_small.ulg"
    if not ulg.exists():  # the shared real logs are not part of a clone
        skip_absent_data(f"real PX4 log {ulg} (../shared/data/real-logs)")
    assert "field 'airframe'" in twin_bad_input(["diagnose", str(ulg)], capsys)


def test_bad_input_is_one_line_exit_2(tmp_path: Path, capsys) -> None:
    assert "does not exist" in twin_bad_input(["diagnose", str(tmp_path / "nope.csv")], capsys)
    assert "field 'recording'" in twin_bad_input(["diagnose"], capsys)
    f = tmp_path / "a.json"
    f.write_text('{"format": "twin-airframe", "version": 1, "base": "pink"}')
    spec = parse_airframe({"format": "twin-airframe", "version": 1, "base": "white"})
    fl = fly_spec(_mission("line"), spec, seed=1)
    rec = write_recording(tmp_path / "r.csv", fl.recording.meta, fl.recording.columns)
    assert "field 'base'" in twin_bad_input(["diagnose", str(rec), "--airframe", str(f)], capsys)


def test_heldout_file_results_in_physical_units_and_what_happened(tmp_path: Path, capsys) -> None:
    """GIVEN a flight with a drag the model lacks and a second flight held out WHEN diagnosed
    with --heldout THEN the held-out file's per-axis RMS before/after is given in m/s^2 and
    rad/s^2 (specific force = force / mass: checked against the NRMSE ratio of the same
    residual), no axis of it is worse by more than 2 %, and the terminal prints the held-out
    table and the "too small to see" lines."""
    spec = parse_airframe({"format": "twin-airframe", "version": 1, "base": "blue",
                           "effects": {"body_drag": {"CdA_m2": 0.03}}})  # fmt: skip
    recs = []
    for seed in (4, 5):
        f = fly_spec(_mission("line"), spec, seed=seed)
        recs.append(write_recording(tmp_path / f"f{seed}.csv", f.recording.meta,
                                    f.recording.columns))  # fmt: skip
    argv = ["diagnose", str(recs[0]), "--heldout", str(recs[1]), "--out", str(tmp_path / "d"),
            "--json", "--no-resim"]  # fmt: skip
    assert main(argv) == 0
    cap = capsys.readouterr()
    r = json.loads(cap.out.strip().splitlines()[-1])
    assert r["findings"][0]["effect"] == "body_drag"
    h = r["heldout"]["files"][0]
    AXES = ("force_x", "force_y", "force_z", "moment_x", "moment_y", "moment_z")
    for i, a in enumerate(AXES[:3]):
        # same residual, two normalisations: the ratios agree
        if h["rms_before"][a] > 0:
            assert h["rms_after"][a] / h["rms_before"][a] == pytest.approx(
                h["nrmse_after"][i] / h["nrmse_before"][i], rel=1e-6
            )
    for i, a in enumerate(AXES):  # no axis worse by > 2 %, unless by less than the noise
        nb, na = h["nrmse_before"][i], h["nrmse_after"][i]
        added = (max(h["rms_after"][a] ** 2 - h["rms_before"][a] ** 2, 0.0)) ** 0.5
        assert na <= 1.02 * nb or added <= 3.0 * h["noise_level"][a]
    worst = max(("force_x", "force_y", "force_z"), key=lambda a: h["rms_before"][a])
    assert h["rms_after"][worst] < 0.6 * h["rms_before"][worst]
    assert "m/s^2" in cap.err and "rad/s^2" in cap.err and "too small to see" in cap.err
    html = (tmp_path / "d" / "report.html").read_text()
    assert "Held-out results" in html and "held-out folds" in html
