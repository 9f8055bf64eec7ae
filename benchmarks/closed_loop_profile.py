"""Where a control period of the closed loop goes: an ablation profile (issue 22).

The kernel (``sim.annular.closed_loop.run_segment``) is one compiled call per flight, so a
Python profiler sees nothing inside it. Instead the flight of :mod:`benchmarks.closed_loop`
(the paper's 60 m line, white airframe, calm air) is flown with one part of the work
added or removed at a time, through :class:`~sim.annular.simulate.FlightOptions` (the
same compiled kernel: no new specialisation), best of ``--repeats`` each, and the cost of
the part is the difference in wall time per control period:

- physics: one more RK4 step per period (``physics_rate_hz`` 1000 instead of 500);
- recording: 100 Hz rows against 10 Hz (``record_rate_hz``);
- aeroelastic noise (17), (23): on against off;
- wind observer (``sim.annular.wind_observer``, 100 Hz): on against off;
- Algorithm 1 (the inner allocation) against the hover allocation (61);
- the rest: the position PID, the outer allocation (42) with its Newton solves, the
  attitude law, crash checks and the loop itself.

Differences of best-of-N wall times on a shared machine are rough (a few us); the table
is the order of magnitude per part. Usage: ``python -m benchmarks.closed_loop_profile
[--repeats N] [--json]``.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import sys
import time

if __package__ in (None, ""):  # run as `python benchmarks/X.py`: make the repo root importable
    sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import numpy as np

from benchmarks.machine import machine_description
from missions.compile import compile_mission
from missions.schema import load_mission
from sim.annular.params import white
from sim.annular.simulate import FlightOptions, simulate

BASE = FlightOptions(timer=time.perf_counter)  # the stepping timed (sim reads no clock)
VARIANTS: dict[str, FlightOptions] = {
    "base (as benchmarks.closed_loop)": BASE,
    "+1 RK4 step per period": dataclasses.replace(BASE, physics_rate_hz=1000.0),
    "record at 10 Hz": dataclasses.replace(BASE, record_rate_hz=10.0),
    "aeroelastic noise off": dataclasses.replace(BASE, aeroelastic_noise=False),
    "wind observer off": dataclasses.replace(BASE, wind_observer=False),
    "hover allocation (61)": dataclasses.replace(BASE, allocation="hover"),
}


def best_wall_s(opts: FlightOptions, repeats: int) -> tuple[float, int]:
    """Best wall time of ``repeats`` flights (s) and the number of control periods."""
    p = white()
    ref = compile_mission(load_mission("missions/line.json"), p.envelope)
    best = float("inf")
    for i in range(repeats):
        r = simulate(p, ref, opts, np.random.default_rng(i))
        best = min(best, r.wall_time_s)
    return best, len(ref)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--json", action="store_true", help="print only the JSON line")
    args = ap.parse_args()
    load_before = os.getloadavg()[0]
    best_wall_s(BASE, 1)  # load the kernels
    us: dict[str, float] = {}
    for name, opts in VARIANTS.items():
        wall, n = best_wall_s(opts, args.repeats)
        us[name] = 1e6 * wall / n
    base = us["base (as benchmarks.closed_loop)"]
    parts = {
        "physics: one RK4 step (4 derivative evaluations)": (us["+1 RK4 step per period"] - base),
        "recording 100 Hz instead of 10 Hz": base - us["record at 10 Hz"],
        "aeroelastic noise (17), (23)": base - us["aeroelastic noise off"],
        "wind observer (100 Hz)": base - us["wind observer off"],
        "Algorithm 1 instead of the hover allocation": base - us["hover allocation (61)"],
    }
    rest = base - sum(parts.values())
    parts["the rest: PID, outer allocation (42), attitude law, checks, loop"] = rest
    load_after = os.getloadavg()[0]
    if not args.json:
        print(f"machine: {machine_description()}")
        print(f"load average {load_before:.2f} -> {load_after:.2f}")
        print(
            f"control period (500 Hz = 2000 us of flight): {base:.2f} us of wall time, "
            f"{2000.0 / base:.0f}x real time (best of {args.repeats})"
        )
        print("| part | us per control period | share |")
        print("| --- | --- | --- |")
        for name, v in parts.items():
            print(f"| {name} | {v:.2f} | {v / base:.0%} |")
    print(
        json.dumps(
            {
                "us_per_control_period": base,
                "variants_us_per_control_period": us,
                "parts_us": parts,
                "repeats": args.repeats,
                "load_average_before": load_before,
                "load_average_after": load_after,
                "machine": machine_description(),
            }
        )
    )


if __name__ == "__main__":
    main()
