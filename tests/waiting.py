"""The one bounded wait of the tests that talk to a live thread, process or socket.

A bounded wait is not a measurement: its timeout only stops a broken test from hanging,
so it is generous (a loaded 2-core machine), and no test asserts how long the wait took.
Timing belongs in ``benchmarks/``; behaviour in time is tested on a
:class:`server.realtime.clock.ManualClock` (docs/testing.md).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import TypeVar

T = TypeVar("T")


def wait_until(
    cond: Callable[[], T],
    timeout_s: float,
    what: str,
    poll_s: float = 0.02,
    pause: Callable[[float], None] = time.sleep,
) -> T:
    """Poll ``cond`` until it returns a truthy value (returned) or ``timeout_s`` passes;
    ``pause(poll_s)`` between polls.

    Raises
    ------
    TimeoutError
        Naming ``what`` was waited for.
    """
    deadline = time.monotonic() + timeout_s
    while True:
        v = cond()
        if v:
            return v
        if time.monotonic() >= deadline:
            raise TimeoutError(f"waited {timeout_s:g} s for {what}")
        pause(poll_s)


def wait_pumped(cond: Callable[[], T], pump: Callable[[int], None], timeout_s: float) -> T:
    """:func:`wait_until` for a browser page: between polls ``pump(200)`` lets the page run
    200 ms (playwright's ``wait_for_timeout``) instead of sleeping the test's thread."""
    return wait_until(cond, timeout_s, "the page", poll_s=0.2, pause=lambda s: pump(round(s * 1e3)))
