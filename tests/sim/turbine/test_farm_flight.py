"""Slow: the fast farm (2 vehicles x 2 turbines, tower only) planned, flown and reported."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from missions.farm_flight import fly_farm
from missions.farm_plan import plan_farm_mission
from missions.farm_schema import load_farm_mission
from sim.turbine.fleet_report import fleet_report, flown_timelines
from sim.turbine.metrics import MIN_CLEARANCE_M

ROOT = Path(__file__).resolve().parents[3]


@pytest.mark.slow
def test_fast_farm_flown_keeps_separation_clearance_and_pack() -> None:
    m = load_farm_mission(ROOT / "missions" / "farm_inspection_fast.json")
    plan = plan_farm_mission(m, "white")
    flown = fly_farm(plan, "white", seed=3)
    rep = fleet_report(plan, flown)
    assert rep["crashes"] == 0
    assert rep["min_separation_flown_m"] >= m.min_separation_m
    assert rep["min_clearance_m"] >= MIN_CLEARANCE_M
    for v in rep["vehicles"]:
        for s in v["sorties"]:
            assert s["energy_Wh"] <= m.pack_Wh
    # triangle inequality: at any instant the flown pair is at most the two tracking errors
    # closer than the planned pair, so the flown minimum >= proof - both largest errors
    err = [max(s.max_position_error_m for s in f) for f in flown]
    assert rep["min_separation_flown_m"] >= rep["reference_min_separation_m"] - sum(err)
    # each tower imaged (the tower metric is below 0.95 by design: docs/turbine-inspection.md)
    for tb in rep["turbines"]:
        assert tb["coverage_tower_fraction"] > 0.5
    assert rep["coverage_metric"].startswith("tower")
    assert rep["requirements"]["coverage"] is None
    assert rep["farm_time_s"] < rep["single_vehicle_time_s"]
    # the fleet clock: every vehicle stands still before its first take-off
    t, tls = flown_timelines(flown, 0.01)
    assert len(tls) == 2 and all(len(x) == len(t) for x in tls)
    assert np.allclose(tls[0][0], flown[0][0].p_W_m[0])
