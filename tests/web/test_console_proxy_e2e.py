"""End-to-end: the console through the API port only, as ``docker run -p 8000:8000`` gives it.

A real ``twin serve`` bound to 127.0.0.2 with an API token, started without ``--mission``,
viser on its default 127.0.0.1 (so the browser cannot reach viser's own port on the
address it uses); a real headless Chromium opens ``http://127.0.0.2:PORT/viewer?token=...``
and must get the page, its WebSocket and every request from that one address and port.
Then, from the console: the Mission dropdown lists the shipped examples on a fresh
server, an example flies from the Start button (REST reports it and its telemetry
advances), a refused Start stays in the status line through several refreshes until the
user acts again. Every wait is bounded; no rate is asserted.
"""

from __future__ import annotations

import contextlib
import re
import time
from collections.abc import Iterator
from typing import Any
from urllib.parse import urlparse

import httpx
import pytest

from tests.waiting import wait_pumped
from tests.web.conftest import REPO, VIEWPORT, Twin

pytestmark = pytest.mark.slow
HOST = "127.0.0.2"
TOKEN = "e2e-proxy-token-0123456789abcdef"
EXAMPLE_FILES = ("line.json", "circle.json", "turbine_inspection.json", "waypoints_example.json")


@pytest.fixture(scope="module")
def twin(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Twin]:
    """``twin serve --host 127.0.0.2`` with a token, no ``--mission``, one flight at a time."""
    srv = Twin(tmp_path_factory.mktemp("proxy") / "data", host=HOST, mission=None, token=TOKEN,
               env={"TWIN_MAX_CONCURRENT_FLIGHTS": "1"})  # fmt: skip
    try:
        srv.wait_ready()
        yield srv
    finally:
        srv.stop()


class Page:
    """One tab on the proxied console with its request log and WebSocket log."""

    def __init__(self, browser: Any, url: str) -> None:
        self.page = browser.new_page(viewport=VIEWPORT)
        self.requests: list[str] = []
        self.sockets: list[str] = []
        self.frames = 0
        self.page.on("request", lambda r: self.requests.append(r.url))
        self.page.on("websocket", self._on_ws)
        self.page.goto(url, timeout=30_000)

    def _on_ws(self, ws: Any) -> None:
        self.sockets.append(ws.url)

        def count(_: Any) -> None:
            self.frames += 1

        ws.on("framereceived", count)

    def pump(self, ms: int) -> None:
        self.page.wait_for_timeout(ms)

    def dismiss_notifications(self) -> None:
        """Close viser's toasts ("software WebGL", refusals): they can cover the panel."""
        self.page.evaluate(
            "() => document.querySelectorAll('.mantine-Notification-closeButton')"
            ".forEach(b => b.click())"
        )


def _open(p: Page, label: str) -> bool:
    """Open viser's dropdown ``label`` (a Mantine Select); ``False`` if the click did not
    go through in 10 s (SwiftShader can keep the page's main thread busy on a loaded
    machine: the caller retries within its bound)."""
    from playwright.sync_api import TimeoutError as PlaywrightTimeout

    p.dismiss_notifications()
    try:
        p.page.get_by_label(label, exact=True).click(timeout=10_000)
    except PlaywrightTimeout:
        return False
    p.pump(300)
    return True


def _options(p: Page, label: str) -> list[str]:
    if not _open(p, label):
        return []
    texts = [str(t) for t in p.page.get_by_role("option").all_inner_texts()]
    p.page.keyboard.press("Escape")
    p.pump(200)
    return texts


def _choose(p: Page, label: str, text: str) -> bool:
    if not _open(p, label):
        return False
    opt = p.page.get_by_role("option").filter(has_text=text)
    if opt.count() == 0:
        p.page.keyboard.press("Escape")
        return False
    opt.first.click()
    p.pump(500)
    return True


def test_without_the_token_the_console_is_refused(twin: Twin, browser: Any) -> None:
    p = Page(browser, f"{twin.base}/viewer")
    try:
        body = p.page.inner_text("body")
        assert "field 'token'" in body and "/viewer?token=" in body
        assert not p.sockets  # no page, no socket
    finally:
        p.page.close()


