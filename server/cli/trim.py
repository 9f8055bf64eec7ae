"""``twin trim --airframe A [--speed V | --hover]``: steady hover / level flight of the plant
model and its electrical power (the annular wing against Table 1 of seed 000, the delta wing
against the trim values printed in seed 001 Sec. 4.1)."""

from __future__ import annotations

import argparse
from typing import Any

from server.cli.options import checked_airframe
from server.cli.output import bad_input, finish, human_console

MAX_SPEED_MPS = 40.0
"""Largest level-flight speed ``twin trim`` accepts, m/s."""


def register(sub: Any) -> argparse.ArgumentParser:
    """Add ``trim`` to the ``twin`` sub-parsers; its parser."""
    t = sub.add_parser("trim", help="steady flight of the plant and its electrical power")
    t.add_argument("--airframe", default="white")
    g = t.add_mutually_exclusive_group()
    g.add_argument("--hover", action="store_true")
    g.add_argument("--speed", type=float, default=10.0, help="level-flight speed, m/s")
    t.add_argument("--json", action="store_true")
    return t


def command(args: argparse.Namespace) -> int:
    """Check the input (one line and exit 2 if bad), trim, print the result."""
    checked_airframe(args.airframe)
    if args.speed is not None and not (0.0 <= args.speed <= MAX_SPEED_MPS):
        bad_input(f"field 'speed': value {args.speed} must be within [0, {MAX_SPEED_MPS:g}] m/s")
    try:
        out = run_trim(args.airframe, 0.0 if args.hover else args.speed, quiet=args.json)
    except ValueError as e:  # e.g. below the delta wing's stall speed
        bad_input(str(e))
    return finish(out, args.json)


def run_trim(airframe: str, speed_mps: float, quiet: bool) -> dict[str, Any]:
    """Trim ``airframe`` at ``speed_mps`` (0: hover) through its
    :meth:`sim.airframes.Airframe.trim_report`, print its summary (and explanation); the
    numbers."""
    from sim.airframes import get_airframe

    out = get_airframe(airframe).trim_report(speed_mps)
    con = human_console(quiet)
    con.print(str(out["summary"]))
    if out.get("explanation"):
        con.print(str(out["explanation"]))
    return out
