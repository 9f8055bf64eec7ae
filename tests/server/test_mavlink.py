"""MAVLink endpoint with a pymavlink ground station on loopback: identity, parameters,
telemetry, the mission protocol and its conversion, commands and a flown mission."""

from __future__ import annotations

import math
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from server.mavlink.frames import attitude_ned_frd, enu_to_ned, ned_to_enu
from tests.waiting import wait_until

from .mavlink_link import (
    HOME,
    command,
    download,
    drain,
    gcs,
    hello,
    item,
    listener,
    manual_vehicle,
    mav,
    twin_vehicle,
    upload,
    wait,
)

pytestmark = pytest.mark.slow
LAT0, LON0 = HOME.lat_lon_e7()


def _ll(e_m: float, n_m: float) -> tuple[int, int]:
    lat, lon, _ = HOME.to_global([e_m, n_m, 0.0])
    return lat, lon


def circle_plan(radius_m: float = 10.0, alt_m: float = 5.0, frame: int = 6) -> list[Any]:
    """Take-off at home, a 1-turn circle whose east point is home, land at home."""
    c = _ll(-radius_m, 0.0)
    return [
        item(0, mav.MAV_CMD_NAV_TAKEOFF, LAT0, LON0, alt_m, frame=frame),
        item(1, mav.MAV_CMD_DO_CHANGE_SPEED, p1=1, p2=5.0, frame=mav.MAV_FRAME_MISSION),
        item(2, mav.MAV_CMD_NAV_LOITER_TURNS, *c, alt_m, p1=1, p3=-radius_m, frame=frame),
        item(3, mav.MAV_CMD_NAV_LAND, 0, 0, 0.0, frame=frame),
    ]


def test_frames_round_trip_and_attitude_convention() -> None:
    assert enu_to_ned([1.0, 2.0, 3.0]) == (2.0, 1.0, -3.0)
    assert ned_to_enu(enu_to_ned([1.0, 2.0, 3.0])) == (1.0, 2.0, 3.0)
    lat, lon, alt = HOME.to_global([30.0, -40.0, 5.0])
    e, n = HOME.to_enu(lat, lon)
    assert abs(e - 30.0) < 0.02 and abs(n + 40.0) < 0.02 and alt == 493000
    # body x along east (identity q_WB): yaw 90 deg in NED, level
    a = attitude_ned_frd([1.0, 0.0, 0.0, 0.0])
    assert abs(math.degrees(a.yaw_rad) - 90.0) < 1e-9 and abs(a.roll_rad) < 1e-9
    # pitched 90 deg (k_B along +x_W east: wing-borne flight east) -> pitch -90 or +90
    s = math.sqrt(0.5)
    a = attitude_ned_frd([s, 0.0, s, 0.0])
    assert abs(abs(math.degrees(a.pitch_rad)) - 90.0) < 1e-6


