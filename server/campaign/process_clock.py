"""When this process started, on the :func:`time.perf_counter` and :func:`time.time` clocks
(Linux ``/proc``).

``twin campaign``'s start-up and overall rate are timed from the process start (the
interpreter and the command's imports included), not from when the runner is called. A
campaign served by ``twin pool`` is timed from its *client's* start: the client sends
:func:`process_start_time` (the wall clock, which both processes share) and the pool turns
it into a value of its own :func:`time.perf_counter` (:func:`perf_counter_of_time`).

Stdlib only: the ``twin campaign`` client imports this before anything heavy.
"""

from __future__ import annotations

import os
import time


def process_age_s() -> float | None:
    """How long ago this process started, s; None where ``/proc`` or ``CLOCK_BOOTTIME``
    is not available.

    ``/proc/self/stat`` field 22 is the start time in clock ticks since boot; the
    process's age is the boot clock now minus it (resolution one tick, 10 ms)."""
    try:
        with open("/proc/self/stat") as f:
            stat = f.read()
        # the command name (field 2) may contain spaces: split after its closing ')'
        start_ticks = int(stat.rsplit(")", 1)[1].split()[19])
        return time.clock_gettime(time.CLOCK_BOOTTIME) - start_ticks / os.sysconf("SC_CLK_TCK")
    except (OSError, ValueError, IndexError, AttributeError):
        return None


def process_start_perf_counter() -> float | None:
    """:func:`time.perf_counter` value at this process's start, s; None where the age is
    not known (:func:`process_age_s`)."""
    age_s = process_age_s()
    return None if age_s is None else time.perf_counter() - age_s


def process_start_time() -> float | None:
    """This process's start on the :func:`time.time` clock, s since the epoch; None where
    the age is not known (:func:`process_age_s`)."""
    age_s = process_age_s()
    return None if age_s is None else time.time() - age_s


def perf_counter_of_time(t: float) -> float:
    """The :func:`time.perf_counter` value of this process at wall-clock time ``t`` (s
    since the epoch, e.g. another process's :func:`process_start_time`), s."""
    return time.perf_counter() - (time.time() - t)
