"""``twin pool``: a foreground daemon that keeps the twin imported and local workers warm,
and flies the campaigns ``twin campaign`` hands it over a Unix socket, one at a time.

A campaign flown by the command itself spends about a second before its first flight
(the command's imports, the forkserver's import of the twin, the kernels' load). The pool
pays that once: it imports the twin and the campaign code, starts the forkserver (which
loads the kernels, :mod:`server.campaign.preload`) and forks its workers eagerly
(:meth:`LocalBackend.start <server.campaign.backends.LocalBackend.start>`), and only then
listens (:mod:`server.campaign.pool_protocol` says where and what is said).

For each campaign the pool goes into the client's working directory, parses the client's
command line with ``twin``'s own parser and checks it with the command's own checks
(:func:`server.cli.campaign.checked_campaign`: the same one-line errors), then runs
:func:`~server.campaign.runner.run_campaign` on its warm workers, timed from the client's
process start, streaming progress, the summary, the report's path and the exit code. A
second client waits (it is told it is queued). A client that sends ``cancel`` (its
Ctrl-C) or goes away stops the campaign: the queued flights are dropped, the running ones
finish, the finished runs are in ``runs.jsonl``, and the pool serves on. The campaign's
environment is the pool's (``TWIN_MEMO_DIR`` and the like), its directory the client's.

Ctrl-C or SIGTERM stops the pool: a running campaign is cancelled as above, the workers
exit, the socket and its key are removed. ``--idle-exit-s S`` stops it after S seconds
without a client.
"""

from __future__ import annotations

import os
import signal
import socket
import sys
import threading
import time
import traceback
from collections.abc import Callable
from concurrent.futures import BrokenExecutor
from multiprocessing import AuthenticationError
from multiprocessing.connection import Connection, Listener
from pathlib import Path
from typing import Any

from server.campaign.pool_protocol import (
    PROTOCOL,
    key_path,
    message,
    private_dir_problem,
    write_key,
)
from server.campaign.process_clock import perf_counter_of_time
from server.campaign.source_stamp import identity_mismatch, source_identity
from server.cli.output import EXIT_FAILED, EXIT_INTERRUPTED, BadInputError

REQUEST_TIMEOUT_S = 30.0
"""Longest wait for a connected client's request after the hello, s."""

WATCH_POLL_S = 0.2
"""How often a client's watcher looks whether its connection is being closed, s."""

STOP_WAIT_S = 60.0
"""Longest wait at the pool's stop for a cancelled campaign to end, s."""

WARM_MODULES = ("sim.flight", "server.campaign.runner", "server.campaign.report", "scipy.stats")
"""Imported by the pool at its start: the twin, the runner, the report and its statistics."""


class ClientLink:
    """One client's connection while its campaign is queued or flies: sends that never
    raise (a client gone sets :attr:`cancel`), and a watcher thread that sets
    :attr:`cancel` when the client sends ``cancel`` or hangs up.

    Parameters
    ----------
    conn : Connection
        The accepted, authenticated connection.
    """

    def __init__(self, conn: Connection) -> None:
        self.conn = conn
        self.cancel = threading.Event()
        self.gone = False
        self._send_lock = threading.Lock()
        self._closing = threading.Event()
        self._watcher = threading.Thread(target=self._watch, name="pool-client", daemon=True)

    def start_watching(self) -> None:
        self._watcher.start()

    def send(self, msg: dict[str, Any]) -> None:
        """Send ``msg``; a client that has gone away is marked so, and its campaign
        cancelled."""
        with self._send_lock:
            if self.gone:
                return
            try:
                self.conn.send(msg)
            except (OSError, EOFError, ValueError):
                self.gone = True
                self.cancel.set()

    def _watch(self) -> None:
        try:
            while not self._closing.is_set():
                if not self.conn.poll(WATCH_POLL_S):
                    continue
                msg = self.conn.recv()
                if isinstance(msg, dict) and msg.get("type") == "cancel":
                    self.cancel.set()
        except (OSError, EOFError, ValueError):
            self.gone = True
            self.cancel.set()

    def close(self) -> None:
        """Stop the watcher, then close the connection."""
        self._closing.set()
        if self._watcher.is_alive():
            self._watcher.join(2 * WATCH_POLL_S + 1.0)
        self.conn.close()