def test_identity_version_params_and_telemetry(tmp_path: Path) -> None:
    with twin_vehicle(tmp_path) as (_svc, ep):
        m = gcs(ep.port)
        hb = hello(m)
        assert hb.type == mav.MAV_TYPE_VTOL_QUADROTOR and hb.autopilot == mav.MAV_AUTOPILOT_GENERIC
        assert hb.get_srcComponent() == 1
        m.mav.command_long_send(
            1,
            1,
            mav.MAV_CMD_REQUEST_MESSAGE,
            0,
            mav.MAVLINK_MSG_ID_AUTOPILOT_VERSION,
            0,
            0,
            0,
            0,
            0,
            0,
        )
        av = wait(m, "AUTOPILOT_VERSION")
        for cap in ("MISSION_INT", "COMMAND_INT", "MAVLINK2"):
            assert av.capabilities & getattr(mav, f"MAV_PROTOCOL_CAPABILITY_{cap}")
        m.mav.command_long_send(1, 1, mav.MAV_CMD_REQUEST_MESSAGE, 0, 300, 0, 0, 0, 0, 0, 0)
        assert wait(m, "PROTOCOL_VERSION").max_version == 200
        # parameters: the full list, then a PARAM_SET that takes effect and one refused
        m.mav.param_request_list_send(1, 1)
        got: dict[str, float] = {}
        deadline = time.monotonic() + 5
        n = None
        while (n is None or len(got) < n) and time.monotonic() < deadline:
            pv = wait(m, "PARAM_VALUE")
            got[pv.param_id] = pv.param_value
            n = pv.param_count
        assert n == len(ep.vehicle.params) and len(got) == n
        assert got["POS_K_P"] == 16.0 and got["TWIN_AIRFRAME"] == 0
        m.mav.param_set_send(1, 1, b"TWIN_AIRFRAME", 1, mav.MAV_PARAM_TYPE_REAL32)
        pv = wait(m, "PARAM_VALUE", cond=lambda p: p.param_id == "TWIN_AIRFRAME")
        assert pv.param_value == 1 and ep.vehicle.params.airframe == "blue"
        m.mav.param_set_send(1, 1, b"POS_K_P", 99.0, mav.MAV_PARAM_TYPE_REAL32)
        pv = wait(m, "PARAM_VALUE", cond=lambda p: p.param_id == "POS_K_P")
        assert pv.param_value == 16.0  # read-only: the unchanged value comes back
        # telemetry at rest at home
        g = wait(m, "GLOBAL_POSITION_INT")
        assert (g.lat, g.lon, g.relative_alt) == (LAT0, LON0, 0)
        assert wait(m, "HOME_POSITION").latitude == LAT0
        es = wait(m, "EXTENDED_SYS_STATE")
        assert es.landed_state == mav.MAV_LANDED_STATE_ON_GROUND
        assert es.vtol_state == mav.MAV_VTOL_STATE_MC
        for t in (
            "ATTITUDE",
            "ATTITUDE_QUATERNION",
            "LOCAL_POSITION_NED",
            "VFR_HUD",
            "SYS_STATUS",
            "BATTERY_STATUS",
            "MISSION_CURRENT",
            "WIND_COV",
            "ESC_TELEMETRY_1_TO_4",
        ):
            wait(m, t)
        # SET_MESSAGE_INTERVAL: ATTITUDE at 50 Hz (the rate itself: the manual-clock test)
        assert (
            command(m, mav.MAV_CMD_SET_MESSAGE_INTERVAL, mav.MAVLINK_MSG_ID_ATTITUDE, 20_000)
            == mav.MAV_RESULT_ACCEPTED
        )
        assert ep.intervals_s[mav.MAVLINK_MSG_ID_ATTITUDE] == pytest.approx(0.02)
        assert command(m, 31999) == mav.MAV_RESULT_UNSUPPORTED  # unknown command: still ACKed


def test_mission_round_trip_in_every_frame_and_refusals(tmp_path: Path) -> None:
    with twin_vehicle(tmp_path) as (svc, ep):
        m = gcs(ep.port)
        hello(m)
        for frame in (0, 3, 5, 6, 10, 11):
            plan = circle_plan(frame=frame)
            if frame in (0, 5):  # AMSL altitudes
                plan = [
                    item(
                        p.seq,
                        p.command,
                        p.x,
                        p.y,
                        p.z + (HOME.alt_m if p.command != 21 else 0),
                        p.param1,
                        p.param2,
                        p.param3,
                        p.param4,
                        p.frame,
                    )
                    for p in plan
                ]
            assert upload(m, plan) == mav.MAV_MISSION_ACCEPTED, frame
            back = download(m)
            assert [
                (b.seq, b.frame, b.command, b.x, b.y, b.z, b.param1, b.param3) for b in back
            ] == [(p.seq, p.frame, p.command, p.x, p.y, p.z, p.param1, p.param3) for p in plan]
        stored = svc.get_mission(ep.vehicle.mission_id)  # the same model a REST upload makes
        assert stored["kind"] == "circle"
        c = stored["content"]
        assert abs(c["radius_m"] - 10.0) < 1e-6 and c["laps"] == 1 and c["direction"] == "ccw"
        assert abs(c["center_W_m"][0] + 10.0) < 0.02 and abs(c["altitude_m"] - 5.0) < 1e-6
        # line: take-off, waypoint 30 m north, back, land
        a = _ll(0.0, 30.0)
        line = [
            item(0, mav.MAV_CMD_NAV_VTOL_TAKEOFF, LAT0, LON0, 6.0),
            item(1, mav.MAV_CMD_NAV_WAYPOINT, *a, 6.0, p1=2.0),
            item(2, mav.MAV_CMD_DO_VTOL_TRANSITION, p1=4, frame=mav.MAV_FRAME_MISSION),
            item(3, mav.MAV_CMD_NAV_WAYPOINT, LAT0, LON0, 6.0),
            item(4, mav.MAV_CMD_NAV_VTOL_LAND, LAT0, LON0, 0.0),
        ]
        assert upload(m, line) == mav.MAV_MISSION_ACCEPTED
        c = svc.get_mission(ep.vehicle.mission_id)["content"]
        assert c["kind"] == "line" and abs(c["length_m"] - 30.0) < 0.05
        assert abs(c["heading_deg"] - 90.0) < 0.1 and c["hover_s"] == 2.0
        n_missions = len(svc.list_missions())
        # refusals: each with its code, the stored plan unchanged
        bad = {
            mav.MAV_MISSION_UNSUPPORTED_FRAME: [item(0, 22, LAT0, LON0, 5, frame=1), *line[1:]],
            mav.MAV_MISSION_UNSUPPORTED: [
                line[0],
                item(1, mav.MAV_CMD_NAV_LOITER_UNLIM, *a, 6.0),
                line[-1],
            ],
            mav.MAV_MISSION_INVALID_PARAM1: [
                *circle_plan()[:2],
                item(2, 18, *_ll(-10, 0), 5.0, p1=1.5, p3=10),
                circle_plan()[3],
            ],
            mav.MAV_MISSION_INVALID: [line[1], line[4]],
        }
        for code, plan in bad.items():
            plan = [
                item(i, p.command, p.x, p.y, p.z, p.param1, p.param2, p.param3, p.param4, p.frame)
                for i, p in enumerate(plan)
            ]
            assert upload(m, plan) == code, code
        assert len(download(m)) == len(line) and len(svc.list_missions()) == n_missions
        # too fast for the airframe: the service's envelope check refuses it
        fast = [line[0], item(1, 178, p2=40.0, frame=2), *line[1:]]
        fast = [
            item(i, p.command, p.x, p.y, p.z, p.param1, p.param2, p.param3, p.param4, p.frame)
            for i, p in enumerate(fast)
        ]
        assert upload(m, fast) == mav.MAV_MISSION_INVALID
        # a waypoint at another height than the take-off: no longer a line, a waypoints chain
        climb = [line[0], item(1, 16, *a, 9.0), *line[2:]]
        assert upload(m, climb) == mav.MAV_MISSION_ACCEPTED
        c = svc.get_mission(ep.vehicle.mission_id)["content"]
        assert c["kind"] == "waypoints" and c["legs"][0]["position_W_m"][2] == 9.0
        # ... but above the airframe's 120 m ceiling it is refused by the envelope check
        assert upload(m, [line[0], item(1, 16, *a, 130.0), *line[2:]]) == mav.MAV_MISSION_INVALID
        # clear
        m.mav.mission_clear_all_send(1, 1, 0)
        assert wait(m, "MISSION_ACK").type == mav.MAV_MISSION_ACCEPTED
        assert download(m) == []


