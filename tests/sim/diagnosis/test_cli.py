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
from tests.tools import skip_absent_data

LOGS = Path(__file__).resolve().parents[4] / "shared" / "data" / "real-logs"


def _bad(argv: list[str], capsys: pytest.CaptureFixture[str]) -> str:
    with pytest.raises(SystemExit) as e:
        main(argv)
    assert e.value.code == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "Traceback" not in err
    return err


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
    assert "field 'airframe'" in _bad(["diagnose", str(ulg)], capsys)


def test_bad_input_is_one_line_exit_2(tmp_path: Path, capsys) -> None:
    assert "does not exist" in _bad(["diagnose", str(tmp_path / "nope.csv")], capsys)
    assert "field 'recording'" in _bad(["diagnose"], capsys)
    f = tmp_path / "a.json"
    f.write_text('{"format": "twin-airframe", "version": 1, "base": "pink"}')
    spec = parse_airframe({"format": "twin-airframe", "version": 1, "base": "white"})
    fl = fly_spec(_mission("line"), spec, seed=1)
    rec = write_recording(tmp_path / "r.csv", fl.recording.meta, fl.recording.columns)
    assert "field 'base'" in _bad(["diagnose", str(rec), "--airframe", str(f)], capsys)