def test_console_through_the_api_port_flies_an_example_and_keeps_a_refusal(
    twin: Twin, browser: Any
) -> None:
    p = Page(browser, f"{twin.base}/viewer?token={TOKEN}")
    try:
        assert "token" not in urlparse(p.page.url).query  # it left the address bar (cookie)
        start = p.page.get_by_role("button", name="Start")
        start.wait_for(timeout=45_000)  # the GUI arrived over the proxied WebSocket
        wait_pumped(lambda: p.frames > 0, p.pump, 20.0)
        p.page.get_by_text("Tail-sitter twin", exact=False).first.wait_for(timeout=20_000)
        p.dismiss_notifications()
        # every request and the socket went to the API port on 127.0.0.2, never to viser's
        assert p.sockets and {urlparse(u).netloc for u in p.sockets} == {f"{HOST}:{twin.port}"}
        assert all(urlparse(u).path == "/viewer" for u in p.sockets), p.sockets
        hosts = {urlparse(u).netloc for u in p.requests if urlparse(u).scheme in ("http", "ws")}
        assert hosts == {f"{HOST}:{twin.port}"}, hosts

        # (c) a fresh server lists the shipped examples, the thesis scenarios too
        opts = wait_pumped(lambda: [o for o in _options(p, "Mission") if "example" in o], p.pump,
                      90.0)  # fmt: skip
        thesis = sorted(f.name for f in (REPO / "missions" / "thesis").glob("*.json"))
        for f in (*EXAMPLE_FILES, *(f"thesis/{n}" for n in thesis)):
            assert any(f"(example {f})" in o for o in opts), (f, opts)

        # an example flies from the Start button
        wait_pumped(lambda: _choose(p, "Mission", "(example circle.json)"), p.pump, 90.0)
        p.dismiss_notifications()
        start.click()

        def flying() -> list[dict[str, Any]]:
            return [f for f in twin.get("/flights") if f["state"] == "flying"]

        (f,) = wait_pumped(flying, p.pump, 30.0)
        assert f["mission_name"] == "paper-circle-r10m-10mps"
        t0 = twin.get(f"/flights/{f['id']}/telemetry")["t_s"] or 0.0

        # (b) a refusal stays in the status line while the live status refreshes
        start.click()  # at most one flight at a time on this server: refused (429)
        # the status line (one paragraph: the standing notice, then the live status; the
        # red toast that also says "Start refused" is closed before each look)
        status = p.page.locator("p").filter(has_text=re.compile(r"Start refused[\s\S]*t = "))
        status.first.wait_for(timeout=20_000)
        seen: set[str] = set()
        deadline = time.monotonic() + 40.0
        while len(seen) < 4 and time.monotonic() < deadline:  # several refreshes of t = ...
            p.dismiss_notifications()
            assert status.count() == 1, "the refusal was overwritten by a refresh"
            seen.add(str(status.first.inner_text()))
            p.pump(700)
        assert len(seen) >= 4, seen  # the live part changed under the standing refusal
        p.pump(2500)  # past the console's list refresh too
        p.dismiss_notifications()
        assert status.count() == 1
        # seen flying: the telemetry advanced, and the console shows this flight
        assert (twin.get(f"/flights/{f['id']}/telemetry")["t_s"] or 0.0) > t0 + 0.5
        assert f["id"] in status.first.inner_text()
        p.page.get_by_role("button", name="Abort").click()  # the user acts again
        wait_pumped(lambda: status.count() == 0, p.pump, 20.0)
        states: list[str] = []
        wait_pumped(lambda: states.append(twin.get(f"/flights/{f['id']}")["state"])
               or states[-1] != "flying", p.pump, 20.0)  # fmt: skip
        if states[-1] != "aborted":  # the circle ended before the click on a slow machine
            assert states[-1] == "landed", states
            p.page.get_by_text("Abort refused", exact=False).first.wait_for(timeout=10_000)
    finally:
        p.page.close()
        with contextlib.suppress(httpx.HTTPError):
            twin.post("/sim/reset")
