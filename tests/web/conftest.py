"""Fixtures of the browser-console tests: a real ``twin serve`` on loopback and a real
headless Chromium (Debian's package) driven by playwright's sync API.

One server and one browser serve the whole module (starting either costs seconds on the
shared 2-core machine). Every wait is bounded. Screenshots kept as artefacts go to
``out/test-artifacts/console/``.
"""

from __future__ import annotations

import contextlib
import os
import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import httpx
import pytest

from tests.tools import require_tool

REPO = Path(__file__).resolve().parents[2]
ARTIFACTS = REPO / "out" / "test-artifacts" / "console"
CHROMIUM_ARGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--disable-background-networking",
]
VIEWPORT = {"width": 1024, "height": 640}


def free_port(host: str = "127.0.0.1") -> int:
    """A TCP port free on ``host`` now."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind((host, 0))
        return int(s.getsockname()[1])


class Twin:
    """A ``twin serve`` subprocess with the console; ``base`` is ``http://HOST:P``.

    ``mission=None`` starts it without ``--mission`` (the server's own default);
    ``token`` sets ``TWIN_API_TOKEN`` and sends it with every request; ``env`` adds
    settings (e.g. ``TWIN_MAX_CONCURRENT_FLIGHTS``)."""

    def __init__(
        self,
        data_dir: Path,
        host: str = "127.0.0.1",
        mission: str | None = "missions/line.json",
        token: str | None = None,
        env: dict[str, str] | None = None,
    ) -> None:
        self.port = free_port(host)
        self.base = f"http://{host}:{self.port}"
        self.api = f"{self.base}/api/v1"
        self.data_dir = data_dir
        self.viewer_port = free_port()
        self.headers = {"authorization": f"Bearer {token}"} if token else {}
        penv = {k: v for k, v in os.environ.items() if not k.startswith("TWIN_")}
        penv.update(TWIN_VIEWER_PORT=str(self.viewer_port), **(env or {}))
        if token:
            penv["TWIN_API_TOKEN"] = token
        if "TWIN_JIT_CACHE_DIR" in os.environ:
            penv["TWIN_JIT_CACHE_DIR"] = os.environ["TWIN_JIT_CACHE_DIR"]
        self.log_path = data_dir.parent / "server.log"
        self._log = self.log_path.open("w")
        argv = [sys.executable, "-m", "server.cli", "serve", "--host", host,
                "--port", str(self.port), "--data-dir", str(data_dir)]  # fmt: skip
        if mission is not None:
            argv += ["--mission", mission]
        self.proc = subprocess.Popen(
            argv, cwd=REPO, env=penv, stdout=self._log, stderr=subprocess.STDOUT
        )

    def wait_ready(self, timeout_s: float = 150.0) -> None:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                raise RuntimeError(f"twin serve exited: {self.log_path.read_text()[-2000:]}")
            with contextlib.suppress(httpx.HTTPError):
                r = httpx.get(f"{self.api}/health", timeout=2.0)
                if r.status_code == 200 and r.json()["ready"]:
                    return
            time.sleep(0.3)
        raise TimeoutError("twin serve did not become ready")

    def get(self, path: str) -> Any:
        r = httpx.get(f"{self.api}{path}", timeout=10.0, headers=self.headers)
        r.raise_for_status()
        return r.json()

    def post(self, path: str, body: Any = None) -> Any:
        r = httpx.post(f"{self.api}{path}", json=body if body is not None else {}, timeout=10.0,
                       headers=self.headers)  # fmt: skip
        r.raise_for_status()
        return r.json()

    def stop(self) -> None:
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(15)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(10)
        self._log.close()


@pytest.fixture(scope="module")
def twin(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Twin]:
    srv = Twin(tmp_path_factory.mktemp("console") / "data")
    try:
        srv.wait_ready()
        yield srv
    finally:
        srv.stop()


@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    exe = str(require_tool("chromium"))  # Debian's package; scripts/test.sh installs it
    sync_playwright = require_tool("playwright").sync_playwright

    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=exe, headless=True, args=CHROMIUM_ARGS)
        try:
            yield b
        finally:
            b.close()


@pytest.fixture(scope="module")
def artifacts() -> Path:
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    return ARTIFACTS
