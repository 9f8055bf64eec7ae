"""``twin margins``: gain and phase margins of each control loop of an airframe.

Through :meth:`sim.airframes.base.Airframe.loop_margins`: the annular wing's cascade
linearised in still-air hover (:mod:`sim.annular.margins`), the delta wing's four
decoupled PIDs in hover and cruise (:mod:`sim.delta.margins`).
"""

from __future__ import annotations

import argparse
import math
from typing import TYPE_CHECKING, Any

from server.cli.output import bad_input, finish, human_console

if TYPE_CHECKING:  # the CLI package imports no numerics until a command runs
    from sim.loop_margins import LoopMargins

MIN_GAIN_MARGIN_DB = 6.0
MIN_PHASE_MARGIN_DEG = 45.0


def _num(x: float) -> float | None:
    return None if not math.isfinite(x) else round(float(x), 3)


def register(sub: Any) -> argparse.ArgumentParser:
    """Add ``margins`` to the ``twin`` sub-parsers; its parser."""
    mg = sub.add_parser("margins", help="gain and phase margins of each control loop")
    mg.add_argument("--airframe", default="white", help="white | blue | delta")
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


def _row(m: LoopMargins) -> dict[str, Any]:
    gm = min(m.gain_margin_dB, m.gain_reduction_margin_dB)
    return {
        "gain_margin_dB": _num(m.gain_margin_dB),
        "gain_reduction_margin_dB": _num(m.gain_reduction_margin_dB),
        "phase_margin_deg": _num(m.phase_margin_deg),
        "crossover_radps": _num(m.crossover_radps),
        "meets_6dB_45deg": bool(
            gm >= MIN_GAIN_MARGIN_DB and m.phase_margin_deg >= MIN_PHASE_MARGIN_DEG
        ),
    }


def run_margins(airframe: str, quiet: bool) -> dict[str, Any]:
    """Margins of every loop at every operating point the airframe linearises
    (JSON-ready; None where a margin is infinite). ``operating_point`` and ``loops`` are
    the first operating point's; ``operating_points`` lists all of them."""
    from rich.table import Table

    from sim import airframes

    af = airframes.get_airframe(airframe)
    if "margins" not in af.analyses:
        raise ValueError(
            f"field 'airframe': value {airframe!r} has no linearised loop model yet"
        )
    points: list[dict[str, Any]] = []
    for op in af.loop_margins():
        loops = {name: _row(m) for name, m in op.loops.items()}
        d: dict[str, Any] = {
            "operating_point": op.operating_point,
            "loops": loops,
            "all_meet_6dB_45deg": all(r["meets_6dB_45deg"] for r in loops.values()),
        }
        if op.spectral_radius is not None:
            d["closed_loop_spectral_radius"] = round(op.spectral_radius, 6)
            d["closed_loop_stable"] = op.spectral_radius < 1.0
            d["neutral_modes"] = op.neutral_modes
        points.append(d)
    out = {"airframe": airframe, "operating_point": points[0]["operating_point"],
           "loops": points[0]["loops"], "operating_points": points,
           "all_meet_6dB_45deg": all(p["all_meet_6dB_45deg"] for p in points)}  # fmt: skip
    if not quiet:
        con = human_console(quiet)
        for pt in points:
            t = Table(title=f"loop margins, {airframe}, linearised at {pt['operating_point']}")
            for col in ("loop", "gain margin dB", "gain reduction dB", "phase margin deg",
                        "crossover rad/s", ">= 6 dB, 45 deg"):  # fmt: skip
                t.add_column(col)
            for name, r in pt["loops"].items():
                t.add_row(name, *(("inf" if r[k] is None else f"{r[k]:.1f}") for k in (
                    "gain_margin_dB", "gain_reduction_margin_dB", "phase_margin_deg",
                    "crossover_radps")), "yes" if r["meets_6dB_45deg"] else "NO")  # fmt: skip
            con.print(t)
            if "closed_loop_stable" in pt:
                con.print(
                    f"closed loop: spectral radius {pt['closed_loop_spectral_radius']:.5f} "
                    f"({'stable' if pt['closed_loop_stable'] else 'UNSTABLE'}), "
                    f"{pt['neutral_modes']} neutral modes (positions the outer loop holds)"
                )
    return out
