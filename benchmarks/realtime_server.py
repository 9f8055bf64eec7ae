"""Real time held under load: a long live flight served while REST and WebSocket clients poll.

Starts ``twin serve`` on 127.0.0.1 (a subprocess, a fresh data directory), uploads a circle
mission with enough laps to last ``--duration-s`` (default 300 s), starts it at 1x, and
meanwhile polls ``GET /flights/{id}/telemetry`` at 20 Hz (one keep-alive client, latency of
every request measured) and holds the telemetry WebSocket at ``--ws-rate-hz``. At the end
it reads the loop's own statistics (``GET /sim``: |sim time - wall time| after every tick,
skipped steps, late ticks) and prints one JSON line with ``lag_p99_ms``, ``skipped_steps``,
``rest_p95_ms``, ``duration_s`` and more. Requirement (issue 4): ``lag_p99_ms <= 5``,
``skipped_steps == 0``, ``rest_p95_ms <= 20``.

``--airframe delta`` flies the delta wing instead: the server's default mission (the paper's
line, 59.5 s) when ``--duration-s`` is at most 60 s, else the turbine inspection
(``missions/turbine_inspection.json``, 43 min); its plan is made when the flight starts
(tens of seconds, before the measured window).

Usage: ``python -m benchmarks.realtime_server [--duration-s 300] [--ws-rate-hz 30]
[--airframe white|blue|delta]``.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import os
import signal
import socket
import subprocess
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


def _start_flight(api: str, airframe: str, duration_s: float) -> dict[str, Any]:
    """Upload the benchmark's mission and start it; returns the flight's status."""
    if airframe == "delta":  # the delta flies lines and turbine inspections, not circles
        body: dict[str, Any] = {"airframe": "delta"}
        if duration_s > DELTA_LINE_S:
            mission = json.loads((REPO / "missions" / "turbine_inspection.json").read_text())
            body["mission_id"] = httpx.post(f"{api}/missions", json=mission, timeout=30).json()[
                "id"
            ]
        httpx.post(f"{api}/sim/reset", timeout=10).raise_for_status()
        r = httpx.post(f"{api}/flights", json=body, timeout=900)  # plans first
        r.raise_for_status()
        return dict(r.json())
    lap_s = 2 * math.pi * RADIUS_M / SPEED_MPS
    laps = max(1, math.ceil((duration_s - OVERHEAD_S) / lap_s))
    mission = {
        "version": 1, "kind": "circle", "name": f"bench-circle-{laps}-laps",
        "radius_m": RADIUS_M, "speed_mps": SPEED_MPS, "laps": laps,
    }  # fmt: skip
    m = httpx.post(f"{api}/missions", json=mission, timeout=10).json()
    httpx.post(f"{api}/sim/reset", timeout=10).raise_for_status()
    body = {"mission_id": m["id"], "airframe": airframe}
    return dict(httpx.post(f"{api}/flights", json=body, timeout=30).json())


def run(
    duration_s: float, ws_rate_hz: float, rest_rate_hz: float, airframe: str = "white"
) -> dict[str, Any]:
    port = _free_port()
    api = f"http://127.0.0.1:{port}/api/v1"
    with tempfile.TemporaryDirectory() as tmp:
        env = {k: v for k, v in os.environ.items() if not k.startswith("TWIN_")}
        proc = subprocess.Popen(
            [sys.executable, "-m", "server.cli", "serve", "--port", str(port),
             "--data-dir", str(Path(tmp) / "data")],
            cwd=REPO, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT,
        )  # fmt: skip
        try:
            deadline = time.monotonic() + 120
            while True:
                with contextlib.suppress(httpx.HTTPError):
                    if httpx.get(f"{api}/health", timeout=2).json().get("ready"):
                        break
                if time.monotonic() > deadline or proc.poll() is not None:
                    raise RuntimeError("server did not start")
                time.sleep(0.2)
            f = _start_flight(api, airframe, duration_s)
            fid = f["id"]
            t0 = time.perf_counter()
            stop = threading.Event()
            lat: list[float] = []
            ws_count = [0]
            ws_url = api.replace("http", "ws") + f"/flights/{fid}/telemetry/ws?rate_hz={ws_rate_hz}"
            threads = [
                threading.Thread(
                    target=_poll_rest, args=(f"{api}/flights/{fid}/telemetry", rest_rate_hz,
                                             stop, lat), daemon=True,
                ),
                threading.Thread(target=_hold_ws, args=(ws_url, stop, ws_count), daemon=True),
            ]  # fmt: skip
            for t in threads:
                t.start()
            while time.perf_counter() - t0 < duration_s:
                time.sleep(0.5)
            stop.set()
            for t in threads:
                t.join(10)
            wall = time.perf_counter() - t0
            sim = httpx.get(f"{api}/sim", timeout=10).json()
            st = httpx.get(f"{api}/flights/{fid}", timeout=10).json()
        finally:
            proc.send_signal(signal.SIGINT)
            try:
                proc.wait(20)
            except subprocess.TimeoutExpired:
                proc.kill()
    a = np.array(lat)
    return {
        "benchmark": "realtime_server",
        "airframe": airframe,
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
        "rest_requests": int(a.size),
        "rest_rate_hz": a.size / wall if wall > 0 else 0.0,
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
    args = p.parse_args(argv)
    out = run(args.duration_s, args.ws_rate_hz, args.rest_rate_hz, args.airframe)
    ok = (
        out["lag_p99_ms"] is not None
        and out["lag_p99_ms"] <= 5.0
        and out["skipped_steps"] == 0
        and out["rest_p95_ms"] is not None
        and out["rest_p95_ms"] <= 20.0
    )
    print(
        f"lag p99 {out['lag_p99_ms']:.2f} ms (max {out['lag_max_ms']:.2f}), skipped steps "
        f"{out['skipped_steps']}, REST p95 {out['rest_p95_ms']:.2f} ms over "
        f"{out['rest_requests']} requests, WebSocket {out['ws_rate_hz']:.1f} msg/s, "
        f"{out['duration_s']:.0f} s: {'requirement met' if ok else 'REQUIREMENT NOT MET'}",
        file=sys.stderr,
    )
    print(json.dumps({**out, "requirement_met": ok}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
