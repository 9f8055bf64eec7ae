"""The wire between ``twin campaign`` and a ``twin pool``: where the socket and its key
live, and the messages the two sides exchange.

The pool listens on a Unix socket (:class:`multiprocessing.connection.Listener`, family
``AF_UNIX``) at :func:`default_socket_path` or ``twin pool --socket PATH``, in a directory
only its user may enter (mode 0700, :func:`private_dir_problem`). Both sides authenticate
with the key in ``PATH.key`` (mode 0600, :func:`key_path`), written by the pool at its start.

Messages are dicts of plain Python data (no class of this package is ever unpickled); the
``type`` key names them:

=============  ======  ======================================================================
type           from    fields
=============  ======  ======================================================================
hello          pool    ``protocol``, ``identity`` (:mod:`~server.campaign.source_stamp`),
                       ``workers``, ``pid``
run            client  ``argv`` (``twin``'s arguments, ``campaign ...``), ``cwd``, ``json``,
                       ``started_at`` (the client's start, s since the epoch, or None),
                       ``sent_at`` (when this message was sent, same clock), ``pid``
cancel         client  (none): stop the campaign, keep the finished runs
queued         pool    ``ahead``: campaigns to finish before this one starts
started        pool    ``out``: the output directory (the input was valid)
progress       pool    ``done``, ``total``: runs finished, runs in the campaign
summary        pool    ``summary``: the result (what ``--json`` prints)
done           pool    ``report``: the report's path; the campaign is complete (exit 0)
error          pool    ``message`` (one line, after ``error: ``), ``exit``: bad input
failed         pool    ``text`` (a traceback), ``exit``: the campaign failed in the pool
interrupted    pool    ``out`` (None if the campaign never started), ``pool_stopped``:
                       cancelled, or the pool stopped; the finished runs are in
                       ``out/runs.jsonl``
=============  ======  ======================================================================

Stdlib only: the ``twin campaign`` client imports this before anything heavy.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path
from typing import Any

PROTOCOL = 1
"""Version of the messages above; a pool speaking another is refused by the client."""

SOCKET_ENV = "TWIN_POOL_SOCKET"
"""Environment variable naming the socket (both sides); else :func:`default_socket_path`."""

KEY_BYTES = 32

TERMINAL = ("done", "error", "failed", "interrupted")
"""Pool messages that end a campaign's conversation."""


def default_socket_path() -> Path:
    """Where ``twin pool`` listens and ``twin campaign`` looks: ``$TWIN_POOL_SOCKET`` if
    set, else ``${XDG_RUNTIME_DIR:-/tmp}/tailsitter-twin-<uid>/pool.sock``."""
    explicit = os.environ.get(SOCKET_ENV)
    if explicit:
        return Path(explicit)
    base = os.environ.get("XDG_RUNTIME_DIR") or "/tmp"
    return Path(base) / f"tailsitter-twin-{os.getuid()}" / "pool.sock"


def key_path(socket_path: Path) -> Path:
    """The key file of the pool at ``socket_path`` (``<socket>.key``, mode 0600)."""
    return socket_path.with_name(socket_path.name + ".key")


def private_dir_problem(directory: Path) -> str | None:
    """Why ``directory`` is not fit to hold a pool's socket and key (another owner, or
    open to group or others), or None when it is private to this user."""
    st = os.stat(directory)
    if st.st_uid != os.getuid():
        return f"directory {str(directory)!r} belongs to uid {st.st_uid}, not to you"
    if st.st_mode & 0o077:
        return (
            f"directory {str(directory)!r} has mode {stat.S_IMODE(st.st_mode):04o}; "
            "it must be private to you (0700)"
        )
    return None


def write_key(path: Path) -> bytes:
    """A new random key in ``path`` (created 0600, replacing any old file); the key."""
    key = os.urandom(KEY_BYTES)
    path.unlink(missing_ok=True)
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    with os.fdopen(fd, "wb") as f:
        f.write(key)
    return key


def read_key(path: Path) -> bytes:
    """The key in ``path``.

    Raises
    ------
    OSError
        The file is missing or unreadable.
    PermissionError
        It is not private to this user (another owner, or readable by others).
    """
    fd = os.open(path, os.O_RDONLY)
    with os.fdopen(fd, "rb") as f:
        st = os.fstat(f.fileno())
        if st.st_uid != os.getuid() or st.st_mode & 0o077:
            raise PermissionError(
                f"key file {str(path)!r} is not private to you "
                f"(uid {st.st_uid}, mode {stat.S_IMODE(st.st_mode):04o})"
            )
        return f.read()


def message(kind: str, **fields: Any) -> dict[str, Any]:
    """A message of type ``kind`` with ``fields`` (plain data)."""
    return {"type": kind, **fields}
