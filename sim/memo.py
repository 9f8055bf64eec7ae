"""Results of slow pure functions, kept across calls and processes.

A function decorated with :func:`memoized` returns, for arguments it has seen, the result
it computed then: from this process's memory, else from a file in the memo directory
(written by any earlier process). The key is a hash of the function's qualified name, of
its arguments in an exact canonical form (floats by their hex form, arrays by dtype, shape
and bytes, dataclasses field by field) and of every ``sim`` source file, so an edit of the
code starts a fresh directory, as the numba cache does (:mod:`sim._jit_cache`).

Only deterministic functions of their arguments may be memoized (no RNG, no clock, no
reads of mutable globals). What it buys: the delta wing's leg design
(:func:`sim.delta.wingborne.design_leg`, ~20 s of shooting and SLSQP) is done once per
airframe and speed, not once per plan and per process.

Directory: ``$TWIN_MEMO_DIR`` if set, else ``memo-<source hash>`` under
``$XDG_CACHE_HOME/tailsitter-twin`` (``~/.cache/tailsitter-twin``). ``TWIN_MEMO=0`` turns
the disk off (memory only). A file that cannot be read or written is ignored: the
function is then simply computed. No equations are implemented here.
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import os
import pickle
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any, ParamSpec, TypeVar

import numpy as np

P = ParamSpec("P")
R = TypeVar("R")

SIM_DIR = Path(__file__).resolve().parent


def source_hash(package_dir: Path) -> str:
    """16 hex digits of SHA-256 over the relative paths and bytes of every ``.py`` file
    below ``package_dir`` (sorted)."""
    h = hashlib.sha256()
    for path in sorted(package_dir.rglob("*.py")):
        h.update(str(path.relative_to(package_dir)).encode())
        h.update(path.read_bytes())
    return h.hexdigest()[:16]


@functools.lru_cache(maxsize=1)
def sim_source_hash() -> str:
    """:func:`source_hash` of the ``sim`` package (computed once per process)."""
    return source_hash(SIM_DIR)


def memo_dir() -> Path | None:
    """The directory of the memo files, None when the disk memo is off (``TWIN_MEMO=0``)."""
    if os.environ.get("TWIN_MEMO", "1") == "0":
        return None
    explicit = os.environ.get("TWIN_MEMO_DIR")
    if explicit:
        return Path(explicit)
    xdg = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(xdg) / "tailsitter-twin" / f"memo-{sim_source_hash()}"


def canonical(obj: Any) -> Any:
    """An exact, hashable description of ``obj`` for the memo key.

    Raises
    ------
    TypeError
        ``obj`` (or a part of it) is of a type whose value the key cannot pin down.
    """
    if obj is None or isinstance(obj, bool | int | str):
        return (type(obj).__name__, obj)
    if isinstance(obj, float):
        return ("float", obj.hex())
    if isinstance(obj, np.floating | np.integer | np.bool_):
        return canonical(obj.item())
    if isinstance(obj, np.ndarray):
        a = np.ascontiguousarray(obj)
        return ("ndarray", a.dtype.str, a.shape, hashlib.sha256(a.tobytes()).hexdigest())
    if isinstance(obj, tuple | list):
        return (type(obj).__name__, tuple(canonical(x) for x in obj))
    if isinstance(obj, dict):
        return ("dict", tuple(sorted((str(k), canonical(v)) for k, v in obj.items())))
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        cls = type(obj)
        return (
            f"{cls.__module__}.{cls.__qualname__}",
            tuple((f.name, canonical(getattr(obj, f.name))) for f in dataclasses.fields(obj)),
        )
    raise TypeError(f"cannot memoize an argument of type {type(obj).__name__}")


def memo_key(qualname: str, args: tuple[Any, ...], kwargs: dict[str, Any]) -> str:
    """Hex SHA-256 of the function name, the canonical arguments and the sim sources."""
    desc = (qualname, sim_source_hash(), canonical(args), canonical(kwargs))
    return hashlib.sha256(repr(desc).encode()).hexdigest()


def read_memo(path: Path) -> tuple[bool, Any]:
    """(True, value) from a memo file, (False, None) if it is missing or unreadable."""
    try:
        with path.open("rb") as f:
            return True, pickle.load(f)
    except Exception:
        return False, None


def write_memo(path: Path, value: Any) -> None:
    """Write atomically (a temporary file renamed into place); failures are ignored."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".tmp-", suffix=".pkl")
        try:
            with os.fdopen(fd, "wb") as f:
                pickle.dump(value, f, protocol=pickle.HIGHEST_PROTOCOL)
            os.replace(tmp, path)
        finally:
            if os.path.exists(tmp):
                os.unlink(tmp)
    except Exception:
        pass


def memoized(fn: Callable[P, R]) -> Callable[P, R]:
    """Memoize a deterministic function in memory and in the memo directory.

    Exceptions are not memoized (the next call computes again). The returned value is
    shared between callers: treat it as read-only."""
    qualname = f"{fn.__module__}.{fn.__qualname__}"
    memory: dict[str, Any] = {}

    @functools.wraps(fn)
    def wrapper(*args: P.args, **kwargs: P.kwargs) -> R:
        key = memo_key(qualname, args, kwargs)
        if key in memory:
            return memory[key]
        base = memo_dir()
        path = None if base is None else base / f"{fn.__name__}-{key[:32]}.pkl"
        if path is not None:
            found, value = read_memo(path)
            if found:
                memory[key] = value
                return value
        value = fn(*args, **kwargs)
        memory[key] = value
        if path is not None:
            write_memo(path, value)
        return value

    wrapper.memory = memory  # type: ignore[attr-defined]
    return wrapper
