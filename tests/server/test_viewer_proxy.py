"""The ``/viewer`` reverse proxy (server/app/viewer_proxy.py) against a real viser server.

Expectations come from viser itself, reached directly on its own port: the proxied page
is byte for byte the page viser serves; a camera pose sent through the proxied WebSocket
is the pose viser reports for that client; closing either side closes the other. The
token rule is the API's (docs/server.md): with a token configured, nothing of the
console without it. The relay's bounded queue is checked with stand-in sockets.
"""

from __future__ import annotations

import asyncio
import contextlib
import hashlib
import hmac
import threading
from collections.abc import Iterator
from types import SimpleNamespace
from typing import Any

import httpx
import msgspec
import pytest
import uvicorn
import viser
from fastapi import FastAPI
from fastapi.testclient import TestClient
from websockets.exceptions import ConnectionClosed, InvalidStatus
from websockets.sync.client import connect

from server.app import viewer_proxy
from tests.waiting import wait_until

from .live_server import free_port

TOKEN = "proxy-test-token-0123456789"
PROTOCOL = f"viser-v{viser.__version__}"


@pytest.fixture(scope="module")
def viser_server() -> Iterator[viser.ViserServer]:
    srv = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        yield srv
    finally:
        srv.stop()


def _app(srv: Any, token: str | None = None, origins: list[str] | None = None) -> FastAPI:
    app = FastAPI()
    app.include_router(viewer_proxy.make_router(token, origins or []))
    app.state.console = (
        None if srv is None else SimpleNamespace(host="127.0.0.1", port=srv.get_port())
    )
    return app


def test_page_is_vipers_own_page(viser_server: viser.ViserServer) -> None:
    direct = httpx.get(f"http://127.0.0.1:{viser_server.get_port()}/", timeout=10.0)
    with TestClient(_app(viser_server)) as c:
        r = c.get("/viewer")
        assert r.status_code == 200
        assert r.content == direct.content and b"<html" in r.content.lower()
        assert r.headers["content-type"].startswith("text/html")
        gz = c.get("/viewer", headers={"accept-encoding": "gzip"})  # passed through encoded
        assert gz.status_code == 200 and gz.content == direct.content
        assert c.get("/viewer/no-such-file.js").status_code == 404  # viser's own answer


def test_no_console_is_404_with_one_line() -> None:
    with TestClient(_app(None)) as c:
        r = c.get("/viewer")
        assert r.status_code == 404 and r.json()["field"] == "viewer"


def test_token_query_sets_a_cookie_and_the_cookie_opens_the_console(
    viser_server: viser.ViserServer,
) -> None:
    with TestClient(_app(viser_server, TOKEN)) as c:
        r = c.get("/viewer")
        assert r.status_code == 401 and r.json()["field"] == "token"
        assert "\n" not in r.json()["detail"] and "/viewer?token=" in r.json()["detail"]
        assert c.get("/viewer?token=wrong-token-0123456789").status_code == 401
        r = c.get(f"/viewer?token={TOKEN}&darkMode", follow_redirects=False)
        assert r.status_code == 303 and r.headers["location"] == "/viewer?darkMode="
        cookie = r.headers["set-cookie"].lower()
        # the cookie is an HMAC of the token (written out here), not the token itself
        mac = hmac.new(TOKEN.encode(), b"twin viewer cookie", hashlib.sha256).hexdigest()
        assert cookie.startswith(f"{viewer_proxy.COOKIE}={mac}") and TOKEN.lower() not in cookie
        assert "httponly" in cookie and "samesite=strict" in cookie and "path=/viewer" in cookie
        assert c.cookies.get(viewer_proxy.COOKIE) == mac
        assert c.get("/viewer").status_code == 200  # the cookie is enough now
        c.cookies.clear()
        assert c.get("/viewer").status_code == 401
        c.cookies.set(viewer_proxy.COOKIE, TOKEN)  # the raw token is no valid cookie
        assert c.get("/viewer").status_code == 401
        c.cookies.clear()
        h = {"authorization": f"Bearer {TOKEN}"}
        assert c.get("/viewer", headers=h).status_code == 200  # the API's header works too


def _camera_message(x: float) -> bytes:
    """A viser ``ViewerCameraMessage`` as the browser sends it (msgpack map, ``type``)."""
    return msgspec.msgpack.encode({
        "type": "ViewerCameraMessage", "wxyz": [1.0, 0.0, 0.0, 0.0], "position": [x, 2.0, 3.0],
        "fov": 1.0, "near": 0.01, "far": 1000.0, "image_height": 480, "image_width": 640,
        "look_at": [0.0, 0.0, 0.0], "up_direction": [0.0, 0.0, 1.0],
    })  # fmt: skip


