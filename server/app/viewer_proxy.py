"""``/viewer`` on the API port: a reverse proxy to the browser console (viser, web/).

viser runs its own HTTP + WebSocket server on its own thread and port (``viewer_port``,
bound to ``viewer_host`` = 127.0.0.1: it has no authentication). This router makes the
whole console reachable through the API port alone (``docker run -p 8000:8000``):

- ``GET /viewer`` and ``GET /viewer/<path>``: viser's client page and any static file
  it serves (``/`` and ``/<path>`` on viser's port), passed through with its encoding;
- ``WS /viewer``: a bidirectional relay to viser's WebSocket. viser's client opens its
  socket at the page address without the query (``window.location`` with ``http`` ->
  ``ws``, query and trailing ``/`` stripped), so the page at ``/viewer`` connects to
  ``ws://<host>/viewer``. Text and binary frames are relayed as they are, with the
  subprotocol the client offered (``viser-v<version>``); a close on either side closes
  the other with its code. viser -> browser frames go through a bounded queue
  (:data:`QUEUE_FRAMES`); when it is full the relay stops reading viser's socket, so
  viser's own per-client buffer (which keeps only the latest state of each scene node)
  holds the backlog, and a browser that takes none for :data:`STALL_S` is closed with
  1013 (viser's client reconnects and receives the whole scene again). Nothing here
  runs on the real-time loop's thread.

**Token.** With an API token configured (mandatory off loopback), the console acts
(Start, Abort, uploads), so every ``/viewer`` request and the WebSocket need the token.
A browser cannot put an ``Authorization`` header on a WebSocket, so it is accepted, in
this order, as the query parameter ``token``, the cookie :data:`COOKIE`, or the API's
headers (``Authorization: Bearer``, ``X-API-Token``). ``GET /viewer?token=T`` with a
valid token sets the cookie (HttpOnly, SameSite=Strict, path ``/viewer``; Secure over
https) and redirects (303) to ``/viewer`` without the token in the address. The cookie
holds :func:`cookie_value` (an HMAC of the token), not the token: it opens the console
only and is no bearer token for the API. Missing or
wrong token: HTTP 401 with one line (``field 'token': ...``), or the WebSocket handshake
is refused (403). A WebSocket whose ``Origin`` is neither this server nor one of
``cors_origins`` is refused (403) whatever the token, so another site's page cannot drive
the console of a browser on this machine.
"""

from __future__ import annotations

import asyncio
import contextlib
import hashlib
import hmac
import secrets
from typing import Any
from urllib.parse import urlencode, urlsplit

import httpx
from fastapi import APIRouter, Request, WebSocket
from fastapi.responses import JSONResponse, RedirectResponse, Response
from starlette.requests import HTTPConnection
from websockets.asyncio.client import ClientConnection, connect
from websockets.exceptions import ConnectionClosed, InvalidHandshake
from websockets.typing import Subprotocol

COOKIE = "twin_viewer_token"
QUEUE_FRAMES = 64
STALL_S = 10.0
MAX_FRAME_BYTES = 64 * 1024 * 1024  # viser's own server accepts 50 MB messages
UPSTREAM_TIMEOUT_S = 10.0
# close codes a server may send (RFC 6455 7.4.1; 1005, 1006, 1015 are never sent)
_SENDABLE = frozenset({1000, 1001, 1002, 1003, 1007, 1008, 1009, 1010, 1011, 1012, 1013})
_PASSED_RESPONSE_HEADERS = ("content-type", "content-encoding", "cache-control", "etag")


def _upstream_host(console: Any) -> str:
    """The address the proxy reaches viser on (a wildcard bind is reached on loopback)."""
    host = str(getattr(console, "host", "127.0.0.1") or "127.0.0.1")
    if host in ("0.0.0.0", ""):
        return "127.0.0.1"
    if host == "::":
        return "[::1]"
    return f"[{host}]" if ":" in host else host