TICK_S = 1 / 128
"""Endpoint tick of the manual-clock tests: exact in binary, so clock sums are exact."""


def test_stream_rates_are_exact_on_the_endpoint_clock(tmp_path: Path) -> None:
    """Over 2 s of the endpoint's clock (256 ticks of 1/128 s) every default stream sends
    exactly f * 2 s messages (the first at the first tick, then one per period; 0.5 Hz: one),
    and after SET_MESSAGE_INTERVAL 31250 us ATTITUDE comes at exactly 32 per second."""
    from server.mavlink.telemetry import DEFAULT_RATES_HZ

    sock = listener()
    with manual_vehicle(tmp_path, target_ports=(sock.getsockname()[1],)) as (_svc, ep, clock):
        parser = mav.MAVLink(None)
        counts: dict[int, int] = {}
        for _ in range(256):
            clock.advance(TICK_S)
            ep.tick()
            for msg in drain(sock, parser):
                counts[msg.get_msgId()] = counts.get(msg.get_msgId(), 0) + 1
        for msg_id, hz in DEFAULT_RATES_HZ.items():
            assert counts.get(msg_id, 0) == max(1, round(hz * 2.0)), (msg_id, hz, counts)
        m = gcs(ep.port)
        m.mav.command_long_send(
            1, 1, mav.MAV_CMD_SET_MESSAGE_INTERVAL, 0, mav.MAVLINK_MSG_ID_ATTITUDE, 31_250,
            0, 0, 0, 0, 0,
        )  # fmt: skip
        ep.tick(wait_s=5.0)  # bounded wait for the datagram; the clock does not move
        ack = wait(m, "COMMAND_ACK")
        assert ack.result == mav.MAV_RESULT_ACCEPTED
        drain(sock, parser)
        n = 0
        for _ in range(128):
            clock.advance(TICK_S)
            ep.tick()
            n += sum(1 for msg in drain(sock, parser) if msg.get_type() == "ATTITUDE")
        assert n == 32
    sock.close()


