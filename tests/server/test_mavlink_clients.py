"""Real ground-station clients against the endpoint on loopback: MAVSDK-Python (3.x with its
bundled mavsdk_server) flies a mission, MAVProxy (headless) loads and lists a WPL file."""

from __future__ import annotations

import asyncio
import math
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tests.tools import require_tool

from .mavlink_link import HOME, free_udp_port, mav, twin_vehicle

pytestmark = pytest.mark.slow
LAT0, LON0 = HOME.lat_lon_e7()
ALT_M, RADIUS_M = 5.0, 10.0
WAYPOINTS_ENU = ((20.0, 0.0), (20.0, 20.0))
"""The plan's two waypoints (E, N), m; the second is the circle's east point."""
CENTER_ENU = (10.0, 20.0)
SEQ_WP, SEQ_LOITER, N_ITEMS = (2, 3), 4, 6


def _ll(e_m: float, n_m: float) -> tuple[int, int]:
    lat, lon, _ = HOME.to_global([e_m, n_m, 0.0])
    return lat, lon


def _plan_items(MissionItem: type) -> list:
    """Take-off at home to 5 m, 5 m/s, a waypoint 20 m east, a waypoint 20 m north of it
    (hold 1 s), one counter-clockwise turn of a 10 m circle entered there, landing at home."""
    f = mav.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT
    rows = [
        (f, mav.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, LAT0, LON0, ALT_M),
        (2, mav.MAV_CMD_DO_CHANGE_SPEED, 1, 5.0, -1, 0, 0, 0, 0.0),
        (f, mav.MAV_CMD_NAV_WAYPOINT, 0, 0, 0, 0, *_ll(*WAYPOINTS_ENU[0]), ALT_M),
        (f, mav.MAV_CMD_NAV_WAYPOINT, 1, 0, 0, 0, *_ll(*WAYPOINTS_ENU[1]), ALT_M),
        (f, mav.MAV_CMD_NAV_LOITER_TURNS, 1, 0, -RADIUS_M, 0, *_ll(*CENTER_ENU), ALT_M),
        (f, mav.MAV_CMD_NAV_LAND, 0, 0, 0, 0, LAT0, LON0, 0.0),
    ]
    assert len(rows) == N_ITEMS
    return [
        MissionItem(i, fr, cmd, 1 if i == 0 else 0, 1, p1, p2, p3, p4, x, y, z, 0)
        for i, (fr, cmd, p1, p2, p3, p4, x, y, z) in enumerate(rows)
    ]


async def _mavsdk_flight(port: int, grpc_port: int) -> dict:
    from mavsdk import System
    from mavsdk.mission_raw import MissionItem

    drone = System(port=grpc_port)
    await drone.connect(system_address=f"udpin://127.0.0.1:{port}")
    async for state in drone.core.connection_state():
        if state.is_connected:
            break
    await drone.telemetry.set_rate_position(50.0)  # SET_MESSAGE_INTERVAL: 50 Hz positions
    items = _plan_items(MissionItem)
    await drone.mission_raw.upload_mission(items)
    back = await drone.mission_raw.download_mission()
    await drone.action.arm()
    await drone.mission_raw.start_mission()
    out: dict = {"items": items, "back": back, "progress": [], "track": []}
    current = {"seq": 0}

    async def progress() -> None:
        async for p in drone.mission_raw.mission_progress():
            out["progress"].append(p.current)
            current["seq"] = p.current
            if p.current >= p.total:
                return

    async def position() -> None:
        async for pos in drone.telemetry.position():
            e, n = HOME.to_enu(round(pos.latitude_deg * 1e7), round(pos.longitude_deg * 1e7))
            out["track"].append((current["seq"], e, n, pos.relative_altitude_m))

    pos_task = asyncio.ensure_future(position())
    await asyncio.wait_for(progress(), 120)
    pos_task.cancel()
    async for armed in drone.telemetry.armed():
        if not armed:
            break
    return out


def _fields(i: object) -> tuple:
    names = ("seq", "frame", "command", "current", "autocontinue", "param1", "param2",
             "param3", "param4", "x", "y", "z", "mission_type")  # fmt: skip
    return tuple(getattr(i, k) for k in names)


