"""A farm flown live by the server's fleet over REST (issue 22 build item 4), on a simulated
clock: the loop thread free-runs on a :class:`~server.realtime.clock.ManualClock` (it
sleeps by advancing it), so every step is taken and nothing depends on wall time.

``missions/farm_inspection_fast.json``: 2 vehicles, turbines T1 and T2 630 m apart, tower
only. Expectations by hand, not from the code under test: the mission's separation
requirement (``min_separation_m`` default 10 m), the issue's 3 m clearance; coverage and
the rest of the report against a second method, the same plan flown offline (the
``twin farm`` path; the tower-only farm has no blade coverage for the issue's 0.95); each
sortie starts at its planned time on the fleet clock and lasts its
reference, so the farm lands when the plan says (within a control period); the flown
separation recomputed here from the two recordings on the fleet clock; the tower
clearance bounded from the NREL 5 MW tower (87.6 m high, 6.0 m base diameter, Jonkman 2009)
and the 0.70 m ring (seed 000).
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from fastapi.testclient import TestClient

from missions.farm_flight import fly_farm
from missions.farm_schema import load_farm_mission
from server.app import create_app
from server.realtime.clock import ManualClock
from server.service import TwinService
from server.service.farm_runs import PLANS
from server.settings import TwinSettings
from sim.recording import read_recording
from sim.turbine.fleet_report import fleet_report
from tests.waiting import wait_until

pytestmark = pytest.mark.slow
REPO = Path(__file__).resolve().parents[2]
FAST = json.loads((REPO / "missions" / "farm_inspection_fast.json").read_text())
LINE = json.loads((REPO / "missions" / "line.json").read_text())
MIN_SEPARATION_M = 10.0  # FarmInspectionMission.min_separation_m default (the 10 m)
MIN_CLEARANCE_M = 3.0
TOWER_TOP_M, TOWER_BASE_RADIUS_M, HALF_SPAN_M = 87.6, 3.0, 0.35
DT_S = 0.002  # the white wing's control period (500 Hz)


@pytest.fixture(scope="module")
def client(tmp_path_factory: pytest.TempPathFactory) -> Iterator[TestClient]:
    s = TwinSettings(data_dir=tmp_path_factory.mktemp("farm") / "data", viewer=False)
    svc = TwinService(s, clock=ManualClock())
    with TestClient(create_app(s, service=svc)) as c:
        assert svc.wait_ready(600)
        yield c


def _svc(c: TestClient) -> TwinService:
    return c.app.state.service  # type: ignore[attr-defined,no-any-return]


def _farm(c: TestClient, fid: str) -> dict[str, Any]:
    r = c.get(f"/api/v1/farms/{fid}")
    assert r.status_code == 200, r.text
    return dict(r.json())


def _fast_farm(c: TestClient, speed: float = 10.0) -> dict[str, Any]:
    mid = c.post("/api/v1/missions", json=FAST).json()["id"]
    r = c.post("/api/v1/farms", json={"mission_id": mid, "speed_factor": speed})
    assert r.status_code == 201, r.text
    assert r.json()["state"] == "planning" and r.json()["n_vehicles"] == FAST["vehicles"]
    return dict(r.json())


def _timeline(recs: list[Any], t: np.ndarray) -> np.ndarray:
    """A vehicle's flown position on fleet clock ``t`` (standing before/after its flights)."""
    tt = np.concatenate([r.meta["extra"]["fleet_start_s"] + r.t_s for r in recs])
    p = np.concatenate([r.vec("p_W_m") for r in recs])
    return np.stack([np.interp(t, tt, p[:, i]) for i in range(3)], axis=1)


