"""``twin campaign`` through a running ``twin pool``: hand the campaign to the pool and draw
what it sends (the same progress bar, summary, JSON line, report line and exit code as a
campaign flown by the command itself).

The pool parses and checks the command line itself, in this command's directory, so a bad
input is the same one line and exit 2. Ctrl-C asks the pool to stop the campaign (its
running flights finish; the finished runs stay in ``runs.jsonl``) and exits 130; the pool
keeps serving. Until a pool has answered, only the stdlib and the small modules of the
client are imported: the numerics are not needed here at all.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from typing import TYPE_CHECKING, Any

from server.campaign.pool_protocol import TERMINAL, default_socket_path, message
from server.campaign.process_clock import process_start_time
from server.cli.output import (
    EXIT_FAILED,
    EXIT_INTERRUPTED,
    bad_input,
    human_console,
    progress_bar,
)

if TYPE_CHECKING:
    from server.campaign.pool_client import PoolConnection

CANCEL_WAIT_S = 60.0
"""Longest wait after Ctrl-C for the pool to stop the campaign (its running flights
finish first), s; a second Ctrl-C exits at once."""


def note(line: str) -> None:
    """One line on stderr (what the user should know; stdout may carry the JSON)."""
    print(line, file=sys.stderr, flush=True)


def run_through_pool(args: argparse.Namespace) -> int | None:
    """Fly the campaign of ``args`` in the pool at :func:`default_socket_path`; its exit
    code, or None when no pool may fly it (none answers, it flies other code, it has
    another number of workers than ``--workers`` asks): the caller then flies it itself.
    """
    started_at = process_start_time()
    argv = getattr(args, "argv", None)
    socket_path = default_socket_path()
    if argv is None or not socket_path.exists():
        return None  # the common case without a pool: nothing more is imported
    from server.campaign.pool_client import PoolUnavailableError, connect
    from server.campaign.source_stamp import source_identity

    try:
        pool = connect(socket_path, source_identity())
    except PoolUnavailableError as e:
        if e.note:
            note(e.note)
        return None
    with pool:
        if args.workers is not None and args.workers != pool.workers:
            note(
                f"note: not using the pool at {socket_path}: it has {pool.workers} workers, "
                f"--workers asks {args.workers}; running without it"
            )
            return None
        return _follow(pool, args, list(argv), started_at)


def _follow(
    pool: PoolConnection, args: argparse.Namespace, argv: list[str], started_at: float | None
) -> int | None:
    from server.campaign.pool_client import PoolGoneError
    from server.cli.campaign import deliver, print_interrupted

    out: str | None = None
    try:
        pool.send(
            message(
                "run",
                argv=argv,
                cwd=os.getcwd(),
                json=bool(args.json),
                started_at=started_at,
                sent_at=time.time(),
                pid=os.getpid(),
            )
        )
        msg = pool.receive()
        while msg["type"] == "queued":
            note(
                f"note: the pool at {pool.socket_path} is flying another campaign; this one "
                f"is queued ({msg['ahead']} ahead)"
            )
            msg = pool.receive()
        if msg["type"] == "started":
            out = msg["out"]
            with progress_bar("campaign") as update:
                msg = pool.receive()
                while msg["type"] not in TERMINAL:
                    if msg["type"] == "progress":
                        update(msg["done"], msg["total"])
                    elif msg["type"] == "summary":
                        deliver(msg["summary"], args.json)
                    msg = pool.receive()
        return _ending(msg, args, out)
    except KeyboardInterrupt:
        try:
            end = pool.cancel(CANCEL_WAIT_S)
        except KeyboardInterrupt:  # a second Ctrl-C: do not wait for the pool
            end = None
        out = end.get("out", out) if end else out
        if out is not None:
            print_interrupted(out)
        else:
            human_console(True).print("interrupted: the campaign had not started in the pool")
        return EXIT_INTERRUPTED
    except PoolGoneError:
        if out is None:  # nothing was flown: fly it here
            note(f"note: the pool at {pool.socket_path} went away: running without it")
            return None
        note(
            f"error: the pool at {pool.socket_path} stopped during the campaign; finished runs "
            f"are in {os.path.join(out, 'runs.jsonl')}; run the same command again to resume"
        )
        return EXIT_FAILED


def _ending(msg: dict[str, Any], args: argparse.Namespace, out: str | None) -> int:
    """Print the pool's last message as the command would have; the exit code."""
    from server.cli.campaign import print_interrupted

    kind = msg["type"]
    if kind == "done":
        human_console(args.json).print(f"report: {msg['report']}")
        return 0
    if kind == "error":
        bad_input(msg["message"])
    if kind == "interrupted":
        if msg.get("pool_stopped"):
            note(f"note: the pool at {default_socket_path()} stopped during the campaign")
        where = msg.get("out") or out
        if where is not None:
            print_interrupted(where)
        else:
            human_console(True).print("interrupted: the pool stopped before the campaign started")
        return EXIT_INTERRUPTED
    if kind == "failed":
        sys.stderr.write(str(msg.get("text", "")))
        return int(msg.get("exit", EXIT_FAILED))
    note(f"error: the pool at {default_socket_path()} sent an unknown message {kind!r}")
    return EXIT_FAILED
