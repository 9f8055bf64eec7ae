"""The real-time loop on a manual clock (exact counts: steps taken, skipped, lag), the
land-now reference, and flights through the service: at 1x on a manual clock (no skipped
step, sim time = clock time), and land now on the wall clock (bounded waits only)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from server.realtime.clock import ManualClock, RunClock
from server.realtime.loop import RealtimeLoop
from server.service import TwinService
from server.service.land_now import land_now_reference
from server.settings import TwinSettings
from sim.recording import read_recording
from sim.trajectory.reference import PHASE_LANDED
from tests.waiting import wait_until


def test_clock_scales_pauses_and_reanchors() -> None:
    c = RunClock(0.002, wall_s=100.0, k=0, speed_factor=2.0)
    assert c.due(101.0, 0) == 1000  # 1 s wall at 2x = 2 s sim = 1000 steps
    c.pause(101.0, 1000)
    assert c.due(150.0, 1000) == 0
    c.resume(150.0, 1000)
    c.set_speed(150.0, 1000, 0.5)
    assert c.due(151.0, 1000) == 250
    assert c.lag_s(151.0, 1250) == pytest.approx(0.0)
    with pytest.raises(ValueError, match="speed_factor"):
        c.set_speed(151.0, 1250, 20.0)


class _FakeRun:
    """A run of 2 ms steps; optionally one stall of ``stall_s`` on the manual clock (as of
    a frozen machine) the first time it advances past step 50."""

    def __init__(self, clock: ManualClock, stall_s: float = 0.0, n_total: int = 10**9) -> None:
        self.run_id = "fake"
        self.aborted = False
        self.clock = RunClock(0.002, clock.now(), 0, 1.0)
        self._manual = clock
        self._k = 0
        self.stall_s = stall_s
        self.n_total = n_total
        self.flushes: list[float] = []

    @property
    def k(self) -> int:
        return self._k

    @property
    def finished(self) -> bool:
        return self._k >= self.n_total

    def advance(self, n: int) -> int:
        if self.stall_s and self._k > 50:
            self._manual.advance(self.stall_s)
            self.stall_s = 0.0
        n = min(n, self.n_total - self._k)
        self._k += n
        return n

    def after_tick(self, wall_s: float) -> None:
        self.flushes.append(wall_s)

    def close(self) -> None: ...


def _loop(clock: ManualClock, run: _FakeRun, max_catch_up_s: float = 0.1) -> RealtimeLoop:
    loop = RealtimeLoop(tick_period_s=0.004, max_catch_up_s=max_catch_up_s, clock=clock)
    loop.add(run)
    return loop


def test_loop_drops_exactly_the_steps_beyond_the_catch_up_after_a_stall() -> None:
    clock = ManualClock(100.0)
    run = _FakeRun(clock, stall_s=0.4)
    loop = _loop(clock, run)
    for _ in range(200):
        clock.advance(0.004)
        loop.tick()
    # by hand: 2 steps per 4 ms tick. Tick 27 (k 52 > 50) stalls 0.4 s and ends at k = 54.
    # Tick 28 at t = 28 * 4 ms + 0.4 s = 0.512 s wants 256 steps: 202 due, the 0.1 s
    # catch-up (50 steps) is taken, 152 are dropped; from there 2 per tick again.
    assert loop.stats.skipped_steps == 152
    assert run.k == 54 + 50 + 2 * (200 - 28)
    assert loop.stats.ticks == 200 and loop.stats.steps == run.k
    # after the drop the run is on its (re-anchored) clock again: no lag at all
    assert loop.stats.summary()["lag_samples"] == 200
    # every sample from tick 28 on is 0 (172 of 200): the median is in the histogram's bin
    # below 1 us
    assert loop.stats.summary()["lag_p50_ms"] <= 1e-3
    assert loop.stats.per_run["fake"]["skipped_steps"] == 152


def test_loop_on_its_clock_skips_nothing_and_tracks_the_clock_to_half_a_step() -> None:
    """Late and irregular wake-ups (a loaded machine) below the catch-up limit: every step
    is taken, none is skipped, and after each tick the sim time is the clock time rounded
    to the step (|lag| <= dt / 2), whatever the intervals."""
    clock = ManualClock(5.0)
    run = _FakeRun(clock)
    loop = _loop(clock, run)
    rng = np.random.default_rng(18)
    t0 = clock.now()
    for gap in rng.uniform(0.0, 0.09, size=400):  # up to 90 ms late, limit 100 ms
        clock.advance(float(gap))
        loop.tick()
        elapsed = clock.now() - t0
        assert run.k == math.floor(elapsed / 0.002 + 0.5)  # rounding to nearest step
    assert loop.stats.skipped_steps == 0
    lag = loop.stats.lag_ms
    assert lag.n == 400 and lag.max_ms <= 0.5 * 2.0 + 1e-9  # ms
    assert run.flushes[-1] == clock.now()  # the run saw the loop clock's time


def test_speed_factor_and_pause_on_the_loop_clock() -> None:
    clock = ManualClock()
    run = _FakeRun(clock)
    loop = _loop(clock, run, max_catch_up_s=0.25)
    for _ in range(250):  # 1 s at 1x: 500 steps
        clock.advance(0.004)
        loop.tick()
    assert run.k == 500
    run.clock.set_speed(clock.now(), run.k, 2.0)
    for _ in range(250):  # 1 s at 2x: 1000 more
        clock.advance(0.004)
        loop.tick()
    assert run.k == 1500
    run.clock.pause(clock.now(), run.k)
    for _ in range(100):
        clock.advance(0.004)
        loop.tick()
    assert run.k == 1500
    run.clock.resume(clock.now(), run.k)
    clock.advance(0.004)
    loop.tick()
    assert run.k == 1504 and loop.stats.skipped_steps == 0


def test_finished_run_leaves_the_loop_and_is_reported() -> None:
    clock = ManualClock()
    run = _FakeRun(clock, n_total=7)
    loop = _loop(clock, run)
    done = []
    for _ in range(5):
        clock.advance(0.004)
        done += loop.tick()
    assert done == [run] and run.k == 7 and loop.active() == []


def test_manual_clock_refuses_going_back() -> None:
    clock = ManualClock(1.0)
    clock.sleep(0.5)
    assert clock.now() == 1.5
    with pytest.raises(ValueError, match="duration_s"):
        clock.advance(-0.1)


def test_land_now_reference_is_continuous_and_ends_on_the_ground() -> None:
    p0, v0, a0 = np.array([5.0, 2.0, 10.0]), np.array([10.0, 0.0, 0.0]), np.array([0.5, 1.0, 0.0])
    ref = land_now_reference(
        p0, v0, a0, 0.3, rest_height_m=0.09, descent_rate_mps=1.0, max_accel_mps2=3.0,
        jerk_pulse_s=1.0, rate_hz=500.0,
    )  # fmt: skip
    np.testing.assert_allclose(ref.p_W_m[0], p0)
    np.testing.assert_allclose(ref.v_W_mps[0], v0)
    np.testing.assert_allclose(ref.a_W_mps2[0], a0)
    # continuity: no sample-to-sample jump bigger than the motion allows
    assert np.max(np.abs(np.diff(ref.p_W_m, axis=0))) < 10.5 / 500
    assert np.max(np.abs(np.diff(ref.v_W_mps, axis=0))) < 3.5 / 500 * 1.01
    assert np.max(np.linalg.norm(ref.a_W_mps2, axis=1)) <= 3.0 + 1e-9
    assert ref.p_W_m[-1, 2] == pytest.approx(0.09)
    assert np.allclose(ref.v_W_mps[-1], 0.0) and ref.phase[-1] == PHASE_LANDED
    assert np.all(ref.psi_rad == 0.3)
    # it stops ahead, in the direction of travel
    assert ref.p_W_m[-1, 0] > p0[0] + 5.0


@pytest.fixture()
def service(tmp_path: Path):
    s = TwinService(
        TwinSettings(data_dir=tmp_path / "data", default_mission_file=Path("missions/line.json"))
    )
    s.start()
    assert s.wait_ready(240)
    yield s
    s.close()


@pytest.fixture()
def manual_service(tmp_path: Path):
    """A service whose loop runs on a manual clock: the test ticks it."""
    clock = ManualClock()
    s = TwinService(
        TwinSettings(data_dir=tmp_path / "data", default_mission_file=Path("missions/line.json")),
        clock=clock,
    )
    s.start(loop_thread=False)
    assert s.wait_ready(240)
    yield s, clock
    s.close()


def _wait_state(svc: TwinService, fid: str, states: set[str], timeout_s: float) -> dict:
    return wait_until(
        lambda: (st := svc.flight_status(fid))["state"] in states and st,
        timeout_s,
        f"flight {fid} in {states}",
    )


def test_live_flight_at_1x_skips_no_step_and_follows_the_loop_clock(manual_service) -> None:
    service, clock = manual_service
    st = service.start_flight(seed=1)
    tick = service.settings.tick_period_s
    n_ticks = round(2.0 / tick)
    for _ in range(n_ticks):  # 2 s of the loop's clock, one tick per period
        clock.advance(tick)
        service.loop.tick()
    snap = service.telemetry(st["id"])
    stats = service.sim_status()
    assert stats["skipped_steps"] == 0 and stats["ticks"] == n_ticks
    # sim time = clock time (2 s), to the latest recorded row: rows at 100 Hz, so at most
    # one 10 ms row period behind (plus the half step of rounding)
    assert 2.0 - 0.011 <= snap["t_s"] <= 2.0 + 0.001
    assert snap["phase"] in ("ground", "takeoff")
    service.abort_flight(st["id"])
    assert service.flight_status(st["id"])["state"] == "aborted"


def test_land_now_lands_the_flight_and_closes_its_recording(service: TwinService) -> None:
    st = service.start_flight(seed=2, speed_factor=10.0)
    fid = st["id"]
    wait_until(lambda: (service.telemetry(fid)["t_s"] or 0.0) >= 4.0, 60, "t_s >= 4 s")
    z_before = service.telemetry(fid)["p_W_m"][2]
    assert service.land_now(fid)["state"] == "landing"
    end = _wait_state(service, fid, {"landed", "crashed"}, timeout_s=10)
    assert end["state"] == "landed" and not end["crashed"]
    assert end["t_s"] < 51.5  # shorter than the full mission
    rec = read_recording(service.data.recording_path(fid))
    z = rec.column("p_W_m_z")
    assert z.max() >= z_before - 0.5  # it climbed no further than the stop allows
    assert z[-1] < 0.2  # standing on its tail again
    assert rec.t_s[-1] == pytest.approx(end["t_s"], abs=0.02)
