"""A farm flown live by a real ``twin serve``: wall time and the fleet report (issue 22 item 4).

Starts ``twin serve`` on 127.0.0.1 (a subprocess, a fresh data directory, its console on),
starts ``POST /api/v1/farms {"example": E, "speed_factor": K}`` (default: the 3-vehicle,
6-turbine ``farm_inspection.json`` at the largest speed factor a live flight may run, 10x),
polls ``GET /api/v1/farms/{id}`` every 2 s until the farm has ended, and prints one JSON
line: ``wall_s`` (POST to end), the farm's ``plan_wall_s`` and ``fly_wall_s``, the report's
crashes, minimum flown separation, minimum clearance, coverage per turbine (blade and
tower), energy per vehicle, farm time against one vehicle, the largest drift of a sortie
from the fleet clock, the loop's skipped steps (all, the fleet clock's, per sortie) and lag
(``GET /api/v1/sim``), the machine and its load average before and after.

Usage: ``python -m benchmarks.farm_live [--example farm_inspection.json] [--speed 10]
[--airframe white] [--wind calm] [--seed 0]``.
"""

from __future__ import annotations

import argparse
import json
import os
import socket
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

if __package__ in (None, ""):  # run as `python benchmarks/X.py`: make the repo root importable
    sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import httpx

from benchmarks.machine import machine_description
from benchmarks.serve_process import twin_serve

REPO = Path(__file__).resolve().parents[1]
POLL_S = 2.0


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def run(example: str, speed: float, airframe: str, wind: str, seed: int) -> dict[str, Any]:
    port = _free_port()
    api = f"http://127.0.0.1:{port}/api/v1"
    load0 = os.getloadavg()
    with tempfile.TemporaryDirectory() as tmp:
        env = {k: v for k, v in os.environ.items() if not k.startswith("TWIN_")}
        env["TWIN_VIEWER_PORT"] = str(_free_port())  # the console on, as `twin serve` runs
        with twin_serve(port, Path(tmp) / "data", env, ready_timeout_s=300):
            body = {"example": example, "speed_factor": speed, "airframe": airframe,
                    "wind_scenario": wind, "seed": seed}  # fmt: skip
            t0 = time.perf_counter()
            r = httpx.post(f"{api}/farms", json=body, timeout=30)
            r.raise_for_status()
            fid = r.json()["id"]
            last = ""
            while True:
                st = httpx.get(f"{api}/farms/{fid}", timeout=10).json()
                line = f"{st['state']} t={st['fleet_t_s']:.0f} s " + ", ".join(
                    f"{v['name']} {v['sortie']}/{v['n_sorties']} {v['state']}"
                    for v in st["vehicles"]
                )
                if line != last:
                    print(f"[{time.perf_counter() - t0:6.0f} s] {line}", file=sys.stderr)
                    last = line
                if st["state"] not in ("planning", "flying", "paused", "reporting"):
                    break
                time.sleep(POLL_S)
            wall_s = time.perf_counter() - t0
            sim = httpx.get(f"{api}/sim", timeout=10).json()
    rep = st.get("report") or {}
    return {
        "example": example,
        "speed_factor": speed,
        "airframe": airframe,
        "wind": wind,
        "seed": seed,
        "state": st["state"],
        "error": st.get("error"),
        "wall_s": wall_s,
        "plan_wall_s": st.get("plan_wall_s"),
        "fly_wall_s": st.get("fly_wall_s"),
        "n_sorties": rep.get("n_sorties"),
        "crashes": rep.get("crashes"),
        "min_separation_flown_m": rep.get("min_separation_flown_m"),
        "reference_min_separation_m": rep.get("reference_min_separation_m"),
        "min_clearance_m": rep.get("min_clearance_m"),
        "coverage_metric": rep.get("coverage_metric"),
        "coverage_per_turbine": {
            t["name"]: {"blade": t["coverage_fraction"], "tower": t["coverage_tower_fraction"]}
            for t in rep.get("turbines", [])
        },
        "energy_Wh_per_vehicle": {v["name"]: v["energy_Wh"] for v in rep.get("vehicles", [])},
        "max_sortie_energy_Wh": max(
            (v["max_sortie_energy_Wh"] for v in rep.get("vehicles", [])), default=None
        ),
        "farm_time_s": rep.get("farm_time_s"),
        "planned_farm_time_s": rep.get("planned_farm_time_s"),
        "single_vehicle_time_s": rep.get("single_vehicle_time_s"),
        "speed_up_vs_single_vehicle": rep.get("speed_up_vs_single_vehicle"),
        "requirement_met": rep.get("requirement_met"),
        "requirements": rep.get("requirements"),
        "lockstep_drift_max_s": rep.get("lockstep_drift_max_s"),
        "loop_skipped_steps": sim.get("skipped_steps"),
        "skipped_steps_fleet_clock": (sim.get("runs") or {}).get(fid, {}).get("skipped_steps"),
        "skipped_steps_by_sortie": {
            k: v["skipped_steps"]
            for k, v in (sim.get("runs") or {}).items()
            if k != fid and v.get("skipped_steps")
        },
        "loop_lag_p99_ms": sim.get("lag_p99_ms"),
        "loop_late_ticks": sim.get("late_ticks"),
        "load_avg_before": load0,
        "load_avg_after": os.getloadavg(),
        "machine": machine_description(),
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--example", default="farm_inspection.json")
    ap.add_argument("--speed", type=float, default=10.0, help="speed factor (0.1 .. 10)")
    ap.add_argument("--airframe", default="white")
    ap.add_argument("--wind", default="calm")
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args(argv)
    print(json.dumps(run(a.example, a.speed, a.airframe, a.wind, a.seed)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
