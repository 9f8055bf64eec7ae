"""Wall clock -> simulation steps for one run, and the clocks the server reads.

A run's clock is an affine map anchored at ``(wall_s, k)``: at wall time ``w`` the run
should have completed ``k_anchor + floor((w - wall_anchor) * speed_factor / dt_s)``
steps. Changing the speed factor, pausing and resuming re-anchor the map at the current
step, so sim time never jumps. ``speed_factor = None`` means as fast as possible (replays,
batch): the loop then gives the run a fixed chunk of steps per tick and no lag is defined.

Every reader of time in the real-time loop and the MAVLink endpoint goes through a
:class:`Clock`: :data:`WALL_CLOCK` in the server, a :class:`ManualClock` in tests, which
moves only when told to, so that "skips no step", "tracks the clock" and message rates
are exact logical checks instead of wall-clock thresholds (docs/testing.md).
"""

from __future__ import annotations

import math
import threading
import time
from typing import Final, Protocol

MIN_SPEED_FACTOR: Final = 0.1
MAX_SPEED_FACTOR: Final = 10.0


class Clock(Protocol):
    """A monotonic time source the server's threads read and sleep on."""

    def now(self) -> float:
        """Current time, s (monotonic; the origin is arbitrary)."""
        ...

    def sleep(self, duration_s: float) -> None:
        """Wait ``duration_s`` seconds of this clock's time."""
        ...


class WallClock:
    """The machine's monotonic clock (``time.perf_counter``, ``time.sleep``)."""

    def now(self) -> float:
        return time.perf_counter()

    def sleep(self, duration_s: float) -> None:
        time.sleep(max(0.0, duration_s))


WALL_CLOCK: Final = WallClock()
"""The one wall clock of the server."""


class ManualClock:
    """A clock that moves only when :meth:`advance` (or :meth:`sleep`) is called.

    Tests drive the real-time loop (:meth:`~server.realtime.loop.RealtimeLoop.tick`) and
    the MAVLink endpoint (:meth:`~server.mavlink.endpoint.MavlinkEndpoint.tick`) on it,
    so every expected count is a hand calculation on simulated seconds.

    Parameters
    ----------
    start_s : float
        Initial reading, s.
    """

    def __init__(self, start_s: float = 0.0) -> None:
        self._t_s = float(start_s)
        self._lock = threading.Lock()

    def now(self) -> float:
        with self._lock:
            return self._t_s

    def advance(self, duration_s: float) -> float:
        """Move the clock forward by ``duration_s`` (>= 0) seconds; returns the new time, s."""
        if not (math.isfinite(duration_s) and duration_s >= 0.0):
            raise ValueError(f"field 'duration_s': {duration_s!r} must be finite and >= 0")
        with self._lock:
            self._t_s += duration_s
            return self._t_s

    def sleep(self, duration_s: float) -> None:
        """Sleeping on a manual clock is advancing it (nothing else moves it)."""
        self.advance(max(0.0, duration_s))


def check_speed_factor(speed_factor: float | None) -> float | None:
    """Validate a speed factor (``None``: as fast as possible)."""
    if speed_factor is None:
        return None
    if not (math.isfinite(speed_factor) and MIN_SPEED_FACTOR <= speed_factor <= MAX_SPEED_FACTOR):
        raise ValueError(
            f"field 'speed_factor': value {speed_factor!r} must be within "
            f"[{MIN_SPEED_FACTOR}, {MAX_SPEED_FACTOR}] (or null: as fast as possible)"
        )
    return float(speed_factor)


class RunClock:
    """Due steps of one run as a function of the wall clock.

    Parameters
    ----------
    dt_s : float
        Duration of one step, s.
    wall_s : float
        Time of the loop's :class:`Clock` at which step ``k`` is due, s.
    k : int
        Step index at ``wall_s``.
    speed_factor : float or None
        Sim seconds per wall second; ``None`` for as fast as possible.
    """

    def __init__(self, dt_s: float, wall_s: float, k: int, speed_factor: float | None = 1.0):
        self.dt_s = dt_s
        self.speed_factor = check_speed_factor(speed_factor)
        self.paused = False
        self._wall0 = wall_s
        self._k0 = k

    def _anchor(self, wall_s: float, k: int) -> None:
        self._wall0, self._k0 = wall_s, k

    def target_steps(self, wall_s: float) -> float:
        """Steps that should be complete at ``wall_s`` (fractional; not for max speed)."""
        if self.paused or self.speed_factor is None:
            return float(self._k0)
        return self._k0 + (wall_s - self._wall0) * self.speed_factor / self.dt_s

    def due(self, wall_s: float, k: int) -> int:
        """Steps to take now to catch up with the wall clock (>= 0; rounded to nearest, so
        the sim time after stepping is within half a step of the scaled wall time)."""
        return max(0, math.floor(self.target_steps(wall_s) + 0.5) - k)

    def lag_s(self, wall_s: float, k: int) -> float:
        """Sim time minus the wall-clock time scaled by the speed factor, s (<= 0: behind)."""
        return (k - self.target_steps(wall_s)) * self.dt_s

    def drop(self, wall_s: float, k: int) -> None:
        """Give up on the steps due beyond ``k`` (they are counted as skipped by the loop)."""
        self._anchor(wall_s, k)

    def set_speed(self, wall_s: float, k: int, speed_factor: float | None) -> None:
        sf = check_speed_factor(speed_factor)
        self._anchor(wall_s, k)
        self.speed_factor = sf

    def pause(self, wall_s: float, k: int) -> None:
        self._anchor(wall_s, k)
        self.paused = True

    def resume(self, wall_s: float, k: int) -> None:
        self._anchor(wall_s, k)
        self.paused = False
