"""The real-time loop thread.

Every ``tick_period_s`` the thread wakes, and for each active run asks the run's
:class:`~server.realtime.clock.RunClock` how many steps the wall clock says are due, takes
them (a 2 ms control step of the compiled twin costs a few microseconds, so a tick's work
is far below its period), lets the run flush its recording, and measures the lag (sim
time minus scaled wall time) right after stepping. If a run ever falls more than
``max_catch_up_s`` behind (a stalled machine), the excess steps are dropped and counted in
``skipped_steps`` rather than replayed in a burst. Runs at ``speed_factor = None`` (as fast
as possible) get ``afap_chunk_s`` of sim time per tick.

Other threads (REST handlers, the viewer, MAVLink) change runs only while holding
:attr:`RealtimeLoop.lock`, which the thread holds while it steps; they never step runs
themselves. The thread never touches the network.
"""

from __future__ import annotations

import collections
import logging
import threading
from collections.abc import Callable
from typing import Any, Protocol

import numpy as np

from server.realtime.clock import WALL_CLOCK, Clock, RunClock

log = logging.getLogger("twin.realtime")
_LAG_SAMPLES = 200_000


class Run(Protocol):
    """What the loop steps: a live flight or a replay."""

    run_id: str
    clock: RunClock
    aborted: bool

    @property
    def k(self) -> int: ...

    @property
    def finished(self) -> bool: ...

    def advance(self, n_steps: int) -> int: ...

    def after_tick(self, wall_s: float) -> None: ...

    def close(self) -> None: ...


class LoopStats:
    """Counters and lag samples of the loop (thread-safe reads via :meth:`summary`)."""

    def __init__(self) -> None:
        self.reset()

    def reset(self) -> None:
        self.ticks = 0
        self.steps = 0
        self.skipped_steps = 0
        self.late_ticks = 0
        self.max_tick_work_ms = 0.0
        self.lag_ms: collections.deque[float] = collections.deque(maxlen=_LAG_SAMPLES)
        self.wake_lag_ms: collections.deque[float] = collections.deque(maxlen=_LAG_SAMPLES)

    def summary(self) -> dict[str, Any]:
        """Statistics with units in the names (percentiles of |lag|)."""
        lag = np.abs(np.array(self.lag_ms)) if self.lag_ms else np.zeros(0)
        wake = np.abs(np.array(self.wake_lag_ms)) if self.wake_lag_ms else np.zeros(0)

        def pct(a: np.ndarray, q: float) -> float | None:
            return float(np.percentile(a, q)) if a.size else None

        return {
            "ticks": self.ticks,
            "steps": self.steps,
            "skipped_steps": self.skipped_steps,
            "late_ticks": self.late_ticks,
            "lag_samples": int(lag.size),
            "lag_p50_ms": pct(lag, 50),
            "lag_p99_ms": pct(lag, 99),
            "lag_max_ms": float(lag.max()) if lag.size else None,
            "wake_lag_p99_ms": pct(wake, 99),
            "max_tick_work_ms": self.max_tick_work_ms,
        }


class RealtimeLoop:
    """One thread stepping every active run in lockstep with the wall clock.

    Parameters
    ----------
    tick_period_s : float
        Wake-up period, s.
    max_catch_up_s : float
        Largest lag, s, the loop catches up on; beyond it steps are dropped and counted.
    afap_chunk_s : float
        Sim time per tick given to as-fast-as-possible runs, s.
    on_finished : callable, optional
        Called (outside the lock, on the loop thread) with each run that finished.
    clock : Clock, optional
        Time source of the thread and of every run's :class:`RunClock` (the wall clock by
        default; a :class:`~server.realtime.clock.ManualClock` in tests, which then call
        :meth:`tick` themselves instead of starting the thread).
    """

    def __init__(
        self,
        tick_period_s: float = 0.004,
        max_catch_up_s: float = 0.25,
        afap_chunk_s: float = 0.5,
        on_finished: Callable[[Any], None] | None = None,
        clock: Clock = WALL_CLOCK,
    ) -> None:
        self.clock = clock
        self.tick_period_s = tick_period_s
        self.max_catch_up_s = max_catch_up_s
        self.afap_chunk_s = afap_chunk_s
        self.on_finished = on_finished
        self.lock = threading.RLock()
        self.stats = LoopStats()
        self._runs: dict[str, Run] = {}
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None

    # ------------------------------------------------------------------ control
    def start(self) -> None:
        if self._thread is None:
            self._stop.clear()
            self._thread = threading.Thread(target=self._main, name="twin-realtime", daemon=True)
            self._thread.start()

    def stop(self, timeout_s: float = 5.0) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout_s)
            self._thread = None

    @property
    def running(self) -> bool:
        return self._thread is not None and self._thread.is_alive()

    def add(self, run: Run) -> None:
        with self.lock:
            run.clock.drop(self.clock.now(), run.k)  # due from now on
            self._runs[run.run_id] = run

    def remove(self, run_id: str) -> Run | None:
        with self.lock:
            return self._runs.pop(run_id, None)

    def active(self) -> list[Run]:
        with self.lock:
            return list(self._runs.values())

    def now(self) -> float:
        """Current time of the loop's clock, s."""
        return self.clock.now()

    # ------------------------------------------------------------------ thread
    def _main(self) -> None:
        period = self.tick_period_s
        next_wake = self.clock.now()
        while not self._stop.is_set():
            woke = self.clock.now()
            if woke - next_wake > period:
                self.stats.late_ticks += 1
            try:
                finished = self.tick()
            except Exception:  # a broken run must not stop the others
                log.exception("real-time tick failed")
                finished = []
            for run in finished:
                try:
                    if self.on_finished is not None:
                        self.on_finished(run)
                except Exception:
                    log.exception("finishing run %s failed", run.run_id)
            self.stats.max_tick_work_ms = max(
                self.stats.max_tick_work_ms, (self.clock.now() - woke) * 1e3
            )
            next_wake += period
            now = self.clock.now()
            if next_wake < now:  # fell behind: do not try to make up ticks
                next_wake = now + period
            self.clock.sleep(max(0.0, next_wake - now))

    def tick(self) -> list[Run]:
        """Advance every active run to the loop's clock once; returns the runs that finished.

        The thread calls it every ``tick_period_s``; tests on a manual clock call it
        directly after advancing the clock."""
        finished: list[Run] = []
        st = self.stats
        with self.lock:
            st.ticks += 1
            for run in list(self._runs.values()):
                clk = run.clock
                if clk.paused:
                    pass
                elif clk.speed_factor is None:
                    st.steps += run.advance(max(1, round(self.afap_chunk_s / clk.dt_s)))
                else:
                    now = self.clock.now()
                    k = run.k
                    st.wake_lag_ms.append(clk.lag_s(now, k) * 1e3)
                    due = clk.due(now, k)
                    limit = max(1, round(self.max_catch_up_s * clk.speed_factor / clk.dt_s))
                    dropped = max(0, due - limit)
                    st.steps += run.advance(due - dropped)
                    after = self.clock.now()
                    if dropped:
                        st.skipped_steps += dropped
                        clk.drop(after, run.k)
                    if not run.finished:
                        st.lag_ms.append(clk.lag_s(after, run.k) * 1e3)
                run.after_tick(self.clock.now())
                if run.finished:
                    self._runs.pop(run.run_id, None)
                    finished.append(run)
        return finished
