"""Real time held under load: live flights served while REST, WebSocket and MAVLink clients poll.

Starts ``twin serve`` on 127.0.0.1 (a subprocess, a fresh data directory), uploads a circle
mission with enough laps to last ``--duration-s`` (default 300 s), starts it at 1x, and
meanwhile polls ``GET /flights/{id}/telemetry`` at 20 Hz (one keep-alive client, latency of
every request measured) and holds the telemetry WebSocket at ``--ws-rate-hz``. At the end
it reads the loop's own statistics (``GET /sim``: |sim time - wall time| after every tick,
skipped steps, late ticks) and prints one JSON line with ``lag_p99_ms``, ``skipped_steps``,
``rest_p95_ms``, ``duration_s`` and more. Requirement (issue 4): ``lag_p99_ms <= 5``,
``skipped_steps == 0``, ``rest_p95_ms <= 20``.

``--flights N`` (issue 22, a fleet) flies N such circles at once, centres 30 m apart, with
the server's MAVLink endpoint on and streaming to a UDP port the benchmark binds: REST
polls the flights round-robin (still ``--rest-rate-hz`` in all), the WebSocket follows
flight 0, and every HEARTBEAT is counted per ``srcSystem`` over the measured window. Each
live flight is its own system (2..N+1; system 1 is the endpoint's idle vehicle), so the
requirement adds ``heartbeat_hz_min >= 0.9`` over N flight systems. The JSON also gives
``heartbeat_hz_by_system``, ``per_run_skipped``, the load average before and after, and
``server_cpu_fraction_of_one_core`` (the server process's CPU time over the window: what
the fleet costs, whatever else loads the machine).

``--airframe delta`` flies the delta wing instead: the server's default mission (the paper's
line, 59.5 s) when ``--duration-s`` is at most 60 s, else the turbine inspection
(``missions/turbine_inspection.json``, 43 min); its plan is made when the flight starts
(tens of seconds, before the measured window).

Usage: ``python -m benchmarks.realtime_server [--duration-s 300] [--flights 1]
[--ws-rate-hz 30] [--airframe white|blue|delta]``.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import socket
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import Any

if __package__ in (None, ""):  # run as `python benchmarks/X.py`: make the repo root importable
    sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import httpx
import numpy as np
from websockets.sync.client import connect

from benchmarks.machine import machine_description
from benchmarks.serve_process import twin_serve

REPO = Path(__file__).resolve().parents[1]
RADIUS_M, SPEED_MPS = 10.0, 10.0
OVERHEAD_S = 25.0  # ground idle, take-off, hovers, speed-up/brake, landing of the circle


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _poll_rest(url: str, rate_hz: float, stop: threading.Event, lat_ms: list[float]) -> None:
    period = 1.0 / rate_hz
    with httpx.Client(timeout=5.0) as c:
        nxt = time.perf_counter()
        while not stop.is_set():
            t0 = time.perf_counter()
            r = c.get(url)
            lat_ms.append((time.perf_counter() - t0) * 1e3)
            r.raise_for_status()
            nxt += period
            time.sleep(max(0.0, nxt - time.perf_counter()))


def _poll_rest_fleet(
    api: str, ids: list[str], rate_hz: float, stop: threading.Event, lat_ms: list[float]
) -> None:
    """GET each flight's telemetry in turn, ``rate_hz`` requests a second in all."""
    period = 1.0 / rate_hz
    i = 0
    with httpx.Client(timeout=5.0) as c:
        nxt = time.perf_counter()
        while not stop.is_set():
            t0 = time.perf_counter()
            r = c.get(f"{api}/flights/{ids[i % len(ids)]}/telemetry")
            lat_ms.append((time.perf_counter() - t0) * 1e3)
            r.raise_for_status()
            i += 1
            nxt += period
            time.sleep(max(0.0, nxt - time.perf_counter()))


