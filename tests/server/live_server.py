"""A real ``twin serve`` process on 127.0.0.1 for tests (bounded waits; the first start after
an edit of sim/ recompiles the numba kernels, hence the generous start-up bound)."""

from __future__ import annotations

import contextlib
import os
import signal
import socket
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import httpx

from tests.waiting import wait_until

REPO = Path(__file__).resolve().parents[2]


def free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


class LiveServer:
    """``python -m server.cli serve`` in a subprocess; ``url`` is ``http://127.0.0.1:P/api/v1``."""

    def __init__(
        self, data_dir: Path, *, env: dict[str, str] | None = None, args: tuple[str, ...] = ()
    ) -> None:
        self.port = free_port()
        self.url = f"http://127.0.0.1:{self.port}/api/v1"
        self.data_dir = data_dir
        e = {
            k: v
            for k, v in os.environ.items()
            if not k.startswith("TWIN_") or k == "TWIN_JIT_CACHE_DIR"
        }
        e.update(env or {})
        self.log = (data_dir.parent / f"server-{self.port}.log").open("w")
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "server.cli", "serve", "--port", str(self.port),
             "--data-dir", str(data_dir), "--mission", "missions/line.json", *args],
            cwd=REPO, env=e, stdout=self.log, stderr=subprocess.STDOUT,
        )  # fmt: skip

    def wait_ready(self, timeout_s: float = 240.0) -> dict:
        def ready() -> dict | None:
            if self.proc.poll() is not None:
                raise RuntimeError(f"server exited with {self.proc.returncode}")
            with contextlib.suppress(httpx.HTTPError):
                r = httpx.get(f"{self.url}/health", timeout=2.0)
                if r.status_code == 200 and r.json()["ready"]:
                    return dict(r.json())
            return None

        return wait_until(ready, timeout_s, "the server to be ready", poll_s=0.2)

    def kill9(self) -> None:
        self.proc.send_signal(signal.SIGKILL)
        self.proc.wait(10)

    def stop(self) -> None:
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGINT)
            try:
                self.proc.wait(15)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(10)
        self.log.close()


@contextlib.contextmanager
def live_server(data_dir: Path, **kw: object) -> Iterator[LiveServer]:
    srv = LiveServer(data_dir, **kw)  # type: ignore[arg-type]
    try:
        srv.wait_ready()
        yield srv
    finally:
        srv.stop()