def prepare_socket_dir(socket_path: Path) -> None:
    """Create the socket's directory private to this user (0700) if it does not exist,
    and refuse a directory that is not private or a socket where a pool already listens;
    a stale socket (nobody listens) is removed.

    Raises
    ------
    BadInputError
        ``field 'socket'``: the directory is not private, or a pool already serves there.
    """
    try:
        socket_path.parent.mkdir(mode=0o700, parents=True, exist_ok=True)
    except OSError as e:
        raise BadInputError(
            f"field 'socket': cannot create {str(socket_path.parent)!r}: {e}"
        ) from e
    problem = private_dir_problem(socket_path.parent)
    if problem:
        raise BadInputError(f"field 'socket': {problem}")
    if socket_path.exists() or socket_path.is_symlink():
        with socket.socket(socket.AF_UNIX) as probe:
            try:
                probe.connect(str(socket_path))
            except OSError:  # refused, or not a socket: stale
                socket_path.unlink()
            else:
                raise BadInputError(
                    f"field 'socket': a pool already serves {str(socket_path)!r} "
                    "(stop it, or choose another --socket)"
                )


def warm_up_twin() -> None:
    """Import in the pool what every campaign needs: the twin, the campaign's checks,
    runner and report modules, and check the stock line once (pydantic's and the
    airframe's first-use costs), so a campaign's own checks take milliseconds."""
    import importlib

    import missions
    from server.cli import build_parser
    from server.cli.campaign import checked_campaign

    for name in WARM_MODULES:
        importlib.import_module(name)
    line = Path(str(missions.__file__)).parent / "line.json"
    if line.exists():
        checked_campaign(build_parser().parse_args(["campaign", str(line), "--wind", "calm"]))


