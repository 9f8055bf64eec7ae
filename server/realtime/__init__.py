"""The real-time loop: one thread that steps every active run in lockstep with the wall clock.

- :mod:`server.realtime.clock`: :class:`RunClock`, clock time -> due steps of one run
  (speed factor, pause, as-fast-as-possible), and the clocks (:data:`WALL_CLOCK`, the
  tests' :class:`ManualClock`);
- :mod:`server.realtime.loop`: :class:`RealtimeLoop`, the thread, and its statistics
  (lag of sim time behind the wall clock, skipped steps, late ticks);
- :mod:`server.realtime.runs`: the things it steps, a live flight (:class:`FlightRun`)
  and a replay of a stored recording (:class:`ReplayRun`).
"""

from server.realtime.clock import (
    MAX_SPEED_FACTOR,
    MIN_SPEED_FACTOR,
    WALL_CLOCK,
    Clock,
    ManualClock,
    RunClock,
    WallClock,
)
from server.realtime.loop import LoopStats, RealtimeLoop

__all__ = [
    "MAX_SPEED_FACTOR",
    "MIN_SPEED_FACTOR",
    "WALL_CLOCK",
    "Clock",
    "LoopStats",
    "ManualClock",
    "RealtimeLoop",
    "RunClock",
    "WallClock",
]