def test_upload_retries_a_lost_item_request_after_its_timeout(tmp_path: Path) -> None:
    """MISSION_COUNT, then silence: the request is repeated when the endpoint clock passes
    ITEM_TIMEOUT_S (1.5 s) since the last one, not before; after MAX_RETRIES (5) repeats
    the upload is cancelled (OPERATION_CANCELLED)."""
    with manual_vehicle(tmp_path) as (_svc, ep, clock):
        m = gcs(ep.port)
        m.mav.mission_count_send(1, 1, 4, 0)
        ep.tick(wait_s=5.0)
        first = wait(m, "MISSION_REQUEST_INT")
        assert first.seq == 0
        requests = []
        for _ in range(round(1.4 / TICK_S)):  # 1.40 s: no repeat yet
            clock.advance(TICK_S)
            ep.tick()
            requests += [x for x in _pending(m) if x.get_type() == "MISSION_REQUEST_INT"]
        assert requests == []
        for _ in range(round(0.2 / TICK_S)):  # past 1.5 s: one repeat of item 0
            clock.advance(TICK_S)
            ep.tick()
            requests += [x for x in _pending(m) if x.get_type() == "MISSION_REQUEST_INT"]
        assert [r.seq for r in requests] == [0]
        acks = []
        for _ in range(round(10.0 / TICK_S)):  # 4 more repeats, then cancelled
            clock.advance(TICK_S)
            ep.tick()
            got = _pending(m)
            requests += [x for x in got if x.get_type() == "MISSION_REQUEST_INT"]
            acks += [x for x in got if x.get_type() == "MISSION_ACK"]
        assert len(requests) == 5
        assert [a.type for a in acks] == [mav.MAV_MISSION_OPERATION_CANCELLED]


def _pending(m: Any) -> list[Any]:
    """Messages already received by the ground station (no waiting)."""
    out = []
    while (msg := m.recv_match(blocking=False)) is not None:
        out.append(msg)
    return out


def test_arm_start_and_fly_the_circle_at_its_radius(tmp_path: Path) -> None:
    with twin_vehicle(tmp_path, speed_factor=5.0) as (svc, ep):
        m = gcs(ep.port)
        hello(m)
        plan = circle_plan(radius_m=10.0, alt_m=5.0)
        assert upload(m, plan) == mav.MAV_MISSION_ACCEPTED
        assert command(m, mav.MAV_CMD_MISSION_START) == mav.MAV_RESULT_DENIED  # not armed
        assert command(m, mav.MAV_CMD_COMPONENT_ARM_DISARM, 1) == mav.MAV_RESULT_ACCEPTED
        assert wait(m, "HEARTBEAT", cond=lambda h: h.base_mode & mav.MAV_MODE_FLAG_SAFETY_ARMED)
        assert command(m, mav.MAV_CMD_MISSION_START, timeout_s=30) == mav.MAV_RESULT_ACCEPTED
        fid = ep.vehicle.flight_id
        assert fid is not None and svc.flight_status(fid)["state"] == "flying"
        reached: list[int] = []
        radii: list[float] = []
        max_alt = 0.0
        deadline = time.monotonic() + 120  # ~6 s at 5x; generous for a loaded machine
        current = 0
        while time.monotonic() < deadline and 3 not in reached:
            msg = m.recv_match(
                type=["MISSION_ITEM_REACHED", "GLOBAL_POSITION_INT", "MISSION_CURRENT"],
                blocking=True,
                timeout=1,
            )
            if msg is None:
                continue
            t = msg.get_type()
            if t == "MISSION_ITEM_REACHED":
                reached.append(msg.seq)
            elif t == "MISSION_CURRENT":
                current = msg.seq
            elif t == "GLOBAL_POSITION_INT":
                max_alt = max(max_alt, msg.relative_alt / 1e3)
                if current == 2 and 0 in reached:
                    e, n = HOME.to_enu(msg.lat, msg.lon)
                    radii.append(math.hypot(e + 10.0, n))
        assert reached == [0, 2, 3], reached
        assert len(radii) > 20
        assert max(abs(r - 10.0) for r in radii) < 1.0, (min(radii), max(radii))
        assert 4.5 < max_alt < 5.6
        st = wait(
            m, "EXTENDED_SYS_STATE", 30, lambda s: s.landed_state == mav.MAV_LANDED_STATE_ON_GROUND
        )
        assert st is not None
        wait(m, "HEARTBEAT", 30, lambda h: not h.base_mode & mav.MAV_MODE_FLAG_SAFETY_ARMED)
        assert svc.flight_status(fid)["state"] == "landed"


