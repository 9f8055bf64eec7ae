"""``twin serve``: the real-time twin server (FastAPI on uvicorn) with its settings.

The process runs uvicorn's event loop on the main thread (REST, WebSocket) and the
real-time loop on its own thread (:mod:`server.realtime.loop`). The interpreter's thread
switch interval is lowered to 1 ms so that the loop thread, when it wakes, gets the GIL
back from a busy request handler within a millisecond (the default is 5 ms, which alone
would eat the 5 ms lag budget).
"""

from __future__ import annotations

import argparse
import sys
from typing import TYPE_CHECKING, Any

from server.cli.options import EVERY_AIRFRAME_HELP
from server.cli.output import bad_input

if TYPE_CHECKING:
    from server.settings import TwinSettings

SWITCH_INTERVAL_S = 0.001


def register(sub: Any) -> argparse.ArgumentParser:
    """Add ``serve`` to the ``twin`` sub-parsers; its parser."""
    s = sub.add_parser("serve", help="serve the real-time twin (REST API, telemetry)")
    s.add_argument("--host", default=None, help="bind address (TWIN_HOST; default 127.0.0.1)")
    s.add_argument("--port", type=int, default=None, help="TCP port (TWIN_PORT; default 8000)")
    s.add_argument("--data-dir", default=None, help="data directory (TWIN_DATA_DIR; ./data)")
    s.add_argument("--mission", default=None, help="default mission file stored at start-up")
    s.add_argument("--airframe", default=None, help=f"default airframe ({EVERY_AIRFRAME_HELP})")
    s.add_argument(
        "--mavlink",
        action="store_true",
        help="run the MAVLink 2 UDP endpoint (TWIN_MAVLINK_ENABLED; docs/mavlink.md)",
    )
    return s


def command(args: argparse.Namespace) -> int:
    """Check the settings (one line and exit 2 if bad), then serve until interrupted."""
    from pydantic import ValidationError

    from server.settings import SettingsError, load_settings
    from sim.flight import AirframeError, get_airframe

    try:
        settings = load_settings(
            host=args.host,
            port=args.port,
            data_dir=args.data_dir,
            default_mission_file=args.mission,
            default_airframe=args.airframe,
            mavlink_enabled=True if args.mavlink else None,
        )
        get_airframe(settings.default_airframe)
    except (SettingsError, AirframeError) as e:
        bad_input(str(e))
    except ValidationError as e:
        err = e.errors()[0]
        bad_input(f"field '{'.'.join(map(str, err['loc']))}': {err['msg']}")
    return run_serve(settings)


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
