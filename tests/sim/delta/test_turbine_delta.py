"""Turbine inspection with the delta wing (issue 9): hover flatness for the inspection,
wing-borne transits, the camera aimed with the heading.

GIVEN missions/turbine_inspection.json (two NREL 5 MW turbines 630 m apart, standoff 8 m,
      margin 2 m) and the delta wing, calm air
WHEN it is planned (sim.delta.turbine) and flown
THEN the transits cruise wing-borne at the default 20 m/s (>= 18 m/s, issue 9), the
     re-timed reference is proved >= standoff - margin = 6 m from the structure, the flight
     keeps >= 3 m, the belly camera images >= 95 % of the blade surface, and tracking stays
     within centimetres (measured 2026-12-15: RMS 0.036 m, max 0.14 m, clearance 5.62 m,
     coverage 0.999).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from missions.errors import MissionError
from missions.schema import load_mission
from sim.delta.params import DeltaParams
from sim.delta.turbine import DELTA_TRANSIT_MPS, plan_delta_inspection, transit_speed_mps
from sim.flight import fly
from sim.trajectory.reference import PHASE_CRUISE

MISSION = load_mission("missions/turbine_inspection.json")


@pytest.fixture(scope="module")
def flight():
    return fly(MISSION, "delta", seed=1)


@pytest.mark.slow
def test_delta_inspects_the_farm_and_transits_wing_borne(flight) -> None:
    m = flight.metrics
    assert not m["crashed"] and not m["failed"], m["failure_reason"]
    assert m["min_clearance_m"] >= 3.0
    assert flight.inspection.proved_clearance_m >= 8.0 - 2.0
    assert m["coverage_fraction"] >= 0.95
    assert m["transit_speed_mps"] >= 18.0
    assert m["transit_speed_mps"] == pytest.approx(DELTA_TRANSIT_MPS, abs=0.05)
    assert m["rms_position_error_m"] < 0.1
    assert m["max_position_error_m"] < 0.3
    # the cruise is wing-borne: the nose (recorded x_B, FLU) within 5 deg of the horizon
    c = flight.result.columns
    transit = flight.inspection.kinds(c["t_s"]) == "transit"
    cruise = transit & (c["phase"].astype(int) == PHASE_CRUISE)
    assert cruise.sum() > 100
    q = np.stack([c[f"q_WB_{k}"] for k in "wxyz"], axis=1)[cruise]
    w, x, y, z = q.T
    nose_up = 2.0 * (x * z - w * y)  # z component of R_WB e_x
    assert np.degrees(np.abs(np.arcsin(np.clip(nose_up, -1, 1)))).max() < 5.0


@pytest.mark.slow
def test_transit_energy_per_km_is_far_below_hover(flight) -> None:
    # hover power of the delta (trim, both propellers) times the time per km at 3 m/s
    # against the flown transit energy per km (which includes both transitions)
    c = flight.result.columns
    hover = c["phase"].astype(int) == 2
    p_hover_W = float(np.median(c["power_W"][hover]))
    hover_Wh_per_km = p_hover_W * (1000.0 / 3.0) / 3600.0
    assert flight.metrics["transit_energy_Wh_per_km"] < 0.5 * hover_Wh_per_km


def test_transit_speeds_the_delta_cannot_fly_are_refused() -> None:
    m = MISSION.model_copy(update={"transit_speed_mps": 7.0})
    with pytest.raises(MissionError) as e:
        plan_delta_inspection(DeltaParams(), m)
    assert e.value.field == "transit_speed_mps"
    assert transit_speed_mps(MISSION) == DELTA_TRANSIT_MPS
    assert transit_speed_mps(MISSION.model_copy(update={"transit_speed_mps": 3.0})) == 3.0
    fast = MISSION.model_copy(update={"transit_speed_mps": 18.0})
    assert math.isclose(transit_speed_mps(fast), 18.0)
