"""Application factory: settings -> service -> FastAPI app with its routers and guards.

The service starts (default mission stored, kernel warmed, real-time loop thread started)
in the app's lifespan and stops with it; ``create_app(settings, service=...)`` lets tests
supply their own.
"""

from __future__ import annotations

import asyncio
from collections.abc import AsyncIterator
from contextlib import asynccontextmanager
from typing import Any

from fastapi import FastAPI
from fastapi.middleware.cors import CORSMiddleware
from fastapi.openapi.utils import get_openapi
from fastapi.responses import RedirectResponse

import sim
from server.app import (
    routes_diagnoses,
    routes_farms,
    routes_flights,
    routes_missions,
    routes_recordings,
    routes_system,
    viewer_proxy,
)
from server.app.errors import install_error_handlers
from server.app.security import GuardMiddleware
from server.realtime.heap import freeze_long_lived
from server.service import TwinService
from server.settings import TwinSettings

API = "/api/v1"
DESCRIPTION = """Real-time digital twin of tail-sitter VTOL drones.

World frame W is ENU (z up); SI units, with the unit in every field name. Mutating
requests need `Authorization: Bearer <token>` when the server has an API token (always
when it is bound off loopback). Errors are `{"detail", "field", "reason"}`.
"""


def create_app(settings: TwinSettings, service: TwinService | None = None) -> FastAPI:
    """Build the app. The service is created (if not given) and started in the lifespan."""

    @asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        svc: TwinService = (
            service if service is not None else await asyncio.to_thread(TwinService, settings)
        )
        app.state.service = svc
        await asyncio.to_thread(svc.start)
        app.state.console = None
        if settings.viewer:  # the browser console (web/): viser on its own port and thread
            from web.console import start_console

            app.state.console = await asyncio.to_thread(
                start_console, svc, settings.viewer_host, settings.viewer_port
            )
        from server.mavlink import start_endpoint  # MAVLink 2 UDP link (server/mavlink)

        app.state.mavlink = await asyncio.to_thread(start_endpoint, svc, settings)
        freeze_long_lived()  # what start-up built lives as long as the process (heap.py)
        try:
            yield
        finally:
            if app.state.mavlink is not None:
                await asyncio.to_thread(app.state.mavlink.stop)
            if app.state.console is not None:
                await asyncio.to_thread(app.state.console.stop)
            await asyncio.to_thread(svc.close)

    app = FastAPI(
        title="Tail-sitter twin",
        version=sim.__version__,
        description=DESCRIPTION,
        lifespan=lifespan,
        openapi_url=f"{API}/openapi.json",
        docs_url=f"{API}/docs",
        redoc_url=None,
    )
    for r in (
        routes_system.router,
        routes_missions.router,
        routes_flights.router,
        routes_farms.router,
        routes_recordings.router,
        routes_diagnoses.router,
    ):
        app.include_router(r, prefix=API)
    # /viewer: the browser console (viser's page, files and WebSocket) through this port
    app.include_router(viewer_proxy.make_router(settings.api_token, settings.cors_origins))

    @app.get(API, include_in_schema=False)
    def api_index() -> dict[str, Any]:
        """The address ``twin serve`` prints: the API's collections (every documented GET
        route one level below it, read from the OpenAPI document so the list cannot drift),
        the docs and the console."""
        collections = sorted(
            path
            for path, ops in app.openapi()["paths"].items()
            if "get" in ops
            and path.startswith(f"{API}/")
            and "/" not in path[len(API) + 1 :]
            and "{" not in path
        )
        return {
            "name": app.title,
            "version": app.version,
            "docs": f"{API}/docs",
            "openapi": f"{API}/openapi.json",
            "viewer": "/viewer" if settings.viewer else None,
            "collections": collections,
        }

    @app.get("/", include_in_schema=False)
    def root() -> RedirectResponse:
        """A browser at the bare address lands in the console (or the API docs without it)."""
        return RedirectResponse("/viewer" if settings.viewer else f"{API}/docs")
    install_error_handlers(app)
    app.add_middleware(
        GuardMiddleware, api_token=settings.api_token, max_body_bytes=settings.max_upload_bytes
    )
    if settings.cors_origins:
        app.add_middleware(
            CORSMiddleware,
            allow_origins=settings.cors_origins,
            allow_methods=["*"],
            allow_headers=["*"],
        )

    def openapi() -> dict[str, Any]:
        if app.openapi_schema is None:
            doc = get_openapi(
                title=app.title,
                version=app.version,
                description=app.description,
                routes=app.routes,
            )
            doc.setdefault("components", {}).setdefault("schemas", {}).update(
                routes_missions.MISSION_DEFS
            )
            app.openapi_schema = doc
        return app.openapi_schema

    app.openapi = openapi  # type: ignore[method-assign]
    return app