def test_pause_continue_and_land_commands_drive_the_service(tmp_path: Path) -> None:
    with twin_vehicle(tmp_path, speed_factor=2.0) as (svc, ep):
        m = gcs(ep.port)
        hello(m)
        assert command(m, mav.MAV_CMD_DO_PAUSE_CONTINUE, 0) == mav.MAV_RESULT_DENIED  # no flight
        upload(m, circle_plan())
        command(m, mav.MAV_CMD_COMPONENT_ARM_DISARM, 1)
        assert command(m, mav.MAV_CMD_MISSION_START, timeout_s=30) == mav.MAV_RESULT_ACCEPTED
        fid = ep.vehicle.flight_id
        wait(m, "GLOBAL_POSITION_INT", 60, lambda g: g.relative_alt > 2000)
        assert command(m, mav.MAV_CMD_DO_PAUSE_CONTINUE, 0) == mav.MAV_RESULT_ACCEPTED
        assert svc.flight_status(fid)["state"] == "paused"
        assert command(m, mav.MAV_CMD_COMPONENT_ARM_DISARM, 0) == mav.MAV_RESULT_DENIED  # in air
        assert command(m, mav.MAV_CMD_DO_PAUSE_CONTINUE, 1) == mav.MAV_RESULT_ACCEPTED
        assert svc.flight_status(fid)["state"] == "flying"
        assert command(m, mav.MAV_CMD_NAV_LAND) == mav.MAV_RESULT_ACCEPTED
        assert svc.flight_status(fid)["state"] == "landing"
        wait(
            m, "EXTENDED_SYS_STATE", 60, lambda s: s.landed_state == mav.MAV_LANDED_STATE_ON_GROUND
        )
        assert command(m, mav.MAV_CMD_DO_ORBIT, 10) == mav.MAV_RESULT_DENIED


def test_every_other_live_flight_is_its_own_system(tmp_path: Path) -> None:
    with twin_vehicle(tmp_path) as (svc, ep):
        m = gcs(ep.port)
        hello(m)
        mid = svc.add_mission(b'{"version": 1, "kind": "line", "length_m": 10}', None)["id"]
        fid = svc.start_flight(mission_id=mid, speed_factor=2.0)["id"]  # a REST-style flight
        hb = wait(m, "HEARTBEAT", 30, lambda h: h.get_srcSystem() == 2)
        assert hb.type == mav.MAV_TYPE_VTOL_QUADROTOR
        g = wait(m, "GLOBAL_POSITION_INT", 10, lambda g: g.get_srcSystem() == 2)
        assert abs(g.lat - LAT0) < 100 and abs(g.lon - LON0) < 200
        assert ep.vehicle.flight_id is None  # system 1 is not flying it
        svc.abort_flight(fid)
        wait_until(lambda: not ep.fleet.members, 30, "system 2 to leave the fleet")


def _fly_and_divert(m: Any, ep: Any, send: Any, settle_m: float = 4.0) -> list[tuple[float, float]]:
    """Arm, start the circle plan, send the re-plan once airborne; returns the ENU track
    until the vehicle is back on the ground."""
    assert command(m, mav.MAV_CMD_COMPONENT_ARM_DISARM, 1) == mav.MAV_RESULT_ACCEPTED
    assert command(m, mav.MAV_CMD_MISSION_START, timeout_s=30) == mav.MAV_RESULT_ACCEPTED
    wait(m, "GLOBAL_POSITION_INT", 60, lambda g: g.relative_alt > settle_m * 1e3)
    assert send() == mav.MAV_RESULT_ACCEPTED
    track: list[tuple[float, float]] = []
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        msg = m.recv_match(type=["GLOBAL_POSITION_INT", "HEARTBEAT"], blocking=True, timeout=1)
        if msg is None:
            continue
        if msg.get_type() == "GLOBAL_POSITION_INT":
            track.append(HOME.to_enu(msg.lat, msg.lon))
        elif msg.get_srcSystem() == 1 and not msg.base_mode & mav.MAV_MODE_FLAG_SAFETY_ARMED:
            break  # landed: the vehicle disarmed itself
    assert not ep.vehicle.flying
    return track


