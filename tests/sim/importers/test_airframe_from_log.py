"""`twin airframe-from-log` on the real logs, and `twin diagnose` running with its output
unchanged (plus the --window / --heldout FILE@T0:T1 split of one log)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import yaml

from server.cli import main
from sim.importers import load_any
from tests.cli_calls import twin_bad_input

LOGS = Path(__file__).resolve().parents[4] / "shared" / "data" / "real-logs"
ULG = LOGS / "sample_log_small.ulg"
BIN = LOGS / "00000081.BIN"

pytestmark = pytest.mark.skipif(not LOGS.exists(), reason="real logs not available")


def _run(argv: list[str], capsys: pytest.CaptureFixture[str]) -> dict:
    assert main([*argv, "--json"]) == 0
    return json.loads(capsys.readouterr().out.strip().splitlines()[-1])


def test_dataflash_airframe_file_then_diagnosis_unchanged(tmp_path: Path, capsys) -> None:
    err = twin_bad_input(["diagnose", str(BIN)], capsys)
    assert f"write one with: twin airframe-from-log {BIN} --out FILE" in err
    f = tmp_path / "quad.yaml"
    out = _run(["airframe-from-log", str(BIN), "--out", str(f)], capsys)
    assert out["airframe_file"] == str(f)
    text = f.read_text()
    assert "ESTIMATE" in text and "mass_kg" in text
    d = yaml.safe_load(text)
    # ArduPilot QUAD/X (FRAME_CLASS 1, FRAME_TYPE 1): motor 1 front-right CCW, 2 rear-left
    # CCW, 3 front-left CW, 4 rear-right CW (ArduPilot "Connect ESCs and motors" diagram)
    quadrant = [(np.sign(r["position_B_m"][0]), np.sign(r["position_B_m"][1]), r["spin"])
                for r in d["rotors"]]  # fmt: skip
    assert quadrant == [(1, -1, 1), (-1, 1, 1), (1, 1, -1), (-1, -1, -1)]
    # hover balance: the thrust map at the log's airborne commands carries the weight
    rec = load_any(BIN)
    air = rec.columns["contact"] < 0.5
    x = rec.indexed("rotor_cmd")[air]
    thrust = d["thrust"]["k_N"] * np.mean(np.sum(x ** d["thrust"]["exponent"], axis=1))
    assert thrust == pytest.approx(d["mass_kg"] * 9.81, rel=0.1)
    # the diagnosis reads the file as written
    r = _run(["diagnose", str(BIN), "--airframe", str(f), "--out", str(tmp_path / "d"),
              "--no-resim"], capsys)  # fmt: skip
    assert r["samples_used"] > 200
    assert set(r["nrmse_before"]) == {"force_x", "force_y", "force_z", "moment_x", "moment_y",
                                      "moment_z"}  # fmt: skip
    notes = " | ".join(r["input_notes"])
    assert "actuator outputs logged at 10 Hz" in notes and "cannot be resolved" in notes
    assert "samples dropped: on the ground by the recording's contact column" in notes


def test_window_split_fits_one_part_and_holds_out_another(tmp_path: Path, capsys) -> None:
    f = tmp_path / "quad.yaml"
    _run(["airframe-from-log", str(BIN), "--out", str(f)], capsys)
    r = _run(["diagnose", str(BIN), "--airframe", str(f), "--window", "0:22",
              "--heldout", f"{BIN}@22:45", "--out", str(tmp_path / "w"), "--no-resim"],
             capsys)  # fmt: skip
    assert r["window_s"] == [0.0, 22.0]
    files = r["heldout"]["files"]
    assert len(files) == 1 and files[0]["source"].endswith("@22:45")
    assert len(files[0]["nrmse_before"]) == 6 and len(files[0]["nrmse_after"]) == 6
    # the fit saw only the window: fewer samples than the airborne part of the whole log
    rec = load_any(BIN)
    dt = float(np.median(np.diff(rec.t_s)))
    in_win = (rec.t_s <= 22.0) & (rec.columns["contact"] < 0.5)
    assert r["samples_used"] <= int(in_win.sum())
    argv = ["diagnose", str(BIN), "--airframe", str(f), "--window", "900:950"]
    assert "window" in twin_bad_input(argv, capsys)
    assert dt > 0


def test_ulog_airframe_file_parses_and_the_ground_only_log_is_refused(tmp_path: Path,
                                                                      capsys) -> None:  # fmt: skip
    from sim.diagnosis.models import load_model

    f = tmp_path / "vtol.yaml"
    out = _run(["airframe-from-log", str(ULG), "--out", str(f)], capsys)
    assert out["rotors"] == 8
    model, _ = load_model(str(f))
    # outputs 0, 1, 3 sit at ~1500 us on the ground (servos), 2 stays idle (pusher):
    # no thrust; 4..7 are the lift motors
    assert [float(k) > 0 for k in model.k_T] == [False] * 4 + [True] * 4
    assert "MPC_THR_HOVER" in f.read_text()  # no hover in the log: from the parameter
    err = twin_bad_input(["diagnose", str(ULG), "--airframe", str(f)], capsys)
    assert err.startswith("error: field 'recording'") and "airborne" in err