class PoolServer:
    """The daemon: warm workers, a listener, one campaign at a time.

    Parameters
    ----------
    socket_path : Path
        Where to listen (its key goes next to it, :func:`key_path`).
    workers : int
        Number of warm worker processes.
    idle_exit_s : float or None
        Stop after this long without a client, s; None: never.
    log : callable
        Where the pool's lines go (default: stdout, flushed).
    """

    def __init__(
        self,
        socket_path: Path,
        workers: int,
        idle_exit_s: float | None = None,
        log: Callable[[str], None] | None = None,
    ) -> None:
        self.socket_path = socket_path.absolute()
        self.workers = workers
        self.idle_exit_s = idle_exit_s
        self.log = log or (lambda line: print(line, flush=True))
        self.home = os.getcwd()
        self.identity: dict[str, str] = {}
        self._backend: Any = None
        self._listener: Listener | None = None
        self._stopping = threading.Event()
        self._campaign_lock = threading.Lock()
        self._state_lock = threading.Lock()
        self._waiting = 0
        self._clients = 0
        self._current: ClientLink | None = None
        self._runner: threading.Thread | None = None
        self._last_active = time.monotonic()
        self._served = 0
        self._key_written = False
        self._listening = False

    # -- start and stop ---------------------------------------------------------------------

    def start(self) -> None:
        """Check the socket, warm the twin and the workers, then listen.

        Raises
        ------
        BadInputError
            The socket's directory is not private, or a pool already serves there.
        RuntimeError
            A source file changed while the pool was starting (it would fly a mix).
        """
        # the identity is taken before the twin is imported: a file edited after this
        # point makes the clients refuse the pool rather than fly a mix of old and new
        self.identity = source_identity()
        prepare_socket_dir(self.socket_path)
        # a `python -c`/`-m` start puts the current directory on sys.path as '': pin it,
        # since a campaign runs in its client's directory
        sys.path[:] = [p or self.home for p in sys.path]
        from server.campaign.backends import LocalBackend, start_forkserver
        from server.campaign.worker import warm_up_ignoring_interrupt

        start_forkserver()
        warm_up_twin()
        self._backend = LocalBackend(
            self.workers, keep_warm=True, initializer=warm_up_ignoring_interrupt
        )
        pids = self._backend.start()
        changed = identity_mismatch(self.identity, source_identity())
        if changed:
            self._backend.close()
            raise RuntimeError(f"{changed} while the pool was starting; start it again")
        key = write_key(key_path(self.socket_path))
        self._key_written = True
        self._listener = Listener(str(self.socket_path), family="AF_UNIX", authkey=key)
        self._listening = True
        self.log(
            f"twin pool: ready on {self.socket_path} with {self.workers} warm workers "
            f"(pids {', '.join(map(str, pids))}; pool pid {os.getpid()}); Ctrl-C stops it"
        )

    def serve_forever(self) -> int:
        """Accept clients until Ctrl-C, SIGTERM or the idle time; then stop cleanly. The
        exit code (0)."""
        acceptor = threading.Thread(target=self._accept_loop, name="pool-accept", daemon=True)
        acceptor.start()
        try:
            while acceptor.is_alive():
                time.sleep(0.25)
                if self._idle_for() >= (self.idle_exit_s or float("inf")):
                    self.log(f"twin pool: no client for {self.idle_exit_s:g} s: stopping")
                    break
        except KeyboardInterrupt:
            self.log("twin pool: stopping")
        finally:
            self.stop()
        return 0

    def _idle_for(self) -> float:
        with self._state_lock:
            if self._clients:
                return 0.0
            return time.monotonic() - self._last_active

    def stop(self) -> None:
        """Cancel the running campaign (its finished runs are kept) and wait for it, stop
        the workers, remove the socket and its key. A second Ctrl-C skips the waits; the
        socket and the key are removed all the same."""
        self._stopping.set()
        try:
            with self._state_lock:
                current, runner = self._current, self._runner
            if current is not None:
                current.cancel.set()
            if runner is not None:
                runner.join(STOP_WAIT_S)
        except KeyboardInterrupt:
            self.log("twin pool: not waiting for the running campaign")
        finally:
            try:
                if self._listener is not None:
                    self._wake_acceptor()
                    self._listener.close()
                    self._listener = None
                if self._backend is not None:
                    backend, self._backend = self._backend, None
                    backend.close()
            finally:
                self._remove_socket()

    def _remove_socket(self) -> None:
        """Remove the key and the socket this pool wrote (never another pool's)."""
        if self._key_written:
            key_path(self.socket_path).unlink(missing_ok=True)
            self._key_written = False
        if self._listening:
            self.socket_path.unlink(missing_ok=True)
            self._listening = False
            self.log(
                f"twin pool: stopped after {self._served} campaigns; removed {self.socket_path}"
            )

    def _wake_acceptor(self) -> None:
        """Connect once to our own socket so a blocked ``accept`` returns and sees the stop."""
        with socket.socket(socket.AF_UNIX) as s:
            try:
                s.settimeout(1.0)
                s.connect(str(self.socket_path))
            except OSError:
                pass

    # -- clients ----------------------------------------------------------------------------

    def _accept_loop(self) -> None:
        assert self._listener is not None
        listener = self._listener
        while not self._stopping.is_set():
            try:
                conn = listener.accept()
            except (OSError, EOFError, ValueError, AuthenticationError):
                # a client that hung up during the handshake or lacks the key, or the
                # listener closed at the stop; pause so a persistent error cannot spin
                if self._stopping.is_set():
                    return
                time.sleep(0.05)
                continue
            if self._stopping.is_set():
                conn.close()
                return
            threading.Thread(
                target=self._handle, args=(conn,), name="pool-conn", daemon=True
            ).start()

    def _handle(self, conn: Connection) -> None:
        with self._state_lock:
            self._clients += 1
        link = ClientLink(conn)
        try:
            link.send(
                message(
                    "hello",
                    protocol=PROTOCOL,
                    identity=self.identity,
                    workers=self.workers,
                    pid=os.getpid(),
                )
            )
            if not conn.poll(REQUEST_TIMEOUT_S):
                return
            request = conn.recv()
            if not isinstance(request, dict) or request.get("type") != "run":
                return
            link.start_watching()
            if self._queue(link):
                try:
                    self._serve(request, link)
                finally:
                    with self._state_lock:
                        self._current = None
                        self._runner = None
                    self._campaign_lock.release()
        except (OSError, EOFError, ValueError):
            pass  # the client went away before its campaign started
        finally:
            link.close()
            with self._state_lock:
                self._clients -= 1
                self._last_active = time.monotonic()

    def _queue(self, link: ClientLink) -> bool:
        """Wait for the campaign slot (telling the client it is queued if it must wait);
        False if the client cancelled or the pool stops meanwhile."""
        if not self._campaign_lock.acquire(blocking=False):
            with self._state_lock:
                self._waiting += 1
                ahead = self._waiting
            link.send(message("queued", ahead=ahead))
            try:
                while not self._campaign_lock.acquire(timeout=WATCH_POLL_S):
                    if link.cancel.is_set() or self._stopping.is_set():
                        link.send(message("interrupted", out=None))
                        return False
            finally:
                with self._state_lock:
                    self._waiting -= 1
        if self._stopping.is_set():
            self._campaign_lock.release()
            link.send(message("interrupted", out=None))
            return False
        with self._state_lock:
            self._current = link
            self._runner = threading.current_thread()
        return True

    # -- one campaign ------------------------------------------------------------------------

    def _serve(self, request: dict[str, Any], link: ClientLink) -> None:
        t0 = time.perf_counter()
        argv = [str(a) for a in request.get("argv", [])]
        code, result = self._fly(request, argv, link)
        self._served += 1
        self.log(
            f"twin pool: campaign {self._served}: twin {' '.join(argv)} (in {request.get('cwd')}, "
            f"client pid {request.get('pid')}): {result}; exit {code}, "
            f"{time.perf_counter() - t0:.2f} s in the pool"
        )

    def _fly(self, request: dict[str, Any], argv: list[str], link: ClientLink) -> tuple[int, str]:
        """Check and fly one campaign for ``link``; the exit code and a few words on it."""
        from server.campaign.backends import CampaignCancelledError
        from server.campaign.runner import CampaignMismatchError, run_campaign
        from server.cli import build_parser
        from server.cli.campaign import checked_campaign
        from server.cli.output import EXIT_BAD_INPUT, plain

        try:
            os.chdir(str(request["cwd"]))
        except (OSError, KeyError, TypeError) as e:
            link.send(message("error", message=f"field 'cwd': {e}", exit=EXIT_BAD_INPUT))
            return EXIT_BAD_INPUT, "no such directory"
        out: Any = None
        try:
            try:
                args = build_parser().parse_args(argv)
                if args.command != "campaign":
                    raise BadInputError(f"field 'argv': {argv[:1]} is not a campaign")
                spec, out, _workers = checked_campaign(args, self.identity.get("sources"))
            except SystemExit:  # argparse (the client parsed the same line: not expected)
                link.send(
                    message(
                        "error",
                        message="field 'argv': the pool could not parse the command line",
                        exit=EXIT_BAD_INPUT,
                    )
                )
                return EXIT_BAD_INPUT, "unparsable command line"
            link.send(message("started", out=str(out)))
            started = request.get("started_at") or request.get("sent_at")
            extra = {}
            if request.get("started_at") and request.get("sent_at"):
                extra["pool_client_s"] = float(request["sent_at"]) - float(request["started_at"])
            summary = run_campaign(
                spec,
                out,
                on_row=lambda done, total: link.send(message("progress", done=done, total=total)),
                on_summary=lambda s: link.send(message("summary", summary=plain(s))),
                started_at=perf_counter_of_time(float(started)) if started else None,
                pool=self._backend,
                cancel=link.cancel,
                extra=extra,
            )
        except (BadInputError, CampaignMismatchError) as e:
            link.send(message("error", message=str(e), exit=EXIT_BAD_INPUT))
            return EXIT_BAD_INPUT, f"bad input: {e}"
        except CampaignCancelledError:
            stopped = self._stopping.is_set()
            link.send(message("interrupted", out=str(out), pool_stopped=stopped))
            why = "the pool stopped" if stopped else "the client cancelled"
            return EXIT_INTERRUPTED, f"cancelled ({why}); finished runs kept in {out}"
        except Exception as e:
            link.send(message("failed", text=traceback.format_exc(), exit=EXIT_FAILED))
            if isinstance(e, BrokenExecutor) and not self._stopping.is_set():
                self._backend.close()
                self._backend.start()  # fresh workers for the next campaign
            return EXIT_FAILED, f"failed: {type(e).__name__}: {e}"
        finally:
            os.chdir(self.home)
        link.send(message("done", report=str(summary["report"])))
        return 0, (
            f"{summary.get('new_runs')} new runs ({summary.get('resumed_runs')} resumed), "
            f"{summary.get('crashes')} crashes, startup {_seconds(summary.get('startup_s'))}"
        )


def _seconds(v: Any) -> str:
    return "-" if v is None else f"{float(v):.2f} s"


def run_pool(socket_path: Path, workers: int, idle_exit_s: float | None) -> int:
    """``twin pool``: start, serve until stopped; the exit code. SIGTERM stops the pool as
    Ctrl-C does.

    Raises
    ------
    BadInputError
        The socket cannot be used (:func:`prepare_socket_dir`).
    """
    signal.signal(signal.SIGTERM, signal.default_int_handler)
    server = PoolServer(socket_path, workers, idle_exit_s)
    try:
        server.start()
    except KeyboardInterrupt:
        server.stop()
        return 0
    return server.serve_forever()
