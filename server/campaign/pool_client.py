"""The client end of a ``twin pool``: reach the pool at a socket, check that it flies this
very code, hand it a campaign and read what it says.

:func:`connect` returns a :class:`PoolConnection` or raises :class:`PoolUnavailableError`,
whose ``note`` is the one line worth telling the user (None when there is simply no pool:
no socket, or a stale one nobody listens on). Every wait for the pool is bounded until it
has said hello; after that the client waits as long as the campaign takes (Ctrl-C
interrupts the wait, :meth:`PoolConnection.cancel` then stops the campaign in the pool).

Stdlib only: ``twin campaign`` imports this before anything heavy.
"""

from __future__ import annotations

import threading
import time
from multiprocessing.connection import Client, Connection
from pathlib import Path
from types import TracebackType
from typing import Any

from server.campaign.pool_protocol import (
    PROTOCOL,
    TERMINAL,
    key_path,
    message,
    private_dir_problem,
    read_key,
)
from server.campaign.source_stamp import identity_mismatch

CONNECT_TIMEOUT_S = 5.0
"""Longest wait for a pool to accept, authenticate and say hello, s."""


class PoolUnavailableError(Exception):
    """No pool to fly this campaign; ``note``: why, in one line (None: nothing to say)."""

    def __init__(self, note: str | None = None) -> None:
        super().__init__(note or "no pool")
        self.note = note


class PoolGoneError(Exception):
    """The pool closed the connection (it stopped or died)."""


def _dial(address: str, key: bytes, timeout_s: float) -> Connection:
    """Connect and authenticate in a helper thread, so a pool that hangs (stopped, or
    stuck) costs at most ``timeout_s``."""
    result: dict[str, Any] = {}

    def go() -> None:
        try:
            result["conn"] = Client(address, family="AF_UNIX", authkey=key)
        except BaseException as e:  # handed to the caller below
            result["error"] = e

    th = threading.Thread(target=go, name="pool-dial", daemon=True)
    th.start()
    th.join(timeout_s)
    if th.is_alive():
        raise PoolUnavailableError(
            f"note: the pool at {address} did not answer within {timeout_s:g} s: running without it"
        )
    err = result.get("error")
    if isinstance(err, FileNotFoundError | ConnectionRefusedError | EOFError):
        raise PoolUnavailableError(None)  # gone, or a stale socket: nobody listens
    if err is not None:
        raise PoolUnavailableError(
            f"note: could not use the pool at {address} ({type(err).__name__}: {err}): "
            "running without it"
        )
    conn: Connection = result["conn"]
    return conn


class PoolConnection:
    """An authenticated connection to a pool that flies this code.

    Attributes
    ----------
    socket_path : Path
        Where the pool listens.
    hello : dict
        The pool's hello (``workers``, ``pid``, ``identity``, ``protocol``).
    """

    def __init__(self, conn: Connection, socket_path: Path, hello: dict[str, Any]) -> None:
        self._conn = conn
        self.socket_path = socket_path
        self.hello = hello

    @property
    def workers(self) -> int:
        """The pool's number of worker processes."""
        return int(self.hello["workers"])

    def send(self, msg: dict[str, Any]) -> None:
        """Send ``msg`` to the pool.

        Raises
        ------
        PoolGoneError
            The pool closed the connection.
        """
        try:
            self._conn.send(msg)
        except (OSError, EOFError) as e:
            raise PoolGoneError(str(e)) from e

    def receive(self) -> dict[str, Any]:
        """The pool's next message; waits as long as it takes (interruptible by Ctrl-C:
        the wait is a ``select``, the read starts only once a message is there).

        Raises
        ------
        PoolGoneError
            The pool closed the connection.
        """
        try:
            self._conn.poll(None)
            msg: dict[str, Any] = self._conn.recv()
        except (OSError, EOFError) as e:
            raise PoolGoneError(str(e)) from e
        return msg

    def cancel(self, timeout_s: float) -> dict[str, Any] | None:
        """Ask the pool to stop the campaign and wait up to ``timeout_s`` for it to end
        (the running flights finish, the finished runs are in ``runs.jsonl``); the pool's
        last message, or None if it did not come in time or the pool went away."""
        deadline = time.monotonic() + timeout_s
        try:
            self._conn.send(message("cancel"))
            while (left := deadline - time.monotonic()) > 0:
                if not self._conn.poll(left):
                    return None
                msg: dict[str, Any] = self._conn.recv()
                if msg.get("type") in TERMINAL:
                    return msg
        except (OSError, EOFError):
            return None
        return None

    def close(self) -> None:
        self._conn.close()

    def __enter__(self) -> PoolConnection:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()


def connect(
    socket_path: Path, identity: dict[str, str], timeout_s: float = CONNECT_TIMEOUT_S
) -> PoolConnection:
    """The pool at ``socket_path``, if one answers and its identity (the code it flies,
    :func:`~server.campaign.source_stamp.source_identity`) equals ``identity``.

    Raises
    ------
    PoolUnavailableError
        No pool answers (``note`` None), or one that must not be used: its directory or
        key is not private, it speaks another protocol, flies other code or does not
        answer in time (``note``: one line saying so).
    """
    try:
        problem = private_dir_problem(socket_path.parent)
    except OSError as e:  # gone meanwhile
        raise PoolUnavailableError(None) from e
    if problem:
        raise PoolUnavailableError(f"note: not using the pool at {socket_path}: {problem}")
    try:
        key = read_key(key_path(socket_path))
    except PermissionError as e:
        raise PoolUnavailableError(f"note: not using the pool at {socket_path}: {e}") from e
    except OSError as e:
        raise PoolUnavailableError(None) from e  # a socket without its key: stale
    conn = _dial(str(socket_path), key, timeout_s)
    try:
        if not conn.poll(timeout_s):
            raise PoolUnavailableError(
                f"note: the pool at {socket_path} did not say hello within {timeout_s:g} s: "
                "running without it"
            )
        hello = conn.recv()
        if not isinstance(hello, dict) or hello.get("type") != "hello":
            raise PoolUnavailableError(
                f"note: the pool at {socket_path} sent no hello: running without it"
            )
        if hello.get("protocol") != PROTOCOL:
            raise PoolUnavailableError(
                f"note: not using the pool at {socket_path}: it speaks protocol "
                f"{hello.get('protocol')}, this command {PROTOCOL}; restart 'twin pool'"
            )
        reason = identity_mismatch(identity, hello.get("identity") or {})
        if reason:
            raise PoolUnavailableError(
                f"note: not using the pool at {socket_path}: {reason}; running without it "
                "(restart 'twin pool' to fly this code there)"
            )
    except (OSError, EOFError) as e:
        conn.close()
        raise PoolUnavailableError(None) from e
    except PoolUnavailableError:
        conn.close()
        raise
    return PoolConnection(conn, socket_path, hello)
