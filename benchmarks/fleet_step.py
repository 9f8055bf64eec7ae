"""Where the real-time loop's time goes with N live flights (issue 22 item 3, step 0).

Builds N circle flights (10 m, 10 m/s, the white wing) exactly as the server does
(:func:`server.service.flight_factory.build_flight_run`), puts them in one
:class:`~server.realtime.loop.RealtimeLoop` on a :class:`~server.realtime.clock.ManualClock`
and ticks it ``--ticks`` times at the server's tick period, measuring with
``time.perf_counter`` (wall) and ``time.process_time`` (CPU: what the process used, the
figure that counts on a shared, loaded machine): microseconds per tick (all flights), per
flight-step call, the fraction of one core at the server's tick period, and per
``FlightRun.telemetry()`` snapshot. ``--profile`` prints the top of a cProfile of the
ticks. Prints one JSON line with the machine and its load.

Usage: ``python -m benchmarks.fleet_step [--flights 1 5 20] [--ticks 2000] [--profile]``.
"""

from __future__ import annotations

import argparse
import cProfile
import json
import os
import pstats
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

if __package__ in (None, ""):
    sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from benchmarks.machine import machine_description
from missions.schema import parse_mission
from server.realtime.clock import ManualClock
from server.realtime.loop import RealtimeLoop
from server.service.flight_factory import FlightSpec, build_flight_run
from server.settings import TwinSettings

CIRCLE = {"version": 1, "kind": "circle", "name": "bench-circle", "radius_m": 10.0,
          "speed_mps": 10.0, "laps": 3}  # fmt: skip


def measure(n: int, ticks: int, tick_s: float, profile: bool, tmp: Path) -> dict[str, Any]:
    clock = ManualClock()
    loop = RealtimeLoop(tick_period_s=tick_s, clock=clock)
    spec = FlightSpec(mission=parse_mission(CIRCLE, "bench"), airframe="white")
    runs = [
        build_flight_run(spec, f"f{i}", tmp / f"f{n}_{i}.twinrec", wall_s=0.0,
                         flush_period_s=0.25)
        for i in range(n)
    ]  # fmt: skip
    for r in runs:
        loop.add(r)
    for _ in range(50):  # warm: JIT load, first flushes
        clock.advance(tick_s)
        loop.tick()
    prof = cProfile.Profile() if profile else None
    t0, c0 = time.perf_counter(), time.process_time()
    if prof is not None:
        prof.enable()
    for _ in range(ticks):
        clock.advance(tick_s)
        loop.tick()
    if prof is not None:
        prof.disable()
    wall = time.perf_counter() - t0
    cpu = time.process_time() - c0
    t1 = time.perf_counter()
    n_snap = 200
    for _ in range(n_snap):
        runs[0].telemetry()
    snap_us = (time.perf_counter() - t1) / n_snap * 1e6
    for r in runs:
        r.close()
    if prof is not None:
        pstats.Stats(prof, stream=sys.stderr).sort_stats("cumulative").print_stats(25)
    return {
        "flights": n,
        "tick_period_s": tick_s,
        "ticks": ticks,
        "us_per_tick": wall / ticks * 1e6,
        "us_per_flight_tick": wall / ticks / n * 1e6,
        "wall_fraction_of_period": wall / (ticks * tick_s),
        "cpu_us_per_tick": cpu / ticks * 1e6,
        "cpu_us_per_flight_tick": cpu / ticks / n * 1e6,
        "cpu_fraction_of_one_core": cpu / (ticks * tick_s),
        "us_per_telemetry_snapshot": snap_us,
    }


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--flights", type=int, nargs="+", default=[1, 5, 20])
    p.add_argument("--ticks", type=int, default=2000)
    p.add_argument(
        "--tick-period-s",
        type=float,
        default=None,
        help="default: the server's (fleet_tick_period_s above the threshold)",
    )
    p.add_argument("--profile", action="store_true")
    a = p.parse_args(argv)
    with tempfile.TemporaryDirectory() as d:
        s = TwinSettings()
        rows = [
            measure(n, a.ticks, a.tick_period_s or (
                s.fleet_tick_period_s if n > s.fleet_threshold_runs else s.tick_period_s),
                a.profile, Path(d))
            for n in a.flights
        ]  # fmt: skip
    for r in rows:
        print(f"{r['flights']:3d} flights, {1e3 * r['tick_period_s']:g} ms ticks: CPU "
              f"{r['cpu_us_per_tick']:8.1f} us/tick, "
              f"{r['cpu_us_per_flight_tick']:6.1f} us per flight-tick, "
              f"{100 * r['cpu_fraction_of_one_core']:5.1f} % of one core",
              file=sys.stderr)  # fmt: skip
    out = {"benchmark": "fleet_step", "results": rows, "load_average": os.getloadavg(),
           "machine": machine_description()}  # fmt: skip
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