@contextlib.contextmanager
def _served(app: FastAPI) -> Iterator[str]:
    """``app`` on a real uvicorn server on loopback (thread); yields ``ws://127.0.0.1:P``."""
    port = free_port()
    server = uvicorn.Server(uvicorn.Config(app, host="127.0.0.1", port=port, log_level="error"))
    t = threading.Thread(target=server.run, daemon=True)
    t.start()
    try:
        wait_until(lambda: server.started, 20.0, "the uvicorn server to start")
        yield f"ws://127.0.0.1:{port}"
    finally:
        server.should_exit = True
        t.join(10.0)


def _refused_status(url: str, **kw: Any) -> int:
    with pytest.raises(InvalidStatus) as e:
        connect(url, subprotocols=[PROTOCOL], open_timeout=10, **kw)
    return int(e.value.response.status_code)


def test_websocket_relays_both_ways_and_closes_upstream() -> None:
    srv = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    gone: list[int] = []
    srv.on_client_disconnect(lambda client: gone.append(client.client_id))
    try:
        with _served(_app(srv, TOKEN)) as base:
            assert _refused_status(f"{base}/viewer") == 403  # no token
            assert _refused_status(f"{base}/viewer?token=wrong-token-0123456789") == 403
            mac = hmac.new(TOKEN.encode(), b"twin viewer cookie", hashlib.sha256).hexdigest()
            cookie = {"cookie": f"{viewer_proxy.COOKIE}={mac}"}
            with connect(f"{base}/viewer", subprotocols=[PROTOCOL], open_timeout=10,
                         additional_headers=cookie) as ws:  # fmt: skip
                assert ws.subprotocol == PROTOCOL
                first = ws.recv(timeout=10)
                assert isinstance(first, bytes) and len(first) > 0  # viser's binary frames
                ws.send(_camera_message(7.25))
                clients = wait_until(lambda: srv.get_clients(), 10.0, "viser to see the client")
                (client,) = clients.values()
                wait_until(
                    lambda: abs(client.camera.position[0] - 7.25) < 1e-9, 10.0, "the camera message"
                )
                assert tuple(client.camera.position) == pytest.approx((7.25, 2.0, 3.0))
            wait_until(
                lambda: gone, 10.0, "viser to see the client leave"
            )  # the browser closed -> viser saw its client leave
    finally:
        srv.stop()


def test_viser_closing_closes_the_browser_socket() -> None:
    srv = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    with _served(_app(srv)) as base:
        with connect(f"{base}/viewer", subprotocols=[PROTOCOL], open_timeout=10) as ws:
            ws.recv(timeout=10)
            srv.stop()
            with pytest.raises(ConnectionClosed):
                for _ in range(10_000):  # what viser sent before it closed, then the close
                    ws.recv(timeout=10)
            assert ws.close_code is not None and ws.close_code != 1006  # a clean close


def test_foreign_origin_is_refused(viser_server: viser.ViserServer) -> None:
    with _served(_app(viser_server, origins=["http://ok.example"])) as base:
        url = f"{base}/viewer"
        assert _refused_status(url, origin="http://evil.example") == 403
        for origin in (base.replace("ws://", "http://"), "http://ok.example"):
            with connect(url, subprotocols=[PROTOCOL], open_timeout=10, origin=origin) as ws:
                assert len(ws.recv(timeout=10)) > 0


class _EndlessViser:
    """Upstream stand-in: yields frames forever, counting them."""

    def __init__(self) -> None:
        self.read = 0
        self.closed_with: int | None = None
        self.close_code: int | None = None
        self.close_reason = ""

    def __aiter__(self) -> _EndlessViser:
        return self

    async def __anext__(self) -> bytes:
        self.read += 1
        await asyncio.sleep(0)
        return b"x" * 100

    async def send(self, data: Any) -> None:
        pass

    async def close(self, code: int = 1000) -> None:
        self.closed_with = code


class _StuckBrowser:
    """Browser stand-in that never takes a frame and never sends one."""

    def __init__(self) -> None:
        self.closed_with: int | None = None

    async def send_bytes(self, data: bytes) -> None:
        await asyncio.Event().wait()

    async def send_text(self, data: str) -> None:
        await asyncio.Event().wait()

    async def receive(self) -> dict[str, Any]:
        await asyncio.Event().wait()
        raise AssertionError

    async def close(self, code: int = 1000, reason: str = "") -> None:
        self.closed_with = code


def test_a_stuck_browser_holds_at_most_the_queue_then_is_closed(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.setattr(viewer_proxy, "STALL_S", 0.3)
    up, down = _EndlessViser(), _StuckBrowser()
    asyncio.run(asyncio.wait_for(viewer_proxy.relay(down, up), 30.0))  # type: ignore[arg-type]
    # one frame in the stuck send, QUEUE_FRAMES queued, one waiting to be queued
    assert up.read <= viewer_proxy.QUEUE_FRAMES + 2
    assert down.closed_with == 1013 and up.closed_with == 1001