def test_orbit_reposition_and_return_replan_the_live_flight(tmp_path: Path) -> None:
    with twin_vehicle(tmp_path, speed_factor=5.0) as (_svc, ep):
        m = gcs(ep.port)
        hello(m)
        assert upload(m, circle_plan()) == mav.MAV_MISSION_ACCEPTED
        gpi = mav.MAVLINK_MSG_ID_GLOBAL_POSITION_INT
        assert command(m, mav.MAV_CMD_SET_MESSAGE_INTERVAL, gpi, 20_000) == mav.MAV_RESULT_ACCEPTED
        # DO_ORBIT (COMMAND_INT): radius 6 m clockwise at 3 m/s about a point 8 m north
        c_lat, c_lon = _ll(0.0, 8.0)

        def orbit() -> int:
            m.mav.command_int_send(1, 1, 6, mav.MAV_CMD_DO_ORBIT, 0, 0, 6.0, 3.0, 0, 1,
                                   c_lat, c_lon, 5.0)  # fmt: skip
            return int(wait(m, "COMMAND_ACK", 30, lambda a: a.command == 34).result)

        track = _fly_and_divert(m, ep, orbit)
        on = [(e, n) for e, n in track if abs(math.hypot(e, n - 8.0) - 6.0) < 0.6]
        bins = {int(math.degrees(math.atan2(n - 8.0, e)) // 10) for e, n in on}
        assert len(bins) >= 33, len(bins)  # the whole orbit was flown at 6 m (+-0.6 m)
        # DO_REPOSITION (COMMAND_LONG, lat/lon in degrees): to 12 m east, 6 m north
        lat, lon = _ll(12.0, 6.0)

        def reposition() -> int:
            return command(m, mav.MAV_CMD_DO_REPOSITION, -1, 0, 0, math.nan,
                           lat * 1e-7, lon * 1e-7, math.nan, timeout_s=30)  # fmt: skip

        track = _fly_and_divert(m, ep, reposition)
        assert math.dist(track[-1], (12.0, 6.0)) < 1.0, track[-1]
        # return to launch from there is the same re-plan towards home
        assert command(m, mav.MAV_CMD_COMPONENT_ARM_DISARM, 1) == mav.MAV_RESULT_ACCEPTED
        assert command(m, mav.MAV_CMD_NAV_RETURN_TO_LAUNCH) == mav.MAV_RESULT_DENIED  # on ground
        track = _fly_and_divert(
            m, ep, lambda: command(m, mav.MAV_CMD_NAV_RETURN_TO_LAUNCH, timeout_s=30)
        )
        assert math.dist(track[-1], (0.0, 0.0)) < 1.0, track[-1]


def test_line_plan_reaches_each_waypoint_where_it_is(tmp_path: Path) -> None:
    """Take-off, a waypoint 20 m east, back, land: each MISSION_ITEM_REACHED comes when the
    vehicle (GLOBAL_POSITION_INT) is at that item (horizontal error < 1 m, height +-0.5 m)."""
    with twin_vehicle(tmp_path, speed_factor=5.0) as (_svc, ep):
        m = gcs(ep.port)
        hello(m)
        gpi = mav.MAVLINK_MSG_ID_GLOBAL_POSITION_INT
        assert command(m, mav.MAV_CMD_SET_MESSAGE_INTERVAL, gpi, 20_000) == mav.MAV_RESULT_ACCEPTED
        a = _ll(20.0, 0.0)
        plan = [
            item(0, mav.MAV_CMD_NAV_TAKEOFF, LAT0, LON0, 6.0),
            item(1, mav.MAV_CMD_NAV_WAYPOINT, *a, 6.0, p1=1.0),
            item(2, mav.MAV_CMD_NAV_WAYPOINT, LAT0, LON0, 6.0),
            item(3, mav.MAV_CMD_NAV_LAND, LAT0, LON0, 0.0),
        ]
        target = {0: (0.0, 0.0, 6.0), 1: (20.0, 0.0, 6.0), 2: (0.0, 0.0, 6.0), 3: (0.0, 0.0, 0.0)}
        assert upload(m, plan) == mav.MAV_MISSION_ACCEPTED
        assert command(m, mav.MAV_CMD_COMPONENT_ARM_DISARM, 1) == mav.MAV_RESULT_ACCEPTED
        assert command(m, mav.MAV_CMD_MISSION_START, timeout_s=30) == mav.MAV_RESULT_ACCEPTED
        last: Any = None
        at: dict[int, tuple[float, float, float]] = {}
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and 3 not in at:
            msg = m.recv_match(
                type=["MISSION_ITEM_REACHED", "GLOBAL_POSITION_INT"], blocking=True, timeout=1
            )
            if msg is None:
                continue
            if msg.get_type() == "GLOBAL_POSITION_INT" and msg.get_srcSystem() == 1:
                last = msg
            elif msg.get_type() == "MISSION_ITEM_REACHED" and last is not None:
                e, n = HOME.to_enu(last.lat, last.lon)
                at[msg.seq] = (e, n, last.relative_alt / 1e3)
        assert sorted(at) == [0, 1, 2, 3], at
        for seq, (e, n, h) in at.items():
            te, tn, th = target[seq]
            assert math.hypot(e - te, n - tn) < 1.0 and abs(h - th) < 0.5, (seq, e, n, h)


def test_turbine_inspection_plan_converts_to_the_turbine_kind() -> None:
    from server.mavlink.mission_convert import PlanRefusedError, convert_plan
    from server.mavlink.mission_items import MissionItem
    from server.mavlink.params import ParamSet

    def mi(seq: int, cmd: int, e: float, n: float, z: float, p2: float = 0, p3: float = 0,
           p4: float = 0, frame: int = 6) -> MissionItem:  # fmt: skip
        lat, lon, _ = HOME.to_global([e, n, 0.0])
        if (e, n) == (0.0, 0.0) and cmd == mav.MAV_CMD_NAV_LAND:
            lat, lon = 0, 0
        return MissionItem(seq, frame, cmd, 0, 1, 0, p2, p3, p4, lat, lon, z)

    roi = mav.MAV_CMD_DO_SET_ROI_LOCATION
    plan = [
        mi(0, mav.MAV_CMD_NAV_TAKEOFF, 0, 0, 40.0),
        mi(1, roi, 300.0, 50.0, 90.0, p2=180.0, p3=0, p4=10.0),
        mi(2, roi, 900.0, 50.0, 90.0, p2=170.0, p3=1),
        mi(3, mav.MAV_CMD_NAV_RETURN_TO_LAUNCH, 0, 0, 0.0),
    ]
    m = convert_plan(plan, HOME, ParamSet()).mission
    assert m.kind == "turbine_inspection" and m.altitude_m == 40.0 and m.standoff_m == 10.0
    t1, t2 = m.turbines
    assert math.dist(t1.position_W_m, (300.0, 50.0)) < 0.05 and t1.yaw_deg == 180.0
    assert math.dist(t2.position_W_m, (900.0, 50.0)) < 0.05 and t2.rotor_lock == "inverted-Y"
    bad = {
        mav.MAV_MISSION_UNSUPPORTED: [*plan[:2], mi(2, 16, 10, 10, 40.0), plan[3]],
        mav.MAV_MISSION_INVALID_PARAM3: [plan[0], mi(1, roi, 300, 50, 90, p3=2), plan[3]],
        mav.MAV_MISSION_INVALID: [plan[0], mi(1, roi, 300, 50, 90, p4=1.0), plan[3]],
    }
    for code, p in bad.items():
        with pytest.raises(PlanRefusedError) as e:
            convert_plan(p, HOME, ParamSet())
        assert e.value.code == code, (code, str(e.value))


def _mi(seq: int, cmd: int, e: float | None, n: float, z: float, p1: float = 0, p2: float = 0,
        p3: float = 0, frame: int = 6) -> Any:  # fmt: skip
    from server.mavlink.mission_items import MissionItem

    lat, lon = (0, 0) if e is None else _ll(e, n)
    return MissionItem(seq, frame, cmd, 0, 1, p1, p2, p3, 0, lat, lon, z)


def waypoints_plan_items() -> list[Any]:
    """Take-off at home (5 m), 5 m/s, waypoint 20 m east, waypoint 20 m north of it (on the
    circle's east point), one ccw turn of a 10 m circle, 6 m/s, land at home."""
    return [
        _mi(0, mav.MAV_CMD_NAV_TAKEOFF, 0.0, 0.0, 5.0),
        _mi(1, mav.MAV_CMD_DO_CHANGE_SPEED, None, 0, 0, p1=1, p2=5.0, frame=2),
        _mi(2, mav.MAV_CMD_NAV_WAYPOINT, 20.0, 0.0, 5.0),
        _mi(3, mav.MAV_CMD_NAV_WAYPOINT, 20.0, 20.0, 5.0, p1=2.0, p2=0.5),
        _mi(4, mav.MAV_CMD_NAV_LOITER_TURNS, 10.0, 20.0, 5.0, p1=1, p3=-10.0),
        _mi(5, mav.MAV_CMD_DO_CHANGE_SPEED, None, 0, 0, p1=1, p2=6.0, frame=2),
        _mi(6, mav.MAV_CMD_NAV_LAND, 0.0, 0.0, 0.0),
    ]


def test_waypoint_chain_with_a_circle_converts_to_the_waypoints_kind() -> None:
    from missions.compile import mission_segments
    from missions.schema import LandLeg, LoiterLeg, SpeedLeg, WaypointLeg
    from server.mavlink.mission_convert import PlanRefusedError, convert_plan
    from server.mavlink.params import ParamSet, airframe_of

    plan = waypoints_plan_items()
    conv = convert_plan(plan, HOME, ParamSet())
    m = conv.mission
    assert m.kind == "waypoints" and m.altitude_m == 5.0
    kinds = [type(leg) for leg in m.legs]
    assert kinds == [SpeedLeg, WaypointLeg, WaypointLeg, LoiterLeg, SpeedLeg, LandLeg]
    w1, w2, lo, land = m.legs[1], m.legs[2], m.legs[3], m.legs[5]
    assert math.dist(w1.position_W_m, (20.0, 0.0, 5.0)) < 0.02
    assert w1.hold_s == 1.0 and w1.acceptance_m == 1.0  # param1 0: MIS_HOLD_S; param2 0: 1 m
    assert w2.hold_s == 2.0 and w2.acceptance_m == 0.5
    assert lo.radius_m == 10.0 and lo.turns == 1 and lo.direction == "ccw"
    # the waypoint before the circle is put exactly on it (degE7 rounding is ~1 cm)
    c = np.array(lo.center_W_m[:2])
    assert abs(np.linalg.norm(np.array(w2.position_W_m[:2]) - c) - 10.0) < 1e-9
    assert land.position_W_m == (0.0, 0.0) and m.legs[4].speed_mps == 6.0
    # every nav item maps to the block at whose end it is reached, in flight order
    segs = mission_segments(m, airframe_of("white").envelope)
    blocks = [conv.reached_segment[s] for s in (0, 2, 3, 4, 6)]
    assert blocks == sorted(blocks) and 1 not in conv.reached_segment
    for seq, k in conv.reached_segment.items():
        if seq in conv.targets:
            point, _acc = conv.targets[seq]
            assert math.dist(segs[k].end_W_m, point) < 1e-9
    assert segs[conv.reached_segment[4]].__class__.__name__ == "CircleMove"
    # refusals keep their codes in a chain too
    bad = [
        (mav.MAV_MISSION_INVALID_PARAM1, [*plan[:4], _mi(4, 18, 10, 20, 5, p1=0.5, p3=10),
                                          plan[6]]),
        (mav.MAV_MISSION_INVALID_PARAM1, [*plan[:3], _mi(3, 16, 20, 9, 5, p1=-1), plan[6]]),
        (mav.MAV_MISSION_INVALID_PARAM3, [*plan[:4], _mi(4, 18, 10, 20, 5, p1=1, p3=0), plan[6]]),
        (mav.MAV_MISSION_UNSUPPORTED, [*plan[:3], _mi(3, mav.MAV_CMD_NAV_LOITER_UNLIM, 5, 5, 5),
                                       plan[6]]),
        (mav.MAV_MISSION_UNSUPPORTED, [*plan, _mi(7, 178, None, 0, 0, p1=1, p2=3.0, frame=2)]),
    ]  # fmt: skip
    for code, p in bad:
        with pytest.raises(PlanRefusedError) as e:
            convert_plan(p, HOME, ParamSet())
        assert e.value.code == code, (code, str(e.value))


def test_takeoff_command_climbs_to_the_height_hovers_and_lands_on_command(
    tmp_path: Path,
) -> None:
    """NAV_TAKEOFF (param7 AMSL) when armed: a live flight that climbs where the vehicle
    stands and hovers there; NAV_LAND brings it down. Refused when not armed."""
    with twin_vehicle(tmp_path, speed_factor=5.0) as (svc, ep):
        m = gcs(ep.port)
        hello(m)
        alt = HOME.alt_m + 4.0
        assert command(m, mav.MAV_CMD_NAV_TAKEOFF, *[0] * 6, alt) == mav.MAV_RESULT_DENIED
        assert command(m, mav.MAV_CMD_COMPONENT_ARM_DISARM, 1) == mav.MAV_RESULT_ACCEPTED
        far = HOME.to_global([50.0, 0.0, 0.0])
        assert (
            command(m, mav.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, far[0] / 1e7, far[1] / 1e7, alt)
            == mav.MAV_RESULT_DENIED
        )  # it takes off where it stands
        r = command(m, mav.MAV_CMD_NAV_TAKEOFF, *[0] * 6, alt, timeout_s=30)
        assert r == mav.MAV_RESULT_ACCEPTED
        fid = ep.vehicle.flight_id
        assert fid is not None and svc.flight_status(fid)["state"] == "flying"
        assert command(m, mav.MAV_CMD_NAV_TAKEOFF, *[0] * 6, alt) == mav.MAV_RESULT_DENIED
        # hovering: 20 consecutive position samples within 0.3 m of 4 m and 0.3 m of home
        deadline = time.monotonic() + 90
        steady = 0
        while time.monotonic() < deadline and steady < 20:
            g = wait(m, "GLOBAL_POSITION_INT", 5, lambda g: g.get_srcSystem() == 1)
            e, n = HOME.to_enu(g.lat, g.lon)
            ok = abs(g.relative_alt / 1e3 - 4.0) < 0.3 and math.hypot(e, n) < 0.3
            steady = steady + 1 if ok else 0
        assert steady >= 20
        assert ep.vehicle.current_seq == 0 and ep.vehicle.reached == []  # no plan is flown
        assert command(m, mav.MAV_CMD_NAV_LAND) == mav.MAV_RESULT_ACCEPTED
        wait(m, "EXTENDED_SYS_STATE", 60,
             lambda s: s.landed_state == mav.MAV_LANDED_STATE_ON_GROUND)  # fmt: skip
        wait(m, "HEARTBEAT", 30, lambda h: not h.base_mode & mav.MAV_MODE_FLAG_SAFETY_ARMED)
        assert svc.flight_status(fid)["state"] == "landed"
