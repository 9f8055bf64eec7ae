"""Closed loop: the annular wing flies a two-waypoint + circle ``waypoints`` mission."""

from __future__ import annotations

import math

import numpy as np
import pytest

from missions.schema import WaypointLeg, WaypointsMission, parse_mission
from sim.flight import Flight, fly

pytestmark = pytest.mark.slow

CENTER_XY, RADIUS_M = (8.0, 15.0), 7.0
MISSION = {
    "version": 1,
    "kind": "waypoints",
    "name": "closed-loop-waypoints",
    "altitude_m": 5.0,
    "cruise_speed_mps": 5.0,
    "hover_s": 1.0,
    "legs": [
        {"type": "waypoint", "position_W_m": [15.0, 0.0, 5.0]},
        {"type": "waypoint", "position_W_m": [15.0, 15.0, 6.0], "hold_s": 1.0},
        {"type": "loiter", "center_W_m": [*CENTER_XY, 6.0], "radius_m": RADIUS_M, "turns": 1},
        {"type": "land", "position_W_m": [0.0, 0.0]},
    ],
}


@pytest.fixture(scope="module")
def flight() -> Flight:
    m = parse_mission(MISSION)
    assert isinstance(m, WaypointsMission)
    return fly(m, "white", seed=3)


def _cols(f: Flight, group: str) -> np.ndarray:
    c = f.result.columns
    return np.stack([c[f"{group}_{a}"] for a in "xyz"], axis=1)


def test_flies_the_whole_mission_and_tracks_within_half_a_metre(flight: Flight) -> None:
    # GIVEN the white airframe, calm air WHEN it flies take-off, two stop-and-go
    # waypoints (one climbing 1 m), a 7 m circle at 5 m/s (3.6 m/s^2 centripetal), landing
    # THEN it does not crash and stays within 0.5 m of the reference all the way
    m = flight.metrics
    assert not m["crashed"], m["crash_reason"]
    assert m["max_position_error_m"] < 0.5, m["max_position_error_m"]
    assert m["max_impact_speed_mps"] < 0.5
    p = _cols(flight, "p_W_m")
    assert math.hypot(p[-1, 0], p[-1, 1]) < 0.3  # landed on the land leg's point


def test_reaches_each_waypoint_and_flies_the_circle_at_its_radius(flight: Flight) -> None:
    p = _cols(flight, "p_W_m")
    t = flight.result.columns["t_s"]
    mission = flight.mission
    assert isinstance(mission, WaypointsMission)
    closest = []
    for leg in mission.legs:
        if isinstance(leg, WaypointLeg):
            d = np.linalg.norm(p - np.array(leg.position_W_m), axis=1)
            assert d.min() < 0.3, (leg.position_W_m, d.min())
            closest.append(t[int(np.argmin(d))])
    assert closest == sorted(closest)
    # during the reference's circle block the vehicle is on the circle (+-0.5 m)
    ref = flight.reference
    r_ref = np.hypot(ref.p_W_m[:, 0] - CENTER_XY[0], ref.p_W_m[:, 1] - CENTER_XY[1])
    on = (np.abs(r_ref - RADIUS_M) < 1e-9) & (ref.speed_mps > 0.5)
    t_on = ref.t_s[on]
    sel = (t >= t_on.min()) & (t <= t_on.max())
    r = np.hypot(p[sel, 0] - CENTER_XY[0], p[sel, 1] - CENTER_XY[1])
    assert sel.sum() > 100
    assert np.abs(r - RADIUS_M).max() < 0.5, (r.min(), r.max())
    speed = np.linalg.norm(_cols(flight, "v_W_mps")[sel], axis=1)
    assert speed.max() == pytest.approx(5.0, abs=0.5)
