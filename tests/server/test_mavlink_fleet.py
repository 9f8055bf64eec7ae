"""Every live flight its own MAVLink system: three flights, three system ids, each with
its own telemetry, commands and mission protocol (on one manual clock, exact ticks).

Flight A is flown by system 1 (a plan uploaded to it by the mission protocol); flights B
and C are started through the service (as REST does) and adopted as systems 2 and 3.
Expectations are the protocol's: a system answers with its own ``srcSystem``; a command
to system 2 changes flight B only; an upload to a flying system is DENIED; once B has
ended a plan uploaded to system 2 and started flies a new flight of system 2 alone.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from contextlib import closing
from pathlib import Path
from typing import Any

import pytest

from .mavlink_link import HOME, Gcs, listener, manual_vehicle, mav

pytestmark = pytest.mark.slow
LAT0, LON0 = HOME.lat_lon_e7()


def _plan(north_m: float) -> list[Any]:
    """Take-off at home to 5 m, a waypoint ``north_m`` north, land there."""
    lat, lon, _ = HOME.to_global([0.0, north_m, 0.0])
    rel = mav.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT
    return [
        mav.MAVLink_mission_item_int_message(
            1, 1, 0, rel, mav.MAV_CMD_NAV_TAKEOFF, 0, 1, 0, 0, 0, 0, LAT0, LON0, 5.0, 0
        ),
        mav.MAVLink_mission_item_int_message(
            1, 1, 1, rel, mav.MAV_CMD_NAV_WAYPOINT, 0, 1, 0, 0, 0, 0, lat, lon, 5.0, 0
        ),
        mav.MAVLink_mission_item_int_message(
            1, 1, 2, rel, mav.MAV_CMD_NAV_LAND, 0, 1, 0, 0, 0, 0, 0, 0, 0.0, 0
        ),
    ]


@pytest.fixture
def link(tmp_path: Path) -> Iterator[Gcs]:
    with (
        closing(listener()) as sock,
        manual_vehicle(tmp_path, (sock.getsockname()[1],)) as (svc, ep, clock),
    ):
        yield Gcs(ep, sock, svc, clock)


def test_three_flights_three_systems_each_its_own(link: Gcs) -> None:
    g, svc, ep = link, link.svc, link.ep
    assert g.upload(1, _plan(30.0)) == mav.MAV_MISSION_ACCEPTED
    assert g.command(1, mav.MAV_CMD_COMPONENT_ARM_DISARM, 1) == mav.MAV_RESULT_ACCEPTED
    assert g.command(1, mav.MAV_CMD_MISSION_START) == mav.MAV_RESULT_ACCEPTED
    fa = ep.vehicle.flight_id
    mid = svc.add_mission(b'{"version": 1, "kind": "line", "length_m": 60}', None)["id"]
    fb = svc.start_flight(mission_id=mid, seed=1)["id"]
    fc = svc.start_flight(mission_id=mid, seed=2)["id"]
    got = g.run(8.0)  # the registry looks every 0.5 s; 8 s: everyone airborne
    hb = {m.get_srcSystem() for m in got if m.get_type() == "HEARTBEAT"}
    assert hb == {1, 2, 3}
    owner = {s.vehicle.flight_id: sid for sid, s in ep.systems().items()}
    assert owner == {fa: 1, fb: 2, fc: 3}
    # each system's position is its own flight's (home = W origin; GPI in degE7, mm)
    last = {}
    for m in got:
        if m.get_type() == "GLOBAL_POSITION_INT":
            last[m.get_srcSystem()] = m
    for sid, fid in ((1, fa), (2, fb), (3, fc)):
        p = svc.telemetry(fid)["p_W_m"]
        e, n = HOME.to_enu(last[sid].lat, last[sid].lon)
        assert math.dist((e, n), p[:2]) < 2.5  # 4 Hz stream: at most 0.25 s old at 10 m/s
        assert abs(last[sid].relative_alt * 1e-3 - p[2]) < 1.5
    # a command to system 2 changes flight B only
    assert g.command(2, mav.MAV_CMD_NAV_LAND) == mav.MAV_RESULT_ACCEPTED
    states = {f: svc.flight_status(f)["state"] for f in (fa, fb, fc)}
    assert states == {fa: "flying", fb: "landing", fc: "flying"}
    # an upload to a flying system is refused; once B has ended, a plan uploaded to system
    # 2 and started flies a new flight of system 2, nobody else's
    assert g.upload(2, _plan(20.0)) == mav.MAV_MISSION_DENIED
    svc.abort_flight(fb)
    g.run(1.0)
    assert g.upload(2, _plan(20.0)) == mav.MAV_MISSION_ACCEPTED
    assert g.command(2, mav.MAV_CMD_COMPONENT_ARM_DISARM, 1) == mav.MAV_RESULT_ACCEPTED
    assert g.command(2, mav.MAV_CMD_MISSION_START) == mav.MAV_RESULT_ACCEPTED
    fd = ep.fleet.get(2).vehicle.flight_id
    assert fd not in (None, fa, fb, fc)
    assert svc.flight_status(fd)["mission_id"] == ep.fleet.get(2).vehicle.mission_id
    assert ep.vehicle.flight_id == fa and ep.fleet.get(3).vehicle.flight_id == fc
    assert {f: svc.flight_status(f)["state"] for f in (fa, fc, fd)} == dict.fromkeys(
        (fa, fc, fd), "flying"
    )
    got = g.run(2.0)
    assert {m.get_srcSystem() for m in got if m.get_type() == "HEARTBEAT"} == {1, 2, 3}
    # flight C ends: system 3 streams "landed" for RELEASE_S (10 s), then its id is free
    svc.abort_flight(fc)
    g.run(5.0)
    assert ep.fleet.get(3) is not None
    g.run(6.0)
    assert ep.fleet.get(3) is None and 3 not in ep.systems()
    got = g.run(2.0)
    assert {m.get_srcSystem() for m in got if m.get_type() == "HEARTBEAT"} == {1, 2}
    # a message to a system nobody has is counted and dropped
    n0 = ep.stats["unknown_target"]
    g.send(mav.MAVLink_mission_request_list_message(77, 1, 0))
    assert ep.stats["unknown_target"] == n0 + 1
