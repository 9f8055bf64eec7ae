"""Fingerprints of a fixed set of flights, to show that a change to the kernels left every
recorded number as it was (docs/performance.md, "Reference counting and division checks").

Flies seven flights (both annular airframes and the delta wing; calm air, Dryden and the
paper's outdoor scenario; truth and the EKF in the loop) and prints, per flight, the
SHA-256 of every recorded column (name and bytes, in name order) and the row count. Run it
on two trees with the same environment and compare the lines:

    python scripts/recording_fingerprints.py            # from the repository root
    (cd OTHER_TREE && PYTHONPATH=. python scripts/recording_fingerprints.py)

Takes about a minute on a warm kernel cache (the delta's plans are memoized).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import sys

if __package__ in (None, ""):  # run as `python scripts/X.py`: make the repo root importable
    sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import numpy as np

from missions.scenarios import load_scenario
from missions.schema import load_mission
from sim.flight import fly

FLIGHTS: tuple[tuple[str, str, str | None, int, str], ...] = (
    ("missions/line.json", "white", None, 0, "truth"),
    ("missions/line.json", "white", "moderate", 3, "truth"),
    ("missions/line.json", "white", "paper-outdoor", 5, "truth"),
    ("missions/line.json", "white", "moderate", 7, "ekf"),
    ("missions/circle.json", "blue", "light", 2, "truth"),
    ("missions/line.json", "delta", "paper-outdoor", 1, "truth"),
    ("missions/line.json", "delta", "moderate", 4, "truth"),
)
"""(mission, airframe, wind scenario or None, seed, estimator) of each fingerprinted flight."""


def fingerprint(columns: dict[str, np.ndarray]) -> str:
    """SHA-256 (hex) over every column's name and bytes, in name order."""
    h = hashlib.sha256()
    for name in sorted(columns):
        h.update(name.encode())
        h.update(np.ascontiguousarray(columns[name]).tobytes())
    return h.hexdigest()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true", help="one JSON line instead of a table")
    args = ap.parse_args()
    out = []
    for mission, airframe, wind, seed, estimator in FLIGHTS:
        f = fly(
            load_mission(mission),
            airframe,
            seed=seed,
            wind=load_scenario(wind) if wind else None,
            estimator=estimator,
        )
        name = f"{airframe} {os.path.basename(mission)} {wind or 'calm'} seed {seed} {estimator}"
        n_rows = len(f.result.columns["t_s"])
        digest = fingerprint(f.result.columns)
        out.append({"flight": name, "rows": n_rows, "sha256": digest})
        if not args.json:
            print(f"{digest[:16]}  {n_rows:6d} rows  {name}", flush=True)
    if args.json:
        print(json.dumps(out))


if __name__ == "__main__":
    main()