def test_mavsdk_flies_takeoff_waypoints_a_loiter_turns_circle_and_landing(
    tmp_path: Path,
) -> None:
    """Issue 8's must-show: MAVSDK-Python uploads take-off, two waypoints, a LOITER_TURNS
    circle and a landing, downloads it back identical, arms, starts it, and sees through
    telemetry the vehicle reach each waypoint and fly the circle at its radius (+-1 m)."""
    require_tool("mavsdk")
    port, grpc = free_udp_port(), free_udp_port()
    with twin_vehicle(tmp_path, target_ports=(port,), speed_factor=5.0) as (svc, ep):
        t0 = time.monotonic()
        out = asyncio.run(asyncio.wait_for(_mavsdk_flight(port, grpc), 180))
        wall = time.monotonic() - t0
        fid = ep.vehicle.flight_id
        assert fid is not None
        stored = svc.get_mission(ep.vehicle.mission_id)["content"]
        reached = list(ep.vehicle.reached)
    assert stored["kind"] == "waypoints"
    assert [_fields(i) for i in out["back"]] == [_fields(i) for i in out["items"]]
    prog = out["progress"]
    # progress never goes back and steps through every navigation item to "finished"
    # (the DO_CHANGE_SPEED at seq 1 is not a place to reach)
    assert prog == sorted(prog) and prog[-1] == N_ITEMS, prog
    assert {2, 3, 4, 5, 6} <= set(prog), prog
    assert reached == [0, 2, 3, 4, 5], reached  # MISSION_ITEM_REACHED, in order
    track = out["track"]
    closest, dists = [], []
    for k, (we, wn) in enumerate(WAYPOINTS_ENU):
        d = [math.hypot(e - we, n - wn) for _, e, n, _ in track]
        i = min(range(len(d)), key=d.__getitem__)
        assert d[i] < 1.0 and abs(track[i][3] - ALT_M) < 0.5, (k, d[i], track[i])
        closest.append(i)
        dists.append(round(d[i], 2))
        # when progress moved past the waypoint the vehicle was there (within 1 m)
        after = next(t for t in track if t[0] > SEQ_WP[k])
        assert math.hypot(after[1] - we, after[2] - wn) < 1.0, (k, after)
    assert closest == sorted(closest)
    on_circle = [(e, n) for seq, e, n, _ in track if seq == SEQ_LOITER]
    radii = [math.hypot(e - CENTER_ENU[0], n - CENTER_ENU[1]) for e, n in on_circle]
    assert len(radii) > 50, len(radii)
    assert max(abs(r - RADIUS_M) for r in radii) <= 1.0, (min(radii), max(radii))
    sectors = {
        int(math.degrees(math.atan2(n - CENTER_ENU[1], e - CENTER_ENU[0])) // 10) % 36
        for e, n in on_circle
    }
    assert len(sectors) >= 34, len(sectors)  # the whole turn was flown
    assert 4.5 < max(a for *_, a in track) < 5.6
    print(
        f"MAVSDK waypoints flight: {wall:.1f} s wall, radius {min(radii):.2f}..{max(radii):.2f} "
        f"m ({len(radii)} samples, {len(sectors)}/36 sectors), waypoint distances "
        f"{dists} m, "
        f"progress {prog}"
    )


WPL = """QGC WPL 110
0\t1\t0\t16\t0\t0\t0\t0\t{lat0:.7f}\t{lon0:.7f}\t488.000000\t1
1\t0\t3\t22\t0\t0\t0\t0\t{lat0:.7f}\t{lon0:.7f}\t6.000000\t1
2\t0\t3\t16\t2\t0\t0\t0\t{lat1:.7f}\t{lon0:.7f}\t6.000000\t1
3\t0\t3\t16\t0\t0\t0\t0\t{lat0:.7f}\t{lon0:.7f}\t6.000000\t1
4\t0\t3\t21\t0\t0\t0\t0\t{lat0:.7f}\t{lon0:.7f}\t0.000000\t1
"""


def _rows(text: str) -> list[list[float]]:
    return [[float(v) for v in ln.split("\t")] for ln in text.strip().splitlines()[1:]]


def test_mavproxy_loads_a_wpl_file_and_lists_it_back(tmp_path: Path) -> None:
    exe = require_tool("MAVProxy")
    port = free_udp_port()
    lat1 = 47.398012  # ~30 m north of home; 6 decimals, as MAVProxy saves WPL files
    length_m = HOME.to_enu(round(lat1 * 1e7), round(HOME.lon_deg * 1e7))[1]
    wpl = tmp_path / "plan.txt"
    wpl.write_text(WPL.format(lat0=HOME.lat_deg, lon0=HOME.lon_deg, lat1=lat1))
    out_file = tmp_path / "back.txt"
    with twin_vehicle(tmp_path, target_ports=(port,)) as (svc, ep):
        proc = subprocess.Popen(
            [
                sys.executable,
                str(exe),
                f"--master=udpin:127.0.0.1:{port}",
                "--mav20",
                "--nodtr",
                f"--state-basedir={tmp_path}",
            ],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            cwd=tmp_path,
            text=True,
            env={**os.environ, "MAVLINK20": "1"},
        )
        assert proc.stdin is not None
        try:
            time.sleep(6.0)  # MAVProxy start-up and first heartbeats
            proc.stdin.write(f"wp load {wpl}\n")
            proc.stdin.flush()
            deadline = time.monotonic() + 30
            while not ep.vehicle.items and time.monotonic() < deadline:
                time.sleep(0.2)
            time.sleep(1.0)
            proc.stdin.write("wp list\n")
            proc.stdin.flush()
            time.sleep(4.0)
            proc.stdin.write(f"wp save {out_file}\n")
            proc.stdin.flush()
            deadline = time.monotonic() + 15
            while not out_file.exists() and time.monotonic() < deadline:
                time.sleep(0.2)
            time.sleep(0.5)
            proc.stdin.write("exit\n")
            proc.stdin.flush()
        finally:
            try:
                text, _ = proc.communicate(timeout=15)
            except subprocess.TimeoutExpired:
                proc.kill()
                text, _ = proc.communicate(timeout=5)
        stored = svc.get_mission(ep.vehicle.mission_id)["content"] if ep.vehicle.mission_id else {}
    assert len(ep.vehicle.items) == 5, text[-2000:]
    assert stored.get("kind") == "line" and abs(stored["length_m"] - length_m) < 0.02
    assert out_file.exists(), text[-2000:]
    got, want = _rows(out_file.read_text()), _rows(wpl.read_text())
    assert len(got) == len(want)
    for g, w in zip(got, want, strict=True):
        assert g[:8] == w[:8] and abs(g[8] - w[8]) < 2e-7 and abs(g[9] - w[9]) < 2e-7
        assert abs(g[10] - w[10]) < 1e-3
    assert "Requesting 5 waypoints" in text or "Loaded 5 waypoints" in text, text[-2000:]
