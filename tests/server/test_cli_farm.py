"""``twin farm``: bad input is one line and exit 2; ``--plan-only`` prints the proved plan."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from server.cli import main
from tests.cli_calls import twin_bad_input

ROOT = Path(__file__).resolve().parents[2]
FAST = ROOT / "missions" / "farm_inspection_fast.json"


def test_bad_fleet_field_is_refused_before_planning(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    d = json.loads(FAST.read_text())
    d["vehicles"] = 0
    bad = tmp_path / "farm.json"
    bad.write_text(json.dumps(d))
    err = twin_bad_input(["farm", str(bad)], capsys)
    assert "'vehicles'" in err


def test_pack_too_small_is_refused_naming_pack_wh(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    d = json.loads(FAST.read_text())
    d["pack_Wh"] = 5.0
    bad = tmp_path / "farm.json"
    bad.write_text(json.dumps(d))
    err = twin_bad_input(["farm", str(bad), "--plan-only"], capsys)
    assert "'pack_Wh'" in err


def test_single_flight_mission_is_not_a_farm(capsys: pytest.CaptureFixture[str]) -> None:
    err = twin_bad_input(["farm", str(ROOT / "missions" / "turbine_inspection.json")], capsys)
    assert "'kind'" in err


def test_plan_only_json_has_the_proof_and_the_sorties(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["farm", str(FAST), "--plan-only", "--json"]) == 0
    out = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert out["reference_min_separation_m"] >= out["required_reference_separation_m"] == 20.0
    assert [len(v["sorties"]) for v in out["vehicles"]] == [1, 1]
    assert sorted(v["turbines"][0] for v in out["vehicles"]) == ["T1", "T2"]
