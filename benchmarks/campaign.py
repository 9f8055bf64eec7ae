"""Campaign throughput: 200 seeded 60 s line flights in moderate turbulence.

Flies the paper's line with longer hovers (60 s of reference) for the white airframe in
the ``moderate`` scenario (Dryden MIL-F-8785C, W20 = 30 kt, at 10 m: sigma_u = 2.9 m/s),
seeds 0..199, on local worker processes (one per core) through the same runner as
``twin campaign``, and reports simulated vehicle-seconds per wall second:

- ``overall``: everything from a cold start (forkserver and worker start-up, imports, JIT
  cache load, the flights, the aggregate, the worst runs' replay and the plots);
- ``flights``: from the start of the campaign to its last row (what ``twin campaign``
  prints);
- ``steady``: between the first and the last row (no start-up, no report).

Flights that crash end early and count only their flown seconds. The machine is shared, so
the single-core closed loop of :mod:`benchmarks.closed_loop` (the paper's line, calm air)
is measured in this process right before and right after the campaign, and the campaign's
figures are also given as a fraction of ``workers x`` that single-core figure: on a loaded
machine the absolute numbers drop, that fraction much less. The target of issue 3 is 1000.

After the campaign, when RotorPy is installed (``pip install -e ".[bench]"``), RotorPy's
batched simulator (``simulate_batch``, PyTorch on the CPU with one intra-op thread per
worker) flies 100 quadrotors under its batched SE3 controller at 500 Hz on the equivalent
task (:mod:`benchmarks.rotorpy_peer`) in this process, and the measured ratio of the
campaign's overall rate to RotorPy's batched rate is printed
(``rotorpy_batch_vehicle_seconds_per_wall_second``, ``ratio_to_rotorpy_same_run``).
Without RotorPy it says so and prints no ratio.

Usage: ``python -m benchmarks.campaign [--seeds N] [--workers K] [--json]``; the last line
of output is a JSON object with the numbers and the machine (``--json``: only that line).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import tempfile
import time
from importlib import metadata
from pathlib import Path
from typing import Any

if __package__ in (None, ""):  # run as `python benchmarks/X.py`: make the repo root importable
    sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import numpy as np

from benchmarks.machine import machine_description
from benchmarks.rotorpy_peer import (
    BATCH_DRONES,
    BATCH_SIM_S,
    BATCH_TASK,
    fly_batch,
    rotorpy_missing,
)
from missions.compile import compile_mission
from missions.scenarios import load_scenario
from missions.schema import LineMission, load_mission
from server.campaign.backends import default_workers, start_forkserver
from server.campaign.runner import run_campaign
from server.campaign.spec import CampaignSpec, Variant
from sim.annular.params import white

TARGET = 1000.0


def sixty_second_line() -> LineMission:
    """missions/line.json with its three hovers stretched so the reference lasts 60 s."""
    base = load_mission("missions/line.json")
    assert isinstance(base, LineMission)
    t0 = len(compile_mission(base, white().envelope)) / 500.0
    m = base.model_copy(update={"name": "line-60s", "hover_s": base.hover_s + (60.0 - t0) / 3})
    return m


def single_core_rtf(repeats: int = 3) -> float:
    """Median real-time factor of :mod:`benchmarks.closed_loop`'s flight, in this process."""
    from sim.annular.simulate import FlightOptions, simulate

    p = white()
    ref = compile_mission(load_mission("missions/line.json"), p.envelope)
    simulate(p, ref, FlightOptions(), np.random.default_rng(0))  # JIT cache load
    rtfs = []
    for i in range(repeats):
        r = simulate(p, ref, FlightOptions(timer=time.perf_counter), np.random.default_rng(i + 1))
        rtfs.append(r.sim_time_s / r.wall_time_s)
    return statistics.median(rtfs)


