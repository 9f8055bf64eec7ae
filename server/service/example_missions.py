"""The example missions shipped inside the ``missions`` package (package data).

The paper's line (``missions/line.json``) is the server's default mission when none is
configured; the console lists every example beside the uploaded missions from the first
start: the paper's line and circle, the turbine inspection, the waypoint example, the
thesis scenarios of the delta wing (``missions/thesis/*.json``) and the two farms flown by a
live fleet (``farm_inspection.json``: 3 vehicles x 6 turbines; ``farm_inspection_fast.json``:
2 x 2, tower only; :mod:`server.service.farm_runs`). Files are found next to
the installed ``missions`` package, so the same list works from a work tree, a wheel and
the Docker image, whatever the working directory.
"""

from __future__ import annotations

from pathlib import Path

import missions

ROOT = Path(missions.__file__).resolve().parent
DEFAULT_FILE = "line.json"
TOP_LEVEL = ("line.json", "circle.json", "turbine_inspection.json", "waypoints_example.json")
FARMS = ("farm_inspection.json", "farm_inspection_fast.json")


def example_files() -> list[str]:
    """Example files, relative to the ``missions`` package (``line.json``, ...,
    ``thesis/climb_4_to_8m.json``, ..., ``farm_inspection.json``), in display order."""
    thesis = sorted(p.relative_to(ROOT).as_posix() for p in (ROOT / "thesis").glob("*.json"))
    return [f for f in (*TOP_LEVEL, *thesis, *FARMS) if (ROOT / f).is_file()]


def example_path(file: str) -> Path | None:
    """Path of example ``file`` (one of :func:`example_files`), ``None`` for any other name
    (so a caller's string never names a file outside the list)."""
    return ROOT / file if file in example_files() else None


def default_mission_path() -> Path:
    """The paper's line, the default mission of a server started without ``--mission``."""
    return ROOT / DEFAULT_FILE
