"""``twin trim`` / ``twin fly`` for the delta wing: last stdout line is JSON."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

TWIN = [sys.executable, "-m", "server.cli"]


def _json(args: list[str]) -> dict:
    r = subprocess.run(TWIN + args, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout.strip().splitlines()[-1])


def test_trim_hover_json() -> None:
    d = _json(["trim", "--airframe", "delta", "--hover", "--json"])
    assert round(d["prop_cmd"], 4) == 0.4986  # eq. (4.6)
    assert "agrees with the thesis's 0.4986" in d["explanation"]  # computed, difference shown
    assert f"difference {d['prop_cmd'] - 0.4986:+.2e}" in d["explanation"]
    assert round(d["prop_cmd_prose_rho"], 4) == 0.4901
    assert d["residual"] < 1e-12 and d["elevon_rad"] == 0.0


def test_trim_20mps_json() -> None:
    d = _json(["trim", "--airframe", "delta", "--speed", "20", "--json"])
    assert d["residual"] < 1e-9
    assert round(d["alpha_rad"], 4) == 0.0254  # Sec. 4.2.1
    assert f"difference {d['alpha_rad'] - 0.0254:+.2e} rad" in d["explanation"]
    for k in ("prop_cmd", "elevon_rad", "alpha_rad", "residual", "thesis", "explanation"):
        assert k in d


def test_trim_below_stall_is_one_line_error() -> None:
    r = subprocess.run([*TWIN, "trim", "--airframe", "delta", "--speed", "5"],
                       capture_output=True, text=True, timeout=300)  # fmt: skip
    assert r.returncode == 2
    assert len([x for x in r.stderr.splitlines() if x.strip()]) == 1 and "stall" in r.stderr


@pytest.mark.slow
def test_fly_scenario_feedback_off(tmp_path: Path) -> None:
    d = _json(["fly", "missions/thesis/hover_roll_45deg.json", "--airframe", "delta", "--json",
               "--feedback", "off", "--out", str(tmp_path)])  # fmt: skip
    assert d["feedback"] is False and d["rms_roll_error_deg"] < 1.0
    assert (tmp_path / "recording.csv").exists() and (tmp_path / "report.html").exists()
    head = (tmp_path / "recording.csv").read_text().splitlines()[1].split(",")
    assert "elevon_rad_0" in head and "rotor_radps_1" in head and "rotor_radps_2" not in head