def rotorpy_batch_figures(
    workers: int, drones: int = BATCH_DRONES, sim_s: float = BATCH_SIM_S
) -> dict[str, Any]:
    """RotorPy's batched rate in this process (``drones`` drones for ``sim_s`` simulated
    seconds, ``workers`` torch threads), or why there is none."""
    missing = rotorpy_missing(batched=True)
    if missing is not None:
        return {"rotorpy_batch_vehicle_seconds_per_wall_second": None, "rotorpy": missing}
    r = fly_batch(BATCH_TASK, drones, threads=workers, sim_s=sim_s)
    return {
        "rotorpy_batch_vehicle_seconds_per_wall_second": r.vehicle_seconds_per_wall_second,
        "rotorpy": (
            f"measured in this run: rotorpy.simulate_batch, {r.vehicles} hummingbirds, "
            f"BatchedSE3Control, 500 Hz, rk4, {workers} torch threads, {r.sim_s:.1f} s "
            f"simulated in {r.wall_s:.1f} s (max position error {r.max_position_error_m:.2f} m)"
        ),
        "rotorpy_batch_drones": r.vehicles,
        "rotorpy_batch_sim_s": r.sim_s,
        "rotorpy_batch_wall_s": r.wall_s,
        "rotorpy_version": metadata.version("rotorpy"),
    }


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=200)
    ap.add_argument("--workers", type=int, default=default_workers())
    ap.add_argument("--json", action="store_true", help="print only the JSON line")
    ap.add_argument("--rotorpy-drones", type=int, default=BATCH_DRONES, help="RotorPy batch size")
    ap.add_argument(
        "--rotorpy-seconds", type=float, default=BATCH_SIM_S, help="RotorPy batch, simulated s"
    )
    args = ap.parse_args()
    load_before = os.getloadavg()
    rtf_before = single_core_rtf()
    marks: list[float] = []
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()  # cold start: the workers' forkserver is not running yet
        start_forkserver()
        mission = sixty_second_line()
        ref_s = len(compile_mission(mission, white().envelope)) / 500.0
        spec = CampaignSpec(
            mission=mission.model_dump(mode="json"),
            mission_file="benchmarks/campaign.py (line-60s)",
            wind=load_scenario("moderate").model_dump(mode="json"),
            variants=(Variant("white"),),
            seeds=tuple(range(args.seeds)),
            software_version="benchmark",
        )
        s = run_campaign(
            spec,
            Path(tmp),
            backend="local",
            workers=args.workers,
            on_row=lambda d, n: marks.append(time.perf_counter()),
            started_at=t0,
        )
        wall = time.perf_counter() - t0
        rows = [json.loads(ln) for ln in (Path(tmp) / "runs.jsonl").read_text().splitlines()]
    rtf_after = single_core_rtf()
    load_after = os.getloadavg()
    peer = rotorpy_batch_figures(args.workers, args.rotorpy_drones, args.rotorpy_seconds)
    rp = peer["rotorpy_batch_vehicle_seconds_per_wall_second"]
    rtf = 0.5 * (rtf_before + rtf_after)
    sim_s = sum(r["flight_time_s"] for r in rows)
    first = marks[1] - t0 if len(marks) > 1 else wall
    flights_wall = marks[-1] - t0
    steady = (sim_s - rows[0]["flight_time_s"]) / (marks[-1] - marks[1]) if len(marks) > 2 else 0
    per_flight = sum(r["wall_s"] for r in rows) / len(rows)
    overall = sim_s / wall
    flights = sim_s / flights_wall
    ideal = args.workers * rtf

    def say(line: str) -> None:
        if not args.json:
            print(line)

    say(f"machine: {machine_description()}")
    say(
        f"load average {load_before[0]:.2f} before, {load_after[0]:.2f} after; single-core "
        f"closed loop {rtf_before:.0f}x before, {rtf_after:.0f}x after "
        f"(x {args.workers} workers = {ideal:.0f})"
    )
    say(
        f"{len(rows)} flights of {ref_s:.1f} s reference, {s['crashes']} crashed "
        f"(mean flown {sim_s / len(rows):.1f} s)"
    )
    say(f"simulated {sim_s:.0f} vehicle-seconds in {wall:.1f} s wall ({args.workers} workers)")
    say(
        f"overall {overall:.0f} vehicle-s per wall-s ({overall / ideal:.0%} of {ideal:.0f}): "
        f"start-up {s['startup_s']:.2f} s to the 1st flight ({first:.1f} s to the 1st row), "
        f"report {wall - flights_wall:.1f} s ({s['report_wall_s']:.2f} s after the result)"
    )
    say(f"flights {flights:.0f} vehicle-s per wall-s ({flights / ideal:.0%})")
    say(
        f"steady state {steady:.0f} vehicle-s per wall-s ({steady / ideal:.0%}); "
        f"one flight {per_flight:.3f} s in a worker"
    )
    say(f"overall / target {TARGET:.0f}: {overall / TARGET:.2f}")
    say(f"RotorPy: {peer['rotorpy']}")
    if rp:
        say(
            f"ratio to RotorPy's batched mode, same run: {overall / rp:.0f} "
            f"(twin overall {overall:.0f} / RotorPy batch {rp:.1f} vehicle-s per wall-s)"
        )
    print(
        json.dumps(
            {
                "flights": len(rows),
                "reference_s": ref_s,
                "crashed": s["crashes"],
                "vehicle_seconds": sim_s,
                "wall_s": wall,
                "workers": args.workers,
                "vehicle_seconds_per_wall_second": overall,
                "flights_vehicle_seconds_per_wall_second": flights,
                "steady_vehicle_seconds_per_wall_second": steady,
                "startup_to_first_row_s": first,
                "startup_s": s["startup_s"],
                "report_after_result_s": s["report_wall_s"],
                "report_s": wall - flights_wall,
                "mean_flight_wall_s_in_worker": per_flight,
                "single_core_rtf_before": rtf_before,
                "single_core_rtf_after": rtf_after,
                "fraction_of_workers_x_single_core": overall / ideal,
                "steady_fraction_of_workers_x_single_core": steady / ideal,
                "load_average_before": load_before[0],
                "load_average_after": load_after[0],
                "ratio_to_target": overall / TARGET,
                **peer,
                "ratio_to_rotorpy_same_run": overall / rp if rp else None,
                "machine": machine_description(),
            }
        )
    )


if __name__ == "__main__":
    main()
