"""`twin envelope`: JSON keys, HTML output, bad input is one line with exit code 2."""

import itertools
import json
import subprocess
import sys
from pathlib import Path

TWIN = [sys.executable, "-m", "server.cli"]


def run(args):
    return subprocess.run(TWIN + args, capture_output=True, text=True, timeout=300)


def test_envelope_json_keys_and_html(tmp_path: Path):
    r = run(["envelope", "--airframe", "white", "--json", "--out", str(tmp_path / "env")])
    assert r.returncode == 0, r.stderr
    env = json.loads(r.stdout.strip().splitlines()[-1])
    for key in ("hover_max_steady_wind_mps", "hover_max_steady_wind_mps_by_direction",
                "cruise_max_headwind_mps", "gust_rejection", "hover_binding_limit",
                "hover_binding_limit_by_direction", "cruise_binding_limit"):  # fmt: skip
        assert key in env, key
    by = env["hover_max_steady_wind_mps_by_direction"]
    assert set(by) == {"broadside", "edge_on", "head", "tail", "vertical"}
    # the worst direction is the minimum over the directions
    assert env["hover_max_steady_wind_mps"] == min(by.values())
    # a headwind U at ground speed V is level flight at airspeed V + U: the sum is constant
    sums = {round(float(v) + h, 6) for v, h in env["cruise_max_headwind_mps"].items()}
    assert sums == {round(env["cruise_max_airspeed_mps"], 6)}
    gusts = env["gust_rejection"]
    assert [g["length_m"] for g in gusts] == sorted(g["length_m"] for g in gusts)
    amps = [g["amplitude_mps"] for g in gusts]
    # longer gusts are gentler: never less amplitude, and never above the steady limit
    assert all(b >= a - 1e-9 for a, b in itertools.pairwise(amps))
    assert max(amps) <= max(by["broadside"], by["edge_on"]) + 1e-9
    page = (tmp_path / "env" / "envelope.html").read_text()
    assert page.count("data:image/png;base64,") == 2


def test_envelope_unknown_airframe_is_one_line_exit_2():
    r = run(["envelope", "--airframe", "green"])
    assert r.returncode == 2
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and "airframe" in lines[0] and "green" in lines[0]
    assert "Traceback" not in r.stderr


def test_envelope_out_is_a_file_is_one_line_exit_2(tmp_path: Path):
    f = tmp_path / "file.txt"
    f.write_text("keep me")
    r = run(["envelope", "--airframe", "white", "--out", str(f)])
    assert r.returncode == 2
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and "out" in lines[0]
    assert f.read_text() == "keep me"