def test_the_fast_farm_flies_live_to_its_fleet_report(client: TestClient) -> None:
    c = client
    svc = _svc(c)
    start = _fast_farm(c)
    fid = start["id"]
    end = wait_until(
        lambda: (st := _farm(c, fid))["state"] in ("done", "failed", "aborted") and st,
        1200, "the farm ended",
    )  # fmt: skip
    assert end["state"] == "done", end
    rep = end["report"]
    assert rep["live"] and rep["n_vehicles"] == 2 and rep["n_turbines"] == 2
    assert rep["crashes"] == 0
    assert rep["min_separation_flown_m"] >= MIN_SEPARATION_M
    assert rep["min_clearance_m"] >= MIN_CLEARANCE_M
    assert {t["name"] for t in rep["turbines"]} == {"T1", "T2"}
    # coverage: this farm asks for the tower only, which the blade requirement
    # (>= 0.95 of the blade area) does not judge (requirements.coverage is null). The
    # second method: the same plan flown offline (missions.farm_flight.fly_farm, the
    # `twin farm` path, one session run to its end per sortie) images the same patches;
    # live, the loop steps the same seeded sessions in chunks on the fleet clock and the
    # report reads the recordings back
    assert rep["coverage_metric"].startswith("tower") and rep["requirements"]["coverage"] is None
    plan = PLANS.get(load_farm_mission(REPO / "missions" / "farm_inspection_fast.json"), "white")
    off = fleet_report(plan, fly_farm(plan, "white", seed=0))
    for t, o in zip(rep["turbines"], off["turbines"], strict=True):
        assert t["name"] == o["name"] and t["vehicle"] == o["vehicle"]
        assert abs(t["coverage_tower_fraction"] - o["coverage_tower_fraction"]) <= 1e-6
    assert abs(rep["min_clearance_m"] - off["min_clearance_m"]) <= 1e-3  # recordings: text
    assert abs(rep["min_separation_flown_m"] - off["min_separation_flown_m"]) <= 1e-3
    assert rep["farm_time_s"] == pytest.approx(off["farm_time_s"], abs=0.011)
    for v in rep["vehicles"]:
        assert v["energy_Wh"] > 0 and v["max_sortie_energy_Wh"] <= rep["pack_Wh"]
    # farm time against one vehicle: both present; the fleet lands when the plan says
    # (each sortie started at its planned fleet time and flew its whole reference)
    assert rep["planned_farm_time_s"] == end["planned_farm_time_s"]
    assert abs(rep["farm_time_s"] - end["planned_farm_time_s"]) <= 0.05
    assert rep["single_vehicle_time_s"] == end["single_vehicle_time_s"]
    assert rep["single_vehicle_time_s"] > rep["farm_time_s"]  # one vehicle does both towers
    # progress: every vehicle flew all its sorties; each sortie is a landed live flight
    # with its own recording in the normal format
    recs: list[list[Any]] = []
    for v in end["vehicles"]:
        assert v["state"] == "done" and v["sorties_flown"] == v["n_sorties"] >= 1
        rs = []
        for flight in v["flight_ids"]:
            st = c.get(f"/api/v1/flights/{flight}").json()
            assert st["state"] == "landed" and not st["crashed"], st
            assert abs(st["t_s"] - st["duration_s"]) <= 0.02
            info = c.get(f"/api/v1/recordings/{flight}").json()
            assert info["complete"] and info["metadata"]["airframe"] == "white"
            rec = read_recording(svc.recording_native_path(flight))
            assert rec.meta["extra"]["farm_id"] == fid
            rs.append(rec)
        recs.append(rs)
    # the flown separation again, from the recordings on the fleet clock
    t = np.arange(0.0, rep["farm_time_s"], 0.01)
    a, b = (_timeline(r, t) for r in recs)
    assert np.linalg.norm(a - b, axis=1).min() >= MIN_SEPARATION_M
    # no point of the flights within 3 m of the tower (a bound: axis distance less the
    # base radius and the ring's half span, below the tower top)
    for rs in recs:
        for rec in rs:
            p = rec.vec("p_W_m")
            low = p[:, 2] < TOWER_TOP_M
            d = min(
                np.hypot(p[low, 0] - x, p[low, 1] - y).min()
                for x, y in (tt["position_W_m"] for tt in FAST["turbines"])
            )
            assert d - TOWER_BASE_RADIUS_M - HALF_SPAN_M >= MIN_CLEARANCE_M


