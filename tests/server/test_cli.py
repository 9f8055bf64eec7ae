"""`twin` command line: bad input gives one line and exit code 2; --json ends with JSON."""

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

TWIN = [sys.executable, "-m", "server.cli"]


def run(args, cwd=None):
    return subprocess.run(TWIN + args, capture_output=True, text=True, timeout=300, cwd=cwd)


def assert_one_line_error(r, *needles):
    assert r.returncode == 2, r.stderr
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1, r.stderr
    assert "Traceback" not in r.stderr
    for n in needles:
        assert n in lines[0], lines[0]


def test_malformed_mission_file(tmp_path: Path):
    bad = tmp_path / "bad.json"
    bad.write_text('{"version": 1, "kind": "line", "length_m": 60,,}')
    assert_one_line_error(run(["fly", str(bad)]), "bad.json")


def test_unknown_airframe():
    assert_one_line_error(
        run(["fly", "missions/line.json", "--airframe", "green"]), "airframe", "green"
    )


def test_mission_beyond_envelope(tmp_path: Path):
    m = json.loads(Path("missions/line.json").read_text())
    m["top_speed_mps"] = 40
    f = tmp_path / "fast.json"
    f.write_text(json.dumps(m))
    assert_one_line_error(run(["fly", str(f)]), "top_speed_mps", "40", "12")


def test_unknown_field(tmp_path: Path):
    m = json.loads(Path("missions/line.json").read_text())
    m["lenght_m"] = 60
    f = tmp_path / "typo.json"
    f.write_text(json.dumps(m))
    assert_one_line_error(run(["fly", str(f)]), "lenght_m")


def test_bad_option_value():
    assert_one_line_error(run(["fly", "missions/line.json", "--seed", "abc"]), "seed")


@pytest.mark.parametrize("mission", ["missions/line.json", "missions/circle.json"])
def test_fly_json_summary_and_outputs(tmp_path: Path, mission):
    r = run(["fly", mission, "--airframe", "blue", "--json", "--out", str(tmp_path)])
    assert r.returncode == 0, r.stderr
    summary = json.loads(r.stdout.strip().splitlines()[-1])
    for key in (
        "rms_position_error_m", "max_position_error_m", "max_speed_mps", "max_tilt_deg",
        "specific_power_hover_W_per_kg", "crashed",
    ):  # fmt: skip
        assert key in summary
    assert summary["crashed"] is False
    assert summary["envelope_verdict"] is None  # a flight that did not crash has no verdict
    assert (tmp_path / "recording.csv").read_text().startswith("# twin-recording ")
    assert "<img" in (tmp_path / "report.html").read_text()


def test_trim_hover_json():
    r = run(["trim", "--airframe", "white", "--hover", "--json"])
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout.strip().splitlines()[-1])
    # by hand, (28) in hover: 4 k c_PT0 (Omega R)^2 = m g, k = rho (pi R)^2 / 2, with
    # m = 0.71 kg, R = 0.1016 m, c_PT0 = 0.0368 (Tables 1-3), rho 1.225, g 9.81
    k = 0.5 * 1.225 * (math.pi * 0.1016) ** 2
    omega = math.sqrt(0.71 * 9.81 / (4 * k * 0.0368)) / 0.1016  # 271.03 rad/s
    assert out["rotor_radps"] == pytest.approx([omega] * 4, rel=1e-6)
    assert out["specific_power_W_per_kg"] == pytest.approx(out["power_W"] / 0.71, rel=1e-12)
    # 116 W/kg is the calibration point: its residual, printed with the difference
    assert abs(out["table1_difference_W_per_kg"]) < 1e-9
    printed = r.stdout + r.stderr  # the human line goes to stderr with --json
    assert "difference +0.0 W/kg" in printed or "difference -0.0 W/kg" in printed
