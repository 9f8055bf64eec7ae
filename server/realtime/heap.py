"""The garbage collector's pauses, measured and kept short for the real-time loop.

CPython's cyclic collector stops every thread (it holds the GIL) while it runs. A full
(generation 2) collection scans every tracked object of the process; a server that has
imported numpy, scipy, numba, pydantic, FastAPI and viser holds about 175 000 of them, and
one such collection took 180-240 ms on this machine (``gc.collect()`` after those imports,
2026-12-24). That is one stall of the loop thread: 20 live flights at 500 Hz then drop
their steps (``skipped_steps``), and every REST request waiting in it is late by as much.

:func:`freeze_long_lived` moves every object alive now into the collector's permanent
generation (:func:`gc.freeze`), so later collections scan only what was created after it:
the modules, the compiled kernels and the service's own structures live as long as the
process, and are never garbage. It is called once the server is started and again when
every airframe's kernel is loaded (:meth:`server.service.TwinService.warm_up`).

:class:`GcPauses` records the length of every collection (:data:`gc.callbacks`), so that
``GET /api/v1/sim`` reports the longest pause and the number of full collections: a
stall in the loop's statistics can be told apart from the machine's own.
"""

from __future__ import annotations

import gc
import threading
import time
from typing import Any

_LOCK = threading.Lock()


def freeze_long_lived() -> int:
    """Move every object tracked now into the permanent generation; their number.

    ``gc.freeze`` splices the generations' lists (no scan), so it costs microseconds and
    may be called on any thread, including while flights are live."""
    with _LOCK:
        gc.freeze()
        return gc.get_freeze_count()


class GcPauses:
    """Duration of every garbage collection of the process (while installed).

    Attributes
    ----------
    collections : list of int
        Collections counted per generation (0, 1, 2).
    max_pause_ms : list of float
        Longest pause per generation, ms.
    recent_full : list of tuple
        The last :data:`RECENT_FULL` full collections: (unix time at its end, s; pause, ms;
        objects collected), so a stall can be placed on a flight's time line.
    """

    RECENT_FULL = 16

    def __init__(self) -> None:
        self.collections = [0, 0, 0]
        self.max_pause_ms = [0.0, 0.0, 0.0]
        self.recent_full: list[tuple[float, float, int]] = []
        self._t0 = 0.0
        self._installed = False

    def _callback(self, phase: str, info: dict[str, Any]) -> None:
        if phase == "start":
            self._t0 = time.perf_counter()
            return
        gen = int(info.get("generation", 0))
        if 0 <= gen <= 2:
            pause_ms = (time.perf_counter() - self._t0) * 1e3
            self.collections[gen] += 1
            if pause_ms > self.max_pause_ms[gen]:
                self.max_pause_ms[gen] = pause_ms
            if gen == 2:
                self.recent_full.append((time.time(), pause_ms, int(info.get("collected", 0))))
                del self.recent_full[: -self.RECENT_FULL]

    def install(self) -> None:
        """Start measuring (idempotent)."""
        if not self._installed:
            gc.callbacks.append(self._callback)
            self._installed = True

    def uninstall(self) -> None:
        """Stop measuring."""
        if self._installed:
            gc.callbacks.remove(self._callback)
            self._installed = False

    def summary(self) -> dict[str, Any]:
        """``gc_collections`` per generation, ``gc_max_pause_ms`` per generation (ms) and
        ``gc_frozen_objects`` (the permanent generation's size)."""
        return {
            "gc_collections": list(self.collections),
            "gc_max_pause_ms": [round(x, 3) for x in self.max_pause_ms],
            "gc_frozen_objects": gc.get_freeze_count(),
            "gc_recent_full": [
                {"unix_s": round(t, 3), "pause_ms": round(p, 3), "collected": c}
                for t, p, c in self.recent_full
            ],
        }