def _count_heartbeats(
    sock: socket.socket, stop: threading.Event, window: list[float], hb: dict[int, int]
) -> None:
    """Count HEARTBEATs per system id while ``window[0] <= now < window[1]``."""
    from pymavlink.dialects.v20 import ardupilotmega as mav

    parser = mav.MAVLink(None)
    parser.robust_parsing = True
    sock.settimeout(0.2)
    while not stop.is_set():
        try:
            data = sock.recv(65535)
        except (TimeoutError, OSError):
            continue
        now = time.perf_counter()
        for m in parser.parse_buffer(data) or []:
            if m.get_type() == "HEARTBEAT" and window[0] <= now < window[1]:
                hb[m.get_srcSystem()] = hb.get(m.get_srcSystem(), 0) + 1


def _hold_ws(url: str, stop: threading.Event, count: list[int]) -> None:
    with connect(url, open_timeout=10) as ws:
        while not stop.is_set():
            try:
                ws.recv(timeout=2.0)
            except TimeoutError:
                continue
            except Exception:
                return
            count[0] += 1


DELTA_LINE_S = 60.0  # the default line flown by the delta wing lasts 59.5 s


def _cpu_s(pid: int) -> float | None:
    """CPU time (user + system) the process ``pid`` has used, s (Linux ``/proc``)."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except (OSError, IndexError):
        return None
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def _circle(duration_s: float, i: int = 0) -> dict[str, Any]:
    lap_s = 2 * math.pi * RADIUS_M / SPEED_MPS
    laps = max(1, math.ceil((duration_s - OVERHEAD_S) / lap_s))
    return {
        "version": 1, "kind": "circle", "name": f"bench-circle-{laps}-laps-{i}",
        "radius_m": RADIUS_M, "speed_mps": SPEED_MPS, "laps": laps,
        "center_W_m": [FLEET_SPACING_M * i, 0.0],
    }  # fmt: skip


FLEET_SPACING_M = 30.0


def _start_fleet(api: str, airframe: str, duration_s: float, n: int) -> list[str]:
    """Upload N circles (centres 30 m apart) and start them all; returns the flight ids."""
    httpx.post(f"{api}/sim/reset", timeout=10).raise_for_status()
    ids = []
    for i in range(n):
        m = httpx.post(f"{api}/missions", json=_circle(duration_s, i), timeout=10).json()
        r = httpx.post(f"{api}/flights", json={"mission_id": m["id"], "airframe": airframe},
                       timeout=60)  # fmt: skip
        r.raise_for_status()
        ids.append(str(r.json()["id"]))
    return ids


def _start_flight(api: str, airframe: str, duration_s: float) -> dict[str, Any]:
    """Upload the benchmark's mission and start it; returns the flight's status."""
    from sim.airframes import get_airframe

    if "circle" not in get_airframe(airframe).mission_kinds:  # the delta: lines, inspections
        body: dict[str, Any] = {"airframe": airframe}
        if duration_s > DELTA_LINE_S:
            mission = json.loads((REPO / "missions" / "turbine_inspection.json").read_text())
            body["mission_id"] = httpx.post(f"{api}/missions", json=mission, timeout=30).json()[
                "id"
            ]
        httpx.post(f"{api}/sim/reset", timeout=10).raise_for_status()
        r = httpx.post(f"{api}/flights", json=body, timeout=900)
        r.raise_for_status()
        st = dict(r.json())
        t_end = time.perf_counter() + 900.0  # the first plan of a process: tens of seconds
        while st.get("state") == "planning" and time.perf_counter() < t_end:
            time.sleep(0.5)  # POST answers at once with state "planning" (issue 21)
            st = dict(httpx.get(f"{api}/flights/{st['id']}", timeout=30).json())
        return st
    m = httpx.post(f"{api}/missions", json=_circle(duration_s), timeout=10).json()
    httpx.post(f"{api}/sim/reset", timeout=10).raise_for_status()
    body = {"mission_id": m["id"], "airframe": airframe}
    return dict(httpx.post(f"{api}/flights", json=body, timeout=30).json())


def run(
    duration_s: float,
    ws_rate_hz: float,
    rest_rate_hz: float,
    airframe: str = "white",
    flights: int = 1,
) -> dict[str, Any]:
    port = _free_port()
    api = f"http://127.0.0.1:{port}/api/v1"
    load_before = os.getloadavg()
    fleet = flights > 1
    udp = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    udp.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 22)
    udp.bind(("127.0.0.1", 0))
    hb: dict[int, int] = {}
    window = [math.inf, math.inf]
    with tempfile.TemporaryDirectory() as tmp:
        env = {k: v for k, v in os.environ.items() if not k.startswith("TWIN_")}
        if fleet:
            env.update(TWIN_MAVLINK_ENABLED="true", TWIN_MAVLINK_PORT=str(udp.getsockname()[1]),
                       TWIN_MAVLINK_API_PORT="0", TWIN_MAVLINK_BIND_PORT="0")  # fmt: skip
        try:
            with twin_serve(port, Path(tmp) / "data", env, ready_timeout_s=120) as proc:
                if fleet:
                    ids = _start_fleet(api, airframe, duration_s, flights)
                else:
                    ids = [str(_start_flight(api, airframe, duration_s)["id"])]
                fid = ids[0]
                t_start_unix = time.time()
                t0 = time.perf_counter()
                cpu0 = _cpu_s(proc.pid)
                stop = threading.Event()
                lat: list[float] = []
                ws_count = [0]
                ws_url = (
                    api.replace("http", "ws") + f"/flights/{fid}/telemetry/ws?rate_hz={ws_rate_hz}"
                )
                if fleet:
                    poll = threading.Thread(
                        target=_poll_rest_fleet,
                        args=(api, ids, rest_rate_hz, stop, lat),
                        daemon=True,
                    )
                else:
                    url = f"{api}/flights/{fid}/telemetry"
                    poll = threading.Thread(
                        target=_poll_rest, args=(url, rest_rate_hz, stop, lat), daemon=True
                    )
                threads = [
                    poll,
                    threading.Thread(target=_hold_ws, args=(ws_url, stop, ws_count), daemon=True),
                    threading.Thread(target=_count_heartbeats, args=(udp, stop, window, hb),
                                     daemon=True),
                ]  # fmt: skip
                settle_s = 2.0 if fleet else 0.0  # the registry adopts new flights every 0.5 s
                window[:] = [t0 + settle_s, t0 + duration_s]
                for t in threads:
                    t.start()
                while time.perf_counter() - t0 < duration_s:
                    time.sleep(0.5)
                stop.set()
                for t in threads:
                    t.join(10)
                wall = time.perf_counter() - t0
                cpu1 = _cpu_s(proc.pid)
                sim = httpx.get(f"{api}/sim", timeout=10).json()
                sts = [httpx.get(f"{api}/flights/{i}", timeout=10).json() for i in ids]
                st = sts[0]
        finally:
            udp.close()
    a = np.array(lat)
    window_s = max(1e-9, duration_s - (window[0] - t0))
    hz = {sid: n / window_s for sid, n in sorted(hb.items())}
    flight_hz = sorted((v for k, v in hz.items() if k != 1), reverse=True)[:flights]
    hb_min = (min(flight_hz) if len(flight_hz) == flights else 0.0) if fleet else None
    runs = sim.get("runs") or {}
    return {
        "benchmark": "realtime_server",
        "airframe": airframe,
        "flights": flights,
        "flights_crashed": sum(bool(x["crashed"]) for x in sts),
        "flight_states": sorted({x["state"] for x in sts}),
        "heartbeat_hz_min": hb_min,
        "heartbeat_systems": len(hz),
        "heartbeat_hz_by_system": hz,
        "per_run_skipped": {i: runs.get(i, {}).get("skipped_steps") for i in ids},
        "load_average_before": load_before,
        "load_average_after": os.getloadavg(),
        "server_cpu_fraction_of_one_core": (cpu1 - cpu0) / wall
        if cpu0 is not None and cpu1 is not None and wall > 0
        else None,
        "flight_crashed": st["crashed"],
        "duration_s": wall,
        "flight_duration_s": st["duration_s"],
        "sim_time_s": st["t_s"],
        "flight_state": st["state"],
        "lag_p50_ms": sim["lag_p50_ms"],
        "lag_p99_ms": sim["lag_p99_ms"],
        "lag_max_ms": sim["lag_max_ms"],
        "wake_lag_p99_ms": sim["wake_lag_p99_ms"],
        "lag_samples": sim["lag_samples"],
        "skipped_steps": sim["skipped_steps"],
        "late_ticks": sim["late_ticks"],
        "ticks": sim["ticks"],
        "max_tick_work_ms": sim["max_tick_work_ms"],
        "gc_collections": sim.get("gc_collections"),
        "gc_max_pause_ms": sim.get("gc_max_pause_ms"),
        "gc_frozen_objects": sim.get("gc_frozen_objects"),
        "gc_recent_full": sim.get("gc_recent_full"),
        "flights_started_unix_s": t_start_unix,
        "rest_requests": int(a.size),
        "rest_rate_hz": a.size / wall if wall > 0 else 0.0,
        "rest_rate_hz_requested": rest_rate_hz,
        "rest_p50_ms": float(np.percentile(a, 50)) if a.size else None,
        "rest_p95_ms": float(np.percentile(a, 95)) if a.size else None,
        "rest_p99_ms": float(np.percentile(a, 99)) if a.size else None,
        "ws_messages": ws_count[0],
        "ws_rate_hz": ws_count[0] / wall if wall > 0 else 0.0,
        "machine": machine_description(),
    }


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--duration-s", type=float, default=300.0)
    p.add_argument("--ws-rate-hz", type=float, default=30.0)
    p.add_argument("--rest-rate-hz", type=float, default=20.0)
    p.add_argument("--airframe", default="white", help="white | blue | delta")
    p.add_argument("--flights", type=int, default=1, help="live flights at once (a fleet)")
    args = p.parse_args(argv)
    if args.flights < 1:
        print("field 'flights': must be at least 1", file=sys.stderr)
        return 2
    out = run(args.duration_s, args.ws_rate_hz, args.rest_rate_hz, args.airframe, args.flights)
    hb_ok = out["heartbeat_hz_min"] is None or out["heartbeat_hz_min"] >= 0.9
    ok = (
        out["lag_p99_ms"] is not None
        and out["lag_p99_ms"] <= 5.0
        and out["skipped_steps"] == 0
        and out["rest_p95_ms"] is not None
        and out["rest_p95_ms"] <= 20.0
        # the REST poll ran the whole time (a poll that died early measures nothing)
        and out["rest_requests"] >= 0.9 * out["rest_rate_hz_requested"] * out["duration_s"]
        and hb_ok
    )
    hb = out["heartbeat_hz_min"]
    hb_text = "" if hb is None else (
        f", HEARTBEAT min {hb:.2f} Hz over {out['heartbeat_systems']} systems")  # fmt: skip
    la = out["load_average_before"]
    gcn, gcp = out["gc_collections"], out["gc_max_pause_ms"]
    gc_text = "" if gcn is None or gcp is None else (
        f", {gcn[2]} full collection(s), longest GC pause {max(gcp):.1f} ms")  # fmt: skip
    print(
        f"{out['flights']} flight(s): lag p99 {out['lag_p99_ms']:.2f} ms (max "
        f"{out['lag_max_ms']:.2f}), skipped steps {out['skipped_steps']}, REST p95 "
        f"{out['rest_p95_ms']:.2f} ms over {out['rest_requests']} requests{hb_text}, "
        f"WebSocket {out['ws_rate_hz']:.1f} msg/s, server CPU "
        f"{100 * (out['server_cpu_fraction_of_one_core'] or 0):.0f} % of a core{gc_text}, "
        f"{out['duration_s']:.0f} s, load average "
        f"{la[0]:.2f} {la[1]:.2f} {la[2]:.2f}: "
        f"{'requirement met' if ok else 'REQUIREMENT NOT MET'}",
        file=sys.stderr,
    )
    print(json.dumps({**out, "requirement_met": ok}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
