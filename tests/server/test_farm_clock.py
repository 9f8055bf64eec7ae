"""The fleet clock of a live farm in the real-time loop (server/realtime/farm_clock.py), on
a manual clock with stand-in sorties (counters of steps), so every expectation is a hand
calculation: 2 ms steps, a 4 ms tick, speed factor 2 -> 4 steps per tick, 1000 per wall
second. A sortie due at fleet step ``s`` has, at any later tick, taken exactly
``k_fleet - s`` steps (it owes nothing and runs no step ahead), through pauses and speed
changes applied to the loop's runs; one prepared after its start by more than the loop's
catch-up starts when it is handed over and says so; one set back by a stall (the loop
re-anchors a run's clock after stepping it) is brought back to the fleet clock in a tick.
"""

from __future__ import annotations

from typing import Any

from server.realtime.clock import ManualClock, RunClock
from server.realtime.farm_clock import FarmClockRun, Launch
from server.realtime.loop import RealtimeLoop

DT_S, TICK_S, SPEED = 0.002, 0.004, 2.0
CATCH_UP_S = 0.25


class Counter:
    """A run that counts its steps (what a sortie's FlightRun does with its session)."""

    kind = "flight"

    def __init__(self, run_id: str, n_steps: int) -> None:
        self.run_id = run_id
        self.clock = RunClock(DT_S, 0.0, 0, 1.0)  # replaced at launch
        self.aborted = False
        self.n_steps = n_steps
        self._k = 0

    @property
    def k(self) -> int:
        return self._k

    @property
    def finished(self) -> bool:
        return self.aborted or self._k >= self.n_steps

    def advance(self, n: int) -> int:
        n = max(0, min(n, self.n_steps - self._k))
        self._k += n
        return n

    def after_tick(self, wall_s: float) -> None:
        return None

    def close(self) -> None:
        return None


def _setup() -> tuple[ManualClock, RealtimeLoop, FarmClockRun]:
    clock = ManualClock(100.0)
    loop = RealtimeLoop(TICK_S, CATCH_UP_S, clock=clock)
    farm = FarmClockRun(
        "farm-1", RunClock(DT_S, clock.now(), 0, SPEED),
        lambda run: loop.add(run, due_from_now=False), CATCH_UP_S,
    )  # fmt: skip
    loop.add(farm)
    return clock, loop, farm


def _ticks(clock: ManualClock, loop: RealtimeLoop, n: int) -> list[Any]:
    done: list[Any] = []
    for _ in range(n):
        clock.advance(TICK_S)
        done += loop.tick()
    return done


def test_sorties_launch_at_their_fleet_step_and_stay_in_lockstep() -> None:
    clock, loop, farm = _setup()
    a, b = Counter("a", 10_000), Counter("b", 10_000)
    farm.pending = {0: Launch(0, 0, a, 0), 1: Launch(1, 0, b, 1000)}  # type: ignore[arg-type]
    _ticks(clock, loop, 1)  # the fleet clock's first 4 steps; a (due at 0) is handed over
    assert farm.k == 4 and a.k == 0 and 0 in farm.flying
    _ticks(clock, loop, 1)  # a takes the 4 steps it owes and this tick's 4
    assert farm.k == 8 and a.k == 8
    _ticks(clock, loop, 248)  # 1 s of wall in all: 1000 fleet steps
    assert farm.k == 1000 and a.k == 1000
    assert b.k == 0 and 1 in farm.flying  # due at 1000: handed over, steps from the next tick
    _ticks(clock, loop, 2)
    assert farm.k == 1008 and a.k == 1008 and b.k == 8
    launched, ended = farm.take_events()
    assert [ln.run.run_id for ln in launched] == ["a", "b"] and not ended
    assert [ln.fleet_start_k for ln in launched] == [0, 1000]
    # pause every run of the loop (what /sim/pause and a farm pause do): nothing moves
    now = clock.now()
    for r in loop.active():
        r.clock.pause(now, r.k)
    k0 = (farm.k, a.k, b.k)
    _ticks(clock, loop, 100)
    assert (farm.k, a.k, b.k) == k0
    now = clock.now()
    for r in loop.active():
        r.clock.resume(now, r.k)
        r.clock.set_speed(now, r.k, 1.0)  # 2 steps per tick from now on
    _ticks(clock, loop, 50)
    assert farm.k == k0[0] + 100 and a.k == farm.k and b.k == farm.k - 1000
    assert loop.stats.skipped_steps == 0
    assert farm.flying[0].max_drift_k == farm.flying[1].max_drift_k == 0  # one clock reading


def test_a_sortie_prepared_late_starts_when_handed_over_and_says_so() -> None:
    clock, loop, farm = _setup()
    _ticks(clock, loop, 250)  # fleet step 1000; the sortie was due at step 100
    late = Counter("late", 10_000)
    farm.pending[0] = Launch(0, 1, late, 100)  # type: ignore[arg-type]
    _ticks(clock, loop, 1)
    ln = farm.flying[0]
    assert ln.fleet_start_k == farm.k == 1004  # not 100: 900 steps is more than catch-up
    _ticks(clock, loop, 10)
    assert late.k == farm.k - 1004 and loop.stats.skipped_steps == 0


def test_an_ended_sortie_is_handed_back_and_the_farm_ends_when_told() -> None:
    clock, loop, farm = _setup()
    short = Counter("short", 40)
    farm.pending[0] = Launch(0, 0, short, 0)  # type: ignore[arg-type]
    finished = _ticks(clock, loop, 20)
    assert short in finished and short.k == 40
    _ticks(clock, loop, 1)
    _, ended = farm.take_events()
    assert [ln.run for ln in ended] == [short] and not farm.flying
    assert farm.changed.is_set()
    farm.complete = True
    assert farm in _ticks(clock, loop, 1) and farm not in loop.active()


def test_a_sortie_set_back_by_a_stall_is_brought_back_to_the_fleet_clock() -> None:
    clock, loop, farm = _setup()
    a = Counter("a", 100_000)
    farm.pending[0] = Launch(0, 0, a, 0)  # type: ignore[arg-type]
    _ticks(clock, loop, 10)
    assert a.k == farm.k == 40
    # what the loop does to a run whose stepping took 50 ms of a stalled tick: its clock is
    # re-anchored after the stepping, so it would owe 100 steps (at 2x) less than the fleet
    a.clock.drop(clock.now() + 0.05, a.k)
    _ticks(clock, loop, 1)
    assert a.k == farm.k == 44
    _ticks(clock, loop, 10)
    assert a.k == farm.k == 84 and farm.flying[0].max_drift_k == 0