def test_pause_holds_the_fleet_clock_and_its_flights_in_lockstep_then_abort(
    client: TestClient,
) -> None:
    c = client
    fid = _fast_farm(c)["id"]  # planned once already: the plan is reused
    st = wait_until(
        lambda: (s := _farm(c, fid))["state"] == "flying"
        and all(v["state"] == "flying" for v in s["vehicles"]) and s["fleet_t_s"] > 5.0 and s,
        600, "both vehicles flying",
    )  # fmt: skip
    r = c.post(f"/api/v1/farms/{fid}/pause")
    assert r.status_code == 200 and r.json()["state"] == "paused", r.text
    held = _farm(c, fid)
    flights = [v["flight_id"] for v in held["vehicles"]]
    t_fl = [c.get(f"/api/v1/flights/{f}").json()["t_s"] for f in flights]
    assert all(c.get(f"/api/v1/flights/{f}").json()["state"] == "paused" for f in flights)
    ticks = _svc(c).loop.stats.ticks  # the loop goes on ticking (2 s of its clock) ...
    wait_until(lambda: _svc(c).loop.stats.ticks > ticks + 500, 60, "500 ticks while paused")
    again = _farm(c, fid)  # ... and nothing of the farm moves
    assert again["fleet_t_s"] == held["fleet_t_s"]
    assert [c.get(f"/api/v1/flights/{f}").json()["t_s"] for f in flights] == t_fl
    # each sortie's clock is the fleet clock less the sortie's start on it (its recording
    # says where), to a control period
    for f, t in zip(flights, t_fl, strict=True):
        meta = c.get(f"/api/v1/recordings/{f}").json()["metadata"]
        assert abs(held["fleet_t_s"] - meta["extra"]["fleet_start_s"] - t) <= DT_S + 1e-9
    assert c.post(f"/api/v1/farms/{fid}/resume").json()["state"] == "flying"
    wait_until(lambda: _farm(c, fid)["fleet_t_s"] > held["fleet_t_s"] + 1.0, 60, "resumed")
    r = c.post(f"/api/v1/farms/{fid}/abort")
    assert r.status_code == 200 and r.json()["state"] == "aborted", r.text
    for f in flights:
        assert wait_until(
            lambda f=f: c.get(f"/api/v1/flights/{f}").json()["state"] == "aborted", 30, "aborted"
        )
    assert c.post(f"/api/v1/farms/{fid}/abort").status_code == 409
    assert st["planned_farm_time_s"] > 0


@pytest.mark.parametrize(
    ("body", "status", "field"),
    [
        ({"airframe": "delta"}, 422, "airframe"),  # no steady power model
        ({"airframe": "nope"}, 422, "airframe"),
        ({"wind_scenario": "hurricane"}, 422, "wind_scenario"),
        ({"speed_factor": 11}, 422, "speed_factor"),
        ({"example": "line.json"}, 422, "mission_id"),  # an example, but not a farm
        ({"example": "../pyproject.toml"}, 404, "example"),
        ({"example": "farm_inspection.json", "mission_id": "m1"}, 422, "example"),
        ({"mission_id": "m-none"}, 404, "mission_id"),
    ],
)
def test_bad_farm_starts_name_the_field(
    client: TestClient, body: dict[str, Any], status: int, field: str
) -> None:
    r = client.post("/api/v1/farms", json={"example": "farm_inspection_fast.json", **body}
                    if "mission_id" not in body and "example" not in body else body)  # fmt: skip
    assert r.status_code == status, r.text
    assert r.json()["field"] == field and "\n" not in r.json()["detail"]


def test_a_line_is_not_a_farm_and_a_farm_is_not_a_flight(client: TestClient) -> None:
    c = client
    line = c.post("/api/v1/missions", json=LINE).json()["id"]
    r = c.post("/api/v1/farms", json={"mission_id": line})
    assert r.status_code == 422 and r.json()["field"] == "mission_id"
    farm = c.post("/api/v1/missions", json=FAST)
    assert farm.status_code == 201 and farm.json()["kind"] == "farm_inspection"
    r = c.post("/api/v1/flights", json={"mission_id": farm.json()["id"]})
    assert r.status_code == 422 and r.json()["field"] == "mission_id"
    assert "/api/v1/farms" in r.json()["detail"]
    doc = c.get("/api/v1/openapi.json").json()
    assert "/api/v1/farms/{farm_id}" in doc["paths"]
    assert "FarmInspectionMission" in doc["components"]["schemas"]


def test_more_vehicles_than_free_slots_is_429_naming_vehicles(tmp_path: Path) -> None:
    s = TwinSettings(data_dir=tmp_path / "data", viewer=False, max_concurrent_flights=1)
    svc = TwinService(s, clock=ManualClock())
    with TestClient(create_app(s, service=svc)) as c:
        r = c.post("/api/v1/farms", json={"example": "farm_inspection_fast.json"})
        assert r.status_code == 429, r.text
        assert r.json()["field"] == "vehicles" and "2 vehicles" in r.json()["detail"]
