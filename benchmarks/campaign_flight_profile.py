"""Where the time of one campaign flight goes (issue 22 item 2): a cProfile breakdown.

Flies the user campaign's task (``missions/line.json``, white, ``paper-outdoor``) through
:func:`server.campaign.worker.run_flight` in this process, as a worker does: warm-up and
kernel load, one flight to fill the worker's caches, then ``--flights`` profiled flights of
seeds 1, 2, ... Prints the milliseconds per flight of the compiled closed loop and of each
part around it (wind, flight conditions, session set-up and ``Model.pack``, result columns,
metrics), the part outside the kernel, and the vehicle-seconds per wall second of this one
worker. Timing is for ``docs/performance.md``; nothing here is a pass/fail check.

Usage: ``python -m benchmarks.campaign_flight_profile [--flights N] [--json]``.
"""

from __future__ import annotations

import argparse
import cProfile
import json
import os
import pstats
import time
from typing import Any

PARTS = {
    "run_flight": ("run_flight", "worker.py"),
    "run_segment": ("run_segment", "closed_loop.py"),
    "build_wind": ("build_wind", "build.py"),
    "turbulence_draw": ("draw", "turbulence.py"),
    "propagate": ("propagate", "propagate.py"),
    "gusts": ("add_gusts", "gusts.py"),
    "flight_conditions": ("conditions_from_reference", "flight_wind.py"),
    "session_setup": ("__init__", "simulate.py"),
    "model_pack": ("pack", "model.py"),
    "result_columns": ("result", "simulate.py"),
    "metrics": ("flight_metrics", "flight.py"),
}
"""Reported part -> (function name, file name) in the profile."""


def profile(n_flights: int) -> dict[str, Any]:
    """Fly ``n_flights`` profiled flights; ms per flight of each of :data:`PARTS`."""
    from missions.files import read_document
    from server.campaign.worker import load_kernels, run_flight, warm_up

    warm_up()
    load_kernels()
    task: dict[str, Any] = {
        "mission": read_document("missions/line.json"),
        "wind": read_document("missions/scenarios/paper-outdoor.yaml"),
        "airframe": "white",
        "allocation": "algorithm1",
        "wind_observer": True,
        "controller": "twin",
        "variant": "white/algorithm1",
        "seed": 0,
    }
    run_flight(task)
    flown_s = 0.0
    prof = cProfile.Profile()
    t0 = time.perf_counter()
    prof.enable()
    for seed in range(1, n_flights + 1):
        task["seed"] = seed
        flown_s += float(run_flight(task)["flight_time_s"])
    prof.disable()
    wall_s = time.perf_counter() - t0
    stats: dict[Any, Any] = pstats.Stats(prof).stats  # type: ignore[attr-defined]
    ms: dict[str, float] = {}
    for part, (name, file) in PARTS.items():
        cum = sum(v[3] for k, v in stats.items() if k[2] == name and k[0].endswith(file))
        ms[part] = 1e3 * cum / n_flights
    ms["outside_kernel"] = ms["run_flight"] - ms["run_segment"]
    return {
        "flights": n_flights,
        "flight_s_mean": flown_s / n_flights,
        "wall_ms_per_flight": 1e3 * wall_s / n_flights,
        "vehicle_seconds_per_wall_second": flown_s / wall_s,
        "ms_per_flight": {k: round(v, 2) for k, v in ms.items()},
        "load_average_1min": os.getloadavg()[0],
    }


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--flights", type=int, default=20, help="profiled flights (default 20)")
    p.add_argument("--json", action="store_true", help="print only the JSON line")
    args = p.parse_args()
    if args.flights < 1:
        p.error(f"field 'flights': value {args.flights} must be >= 1")
    out = profile(args.flights)
    if not args.json:
        print(
            f"{out['wall_ms_per_flight']:.1f} ms per flight of {out['flight_s_mean']:.1f} s "
            f"({out['vehicle_seconds_per_wall_second']:.0f} vehicle-s per wall-s, one worker; "
            f"load {out['load_average_1min']:.2f})"
        )
        for part, v in out["ms_per_flight"].items():
            print(f"  {part:18s} {v:8.2f} ms")
    print(json.dumps(out))


if __name__ == "__main__":
    main()