def cookie_value(api_token: str) -> str:
    """Value of the :data:`COOKIE` cookie for ``api_token`` (HMAC-SHA256, hex)."""
    return hmac.new(api_token.encode(), b"twin viewer cookie", hashlib.sha256).hexdigest()


def presented_token(conn: HTTPConnection) -> str:
    """The token a request carries: ``?token=`` or the API headers (``Authorization:
    Bearer``, ``X-API-Token``); ``""`` when none."""
    got = conn.query_params.get("token")
    if got:
        return got
    auth = conn.headers.get("authorization", "")
    if auth.lower().startswith("bearer "):
        return auth[7:].strip()
    return conn.headers.get("x-api-token", "")


def token_ok(conn: HTTPConnection, api_token: str | None) -> bool:
    """Whether the request may use the console: no token configured, the token, or the
    cookie set from it."""
    if not api_token:
        return True
    cookie = conn.cookies.get(COOKIE, "")
    if cookie and secrets.compare_digest(cookie.encode(), cookie_value(api_token).encode()):
        return True
    return secrets.compare_digest(presented_token(conn).encode(), api_token.encode())


def origin_ok(conn: HTTPConnection, allowed: list[str]) -> bool:
    """A WebSocket from this server's own page (``Origin`` host equals ``Host``), from a
    configured CORS origin, or from a non-browser client (no ``Origin``)."""
    origin = conn.headers.get("origin")
    if origin is None:
        return True
    if origin in allowed:
        return True
    return urlsplit(origin).netloc.lower() == conn.headers.get("host", "").lower()


def _unauthorised() -> JSONResponse:
    return JSONResponse(
        {
            "detail": "field 'token': the console needs the API token: open "
            "/viewer?token=<API token> (sets a cookie) or send Authorization: Bearer",
            "field": "token",
            "reason": "missing or wrong token",
        },
        status_code=401,
        headers={"www-authenticate": "Bearer"},
    )


def _not_running() -> JSONResponse:
    return JSONResponse(
        {
            "detail": "the browser console is not running (viewer disabled)",
            "field": "viewer",
            "reason": "not running",
        },
        status_code=404,
    )


def make_router(api_token: str | None, allowed_origins: list[str]) -> APIRouter:
    """The ``/viewer`` routes; the console is ``app.state.console`` (``host``, ``port``)."""
    router = APIRouter(tags=["viewer"])

    async def page(request: Request, path: str) -> Response:
        console = getattr(request.app.state, "console", None)
        if console is None:
            return _not_running()
        if not token_ok(request, api_token):
            return _unauthorised()
        if api_token and "token" in request.query_params and path == "":
            rest = [(k, v) for k, v in request.query_params.multi_items() if k != "token"]
            target = "/viewer" + (f"?{urlencode(rest)}" if rest else "")
            resp: Response = RedirectResponse(target, status_code=303)
            resp.set_cookie(COOKIE, cookie_value(api_token), path="/viewer", httponly=True,
                            samesite="strict", secure=request.url.scheme == "https")  # fmt: skip
            return resp
        url = f"http://{_upstream_host(console)}:{console.port}/{path}"
        headers = {"accept-encoding": request.headers.get("accept-encoding", "identity")}
        try:
            async with httpx.AsyncClient(timeout=UPSTREAM_TIMEOUT_S) as client:
                async with client.stream("GET", url, headers=headers) as r:
                    body = b"".join([chunk async for chunk in r.aiter_raw()])
        except httpx.HTTPError as e:
            return JSONResponse(
                {"detail": f"the browser console did not answer: {e}", "field": "viewer",
                 "reason": "upstream unreachable"},
                status_code=502,
            )  # fmt: skip
        out = {k: r.headers[k] for k in _PASSED_RESPONSE_HEADERS if k in r.headers}
        return Response(body, status_code=r.status_code, headers=out)

    @router.get("/viewer", include_in_schema=False)
    async def viewer_page(request: Request) -> Response:
        return await page(request, "")

    @router.get("/viewer/{path:path}", include_in_schema=False)
    async def viewer_file(request: Request, path: str) -> Response:
        return await page(request, path)

    @router.websocket("/viewer")
    async def viewer_socket(ws: WebSocket) -> None:
        console = getattr(ws.app.state, "console", None)
        if console is None or not token_ok(ws, api_token) or not origin_ok(ws, allowed_origins):
            await ws.close(code=1008)  # before accept: the handshake gets HTTP 403
            return
        offered = [Subprotocol(s) for s in ws.scope.get("subprotocols") or []]
        try:
            upstream = await connect(
                f"ws://{_upstream_host(console)}:{console.port}/",
                subprotocols=offered or None,
                max_size=MAX_FRAME_BYTES,
                compression=None,
                open_timeout=UPSTREAM_TIMEOUT_S,
            )
        except (OSError, InvalidHandshake, TimeoutError):
            await ws.close(code=1011)
            return
        await ws.accept(subprotocol=upstream.subprotocol)
        await relay(ws, upstream)

    return router


