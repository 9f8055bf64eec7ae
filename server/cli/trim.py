"""``twin trim --airframe A [--speed V | --hover]``: steady hover / level flight of the plant
model and its electrical power (the annular wing against Table 1 of seed 000, the delta wing
against the trim values printed in seed 001 Sec. 4.1)."""

from __future__ import annotations

import argparse
import math
from typing import Any, cast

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
    """Trim ``airframe`` at ``speed_mps`` (0: hover), print one line; the numbers."""
    from sim.annular.params import AnnularParams
    from sim.annular.power import solve_trim
    from sim.annular.table1 import TABLE1_10MPS_W_PER_KG, TABLE1_HOVER_W_PER_KG
    from sim.flight import get_airframe

    if airframe == "delta":
        return run_trim_delta(speed_mps, quiet)
    p = cast(AnnularParams, get_airframe(airframe))  # the delta wing is handled above
    t = solve_trim(p, speed_mps)
    sp = t.specific_power_W_per_kg(p.mass_kg)
    table = TABLE1_HOVER_W_PER_KG if speed_mps == 0.0 else TABLE1_10MPS_W_PER_KG
    out: dict[str, Any] = {
        "airframe": airframe,
        "speed_mps": speed_mps,
        "alpha_rad": t.alpha_rad,
        "alpha_deg": math.degrees(t.alpha_rad),
        "bank_rad": t.bank_rad,
        "rotor_radps": t.omega_radps.tolist(),
        "motor_V": t.motor_V.tolist(),
        "motor_A": t.motor_A.tolist(),
        "power_W": t.power_W,
        "specific_power_W_per_kg": sp,
        "table1_specific_power_W_per_kg": table.get(airframe) if speed_mps in (0.0, 10.0) else None,
        "residual": t.residual,
    }
    t1 = out["table1_specific_power_W_per_kg"]
    out["table1_difference_W_per_kg"] = sp - t1 if t1 else None
    con = human_console(quiet)
    con.print(
        f"{airframe}: {'hover' if speed_mps == 0 else f'level flight at {speed_mps:g} m/s'}: "
        f"alpha {math.degrees(t.alpha_rad):.2f} deg, "
        f"rotors {', '.join(f'{w:.1f}' for w in t.omega_radps)} rad/s, "
        f"{t.power_W:.1f} W = {sp:.1f} W/kg"
        + (
            f" (Table 1: {t1:g} W/kg; difference {sp - t1:+.1f} W/kg, {(sp - t1) / t1:+.1%})"
            if t1
            else ""
        )
        + f", residual {t.residual:.1e}"
    )
    return out


def run_trim_delta(speed_mps: float, quiet: bool) -> dict[str, Any]:
    """Delta-wing trim (seed 001 Sec. 4.1): ours beside the thesis's printed values."""
    from sim.delta.params import DeltaParams
    from sim.delta.trim import trim_summary

    out = trim_summary(DeltaParams(), speed_mps)
    con = human_console(quiet)
    th: dict[str, Any] = out["thesis"] or {}  # type: ignore[assignment]
    con.print(
        f"delta: {'hover' if speed_mps == 0 else f'level flight at {speed_mps:g} m/s'}: "
        f"prop {out['prop_cmd']:.4f} (thesis {th.get('prop_cmd')}), "
        f"elevons {out['elevon_rad']:.4f} rad (thesis {th.get('elevon_rad')}), "
        f"alpha {out['alpha_rad']:.4f} rad (thesis {th.get('alpha_rad')}), "
        f"residual {out['residual']:.1e}"
    )
    con.print(str(out["explanation"]))
    return out
