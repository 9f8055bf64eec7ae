"""``twin margins``: gain and phase margins of each loop of the annular-wing controller.

The loops are linearised in still-air hover (:mod:`sim.annular.margins`); the numbers are
the same for ``--controller twin`` and ``paper`` (the twin's additions are bounds that are
inactive for small signals, docs/controller.md).
"""

from __future__ import annotations

import argparse
import math
from typing import Any

from server.cli.output import bad_input, finish, human_console

MIN_GAIN_MARGIN_DB = 6.0
MIN_PHASE_MARGIN_DEG = 45.0


def _num(x: float) -> float | None:
    return None if not math.isfinite(x) else round(float(x), 3)


def register(sub: Any) -> argparse.ArgumentParser:
    """Add ``margins`` to the ``twin`` sub-parsers; its parser."""
    mg = sub.add_parser("margins", help="gain and phase margins of each control loop")
    mg.add_argument("--airframe", default="white", help="white | blue")
    mg.add_argument("--json", action="store_true", help="print JSON")
    return mg


def command(args: argparse.Namespace) -> int:
    """Check the airframe (one line and exit 2 if bad), print the margins."""
    from sim.flight import AirframeError

    try:
        out = run_margins(args.airframe, quiet=args.json)
    except (AirframeError, ValueError) as e:
        bad_input(str(e))
    return finish(out, args.json)


def run_margins(airframe: str, quiet: bool) -> dict[str, Any]:
    """Margins of every loop (JSON-ready; None where a margin is infinite)."""
    from rich.table import Table

    from sim import airframes
    from sim.annular.margins import all_margins
    from sim.annular.params import DEFAULT_GAINS

    af = airframes.get_airframe(airframe)
    p = af.params
    if "margins" not in af.analyses:
        raise ValueError(
            f"field 'airframe': value {airframe!r} has no linearised loop model yet "
            "(margins are for the annular wing: white, blue)"
        )
    loops: dict[str, Any] = {}
    ok = True
    for name, m in all_margins(p, DEFAULT_GAINS).items():
        gm = min(m.gain_margin_dB, m.gain_reduction_margin_dB)
        passed = gm >= MIN_GAIN_MARGIN_DB and m.phase_margin_deg >= MIN_PHASE_MARGIN_DEG
        ok = ok and passed
        loops[name] = {
            "gain_margin_dB": _num(m.gain_margin_dB),
            "gain_reduction_margin_dB": _num(m.gain_reduction_margin_dB),
            "phase_margin_deg": _num(m.phase_margin_deg),
            "crossover_radps": _num(m.crossover_radps),
            "meets_6dB_45deg": passed,
        }
    out = {"airframe": airframe, "operating_point": "hover, still air", "loops": loops,
           "all_meet_6dB_45deg": ok}  # fmt: skip
    if not quiet:
        t = Table(title=f"loop margins, {airframe}, linearised in hover")
        for col in ("loop", "gain margin dB", "gain reduction dB", "phase margin deg",
                    "crossover rad/s", ">= 6 dB, 45 deg"):  # fmt: skip
            t.add_column(col)
        for name, d in loops.items():
            t.add_row(name, *(("inf" if d[k] is None else f"{d[k]:.1f}") for k in (
                "gain_margin_dB", "gain_reduction_margin_dB", "phase_margin_deg",
                "crossover_radps")), "yes" if d["meets_6dB_45deg"] else "NO")  # fmt: skip
        human_console(quiet).print(t)
    return out
