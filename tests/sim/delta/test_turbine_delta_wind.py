"""Turbine inspection with the delta wing in paper-outdoor wind (issue 9 must-show).

GIVEN missions/turbine_inspection.json, the delta wing and paper-outdoor (2 m/s at 10 m,
      power law 1/7: 2.4-2.9 m/s over 40-150 m, Dryden W20 = 4 kt, three 1-3 m/s gusts), seed 1
WHEN it is planned in the forecast mean wind (air-relative hover work flown edge-on to the
     air, the camera's gimbal panning to the target; wing-borne legs drifted with the air
     mass, sim/delta/turbine.py) and flown
THEN it completes without crash or clearance failure, keeps >= 3 m from the structure,
     images >= 95 % of the blade surface, transits at >= 18 m/s and the forward-flight
     transit costs far less energy per km than hover-mode transit.
Measured 2026-12-15 (`twin fly ... --airframe delta --wind paper-outdoor --seed 1`): RMS /
max position error 0.118 / 1.84 m, clearance 5.61 m, coverage 0.999, transit 19.6 m/s
(ground speed), 8.76 Wh/km vs hover mode (ratio 0.144), 360 Wh; seeds 2-5 also complete
(max error 0.84-2.1 m).
"""

from __future__ import annotations

import numpy as np
import pytest

from missions.scenarios.schema import load_scenario
from missions.schema import load_mission
from sim.delta.turbine import DELTA_CAMERA
from sim.flight import fly
from sim.rotations import quat_to_rotmat
from sim.turbine.metrics import plan_optical_axis_W

MISSION = load_mission("missions/turbine_inspection.json")


@pytest.fixture(scope="module")
def flight():
    return fly(MISSION, "delta", seed=1, wind=load_scenario("paper-outdoor"))


@pytest.mark.slow
def test_delta_inspects_the_farm_in_paper_outdoor_wind(flight) -> None:
    m = flight.metrics
    assert not m["crashed"] and not m["failed"], m["failure_reason"]
    assert m["min_clearance_m"] >= 3.0
    assert m["coverage_fraction"] >= 0.95
    assert m["transit_speed_mps"] >= 18.0
    assert m["rms_position_error_m"] < 0.3
    assert m["max_position_error_m"] < 3.0
    # hover power (median over the hover phases) per km at 3 m/s against the flown transit
    # energy per km (both transitions and the drift ramps' share excluded: transit only)
    c = flight.result.columns
    p_hover_W = float(np.median(c["power_W"][c["phase"].astype(int) == 2]))
    hover_Wh_per_km = p_hover_W * (1000.0 / 3.0) / 3600.0
    assert m["transit_energy_Wh_per_km"] < 0.5 * hover_Wh_per_km


@pytest.mark.slow
def test_hover_work_meets_the_air_edge_on_and_the_gimbal_pans_to_the_target(flight) -> None:
    # every hover activity, the camera's passes included, keeps the span along the air it
    # meets: the air's component normal to the wing, (v - w) . z_B, stays below 1.5 m/s
    # on almost all of it (face-on it would be the full 2.4-2.9 m/s mean wind); the
    # camera's pan gimbal (DELTA_CAMERA, pan all round) takes the plan's azimuth, so the
    # optical axis' heading is the commanded one while the belly's is up to 90 deg off
    c = flight.result.columns
    t = c["t_s"]
    kinds = flight.inspection.kinds(t)
    q = np.stack([c[f"q_WB_{k}"] for k in "wxyz"], axis=1)
    w, x, y, z = q.T
    z_B = np.stack([2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)], axis=1)
    air = np.stack([c[f"v_W_mps_{k}"] - c[f"wind_W_mps_{k}"] for k in "xyz"], axis=1)
    normal = np.abs(np.einsum("ni,ni->n", air, z_B))
    free = np.isin(kinds, ["reposition", "takeoff", "landing", "hover"])
    camera = np.isin(kinds, ["blade_pass", "tower_scan"])
    assert float(np.mean(normal[free] > 1.5)) < 0.05
    assert float(np.mean(normal[camera] > 1.5)) < 0.05
    # the gimbal: optical-axis heading vs the commanded azimuth, and the belly (-z_B)
    sel = np.flatnonzero(camera)[::50]
    R = quat_to_rotmat(q[sel])
    axis = plan_optical_axis_W(flight.inspection, t[sel], R, DELTA_CAMERA)
    az = flight.inspection.azimuth_rad(t[sel])
    wrap = lambda a: (a + np.pi) % (2 * np.pi) - np.pi  # noqa: E731
    assert np.all(np.isfinite(az))
    assert np.max(np.abs(wrap(np.arctan2(axis[:, 1], axis[:, 0]) - az))) < 1e-9
    belly = -z_B[sel]
    off = np.abs(wrap(np.arctan2(belly[:, 1], belly[:, 0]) - az))
    assert float(np.percentile(off, 90)) > np.radians(45.0)