async def relay(ws: WebSocket, upstream: ClientConnection) -> None:
    """Relay frames both ways until one side closes; close the other with its code.

    viser -> browser frames pass a queue of :data:`QUEUE_FRAMES`; a browser that takes no
    frame for :data:`STALL_S` while the queue is full is closed with 1013.
    """
    queue: asyncio.Queue[str | bytes | None] = asyncio.Queue(maxsize=QUEUE_FRAMES)
    outcome: dict[str, Any] = {}

    async def from_viser() -> None:
        try:
            async for msg in upstream:
                await asyncio.wait_for(queue.put(msg), STALL_S)
        except ConnectionClosed:
            pass
        except TimeoutError:
            outcome["stalled"] = True
            return
        outcome["viser_code"] = upstream.close_code
        outcome["viser_reason"] = upstream.close_reason or ""
        try:
            await asyncio.wait_for(queue.put(None), STALL_S)
        except TimeoutError:
            outcome["stalled"] = True

    async def to_browser() -> None:
        while (msg := await queue.get()) is not None:
            if isinstance(msg, bytes):
                await ws.send_bytes(msg)
            else:
                await ws.send_text(msg)

    async def from_browser() -> None:
        while True:
            m = await ws.receive()
            if m["type"] == "websocket.disconnect":
                outcome["browser_code"] = int(m.get("code") or 1000)
                return
            data = m.get("bytes")
            await upstream.send(data if data is not None else m.get("text") or "")

    fv, tb, fb = (asyncio.ensure_future(c) for c in (from_viser(), to_browser(), from_browser()))
    waiting = {fv, tb, fb}
    while True:
        done, _ = await asyncio.wait(waiting, return_when=asyncio.FIRST_COMPLETED)
        viser_closed = done == {fv} and fv.exception() is None and not outcome.get("stalled")
        if not viser_closed:
            break
        waiting = {tb, fb}  # viser closed: let the browser take what is queued
    for t in (fv, tb, fb):
        t.cancel()
    await asyncio.gather(fv, tb, fb, return_exceptions=True)
    browser_gone = "browser_code" in outcome or (
        tb in done and not tb.cancelled() and tb.exception() is not None
    )
    if browser_gone:
        code = outcome.get("browser_code", 1001)
        with contextlib.suppress(Exception):
            await upstream.close(code if code in _SENDABLE else 1000)
        return
    with contextlib.suppress(Exception):
        await upstream.close(1001)
    if outcome.get("stalled"):
        code, reason = 1013, "browser too slow: reconnect"
    else:
        got = outcome.get("viser_code")
        code = got if got in _SENDABLE else 1011
        reason = str(outcome.get("viser_reason", ""))[:120]
    with contextlib.suppress(Exception):
        await ws.close(code=code, reason=reason)
