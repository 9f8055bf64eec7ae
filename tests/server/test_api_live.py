"""A real ``twin serve`` on 127.0.0.1: REST and WebSocket over the network, the API token
over real HTTP, and kill -9 mid-flight followed by a restart (nothing stored is lost; the
interrupted recording opens and holds the flight up to at most 1 s before the kill)."""

from __future__ import annotations

import json
import subprocess
import sys
import warnings
from pathlib import Path

import httpx
import pytest
from websockets.sync.client import connect

from sim.recording import TruncatedRecordingWarning, read_recording
from tests.waiting import wait_until

from .live_server import REPO, LiveServer, live_server

LINE = json.loads((REPO / "missions/line.json").read_text())


def test_kill_9_mid_flight_then_restart_keeps_everything(tmp_path: Path) -> None:
    data = tmp_path / "data"
    srv = LiveServer(data)
    try:
        srv.wait_ready()
        api = srv.url
        m = httpx.post(f"{api}/missions", json={**LINE, "name": "kept", "length_m": 12}).json()
        short = httpx.post(
            f"{api}/missions", json={**LINE, "name": "done", "length_m": 5, "hover_s": 0.2}
        ).json()
        done = httpx.post(
            f"{api}/flights", json={"mission_id": short["id"], "speed_factor": 10.0}
        ).json()
        wait_until(
            lambda: httpx.get(f"{api}/flights/{done['id']}").json()["state"] == "landed",
            120,
            "the short flight to land",
        )
        done_native = httpx.get(f"{api}/recordings/{done['id']}/native").content
        live = httpx.post(f"{api}/flights", json={"mission_id": m["id"], "seed": 4}).json()
        t_before_kill = wait_until(
            lambda: (
                (httpx.get(f"{api}/flights/{live['id']}/telemetry").json()["t_s"] or 0.0) >= 3.0
                and httpx.get(f"{api}/flights/{live['id']}/telemetry").json()["t_s"]
            ),
            120,
            "3 s of the live flight",
        )
        srv.kill9()
    finally:
        srv.stop()
    # the recording on disk right after the kill
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", TruncatedRecordingWarning)
        rec = read_recording(data / "recordings" / f"{live['id']}.csv")
    assert rec.t_s[-1] >= t_before_kill - 1.0
    assert rec.meta["seed"] == 4 and rec.meta["extra"]["flight_id"] == live["id"]
    with live_server(data) as srv2:
        api = srv2.url
        h = httpx.get(f"{api}/health").json()
        assert h["interrupted_flights_at_start"] == 1
        names = {x["name"] for x in httpx.get(f"{api}/missions").json()}
        assert {"kept", "done", LINE["name"]} <= names
        assert httpx.get(f"{api}/recordings/{done['id']}/native").content == done_native
        st = httpx.get(f"{api}/flights/{live['id']}").json()
        assert st["state"] == "interrupted"
        r = httpx.get(f"{api}/recordings/{live['id']}/csv")
        assert r.status_code == 200 and r.text.startswith("t_s,")
        # the interrupted recording can be replayed like any other
        rp = httpx.post(f"{api}/replays", json={"recording_id": live["id"], "speed_factor": None})
        assert rp.status_code == 201, rp.text


def test_websocket_stream_rate_and_token_over_real_http(tmp_path: Path) -> None:
    token = "live-token-0123456789abcdef"
    with live_server(tmp_path / "data", env={"TWIN_API_TOKEN": token}) as srv:
        api = srv.url
        assert httpx.post(f"{api}/flights", json={}).status_code == 401
        hdr = {"authorization": f"Bearer {token}"}
        fid = httpx.post(f"{api}/flights", json={}, headers=hdr).json()["id"]
        ws_url = api.replace("http://", "ws://") + f"/flights/{fid}/telemetry/ws?rate_hz=20"
        with connect(ws_url, open_timeout=30) as ws:  # bounded waits, not a rate
            msgs = [json.loads(ws.recv(timeout=30)) for _ in range(10)]
        # the stream's rate is a benchmark figure (benchmarks/realtime_server.py); here: the
        # messages are this flight's, in order, and the flight moves between them
        assert all(m["flight_id"] == fid for m in msgs)
        ts = [m["t_s"] for m in msgs if m["t_s"] is not None]
        assert ts == sorted(ts) and ts[-1] > ts[0]
        assert httpx.post(f"{api}/flights/{fid}/land", headers=hdr).json()["state"] in (
            "landing",
            "landed",
        )


def test_serve_refuses_a_non_loopback_bind_without_token(tmp_path: Path) -> None:
    r = subprocess.run(
        [sys.executable, "-m", "server.cli", "serve", "--host", "0.0.0.0",
         "--data-dir", str(tmp_path / "d")],
        capture_output=True, text=True, timeout=60, cwd=REPO,
        env={"PATH": "/usr/bin:/bin", "HOME": str(Path.home())},
    )  # fmt: skip
    assert r.returncode == 2
    assert "api_token" in r.stderr and "0.0.0.0" in r.stderr
    assert not (tmp_path / "d").exists()  # refused before anything was created or bound


@pytest.mark.parametrize("port", ["-1", "70000"])
def test_serve_rejects_bad_port(tmp_path: Path, port: str) -> None:
    r = subprocess.run(
        [sys.executable, "-m", "server.cli", "serve", "--port", port],
        capture_output=True, text=True, timeout=60, cwd=REPO,
    )  # fmt: skip
    assert r.returncode == 2 and "port" in r.stderr
