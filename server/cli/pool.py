"""``twin pool [--workers N] [--socket PATH] [--idle-exit-s S]``: a foreground daemon that
keeps the twin imported and local workers warm, so ``twin campaign`` (local backend)
starts flying at once instead of after a second of imports and kernel loading.

The daemon is :mod:`server.campaign.pool_server`; the socket, its key and the messages are
:mod:`server.campaign.pool_protocol`. Ctrl-C or SIGTERM stops it (a running campaign is
cancelled with its finished runs kept) and removes its socket.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from server.cli.output import BadInputError, bad_input


def register(sub: Any) -> argparse.ArgumentParser:
    """Add ``pool`` to the ``twin`` sub-parsers; its parser."""
    p = sub.add_parser(
        "pool", help="keep warm campaign workers for 'twin campaign' (a foreground daemon)"
    )
    p.add_argument(
        "--workers", type=int, default=None, help="warm worker processes (default: one per core)"
    )
    p.add_argument(
        "--socket",
        default=None,
        help="Unix socket to listen on (default: $TWIN_POOL_SOCKET, else "
        "${XDG_RUNTIME_DIR:-/tmp}/tailsitter-twin-<uid>/pool.sock)",
    )
    p.add_argument(
        "--idle-exit-s",
        type=float,
        default=None,
        help="stop after this many seconds without a client (default: never)",
    )
    return p


def command(args: argparse.Namespace) -> int:
    """Check the options (one line and exit 2 if bad), then serve until stopped."""
    import math

    from server.campaign.backends import default_workers
    from server.campaign.pool_protocol import default_socket_path
    from server.campaign.pool_server import run_pool

    workers = args.workers if args.workers is not None else default_workers()
    if not 1 <= workers <= 512:
        bad_input(f"field 'workers': value {workers} must be within [1, 512]")
    idle = args.idle_exit_s
    if idle is not None and not (math.isfinite(idle) and idle > 0):
        bad_input(f"field 'idle-exit-s': value {idle} must be a number of seconds > 0")
    socket_path = Path(args.socket) if args.socket else default_socket_path()
    if len(str(socket_path.absolute()).encode()) > 107:  # sun_path holds 108 bytes
        bad_input(f"field 'socket': path {str(socket_path)!r} is longer than 107 bytes")
    try:
        return run_pool(socket_path, workers, idle)
    except BadInputError as e:
        bad_input(str(e))
    except RuntimeError as e:  # the sources changed while it started
        print(f"error: {e}", file=sys.stderr)
        return 1
