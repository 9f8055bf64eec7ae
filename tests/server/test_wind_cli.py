"""`twin wind-check` and `twin fly --wind`: numbers, bad input, bit-identical replay."""

import hashlib
import json
import subprocess
import sys
from pathlib import Path

import pytest

TWIN = [sys.executable, "-m", "server.cli"]


def run(args, timeout=300):
    return subprocess.run(TWIN + args, capture_output=True, text=True, timeout=timeout)


def one_line_error(r, *needles):
    assert r.returncode == 2, r.stderr
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1, r.stderr
    assert "Traceback" not in r.stderr
    for n in needles:
        assert n in lines[0], lines[0]


@pytest.mark.slow
def test_wind_check_json_numbers_and_plot(tmp_path: Path):
    # GIVEN light turbulence at the default 50 m, V = 50 m/s so that 4000 s at 1 kHz hold
    # 30 Welch segments of 32 L_u / V
    r = run(["wind-check", "light", "--airspeed-mps", "50", "--duration-s", "4000",
             "--out", str(tmp_path), "--json"])  # fmt: skip
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout.strip().splitlines()[-1])
    # THEN the expected values are the field notes' (h = 50 m light) and the PSD is within
    # 1 dB; sigma_u within 3 s.e. (s.e. of the variance sqrt(2 * 4 s / 4000 s) = 4.5 %)
    assert out["expected_sigma_u_mps"] == pytest.approx(1.23, abs=0.005)
    assert out["expected_sigma_w_mps"] == pytest.approx(0.772, abs=0.001)
    assert out["psd_max_dev_db"] < 1.0
    assert abs(out["sigma_w_mps"] / out["expected_sigma_w_mps"] - 1) < 0.05
    assert abs(out["sigma_u_mps"] / out["expected_sigma_u_mps"] - 1) < 0.07
    assert (tmp_path / "psd.png").stat().st_size > 10_000


def test_wind_check_refuses_bad_scenario_file(tmp_path: Path):
    f = tmp_path / "bad.yaml"
    f.write_text("version: 1\nname: bad\nturbulence:\n  model: dryden-mil-f-8785c\n  w20_kt: -3\n")
    one_line_error(run(["wind-check", str(f)]), "bad.yaml", "turbulence.w20_kt", "-3", ">= 0")


def test_wind_check_refuses_scenario_without_turbulence():
    one_line_error(run(["wind-check", "calm"]), "turbulence")


def test_fly_refuses_unknown_scenario():
    one_line_error(run(["fly", "missions/line.json", "--wind", "tornado"]), "wind", "tornado")


@pytest.mark.slow
def test_replay_is_bit_identical_across_processes(tmp_path: Path):
    # GIVEN the same mission + scenario + seed + airframe flown by two separate processes
    digests = []
    for i in range(2):
        out = tmp_path / f"run{i}"
        r = run(["fly", "missions/line.json", "--airframe", "white", "--wind", "paper-outdoor",
                 "--seed", "7", "--out", str(out), "--json"])  # fmt: skip
        assert r.returncode == 0, r.stderr
        digests.append(hashlib.sha256((out / "recording.csv").read_bytes()).hexdigest())
        summary = json.loads(r.stdout.strip().splitlines()[-1])
        assert summary["wind"] == "paper-outdoor"
    # THEN the recordings are byte for byte the same
    assert digests[0] == digests[1]
    text = (tmp_path / "run0" / "recording.csv").read_text()
    assert '"wind_scenario":"paper-outdoor"' in text and '"wind_seed":7' in text


def test_default_report_folder_keeps_calm_and_wind_flights_apart():
    # GIVEN the same mission, airframe and seed flown calm and in paper-outdoor, for either
    # airframe; WHEN no --out is given THEN the two reports go to different folders (the
    # wind one suffixed with the scenario), so the wind flight does not overwrite the calm one
    from missions.scenarios.schema import load_scenario
    from server.cli.fly_common import default_out_dir

    wind = load_scenario("paper-outdoor")
    for airframe, alloc in (("white", "algorithm1"), ("delta", "flatness-svdpid")):
        calm = default_out_dir("turbine-inspection", airframe, alloc, 1, None)
        windy = default_out_dir("turbine-inspection", airframe, alloc, 1, wind)
        assert calm.name == f"turbine-inspection-{airframe}-{alloc}-seed1"
        assert windy.name == f"{calm.name}-wind-paper-outdoor"
