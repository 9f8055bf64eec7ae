"""A live farm started over MAVLink (issue 22 item 4): a turbine-inspection plan uploaded
to system 1 with ``MIS_FARM_VEH`` >= 2 is a ``farm_inspection``; ARM + MISSION_START
starts it through the farm runner REST uses; its sorties are systems 2 and 3; system 1
pauses and continues the whole farm and reports its states as STATUSTEXT.

Expectations by hand, not from the code under test: the plan's items (tower bases,
nacelle yaws, locks) and the parameters set; the ceiling rule (transit layers at
``altitude_m`` + i x 25 m, the schema's ``transit_layer_step_m`` default, under the white
wing's 120 m: 5 vehicles at 40 m reach 140 m, 4 reach 115 m); the layout rule (towers at
least the 126 m rotor diameter + 2 x 8 m standoff = 142 m apart, NREL 5 MW); the result
against a second method, the same stored mission started over REST (``POST
/api/v1/farms``) on the same server: same seeded sorties, so the same coverage,
clearance and separation. The end-to-end test runs the service and the endpoint on one
manual clock (``Gcs.run`` ticks both); the farm's planner runs in its worker thread.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterator
from contextlib import closing
from pathlib import Path
from typing import Any

import pytest
from fastapi.testclient import TestClient

from missions.errors import MissionError
from missions.farm_plan import check_farm_mission
from missions.farm_schema import FarmInspectionMission
from server.app import create_app
from server.mavlink.mission_convert import PlanRefusedError, convert_plan
from server.mavlink.mission_items import MissionItem
from server.mavlink.params import ParamSet
from server.settings import TwinSettings

from .mavlink_link import HOME, Gcs, listener, manual_vehicle, mav

ROI = mav.MAV_CMD_DO_SET_ROI_LOCATION
REL = mav.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT
TOWER = 16  # MIS_TURB_SURF bit 4: INSPECTION_SURFACES[4] == "tower"
T2_EAST_M = 630.0  # missions/farm_inspection_fast.json: T1 at (0, 0), T2 630 m east
TAKEOFF_EN_M = (-60.0, -40.0)  # not used by a farm (the planner chooses the pads)


def _ll(e: float, n: float) -> tuple[int, int]:
    lat, lon, _ = HOME.to_global([e, n, 0.0])
    return int(lat), int(lon)


def _item(seq: int, cmd: int, en: tuple[float, float] | None, z: float, p2: float = 0.0,
          p3: float = 0.0, p4: float = 0.0) -> MissionItem:  # fmt: skip
    lat, lon = (0, 0) if en is None else _ll(*en)
    return MissionItem(seq, REL, cmd, 0, 1, 0.0, p2, p3, p4, lat, lon, z)


def farm_plan(t2_east_m: float = T2_EAST_M) -> list[MissionItem]:
    """TAKEOFF to 40 m, T1 at the origin and T2 ``t2_east_m`` east (both facing south,
    yaw -90 deg, Y lock), RTL: the layout of missions/farm_inspection_fast.json."""
    return [
        _item(0, mav.MAV_CMD_NAV_TAKEOFF, TAKEOFF_EN_M, 40.0),
        _item(1, ROI, (0.0, 0.0), 0.0, p2=-90.0),
        _item(2, ROI, (t2_east_m, 0.0), 0.0, p2=-90.0),
        _item(3, mav.MAV_CMD_NAV_RETURN_TO_LAUNCH, None, 0.0),
    ]


def _params(**values: float) -> ParamSet:
    p = ParamSet()
    for k, v in values.items():
        assert p.set(k, v), k
    return p


def test_mis_farm_veh_makes_the_turbine_plan_a_farm_of_that_many_vehicles() -> None:
    one = convert_plan(farm_plan(), HOME, ParamSet()).mission
    assert one.kind == "turbine_inspection"  # the default, 1: one vehicle
    assert set(one.surfaces) == {"leading_edge", "trailing_edge", "pressure_side",
                                 "suction_side", "tower"}  # fmt: skip
    m = convert_plan(farm_plan(), HOME, _params(MIS_FARM_VEH=2, MIS_TURB_SURF=TOWER)).mission
    assert isinstance(m, FarmInspectionMission) and m.vehicles == 2
    assert m.surfaces == ("tower",) and m.altitude_m == 40.0 and m.standoff_m == 8.0
    t1, t2 = m.turbines
    assert math.dist(t1.position_W_m, (0.0, 0.0)) < 0.02  # degE7: ~1 cm
    assert math.dist(t2.position_W_m, (T2_EAST_M, 0.0)) < 0.02
    assert t1.yaw_deg == t2.yaw_deg == -90.0 and t1.rotor_lock == t2.rotor_lock == "Y"
    # fleet fields at the schema's defaults (the 10 m separation)
    assert m.min_separation_m == 10.0
    # MIS_FARM_VEH is an integer in 1..8 (the schema's bound)
    p = ParamSet()
    assert not p.set("MIS_FARM_VEH", 0) and not p.set("MIS_FARM_VEH", 9)
    assert not p.set("MIS_FARM_VEH", 2.5) and p.set("MIS_FARM_VEH", 8)
    assert not p.set("MIS_TURB_SURF", 0) and not p.set("MIS_TURB_SURF", 32)


def test_twin_wind_names_a_shipped_scenario_calm_first() -> None:
    files = sorted(
        f.stem for f in (Path(__file__).parents[2] / "missions" / "scenarios").glob("*.yaml")
    )
    p = ParamSet()
    assert p.wind_scenario == "calm"  # default 0
    others = [f for f in files if f != "calm"]
    for i, name in enumerate(others, start=1):
        assert p.set("TWIN_WIND", i) and p.wind_scenario == name
    assert not p.set("TWIN_WIND", len(others) + 1) and p.wind_scenario == others[-1]


@pytest.mark.parametrize(
    ("params", "plan", "words"),
    [
        # 40 m + 4 x 25 m = 140 m above the 120 m ceiling
        ({"MIS_FARM_VEH": 5}, farm_plan(), "transit_layer_step_m"),
        # towers 100 m apart: less than 126 m + 2 x 8 m
        ({"MIS_FARM_VEH": 2}, farm_plan(100.0), "turbines[1].position_W_m"),
        # the delta wing has no steady power model for the farm planner
        ({"MIS_FARM_VEH": 2, "TWIN_AIRFRAME": 2}, farm_plan(), "airframe"),
    ],
)
def test_a_farm_the_planner_refuses_is_invalid_naming_the_field(
    params: dict[str, float], plan: list[MissionItem], words: str
) -> None:
    with pytest.raises(PlanRefusedError) as e:
        convert_plan(plan, HOME, _params(**params))
    assert e.value.code == mav.MAV_MISSION_INVALID and words in str(e.value)
    assert "\n" not in str(e.value)


def test_four_vehicles_at_40_m_stay_under_the_ceiling_at_50_m_they_do_not() -> None:
    m = convert_plan(farm_plan(), HOME, _params(MIS_FARM_VEH=4)).mission
    assert isinstance(m, FarmInspectionMission) and m.vehicles == 4  # 40 + 3 x 25 = 115 m
    with pytest.raises(MissionError) as e:  # 50 + 3 x 25 = 125 m; the planner's own check
        check_farm_mission(m.model_copy(update={"altitude_m": 50.0}), "white")
    assert e.value.field == "transit_layer_step_m"


# ----------------------------------------------------------------------- end to end
@pytest.fixture
def farm_link(tmp_path: Path) -> Iterator[tuple[Gcs, TestClient]]:
    settings = TwinSettings(data_dir=tmp_path / "data", viewer=False)
    with (
        closing(listener()) as sock,
        manual_vehicle(tmp_path, (sock.getsockname()[1],), settings) as (svc, ep, clock),
    ):
        app = create_app(settings, service=svc)
        app.state.service = svc  # what the lifespan does; without it: the test ticks the loop
        yield Gcs(ep, sock, svc, clock), TestClient(app)


def _items_msgs(plan: list[MissionItem]) -> list[Any]:
    return [it.to_msg(1, 1) for it in plan]


def _param_set(g: Gcs, name: str, value: float) -> float:
    got = g.send(mav.MAVLink_param_set_message(1, 1, name.encode(), value,
                                               mav.MAV_PARAM_TYPE_REAL32))  # fmt: skip
    pv = [m for m in got if m.get_type() == "PARAM_VALUE" and m.param_id == name]
    assert pv, name
    return float(pv[-1].param_value)


def _texts(msgs: list[Any], sysid: int = 1) -> list[str]:
    return [m.text for m in msgs if m.get_type() == "STATUSTEXT" and m.get_srcSystem() == sysid]


def _run_until(g: Gcs, pred: Callable[[], Any], wall_s: float, what: str) -> Any:
    """Tick 1 s of the manual clock at a time until ``pred()`` is true (bounded in wall
    time: the farm planner runs in its own thread)."""
    deadline = time.monotonic() + wall_s
    while time.monotonic() < deadline:
        r = pred()
        if r:
            return r
        g.run(1.0)
        time.sleep(0.01)  # let the farm's worker thread run
    raise AssertionError(f"not within {wall_s:g} s: {what}")


@pytest.mark.slow
def test_a_farm_flown_over_mavlink_equals_the_same_farm_over_rest(
    farm_link: tuple[Gcs, TestClient],
) -> None:
    g, rest = farm_link
    svc, ep = g.svc, g.ep
    # refused plans: MISSION_ACK INVALID with the reason as STATUSTEXT; the plan stays
    assert _param_set(g, "MIS_FARM_VEH", 5) == 5
    assert g.upload(1, _items_msgs(farm_plan())) == mav.MAV_MISSION_INVALID
    assert any("transit_layer_step_m" in t for t in _texts(g.seen))  # the field to change
    assert _param_set(g, "MIS_FARM_VEH", 2) == 2
    assert g.upload(1, _items_msgs(farm_plan(100.0))) == mav.MAV_MISSION_INVALID
    assert any("turbines[1]" in t for t in _texts(g.seen))
    assert ep.vehicle.mission_id is None
    assert _param_set(g, "MIS_FARM_VEH", 9) == 2  # out of range: unchanged
    # the farm: tower only, 10x
    assert _param_set(g, "MIS_TURB_SURF", TOWER) == TOWER
    assert _param_set(g, "TWIN_SPEED_FAC", 10.0) == 10.0
    assert g.upload(1, _items_msgs(farm_plan())) == mav.MAV_MISSION_ACCEPTED
    mid = ep.vehicle.mission_id
    assert mid is not None
    stored = svc.get_mission(mid)["content"]
    assert stored["kind"] == "farm_inspection" and stored["vehicles"] == 2
    # not armed: DENIED; armed: the farm starts (planning first)
    assert g.command(1, mav.MAV_CMD_MISSION_START) == mav.MAV_RESULT_DENIED
    assert g.command(1, mav.MAV_CMD_COMPONENT_ARM_DISARM, 1) == mav.MAV_RESULT_ACCEPTED
    n0 = len(g.seen)
    assert g.command(1, mav.MAV_CMD_MISSION_START) == mav.MAV_RESULT_ACCEPTED
    farm_id = ep.vehicle.farm_id
    assert farm_id is not None and svc.farms.status(farm_id)["state"] == "planning"
    assert "farm planning: 2 vehicles" in _texts(g.seen[n0:])
    # while it runs: a second start, an upload and disarming are refused
    assert g.command(1, mav.MAV_CMD_MISSION_START) == mav.MAV_RESULT_DENIED
    assert g.upload(1, _items_msgs(farm_plan())) == mav.MAV_MISSION_DENIED
    assert g.command(1, mav.MAV_CMD_COMPONENT_ARM_DISARM, 0) == mav.MAV_RESULT_DENIED
    # flying: each sortie its own system, 2 and 3, with HEARTBEATs
    st = _run_until(
        g,
        lambda: (s := svc.farms.status(farm_id))["state"] == "flying"
        and all(v["state"] == "flying" for v in s["vehicles"]) and s,
        600, "both sorties flying",
    )  # fmt: skip
    sorties = {v["flight_id"] for v in st["vehicles"]}
    assert len(sorties) == 2 and None not in sorties
    got = g.run(2.0)
    owner = {s.vehicle.flight_id: sid for sid, s in ep.systems().items()}
    assert {owner[f] for f in sorties} == {2, 3}
    assert {m.get_srcSystem() for m in got if m.get_type() == "HEARTBEAT"} == {1, 2, 3}
    assert any(t.startswith("farm flying") for t in _texts(g.seen[n0:]))
    hb1 = [m for m in got if m.get_type() == "HEARTBEAT" and m.get_srcSystem() == 1][-1]
    assert hb1.base_mode & mav.MAV_MODE_FLAG_SAFETY_ARMED
    # system 1 lands nobody (its sorties are commanded on their own systems)
    assert g.command(1, mav.MAV_CMD_NAV_RETURN_TO_LAUNCH) == mav.MAV_RESULT_DENIED
    # pause and continue the whole farm: the fleet clock and both sorties hold
    n2 = len(g.seen)
    assert g.command(1, mav.MAV_CMD_DO_PAUSE_CONTINUE, 0) == mav.MAV_RESULT_ACCEPTED
    assert "farm paused" in _texts(g.seen[n2:])  # right after the ACK
    held = svc.farms.status(farm_id)
    assert held["state"] == "paused"
    t_held = {f: svc.flight_status(f)["t_s"] for f in sorties}
    g.run(3.0)
    assert svc.farms.status(farm_id)["fleet_t_s"] == held["fleet_t_s"]
    assert {f: svc.flight_status(f)["t_s"] for f in sorties} == t_held
    # DO_SET_MODE AUTO.MISSION (MAVSDK's start_mission) continues it
    assert g.command(1, mav.MAV_CMD_DO_SET_MODE, 1, 4, 4) == mav.MAV_RESULT_ACCEPTED
    assert svc.farms.status(farm_id)["state"] == "flying"
    # the same stored mission started over REST, with the same seed and airframe
    r = rest.post("/api/v1/farms", json={"mission_id": mid, "speed_factor": 10.0})
    assert r.status_code == 201, r.text
    rest_id = r.json()["id"]
    ended = ("done", "failed", "aborted")

    def both_ended() -> bool:
        return all(svc.farms.status(f)["state"] in ended for f in (farm_id, rest_id))

    _run_until(g, both_ended, 1200, "both farms ended")
    a, b = svc.farms.status(farm_id), rest.get(f"/api/v1/farms/{rest_id}").json()
    assert a["state"] == b["state"] == "done", (a["error"], b["error"])
    ra, rb = a["report"], b["report"]
    assert ra["crashes"] == rb["crashes"] == 0 and ra["n_vehicles"] == 2
    assert ra["all_sorties_flown"] and rb["all_sorties_flown"]  # each vehicle its 1 sortie
    assert [v["sorties_flown"] for v in a["vehicles"]] == [1, 1]
    for ta, tb in zip(ra["turbines"], rb["turbines"], strict=True):
        assert ta["name"] == tb["name"] and ta["vehicle"] == tb["vehicle"]
        assert ta["coverage_tower_fraction"] == tb["coverage_tower_fraction"]
    for key in ("min_clearance_m", "min_separation_flown_m", "farm_time_s",
                "min_coverage_fraction", "planned_farm_time_s"):  # fmt: skip
        assert ra[key] == rb[key], key
    assert ra["min_separation_flown_m"] >= 10.0 and ra["min_clearance_m"] >= 3.0
    # STATUSTEXT: done with the report's headline numbers; system 1 disarmed itself
    g.run(1.0)
    texts = _texts(g.seen)
    assert f"farm done: {ra['farm_time_s']:.0f} s, 0 crashes" in texts
    assert f"farm clearance {ra['min_clearance_m']:.2f} m" in texts
    assert f"farm separation {ra['min_separation_flown_m']:.2f} m" in texts
    got = g.run(1.5)
    hb1 = [m for m in got if m.get_type() == "HEARTBEAT" and m.get_srcSystem() == 1][-1]
    assert not hb1.base_mode & mav.MAV_MODE_FLAG_SAFETY_ARMED
    assert ep.vehicle.farm_state == "done" and not ep.vehicle.flying


@pytest.mark.slow
def test_flight_termination_aborts_the_farm_and_a_start_the_service_refuses_fails(
    farm_link: tuple[Gcs, TestClient],
) -> None:
    g, _ = farm_link
    svc, ep = g.svc, g.ep
    for name, value in (("MIS_FARM_VEH", 2), ("MIS_TURB_SURF", TOWER), ("TWIN_SPEED_FAC", 10)):
        assert _param_set(g, name, value) == value
    assert g.upload(1, _items_msgs(farm_plan())) == mav.MAV_MISSION_ACCEPTED
    assert g.command(1, mav.MAV_CMD_COMPONENT_ARM_DISARM, 1) == mav.MAV_RESULT_ACCEPTED
    # the delta wing chosen after the upload: the farm runner refuses it (no power model)
    assert _param_set(g, "TWIN_AIRFRAME", 2) == 2
    n0 = len(g.seen)
    assert g.command(1, mav.MAV_CMD_MISSION_START) == mav.MAV_RESULT_FAILED
    assert any("airframe" in t for t in _texts(g.seen[n0:]))
    assert ep.vehicle.farm_id is None and not svc.farms.list()
    assert _param_set(g, "TWIN_AIRFRAME", 0) == 0
    assert g.command(1, mav.MAV_CMD_MISSION_START) == mav.MAV_RESULT_ACCEPTED
    farm_id = ep.vehicle.farm_id
    assert farm_id is not None
    st = _run_until(
        g,
        lambda: (s := svc.farms.status(farm_id))["state"] == "flying"
        and all(v["state"] == "flying" for v in s["vehicles"]) and s,
        600, "both sorties flying",
    )  # fmt: skip
    sorties = [v["flight_id"] for v in st["vehicles"]]
    g.run(2.0)
    # param1 0: "do not terminate"; 1: the farm is aborted, its sorties with it
    assert g.command(1, mav.MAV_CMD_DO_FLIGHTTERMINATION, 0) == mav.MAV_RESULT_ACCEPTED
    assert svc.farms.status(farm_id)["state"] == "flying"
    n1 = len(g.seen)
    assert g.command(1, mav.MAV_CMD_DO_FLIGHTTERMINATION, 1) == mav.MAV_RESULT_ACCEPTED
    assert "farm aborted" in _texts(g.seen[n1:])
    assert svc.farms.status(farm_id)["state"] == "aborted"
    g.run(1.0)
    assert all(svc.flight_status(f)["state"] == "aborted" for f in sorties)
    assert not ep.vehicle.armed and not ep.vehicle.flying
    # nothing left to terminate
    assert g.command(1, mav.MAV_CMD_DO_FLIGHTTERMINATION, 1) == mav.MAV_RESULT_DENIED
