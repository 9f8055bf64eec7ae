"""Real-time factor of the full annular-wing closed loop on one core.

Physics RK4 at the default step (500 Hz, one step per control period) + the whole Section 3
cascade at 500 Hz (position PID, Newton outer allocation twice per step, tilt-prioritised
attitude law, Algorithm 1, motor PI) + the aeroelastic noise, flying the paper's 60 m line.
Start-up (imports, JIT load from the numba cache, mission compilation) is timed separately
and excluded from the factor.

Usage: ``python -m benchmarks.closed_loop [--repeats N]`` (or ``python
benchmarks/closed_loop.py``). The last line of output is a JSON object with
``real_time_factor`` and the machine.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time

if __package__ in (None, ""):  # run as `python benchmarks/X.py`: make the repo root importable
    sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

t_start = time.perf_counter()

import numpy as np  # noqa: E402

from benchmarks.machine import machine_description  # noqa: E402
from missions.compile import compile_mission  # noqa: E402
from missions.schema import load_mission  # noqa: E402
from sim.annular.params import white  # noqa: E402
from sim.annular.simulate import FlightOptions, simulate  # noqa: E402

NO_ROTORPY = "RotorPy not measured in this run: no ratio"
"""A ratio to RotorPy needs RotorPy timed beside us on the same machine and load; a
remembered figure from another day is not a measurement of this run."""


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    p = white()
    ref = compile_mission(load_mission("missions/line.json"), p.envelope)
    # warm-up flight: loads the compiled kernels
    simulate(p, ref, FlightOptions(), np.random.default_rng(0))
    startup_s = time.perf_counter() - t_start
    rtfs = []
    for i in range(args.repeats):
        r = simulate(p, ref, FlightOptions(), np.random.default_rng(i + 1))
        rtfs.append(r.sim_time_s / r.wall_time_s)
        print(
            f"run {i}: {r.sim_time_s:.1f} s simulated in {r.wall_time_s * 1e3:.1f} ms "
            f"-> {rtfs[-1]:.0f}x real time"
        )
    rtf = statistics.median(rtfs)
    print(f"median real-time factor {rtf:.0f}x; {NO_ROTORPY}")
    print(f"start-up including JIT cache load: {startup_s:.2f} s")
    print(
        json.dumps(
            {
                "real_time_factor": rtf,
                "real_time_factor_runs": rtfs,
                "ratio_to_rotorpy_500hz": None,
                "rotorpy": NO_ROTORPY,
                "startup_s": startup_s,
                "simulated_s_per_run": r.sim_time_s,
                "physics_rate_hz": FlightOptions().physics_rate_hz,
                "control_rate_hz": 500.0,
                "machine": machine_description(),
            }
        )
    )


if __name__ == "__main__":
    main()
