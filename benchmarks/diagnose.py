"""Time ``diagnose`` on a 10-minute, 100 Hz twin recording (issue 7: <= 30 s).

Flies the circle mission with enough laps for ~10 minutes (white airframe, sensor noise,
a concealed rotor H-force error), then times the whole diagnosis (locate, selection,
bootstrap intervals) excluding the flight. ``python -m benchmarks.diagnose``.
"""

from __future__ import annotations

import json
import os
import sys
import time

if __package__ in (None, ""):  # run as `python benchmarks/X.py`: make the repo root importable
    sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from missions.schema import load_mission
from sim.diagnosis.diagnose import diagnose
from sim.diagnosis.models import AnnularNominal
from sim.effects.fly import fly_spec
from sim.effects.override import builtin, parse_airframe


def main() -> None:
    m = load_mission("missions/circle.json").model_copy(update={"laps": 95})
    spec = parse_airframe({"format": "twin-airframe", "version": 1, "base": "white",
                           "effects": {"rotor_h_force": {"delta": 0.2}}})  # fmt: skip
    t0 = time.perf_counter()
    f = fly_spec(m, spec, seed=1)
    t1 = time.perf_counter()
    diagnose(f.recording, AnnularNominal(builtin("white")))  # warm-up (numba cache load)
    t2 = time.perf_counter()
    D = diagnose(f.recording, AnnularNominal(builtin("white")))
    t3 = time.perf_counter()
    out = {
        "recording_s": float(f.recording.t_s[-1]),
        "samples": f.recording.n_samples,
        "fly_wall_s": t1 - t0,
        "diagnose_first_call_s": t2 - t1,
        "diagnose_wall_s": t3 - t2,
        "top_finding": D.result["findings"][0]["effect"] if D.result["findings"] else None,
    }
    dt, dt1 = out["diagnose_wall_s"], out["diagnose_first_call_s"]
    print(f"{out['recording_s']:.0f} s recording ({out['samples']} rows): diagnosed in "
          f"{dt:.1f} s (first call {dt1:.1f} s)")  # fmt: skip
    print(json.dumps(out))


if __name__ == "__main__":
    main()
