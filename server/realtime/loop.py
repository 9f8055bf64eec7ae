"""The real-time loop thread.

Every ``tick_period_s`` the thread wakes, and for each active run asks the run's
:class:`~server.realtime.clock.RunClock` how many steps the wall clock says are due, takes
them (a 2 ms control step of the compiled twin costs a few microseconds, so a tick's work
is far below its period), lets the run flush its recording, and measures the lag (sim
time minus scaled wall time) right after stepping. If a run ever falls more than
``max_catch_up_s`` behind (a stalled machine), the excess steps are dropped and counted in
``skipped_steps`` rather than replayed in a burst. Runs at ``speed_factor = None`` (as fast
as possible) get ``afap_chunk_s`` of sim time per tick.

Lag samples go into :class:`~server.realtime.lag_histogram.LagHistogram` (fixed memory,
exact counts over the whole run: a fleet of 20 flights takes 5000 samples a second), and
each run's steps, skipped steps and largest lag are kept per run (``per_run``).

Other threads (REST handlers, the viewer, MAVLink) change runs only while holding
:attr:`RealtimeLoop.lock`, which the thread holds while it steps; they never step runs
themselves. The thread never touches the network.
"""

from __future__ import annotations

import logging
import threading
from collections.abc import Callable
from typing import Any, Protocol

from server.realtime.clock import WALL_CLOCK, Clock, RunClock
from server.realtime.lag_histogram import LagHistogram

log = logging.getLogger("twin.realtime")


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
        self.lag_ms = LagHistogram()
        self.wake_lag_ms = LagHistogram()
        self.per_run: dict[str, dict[str, float]] = {}

    def run_stats(self, run_id: str) -> dict[str, float]:
        """The counters of one run (created on first use)."""
        r = self.per_run.get(run_id)
        if r is None:
            r = self.per_run[run_id] = {"steps": 0, "skipped_steps": 0, "lag_max_ms": 0.0}
        return r

    def summary(self) -> dict[str, Any]:
        """Statistics with units in the names (percentiles of |lag|, per-run counters)."""
        lag, wake = self.lag_ms, self.wake_lag_ms
        return {
            "ticks": self.ticks,
            "steps": self.steps,
            "skipped_steps": self.skipped_steps,
            "late_ticks": self.late_ticks,
            "lag_samples": lag.n,
            "lag_p50_ms": lag.percentile(50),
            "lag_p99_ms": lag.percentile(99),
            "lag_max_ms": lag.max_ms if lag.n else None,
            "wake_lag_p99_ms": wake.percentile(99),
            "max_tick_work_ms": self.max_tick_work_ms,
            "runs": {k: dict(v) for k, v in self.per_run.items()},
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
    fleet_tick_period_s : float, optional
        Wake-up period, s, while more than ``fleet_threshold_runs`` runs are active (a
        fleet): each run then takes more steps per call, which halves the per-call Python
        cost (the compiled kernel's dispatch, the bookkeeping) at 8 ms; the lag measured
        after stepping is unchanged, the wake lag grows by the difference. ``None``: always
        ``tick_period_s``.
    fleet_threshold_runs : int
        Active runs above which ``fleet_tick_period_s`` applies.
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
        fleet_tick_period_s: float | None = None,
        fleet_threshold_runs: int = 4,
    ) -> None:
        self.clock = clock
        self.tick_period_s = tick_period_s
        self.fleet_tick_period_s = fleet_tick_period_s
        self.fleet_threshold_runs = fleet_threshold_runs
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

    def add(self, run: Run, *, due_from_now: bool = True) -> None:
        """Step ``run`` from the next tick on. ``due_from_now=False`` keeps its clock's
        anchor: the steps it already owes (a farm's sortie launched a fraction of a tick
        after its start on the fleet clock, :mod:`server.realtime.farm_clock`) are taken
        on the next tick."""
        with self.lock:
            if due_from_now:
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

    def period_s(self) -> float:
        """The wake-up period for the runs active now, s."""
        fleet = self.fleet_tick_period_s
        if fleet is not None and len(self._runs) > self.fleet_threshold_runs:
            return max(self.tick_period_s, fleet)
        return self.tick_period_s

    # ------------------------------------------------------------------ thread
    def _main(self) -> None:
        period = self.tick_period_s
        next_wake = self.clock.now()
        while not self._stop.is_set():
            woke = self.clock.now()
            period = self.period_s()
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
        now_fn = self.clock.now
        with self.lock:
            st.ticks += 1
            for run in list(self._runs.values()):
                clk = run.clock
                rs = st.run_stats(run.run_id)
                if clk.paused:
                    pass
                elif clk.speed_factor is None:
                    n = run.advance(max(1, round(self.afap_chunk_s / clk.dt_s)))
                    st.steps += n
                    rs["steps"] += n
                else:
                    now = now_fn()
                    k = run.k
                    st.wake_lag_ms.add(clk.lag_s(now, k) * 1e3)
                    due = clk.due(now, k)
                    limit = max(1, round(self.max_catch_up_s * clk.speed_factor / clk.dt_s))
                    dropped = max(0, due - limit)
                    n = run.advance(due - dropped)
                    st.steps += n
                    rs["steps"] += n
                    after = now_fn()
                    k = run.k
                    if dropped:
                        st.skipped_steps += dropped
                        rs["skipped_steps"] += dropped
                        clk.drop(after, k)
                    if not run.finished:
                        lag_ms = abs(clk.lag_s(after, k) * 1e3)
                        st.lag_ms.add(lag_ms)
                        if lag_ms > rs["lag_max_ms"]:
                            rs["lag_max_ms"] = lag_ms
                run.after_tick(now_fn())
                if run.finished:
                    self._runs.pop(run.run_id, None)
                    finished.append(run)
        return finished
