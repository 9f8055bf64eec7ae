"""When this process started, on the :func:`time.perf_counter` clock (Linux ``/proc``).

``twin campaign``'s start-up and overall rate are timed from the process start (the
interpreter and the command's imports included), not from when the runner is called.
"""

from __future__ import annotations

import os
import time


def process_start_perf_counter() -> float | None:
    """:func:`time.perf_counter` value at this process's start, s; None where ``/proc``
    or ``CLOCK_BOOTTIME`` is not available.

    ``/proc/self/stat`` field 22 is the start time in clock ticks since boot; the
    process's age is the boot clock now minus it (resolution one tick, 10 ms)."""
    try:
        with open("/proc/self/stat") as f:
            stat = f.read()
        # the command name (field 2) may contain spaces: split after its closing ')'
        start_ticks = int(stat.rsplit(")", 1)[1].split()[19])
        age_s = time.clock_gettime(time.CLOCK_BOOTTIME) - start_ticks / os.sysconf("SC_CLK_TCK")
    except (OSError, ValueError, IndexError, AttributeError):
        return None
    return time.perf_counter() - age_s
