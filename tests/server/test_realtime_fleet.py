"""A fleet of live flights in one real-time loop, on a manual clock (exact counts).

Expectations by hand: the white wing's control step is 2 ms (500 Hz); 20 flights are more
than ``fleet_threshold_runs`` (4), so the loop's period is ``fleet_tick_period_s`` (8 ms),
four steps per run and tick. Nothing here reads the wall clock.
"""

from __future__ import annotations

from collections.abc import Iterator

import pytest

from server.realtime.clock import ManualClock
from server.service import TwinService
from server.service.errors import ServiceError
from server.settings import TwinSettings

pytestmark = pytest.mark.slow
N = 20
DT_S = 0.002
TICK_S = 0.008


@pytest.fixture(scope="module")
def fleet(tmp_path_factory: pytest.TempPathFactory) -> Iterator[tuple[TwinService, ManualClock]]:
    clock = ManualClock()
    tmp = tmp_path_factory.mktemp("fleet")
    svc = TwinService(TwinSettings(data_dir=tmp / "data"), clock=clock)
    svc.start(loop_thread=False)
    assert svc.wait_ready(600)
    yield svc, clock
    svc.close()


def _k(svc: TwinService) -> dict[str, int]:
    return {r.run_id: r.k for r in svc.loop.active()}


def _ticks(svc: TwinService, clock: ManualClock, n: int) -> None:
    for _ in range(n):
        clock.advance(TICK_S)
        svc.loop.tick()


def test_twenty_flights_step_in_lockstep_and_record_each(fleet: tuple) -> None:
    svc, clock = fleet
    assert svc.settings.max_concurrent_flights >= N  # the default allows the fleet
    mid = svc.add_mission(b'{"version": 1, "kind": "line", "length_m": 30}', None)["id"]
    ids = [svc.start_flight(mission_id=mid, seed=i)["id"] for i in range(N)]
    assert svc.loop.period_s() == TICK_S  # 20 > 4 runs: the fleet period
    s0 = svc.loop.stats.summary()["runs"]
    assert all(_k(svc)[f] == 0 for f in ids)
    _ticks(svc, clock, 125)  # 1 s
    runs = svc.loop.stats.summary()["runs"]
    k = _k(svc)
    for f in ids:
        assert k[f] == 500  # 1 s / 2 ms, every flight
        assert runs[f]["skipped_steps"] == 0
    assert sum(runs[f]["steps"] - s0.get(f, {}).get("steps", 0) for f in ids) == N * 500
    # pause #7, double #3's speed: 1 s later #7 has not moved, #3 took 1000 steps
    svc.pause_flight(ids[7])
    svc.set_flight_speed(ids[3], 2.0)
    _ticks(svc, clock, 125)
    k = _k(svc)
    assert k[ids[7]] == 500 and k[ids[3]] == 1500 and k[ids[0]] == 1000
    # a 1 s stall: each 1x run is 500 steps behind, takes the 0.25 s catch-up (125 steps)
    # and drops 375; #3 at 2x drops 1000 - 250 = 750; paused #7 drops nothing
    before = svc.loop.stats.summary()["runs"]
    clock.advance(1.0)
    svc.loop.tick()
    after = svc.loop.stats.summary()["runs"]
    dropped = {f: after[f]["skipped_steps"] - before[f]["skipped_steps"] for f in ids}
    assert dropped[ids[0]] == 500 - 125 and dropped[ids[3]] == 1000 - 250
    assert dropped[ids[7]] == 0
    # every flight records its own file: 100 Hz rows, one recording per flight
    for r in svc.loop.active():
        r.after_tick(clock.now() + 10.0)  # flush now (the flush period has passed)
    recs = {r["flight_id"]: r for r in svc.list_recordings()}
    assert set(ids) <= set(recs)
    sizes = {f: svc.recording_native_path(recs[f]["id"]).stat().st_size for f in ids}
    assert len({recs[f]["id"] for f in ids}) == N and min(sizes.values()) > 0


def test_the_limit_refuses_the_25th_flight(fleet: tuple) -> None:
    svc, _clock = fleet
    svc.reset()
    mid = svc.add_mission(b'{"version": 1, "kind": "line", "length_m": 30}', None)["id"]
    for i in range(svc.settings.max_concurrent_flights):
        svc.start_flight(mission_id=mid, seed=i)
    with pytest.raises(ServiceError) as e:
        svc.start_flight(mission_id=mid)
    assert getattr(e.value, "status", None) == 429
    svc.reset()
