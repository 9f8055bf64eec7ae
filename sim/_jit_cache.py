"""Where numba keeps its compiled kernels.

numba's on-disk cache is keyed on each function's own source file only: a cached caller is
not invalidated when a kernel it calls, in another file, changes. We therefore put the cache
in a directory named after a hash of every ``sim`` source file, so any edit starts a fresh
cache. Base directory: ``$TWIN_JIT_CACHE_DIR``, else ``$XDG_CACHE_HOME/tailsitter-twin`` or
``~/.cache/tailsitter-twin``. An explicit ``NUMBA_CACHE_DIR`` is respected.
"""

from __future__ import annotations

import os

from sim.memo import sim_source_hash


def configure() -> None:
    if os.environ.get("NUMBA_CACHE_DIR"):
        return
    base = os.environ.get("TWIN_JIT_CACHE_DIR")
    if not base:
        xdg = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
        base = os.path.join(xdg, "tailsitter-twin")
    path = os.path.join(base, "numba-" + sim_source_hash())
    try:
        os.makedirs(path, exist_ok=True)
    except OSError:
        return  # numba falls back to its default location (or compiles without caching)
    import numba

    numba.config.CACHE_DIR = path  # type: ignore[attr-defined]
