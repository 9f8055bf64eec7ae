"""``twin airframe-from-log LOG.ulg|LOG.bin [--out FILE] [--mass-kg M] [--arm-m L]``.

Imports the log (:mod:`sim.importers`), builds a ``kind: multirotor`` airframe file from what
the log knows (:mod:`sim.importers.airframe_from_log`: rotor geometry from its parameters,
thrust map calibrated on its hover) with the quantities it cannot know marked ESTIMATE in
YAML comments, and writes it (default ``<log stem>.airframe.yaml`` next to the log's name in
the current directory). The file is what ``twin diagnose LOG --airframe FILE`` reads.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from server.cli.output import bad_input, finish, human_console


def register(sub: Any) -> argparse.ArgumentParser:
    """Add ``airframe-from-log`` to the ``twin`` sub-parsers; its parser."""
    af = sub.add_parser("airframe-from-log", help="write a kind: multirotor airframe file from "
                        "a PX4 .ulg or ArduPilot .bin log")  # fmt: skip
    af.add_argument("log", help=".ulg | .bin")
    af.add_argument("--out", default=None, help="airframe file (default <log stem>.airframe.yaml)")
    af.add_argument("--mass-kg", type=float, default=None, help="vehicle mass (default 1.5 kg, "
                    "an estimate; the thrust map scales with it)")  # fmt: skip
    af.add_argument("--arm-m", type=float, default=None, help="arm length for frame-table "
                    "geometry (default 0.225 m, an estimate)")  # fmt: skip
    af.add_argument("--json", action="store_true", help="last stdout line is the JSON result")
    return af


def command(args: argparse.Namespace) -> int:
    """Check the input (one line and exit 2 if bad), write the airframe file."""
    from sim.recording import RecordingFormatError

    if not Path(args.log).exists():
        bad_input(f"field 'log': value {args.log!r} does not exist")
    try:
        out = run_airframe_from_log(Path(args.log), Path(args.out) if args.out else None,
                                    args.mass_kg, args.arm_m, quiet=args.json)  # fmt: skip
    except (RecordingFormatError, ValueError) as e:
        bad_input(str(e).splitlines()[0])
    return finish(out, args.json)


def run_airframe_from_log(
    log: Path, out: Path | None, mass_kg: float | None, arm_m: float | None, quiet: bool
) -> dict[str, Any]:
    """Write the airframe file; returns ``{"airframe_file", "rotors", "k_N", "notes"}``.
    Raises ValueError subclasses (one line naming the field) on bad input."""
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
    console = human_console(quiet)
    console.print(f"[bold]{path}[/]: {len(d['rotors'])} outputs, thrust k_N = "
                  f"{d['thrust']['k_N']:.4g} N per unit command^2")  # fmt: skip
    for line in notes:
        console.print("  " + line)
    console.print(f"  next: twin diagnose {log} --airframe {path}")
    return {"airframe_file": str(path), "rotors": len(d["rotors"]), "k_N": d["thrust"]["k_N"],
            "notes": notes}  # fmt: skip
