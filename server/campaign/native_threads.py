"""Keep a campaign worker's native math libraries single-threaded.

A campaign already runs one worker process per core. numpy and scipy each bundle an
OpenBLAS that, by default, starts one thread per core and lets those threads busy-wait for
a while after every BLAS call: the wind generator's rotation of the turbulence into the
world frame (a (N, 3) x (3, 3) product, N = 60 001 for a 60 s flight) is such a call, so in
a pool of two workers each flight's spinning helper thread took the other worker's core.
Measured on this 2-core machine (``docs/performance.md``): a moderate-turbulence flight
took ~0.2 s of wall time in each of two workers against ~0.11 s alone.

OpenBLAS reads ``OPENBLAS_NUM_THREADS`` when it is loaded, which in a worker forked from a
forkserver that imported numpy is too late; :func:`limit_blas_threads` therefore also
calls ``*openblas_set_num_threads*`` on every OpenBLAS already mapped into the process
(found in ``/proc/self/maps``, Linux). Results do not change: OpenBLAS splits a product
over threads by rows and columns, never along the summed dimension.
"""

from __future__ import annotations

import ctypes
import os
from pathlib import Path

THREAD_ENV = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")
"""Variables the math libraries read when they are loaded."""

_SETTERS = (
    "scipy_openblas_set_num_threads64_",
    "scipy_openblas_set_num_threads",
    "openblas_set_num_threads64_",
    "openblas_set_num_threads",
)
_GETTERS = tuple(s.replace("set_num", "get_num") for s in _SETTERS)


def loaded_openblas(maps: Path = Path("/proc/self/maps")) -> list[str]:
    """Paths of the OpenBLAS shared libraries mapped into this process (empty off Linux)."""
    try:
        text = maps.read_text()
    except OSError:
        return []
    paths = {ln.split()[-1] for ln in text.splitlines() if "openblas" in ln.rsplit("/", 1)[-1]}
    return sorted(p for p in paths if p.startswith("/") and ".so" in p)


def _call_first(lib: ctypes.CDLL, names: tuple[str, ...], *args: int) -> int | None:
    for name in names:
        fn = getattr(lib, name, None)
        if fn is not None:
            return int(fn(*args))
    return None


def blas_threads() -> dict[str, int]:
    """Thread count of each loaded OpenBLAS, by library file name."""
    out: dict[str, int] = {}
    for path in loaded_openblas():
        n = _call_first(ctypes.CDLL(path), _GETTERS)
        if n is not None:
            out[Path(path).name] = n
    return out


def limit_blas_threads(n_threads: int = 1) -> dict[str, int]:
    """Set ``THREAD_ENV`` to ``n_threads`` and limit every loaded OpenBLAS to it.

    Returns :func:`blas_threads` afterwards (one entry per library that was limited)."""
    if n_threads < 1:
        raise ValueError(f"field 'n_threads': value {n_threads} must be >= 1")
    for var in THREAD_ENV:
        os.environ[var] = str(n_threads)
    for path in loaded_openblas():
        lib = ctypes.CDLL(path)
        for name in _SETTERS:
            fn = getattr(lib, name, None)
            if fn is not None:
                fn(ctypes.c_int(n_threads))
                break
    return blas_threads()
