"""A farm's fleet clock in the real-time loop: each vehicle's next sortie launched on time.

The farm planner (:mod:`sim.turbine.farm_planner`) proves the separation of the vehicles
on one fleet clock: sortie ``j`` of vehicle ``i`` starts at ``start_s`` of that clock. Live,
that clock is a :class:`FarmClockRun`, a run of the real-time loop like a flight (so the
loop's speed factor, pause and resume move it with the flights, and a tick steps it with
them) whose "steps" are control periods of the fleet clock. Sorties are prepared ahead
(session and recording built off the loop thread, :mod:`server.service.farm_runs`) and
handed to it as :class:`Launch`; in the tick in which the fleet clock reaches a launch's
start it gives the sortie's :class:`~server.realtime.clock.RunClock` the fleet clock's
speed and an anchor that owes the steps since the exact start (fewer than a tick's), and
adds it to the loop without re-anchoring (``RealtimeLoop.add(..., due_from_now=False)``):
from then on fleet clock and sortie share one affine map from the wall clock, in lockstep,
through speed changes and pauses applied to both. The fleet clock is the master: the loop
re-anchors a run's clock after stepping it when a stalled tick made it drop steps, so a
sortie that took long to step is set back against the fleet clock by that time (times the
speed factor); every tick the fleet clock re-anchors each flying sortie's clock to owe
exactly the steps that bring it to the fleet clock's time (at most the loop's catch-up per
tick), so sorties never drift apart. :attr:`Launch.max_drift_k` records the largest
difference left at the end of a tick. A launch prepared too late (later than
the loop's catch-up) starts now instead, and its actual start is what it records.

Everything here runs on the loop thread under the loop's lock, except the queues the farm
runner reads under the same lock; the runner is woken through :attr:`FarmClockRun.changed`.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from dataclasses import dataclass

from server.realtime.clock import RunClock
from server.realtime.runs import FlightRun


@dataclass
class Launch:
    """One prepared sortie of one vehicle.

    Attributes
    ----------
    vehicle : int
        Vehicle index in the farm plan.
    sortie : int
        Sortie index of the vehicle, from 0.
    run : FlightRun
        The sortie's flight, not yet stepped.
    start_k : int
        Planned start on the fleet clock, in fleet-clock steps.
    fleet_start_k : int or None
        Actual start on the fleet clock (set at launch), steps.
    max_drift_k : int
        Largest difference seen at the end of a tick between the sortie's steps and the
        fleet clock's since its start, steps (0 unless a stall set it back by more than the
        loop's catch-up).
    """

    vehicle: int
    sortie: int
    run: FlightRun
    start_k: int
    fleet_start_k: int | None = None
    max_drift_k: int = 0


class FarmClockRun:
    """The fleet clock of one live farm, stepped by the real-time loop.

    Parameters
    ----------
    run_id : str
        The farm's id (listed in the loop's active runs).
    clock : RunClock
        Its clock; ``dt_s`` is the sorties' control period.
    add_run : callable
        Adds a launched sortie's run to the loop, keeping its clock's anchor.
    max_catch_up_s : float
        The loop's catch-up limit, s: a launch later than this starts now.
    """

    kind = "farm"

    def __init__(
        self,
        run_id: str,
        clock: RunClock,
        add_run: Callable[[FlightRun], None],
        max_catch_up_s: float,
    ) -> None:
        self.run_id = run_id
        self.clock = clock
        self.aborted = False
        self.complete = False  # set by the farm runner when every vehicle is done
        self.dt_s = clock.dt_s
        self._add_run = add_run
        self._max_catch_up_s = max_catch_up_s
        self._k = 0
        self.pending: dict[int, Launch] = {}  # vehicle -> its prepared next sortie
        self.flying: dict[int, Launch] = {}  # vehicle -> its sortie in the loop
        self.launched: list[Launch] = []  # since the runner last read them
        self.ended: list[Launch] = []  # likewise
        self.changed = threading.Event()

    # ------------------------------------------------------------------ loop side
    @property
    def k(self) -> int:
        return self._k

    @property
    def t_s(self) -> float:
        """Fleet time, s."""
        return self._k * self.dt_s

    @property
    def finished(self) -> bool:
        return self.aborted or self.complete

    @property
    def state(self) -> str:
        """``aborted``, ``done`` (every vehicle done), ``paused`` or ``flying``."""
        if self.aborted:
            return "aborted"
        if self.complete:
            return "done"
        return "paused" if self.clock.paused else "flying"

    def advance(self, n_steps: int) -> int:
        if self.finished:
            return 0
        for ln in self.flying.values():  # at the end of the last tick, before this one's
            if ln.fleet_start_k is not None and ln.run.k > 0 and not ln.run.finished:
                d = abs(self._k - ln.fleet_start_k - ln.run.k)
                ln.max_drift_k = max(ln.max_drift_k, d)
        self._k += max(0, n_steps)
        return max(0, n_steps)

    def after_tick(self, wall_s: float) -> None:
        """Hand ended sorties to the runner; launch the sorties whose start has come."""
        for v, ln in list(self.flying.items()):
            if ln.run.finished:
                del self.flying[v]
                self.ended.append(ln)
                self.changed.set()
        if self.clock.paused or self.finished:
            return
        speed = self.clock.speed_factor or 1.0
        limit = max(1, round(self._max_catch_up_s * speed / self.dt_s))
        for ln in self.flying.values():  # the fleet clock is the sorties' master clock
            run = ln.run
            if ln.fleet_start_k is None or run.finished or run.clock.paused:
                continue
            target = self._k - ln.fleet_start_k
            run.clock.drop(wall_s, min(target, run.k + limit))
        for v, ln in list(self.pending.items()):
            if self._k < ln.start_k:
                continue
            behind = self._k - ln.start_k
            if behind > limit:  # prepared too late: it starts now, and says so
                behind = 0
            ln.run.clock = RunClock(ln.run.clock.dt_s, wall_s, behind, self.clock.speed_factor)
            ln.fleet_start_k = self._k - behind
            del self.pending[v]
            self.flying[v] = ln
            self._add_run(ln.run)
            self.launched.append(ln)
            self.changed.set()

    def close(self) -> None:
        return None

    # ------------------------------------------------------------------ runner side
    def take_events(self) -> tuple[list[Launch], list[Launch]]:
        """The sorties launched and ended since the last call (call under the loop lock)."""
        launched, ended = self.launched, self.ended
        self.launched, self.ended = [], []
        return launched, ended
