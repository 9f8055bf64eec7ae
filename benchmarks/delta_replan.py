"""Time of a delta-wing land-now re-plan from hover (:mod:`sim.delta.replan`).

Plans the thesis hover climb (4 -> 8 m over [10, 40] s, not timed), flies it to
``--at-s`` (default 20 s, mid-climb), then times :meth:`DeltaSession.replace_reference_from_now`
with the land-now reference of :func:`server.service.land_now.land_now_reference` (the
hover-flatness rows of the stop, hold and landing: one hover trim, one hover design, and
the flatness of the samples; no manoeuvre design). The first call is reported apart (it
includes the one-time solve of the hover trim); the others are repeats on fresh sessions.
It then flies the landing and prints the horizontal landing error from the stop point.

Usage: ``python -m benchmarks.delta_replan [--at-s T] [--repeats N]`` (run from the
repository root). The last line is a JSON object.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path

import numpy as np

from missions.schema import LineMission, load_any_mission
from server.service.land_now import land_now_reference
from sim.airframes import get_airframe
from sim.annular.simulate import FlightOptions

REPO = Path(__file__).resolve().parents[1]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--at-s", type=float, default=20.0)
    ap.add_argument("--repeats", type=int, default=3)
    a = ap.parse_args()
    af = get_airframe("delta")
    m = load_any_mission(REPO / "missions" / "thesis" / "climb_4_to_8m.json")
    line = LineMission()
    plan = af.plan(m, None, padding_s=30.0)
    times: list[float] = []
    out: dict[str, float] = {}
    for i in range(a.repeats + 1):
        s = af.session(plan, af.flight_options(FlightOptions()), np.random.default_rng(0))
        s.step(round(a.at_s / s.dt_s))
        k_s = s.replan_step("land now")
        p0, v0, a0, psi, _ph = s.reference_sample(k_s)
        t0 = time.perf_counter()
        ref = land_now_reference(
            p0, v0, a0, psi, rest_height_m=af.envelope.rest_height_m,
            descent_rate_mps=line.descent_rate_mps, max_accel_mps2=line.max_accel_mps2,
            jerk_pulse_s=line.jerk_pulse_s, rate_hz=1.0 / s.dt_s,
        )  # fmt: skip
        s.replace_reference_from_now(ref, k_s)
        times.append(time.perf_counter() - t0)
        if i == 0:
            s.step(k_s - s.k + len(ref))
            row = s.latest()
            stop = ref.p_W_m[-1]
            out = {
                "samples": float(len(ref)),
                "landing_error_m": float(
                    np.hypot(row["p_W_m_x"] - stop[0], row["p_W_m_y"] - stop[1])
                ),
                "end_height_m": row["p_W_m_z"],
                "crashed": float(s.crashed),
                "landed_at_s": s.t_s,
            }
    med = statistics.median(times[1:])
    n = out["samples"]
    print(f"first re-plan {times[0] * 1e3:.0f} ms, repeats {med * 1e3:.0f} ms, {n:.0f} samples")
    print(json.dumps({"replan_first_s": times[0], "replan_median_s": med, **out}))


if __name__ == "__main__":
    main()
