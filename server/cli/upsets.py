"""``twin upsets --airframe A --n N``: recovery from random upsets at 30 m (robustness of
the cascade, :mod:`sim.annular.upsets`)."""

from __future__ import annotations

import argparse
from typing import Any

from server.cli.options import checked_airframe
from server.cli.output import bad_input, finish, human_console, tracked


def register(sub: Any) -> argparse.ArgumentParser:
    """Add ``upsets`` to the ``twin`` sub-parsers; its parser."""
    u = sub.add_parser("upsets", help="random-upset recovery campaign at 30 m")
    u.add_argument("--airframe", default="white")
    u.add_argument("--n", type=int, default=1000)
    u.add_argument("--seed", type=int, default=0)
    u.add_argument("--json", action="store_true")
    return u


def command(args: argparse.Namespace) -> int:
    """Check the input (one line and exit 2 if bad), run the campaign, print the result."""
    checked_airframe(args.airframe)
    if args.n < 1:
        bad_input(f"field 'n': value {args.n} must be >= 1")
    try:
        out = run_upsets(args.airframe, args.n, args.seed, quiet=args.json)
    except ValueError as e:  # e.g. the delta wing has no upset campaign
        bad_input(str(e))
    return finish(out, args.json)


def run_upsets(airframe: str, n: int, seed: int, quiet: bool) -> dict[str, Any]:
    """``n`` random upsets of ``airframe`` from ``seed``; prints one line; the summary."""
    import numpy as np

    from sim import airframes
    from sim.annular.upsets import UpsetCampaign, run_upset_campaign

    af = airframes.get_airframe(airframe)
    if "upsets" not in af.analyses:
        raise ValueError(f"field 'airframe': value {airframe!r} has no upset campaign yet")
    p = af.params
    rng = np.random.default_rng(seed)
    campaign: UpsetCampaign = run_upset_campaign(p, n, rng, progress=tracked("upsets", n))
    out = campaign.summary()
    out["airframe"] = airframe
    out["seed"] = seed
    human_console(quiet).print(
        f"{airframe}: {out['runs']} upsets, {out['recovered']} recovered "
        f"({100 * out['recovery_rate']:.1f} %), {out['nonfinite']} non-finite, "
        f"{out['exceptions']} exceptions, "
        f"{out['crashed']} crashed; worst altitude loss {out['worst_altitude_loss_m']:.2f} m, "
        f"median recovery time {out['median_recovery_time_s']:.2f} s"
    )
    return out
