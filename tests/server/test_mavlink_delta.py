"""The delta wing over MAVLink (issue 21): its own HEARTBEAT type, a mission uploaded by a
pymavlink ground station and flown by it, and ``EXTENDED_SYS_STATE.vtol_state`` through
the transition to wing-borne flight and back.

Expected values are MAVLink's (common.xml): MAV_TYPE_VTOL_TAILSITTER_DUOROTOR = 19 (the
older name VTOL_DUOROTOR), MAV_VTOL_STATE MC 3, TRANSITION_TO_FW 1, FW 4, TRANSITION_TO_MC
2. The plan is the paper's line shape (take-off, 60 m out at 10 m/s, back, land); the delta
flies lines from 10 m/s on wing-borne (docs/delta-model.md), so it must transition twice.
Waits are bounded; no pass/fail threshold is a wall time.
"""

from __future__ import annotations

import time
from pathlib import Path

import pytest

from tests.server.mavlink_link import (
    HOME,
    command,
    gcs,
    hello,
    item,
    mav,
    twin_vehicle,
    upload,
    wait,
)

pytestmark = pytest.mark.slow
LAT0, LON0 = HOME.lat_lon_e7()
VTOL_MC, VTOL_TO_FW, VTOL_FW, VTOL_TO_MC = 3, 1, 4, 2


def _ll(e_m: float, n_m: float) -> tuple[int, int]:
    lat, lon, _ = HOME.to_global([e_m, n_m, 0.0])
    return lat, lon


def test_delta_heartbeat_mission_and_vtol_states(tmp_path: Path) -> None:
    with twin_vehicle(tmp_path, speed_factor=2.0) as (svc, ep):
        m = gcs(ep.port)
        hb = hello(m)
        assert hb.type == 20  # the annular wing (white) first: a quad-rotor tail-sitter
        m.mav.param_set_send(1, 1, b"TWIN_AIRFRAME", 2, mav.MAV_PARAM_TYPE_REAL32)
        pv = wait(m, "PARAM_VALUE", cond=lambda p: p.param_id == "TWIN_AIRFRAME")
        assert pv.param_value == 2 and ep.vehicle.params.airframe == "delta"
        hb = wait(m, "HEARTBEAT", 5, lambda h: h.get_srcSystem() == 1 and h.type == 19)
        assert hb.type == mav.MAV_TYPE_VTOL_DUOROTOR == 19
        far = _ll(0.0, 60.0)
        plan = [
            item(0, mav.MAV_CMD_NAV_TAKEOFF, LAT0, LON0, 10.0),
            item(1, mav.MAV_CMD_DO_CHANGE_SPEED, p1=1, p2=10.0, frame=mav.MAV_FRAME_MISSION),
            item(2, mav.MAV_CMD_NAV_WAYPOINT, *far, 10.0, p1=3.0),
            item(3, mav.MAV_CMD_NAV_WAYPOINT, LAT0, LON0, 10.0),
            item(4, mav.MAV_CMD_NAV_LAND, LAT0, LON0, 0.0),
        ]
        assert upload(m, plan) == mav.MAV_MISSION_ACCEPTED
        stored = svc.get_mission(ep.vehicle.mission_id)["content"]
        assert stored["kind"] == "line" and stored["top_speed_mps"] == 10.0
        ess = mav.MAVLINK_MSG_ID_EXTENDED_SYS_STATE
        assert command(m, mav.MAV_CMD_SET_MESSAGE_INTERVAL, ess, 20_000) == mav.MAV_RESULT_ACCEPTED
        assert command(m, mav.MAV_CMD_COMPONENT_ARM_DISARM, 1) == mav.MAV_RESULT_ACCEPTED
        # the delta's planner takes tens of seconds: MISSION_START is refused for "try again"
        # (TEMPORARILY_REJECTED) while it plans in the background, then accepted
        deadline = time.monotonic() + 900
        res = command(m, mav.MAV_CMD_MISSION_START)
        assert res in (mav.MAV_RESULT_TEMPORARILY_REJECTED, mav.MAV_RESULT_ACCEPTED)
        while res == mav.MAV_RESULT_TEMPORARILY_REJECTED and time.monotonic() < deadline:
            time.sleep(1.0)
            m.mav.heartbeat_send(mav.MAV_TYPE_GCS, mav.MAV_AUTOPILOT_INVALID, 0, 0, 0)
            res = command(m, mav.MAV_CMD_MISSION_START)
        assert res == mav.MAV_RESULT_ACCEPTED
        fid = ep.vehicle.flight_id
        assert fid is not None and svc.flight_status(fid)["airframe"] == "delta"
        states: list[int] = []
        airborne = False
        msg = wait(m, "EXTENDED_SYS_STATE", 120, lambda s: s.get_srcSystem() == 1 and (
            s.landed_state == mav.MAV_LANDED_STATE_IN_AIR))  # fmt: skip
        while True:  # until it stands on the ground again (bounded by the wait)
            if msg.get_srcSystem() == 1:
                if not states or states[-1] != msg.vtol_state:
                    states.append(int(msg.vtol_state))
                airborne |= msg.landed_state == mav.MAV_LANDED_STATE_IN_AIR
                if airborne and msg.landed_state == mav.MAV_LANDED_STATE_ON_GROUND:
                    break
            msg = wait(m, "EXTENDED_SYS_STATE", 120)
        assert states[:5] == [VTOL_MC, VTOL_TO_FW, VTOL_FW, VTOL_TO_MC, VTOL_MC], states
        assert VTOL_TO_FW in states[5:] and states[-1] == VTOL_MC, states
        end = wait_landed(svc, fid)
        assert end["state"] == "landed" and not end["crashed"], end


def wait_landed(svc, fid: str) -> dict:
    from tests.waiting import wait_until

    return dict(
        wait_until(
            lambda: (st := svc.flight_status(fid))["state"] in ("landed", "crashed") and st,
            120,
            "flight ended",
        )
    )
