"""The delta wing's turbine inspection in turbine-kaimal, flown up to a time cap (issue 20).

Measurement, not a test: ``twin campaign`` flies the whole inspection (2900 s of flight per
seed on the loaded machine is about an hour); this flies the same flights (the campaign's
plan, wind and seeds) only up to ``--until-s`` and prints per seed: crashed or not, the
crash time, reason and the plan's activity at that time, the smallest distance to the
structure flown so far and the largest position error.

    nice -n 10 .venv/bin/python benchmarks/delta_turbine_kaimal.py --seeds 0 1 2 --until-s 260
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from missions.errors import MissionError
from missions.scenarios.schema import load_scenario
from missions.schema import load_mission
from sim import airframes
from sim.annular.simulate import FlightOptions
from sim.flight import prepare
from sim.sensors.scenario import suite_from_scenario
from sim.wind.flight_wind import flight_wind

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mission", default=str(ROOT / "missions" / "turbine_inspection.json"))
    ap.add_argument("--wind", default="turbine-kaimal")
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    ap.add_argument("--until-s", type=float, default=260.0)
    a = ap.parse_args()
    try:
        mission = load_mission(a.mission)
        wind = load_scenario(a.wind)
    except MissionError as e:
        sys.exit(f"delta_turbine_kaimal: {e}")
    af = airframes.get_airframe("delta")
    prep = prepare(mission, "delta", wind)
    plan = prep.plan
    assert plan is not None and plan.inspection is not None
    insp = plan.inspection
    acts = insp.activities
    for seed in a.seeds:
        wind_input, _info = flight_wind(
            wind, plan.reference, plan.altitude_m, af.params, af.physics_rate_hz, seed
        )
        opts = af.flight_options(FlightOptions(wind=wind_input, sensors=suite_from_scenario(wind)))
        s = af.session(plan, opts, np.random.default_rng(seed))
        while not s.done and s.t_s < a.until_s:
            s.step(500)
        res = s.result()
        c = res.columns
        p = np.stack([c[f"p_W_m_{k}"] for k in "xyz"], axis=1)
        pr = np.stack([c[f"p_ref_W_m_{k}"] for k in "xyz"], axis=1)
        t_end = float(c["t_s"][-1])
        where = next((f"{x.kind}: {x.label}" for x in acts if x.t0_s <= t_end <= x.t1_s), "?")
        print(json.dumps({
            "seed": seed,
            "crashed": bool(res.crashed),
            "crash_reason": res.crash_reason,
            "t_end_s": round(t_end, 2),
            "activity_at_end": where,
            "min_clearance_m": round(float(insp.clearance.by_part(p).min()), 2),
            "max_position_error_m": round(float(np.linalg.norm(p - pr, axis=1).max()), 2),
        }), flush=True)


if __name__ == "__main__":
    main()
