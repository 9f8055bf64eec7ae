"""``twin serve``: the real-time twin server (FastAPI on uvicorn) with its settings.

The process runs uvicorn's event loop on the main thread (REST, WebSocket) and the
real-time loop on its own thread (:mod:`server.realtime.loop`). The interpreter's thread
switch interval is lowered to 1 ms so that the loop thread, when it wakes, gets the GIL
back from a busy request handler within a millisecond (the default is 5 ms, which alone
would eat the 5 ms lag budget).
"""

from __future__ import annotations

import sys

from server.settings import TwinSettings

SWITCH_INTERVAL_S = 0.001


def run_serve(settings: TwinSettings) -> int:
    """Serve until interrupted (SIGINT/SIGTERM); returns the exit code."""
    import uvicorn

    from server.app import create_app

    sys.setswitchinterval(SWITCH_INTERVAL_S)
    app = create_app(settings)
    base = f"http://{settings.host}:{settings.port}/api/v1"
    print(
        f"twin serve: data dir {settings.data_dir}; API {base} (health {base}/health, "
        f"docs {base}/docs)",
        flush=True,
    )
    if settings.mavlink_enabled:
        print(
            f"twin serve: MAVLink 2 vehicle on udp {settings.host}:{settings.mavlink_bind_port}, "
            f"streaming to {settings.mavlink_target_host}:{settings.mavlink_port} (GCS) and "
            f":{settings.mavlink_api_port} (API)",
            flush=True,
        )
    if settings.viewer:
        page = f"http://{settings.host}:{settings.port}/viewer"
        print(
            f"twin serve: browser console {page}"
            + ("?token=<API token>" if settings.api_token else "")
            + f" (proxied to viser on {settings.viewer_host}:{settings.viewer_port} or the "
            "next free port)",
            flush=True,
        )
    config = uvicorn.Config(
        app,
        host=settings.host,
        port=settings.port,
        log_level="warning",
        access_log=False,
        ws_ping_interval=20.0,
        timeout_graceful_shutdown=5,
    )
    server = uvicorn.Server(config)
    server.run()
    return 0
