"""``twin airframe-from-log LOG.ulg|LOG.bin [--out FILE] [--mass-kg M] [--arm-m L]``.

Imports the log (:mod:`sim.importers`), builds a ``kind: multirotor`` airframe file from what
the log knows (:mod:`sim.importers.airframe_from_log`: rotor geometry from its parameters,
thrust map calibrated on its hover) with the quantities it cannot know marked ESTIMATE in
YAML comments, and writes it (default ``<log stem>.airframe.yaml`` next to the log's name in
the current directory). The file is what ``twin diagnose LOG --airframe FILE`` reads.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any


def run_airframe_from_log(
    log: Path, out: Path | None, mass_kg: float | None, arm_m: float | None, quiet: bool
) -> dict[str, Any]:
    """Write the airframe file; returns ``{"airframe_file", "rotors", "k_N", "notes"}``.
    Raises ValueError subclasses (one line naming the field) on bad input."""
    from rich.console import Console

    from sim.diagnosis.models import load_model
    from sim.importers import load_any
    from sim.importers.airframe_from_log import airframe_from_recording, airframe_yaml

    if mass_kg is not None and not mass_kg > 0:
        raise ValueError(f"field 'mass-kg': value {mass_kg!r} must be > 0")
    if arm_m is not None and not arm_m > 0:
        raise ValueError(f"field 'arm-m': value {arm_m!r} must be > 0")
    if log.suffix.lower() not in (".ulg", ".bin", ".log", ".tlog"):
        raise ValueError(f"field 'log': value {str(log)!r} is not a PX4 .ulg or ArduPilot .bin log")
    rec = load_any(log)
    d, notes = airframe_from_recording(rec, mass_kg, arm_m)
    path = out or Path(f"{log.stem}.airframe.yaml")
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(airframe_yaml(d, notes, log.name))
    load_model(str(path))  # the file parses as the diagnosis will read it
    console = Console(stderr=quiet)
    console.print(f"[bold]{path}[/]: {len(d['rotors'])} outputs, thrust k_N = "
                  f"{d['thrust']['k_N']:.4g} N per unit command^2")  # fmt: skip
    for line in notes:
        console.print("  " + line)
    console.print(f"  next: twin diagnose {log} --airframe {path}")
    return {"airframe_file": str(path), "rotors": len(d["rotors"]), "k_N": d["thrust"]["k_N"],
            "notes": notes}  # fmt: skip
