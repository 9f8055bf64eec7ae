"""The ``farm_inspection`` mission kind: the shipped examples load; bad fields are named."""

from __future__ import annotations

import itertools
import json
from pathlib import Path

import pytest

from missions.errors import MissionError
from missions.farm_schema import load_farm_mission, parse_farm_mission

ROOT = Path(__file__).resolve().parents[2]


def farm_doc(**over: object) -> dict[str, object]:
    d = json.loads((ROOT / "missions" / "farm_inspection.json").read_text())
    d.update(over)
    return d


def test_shipped_farm_has_three_vehicles_and_six_turbines_630_m_apart() -> None:
    m = load_farm_mission(ROOT / "missions" / "farm_inspection.json")
    assert m.vehicles == 3 and len(m.turbines) == 6
    xs = [t.position_W_m[0] for t in m.turbines]
    assert [b - a for a, b in itertools.pairwise(xs)] == [630.0] * 5
    fast = load_farm_mission(ROOT / "missions" / "farm_inspection_fast.json")
    assert fast.vehicles == 2 and fast.surfaces == ("tower",)


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("vehicles", 0),
        ("vehicles", 9),
        ("min_separation_m", 5.0),
        ("pack_Wh", -1.0),
        ("energy_reserve_fraction", 1.0),
        ("battery_swap_s", -5.0),
        ("transit_layer_step_m", "high"),
    ],
)
def test_bad_fleet_field_is_one_line_naming_it(field: str, value: object) -> None:
    with pytest.raises(MissionError) as e:
        parse_farm_mission(farm_doc(**{field: value}), "farm.json")
    msg = str(e.value)
    assert f"'{field}'" in msg and "\n" not in msg


def test_unknown_field_and_wrong_kind_are_named() -> None:
    with pytest.raises(MissionError, match="'drones'"):
        parse_farm_mission(farm_doc(drones=3), "farm.json")
    with pytest.raises(MissionError, match="'kind'"):
        parse_farm_mission(farm_doc(kind="turbine_inspection"), "farm.json")


def test_overlapping_turbines_are_refused_as_for_one_vehicle() -> None:
    d = farm_doc()
    turbines = list(d["turbines"])  # type: ignore[call-overload]
    turbines[1] = {**turbines[1], "position_W_m": [50.0, 0.0]}
    with pytest.raises(MissionError, match=r"turbines\[1\].position_W_m"):
        parse_farm_mission({**d, "turbines": turbines}, "farm.json")
