"""A ``twin serve`` subprocess for the benchmarks that measure the server from outside
(:mod:`benchmarks.realtime_server`, :mod:`benchmarks.farm_live`)."""

from __future__ import annotations

import contextlib
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import httpx

REPO = Path(__file__).resolve().parents[1]


@contextlib.contextmanager
def twin_serve(
    port: int, data_dir: Path, env: dict[str, str], ready_timeout_s: float
) -> Iterator[subprocess.Popen[bytes]]:
    """Start ``twin serve`` on 127.0.0.1:``port`` with ``data_dir`` and the environment
    ``env``, wait until ``/health`` says ready (``RuntimeError`` after
    ``ready_timeout_s`` or if it exits), yield the process, then stop it with SIGINT
    (killed if it has not exited 30 s later)."""
    api = f"http://127.0.0.1:{port}/api/v1"
    proc = subprocess.Popen(
        [sys.executable, "-m", "server.cli", "serve", "--port", str(port),
         "--data-dir", str(data_dir)],
        cwd=REPO, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT,
    )  # fmt: skip
    try:
        deadline = time.monotonic() + ready_timeout_s
        while True:
            with contextlib.suppress(httpx.HTTPError):
                if httpx.get(f"{api}/health", timeout=2).json().get("ready"):
                    break
            if time.monotonic() > deadline or proc.poll() is not None:
                raise RuntimeError("server did not start")
            time.sleep(0.2)
        yield proc
    finally:
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(30)
        except subprocess.TimeoutExpired:
            proc.kill()
