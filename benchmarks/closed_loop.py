"""Real-time factor of the full annular-wing closed loop on one core.

Physics RK4 at the default step (500 Hz, one step per control period) + the whole Section 3
cascade at 500 Hz (position PID, Newton outer allocation twice per step, tilt-prioritised
attitude law, Algorithm 1, motor PI) + the aeroelastic noise, flying the paper's 60 m line.
Start-up (imports, JIT load from the numba cache, mission compilation) is timed separately
and excluded from the factor.

In the same run, when RotorPy is installed (``pip install -e ".[bench]"``), RotorPy's
quadrotor under its SE3 controller at 500 Hz flies the equivalent task (hover, the 60 m
line at 10 m/s, hover: :mod:`benchmarks.rotorpy_peer`) on this core, and the measured
ratio of the two real-time factors is printed (``rotorpy_rtf_same_run``,
``ratio_to_rotorpy_same_run``: best over best). These hosts change speed within a run (seen:
the twin's factor stepping from 345x to 285x between two consecutive flights), so each
RotorPy flight is also bracketed by a twin flight just before and just after it, and
``ratio_to_rotorpy_interleaved`` is the median over the RotorPy flights of (mean of its two
brackets) / (its factor): both sides then see the same host speed.
Without RotorPy it says so and prints no ratio.

Usage: ``python -m benchmarks.closed_loop [--repeats N] [--rotorpy-repeats M] [--json]``
(or ``python benchmarks/closed_loop.py``). The last line of output is a JSON object with
``real_time_factor``, the RotorPy figures and the machine; ``--json`` prints only it.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from collections.abc import Callable
from importlib import metadata
from typing import Any

if __package__ in (None, ""):  # run as `python benchmarks/X.py`: make the repo root importable
    sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

t_start = time.perf_counter()

import numpy as np  # noqa: E402

from benchmarks.machine import machine_description  # noqa: E402
from benchmarks.rotorpy_peer import LineTask, fly_single, rotorpy_missing  # noqa: E402
from missions.compile import compile_mission  # noqa: E402
from missions.schema import load_mission  # noqa: E402
from sim.annular.params import white  # noqa: E402
from sim.annular.simulate import FlightOptions, simulate  # noqa: E402


def rotorpy_figures(
    repeats: int, say: Callable[[str], None], bracket: Callable[[], float] | None = None
) -> dict[str, Any]:
    """RotorPy's single-vehicle real-time factor in this process (best of ``repeats``
    flights of :class:`~benchmarks.rotorpy_peer.LineTask`), or why there is none.

    ``bracket``: flies one twin flight and returns its real-time factor; called just before
    and just after each RotorPy flight for the interleaved ratio (module docstring)."""
    missing = rotorpy_missing()
    if missing is not None:
        say(missing)
        return {"rotorpy_rtf_same_run": None, "rotorpy": missing,
                "ratio_to_rotorpy_interleaved": None}  # fmt: skip
    task = LineTask()
    rtfs = []
    ratios = []
    for i in range(repeats):
        before = bracket() if bracket is not None else None
        r = fly_single(task, seed=i)
        rtfs.append(r.sim_s / r.wall_s)
        after = bracket() if bracket is not None else None
        say(
            f"RotorPy run {i}: {r.sim_s:.1f} s simulated in {r.wall_s:.2f} s -> {rtfs[-1]:.2f}x "
            f"real time (max position error {r.max_position_error_m:.2f} m, {r.exit_status})"
        )
        if before is not None and after is not None:
            ratios.append(0.5 * (before + after) / rtfs[-1])
            say(f"  twin just before / after it: {before:.0f}x / {after:.0f}x -> ratio "
                f"{ratios[-1]:.0f}")  # fmt: skip
    return {
        "rotorpy_rtf_same_run": max(rtfs),
        "rotorpy_rtf_runs": rtfs,
        "rotorpy": "measured in this run: rotorpy.simulate, hummingbird, SE3Control, 500 Hz",
        "rotorpy_task_s": task.duration_s,
        "rotorpy_version": metadata.version("rotorpy"),
        "ratio_to_rotorpy_interleaved": statistics.median(ratios) if ratios else None,
        "ratio_to_rotorpy_interleaved_runs": ratios,
    }


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument(
        "--rotorpy-repeats", type=int, default=3, help="RotorPy flights (15 s simulated each)"
    )
    ap.add_argument("--json", action="store_true", help="print only the JSON line")
    args = ap.parse_args()

    def say(line: str) -> None:
        if not args.json:
            print(line)

    p = white()
    ref = compile_mission(load_mission("missions/line.json"), p.envelope)
    # warm-up flight: loads the compiled kernels
    simulate(p, ref, FlightOptions(), np.random.default_rng(0))
    startup_s = time.perf_counter() - t_start
    rtfs = []
    for i in range(args.repeats):
        r = simulate(p, ref, FlightOptions(timer=time.perf_counter), np.random.default_rng(i + 1))
        rtfs.append(r.sim_time_s / r.wall_time_s)
        say(
            f"run {i}: {r.sim_time_s:.1f} s simulated in {r.wall_time_s * 1e3:.1f} ms "
            f"-> {rtfs[-1]:.0f}x real time"
        )
    rtf = statistics.median(rtfs)
    say(f"median real-time factor {rtf:.0f}x (best {max(rtfs):.0f}x)")
    say(f"start-up including JIT cache load: {startup_s:.2f} s")
    seeds = iter(range(args.repeats + 1, 10**6))

    def bracket() -> float:
        b = simulate(p, ref, FlightOptions(timer=time.perf_counter),
                     np.random.default_rng(next(seeds)))  # fmt: skip
        return b.sim_time_s / b.wall_time_s

    peer = rotorpy_figures(args.rotorpy_repeats, say, bracket)
    rp = peer["rotorpy_rtf_same_run"]
    ratio = max(rtfs) / rp if rp else None
    if ratio is not None:
        say(
            f"ratio to RotorPy, same run, one core: {ratio:.0f} "
            f"(twin best {max(rtfs):.0f}x / RotorPy best {rp:.2f}x real time); interleaved "
            f"(median of {len(peer['ratio_to_rotorpy_interleaved_runs'])} bracketed flights): "
            f"{peer['ratio_to_rotorpy_interleaved']:.0f}"
        )
    load = os.getloadavg()[0]
    say(f"machine: {machine_description()}; load average {load:.2f}")
    print(
        json.dumps(
            {
                "real_time_factor": rtf,
                "real_time_factor_best": max(rtfs),
                "real_time_factor_runs": rtfs,
                **peer,
                "ratio_to_rotorpy_same_run": ratio,
                "load_average": load,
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
