"""Schemathesis against the OpenAPI schema of a live server on 127.0.0.1 (bounded in
time): no generated request, valid or not, gets a 5xx response."""

from __future__ import annotations

import subprocess
from pathlib import Path

from tests.tools import require_tool

from .live_server import live_server

MAX_TIME_S = 30


def test_schemathesis_finds_no_server_error(tmp_path: Path) -> None:
    st = require_tool("schemathesis")
    with live_server(tmp_path / "data") as srv:
        r = subprocess.run(
            [
                str(st), "run", f"{srv.url}/openapi.json",
                "--checks", "not_a_server_error",
                "--max-time", str(MAX_TIME_S),
                "--max-examples", "20",
                "--seed", "1",
                "--workers", "1",
                "--request-timeout", "10",
                "--no-shrink",
            ],
            capture_output=True, text=True, timeout=MAX_TIME_S + 60, cwd=tmp_path,
        )  # fmt: skip
        health = subprocess.run(
            ["curl", "-sf", f"{srv.url}/health"], capture_output=True, timeout=10
        )
    out = r.stdout + r.stderr
    assert "ST101" not in out and "Server error" not in out, out[-4000:]
    assert r.returncode == 0, out[-4000:]
    assert health.returncode == 0  # the server survived the run
