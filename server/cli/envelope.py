"""``twin envelope --airframe A [--json] [--out DIR]``: the wind envelope of an airframe.

The numbers come from :func:`sim.envelope.compute.compute_envelope` (pure numerics); this
module parses the options, prints a summary, and with ``--out DIR`` writes ``envelope.json``,
two plots (polar of the largest steady hover wind by direction, gust amplitude against
length) and ``envelope.html`` with the plots embedded. Bad input: one line, exit 2.
"""

from __future__ import annotations

import argparse
import base64
import html
import math
import sys
from pathlib import Path
from typing import Any

from server.cli.options import EVERY_AIRFRAME_HELP
from server.cli.output import bad_input, json_text, print_json

AIRFRAMES = ("white", "blue", "delta")


def register(sub: Any) -> argparse.ArgumentParser:
    """Add ``envelope`` to the ``twin`` sub-parsers; its parser."""
    e = sub.add_parser("envelope", help="steady-wind and gust envelope of an airframe")
    e.add_argument("--airframe", default="white", help=EVERY_AIRFRAME_HELP)
    e.add_argument("--out", default=None, help="write envelope.json, plots and envelope.html here")
    e.add_argument("--json", action="store_true", help="last stdout line is the envelope JSON")
    return e


def summary_lines(env: dict[str, Any]) -> list[str]:
    """Human summary of an envelope (one line per fact)."""
    by = env["hover_max_steady_wind_mps_by_direction"]
    bind = env["hover_binding_limit_by_direction"]
    lines = [
        f"{env['airframe']}: hover holds {env['hover_max_steady_wind_mps']:.2f} m/s of steady "
        f"wind in its worst direction ({env['hover_worst_direction']}, limit "
        f"{env['hover_binding_limit']})",
        "  by direction: " + ", ".join(f"{d} {v:.2f} m/s ({bind[d]})" for d, v in by.items()),
        f"  cruise: largest airspeed {env['cruise_max_airspeed_mps']:.2f} m/s "
        f"({env['cruise_binding_limit']}); max headwind by ground speed: "
        + ", ".join(f"{v} m/s: {h:.2f}" for v, h in env["cruise_max_headwind_mps"].items()),
        "  1-cosine gusts from hover: "
        + ", ".join(
            f"L {g['length_m']:g} m: {g['amplitude_mps']:.2f} m/s ({g['binding_limit']})"
            for g in env["gust_rejection"]
        ),
    ]
    return lines


def _png_b64(path: Path) -> str:
    return base64.b64encode(path.read_bytes()).decode("ascii")


def write_html(env: dict[str, Any], out: Path) -> Path:
    """Write ``envelope.json``, ``hover_polar.png``, ``gusts.png``, ``envelope.html``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    out.mkdir(parents=True, exist_ok=True)
    (out / "envelope.json").write_text(json_text(env, indent=2) + "\n")
    by = env["hover_max_steady_wind_mps_by_direction"]
    # polar of the horizontal directions in the hover body, mirrored by the airframe's
    # symmetry (AirframeModel.polar_deg: annular 4-fold, delta the wing's two planes)
    from sim.envelope.compute import model_of

    at = model_of(env["airframe"]).polar_deg
    fig = plt.figure(figsize=(5, 4.5))
    ax = fig.add_subplot(projection="polar")
    th = [math.radians(a) for d in at for a in at[d]]
    r = [by[d] for d in at for _ in at[d]]
    order = np.argsort(th)
    t_sorted = np.array(th)[order]
    r_sorted = np.array(r)[order]
    ax.plot(np.append(t_sorted, t_sorted[0]), np.append(r_sorted, r_sorted[0]), "o-")
    ax.set_title(
        f"{env['airframe']}: largest steady horizontal wind in hover (m/s)\n"
        f"downdraft (head) {by['head']:.1f}, updraft (tail) {by['tail']:.1f} m/s",
        fontsize=9,
    )
    polar = out / "hover_polar.png"
    fig.tight_layout()
    fig.savefig(polar, dpi=100)
    plt.close(fig)
    fig, ax2 = plt.subplots(figsize=(5.5, 3.8))
    L = [g["length_m"] for g in env["gust_rejection"]]
    A = [g["amplitude_mps"] for g in env["gust_rejection"]]
    ax2.semilogx(L, A, "o-", label="largest rejected 1-cosine gust")
    ax2.axhline(
        env["hover_max_steady_wind_mps"], ls="--", c="gray", label="steady, worst direction"
    )
    ax2.set_xlabel("gust length L (m)")
    ax2.set_ylabel("amplitude A (m/s)")
    ax2.set_title(f"{env['airframe']}: gust rejection from hover (T = L / A)", fontsize=9)
    ax2.grid(True, which="both", alpha=0.3)
    ax2.legend(fontsize=8)
    gust = out / "gusts.png"
    fig.tight_layout()
    fig.savefig(gust, dpi=100)
    plt.close(fig)
    rows = "".join(
        f"<tr><td>{html.escape(d)}</td><td>{v:.2f}</td>"
        f"<td>{html.escape(env['hover_binding_limit_by_direction'][d])}</td></tr>"
        for d, v in by.items()
    )
    grows = "".join(
        f"<tr><td>{g['length_m']:g}</td><td>{g['amplitude_mps']:.2f}</td>"
        f"<td>{html.escape(g['direction'])}</td><td>{html.escape(g['binding_limit'])}</td></tr>"
        for g in env["gust_rejection"]
    )
    crows = "".join(
        f"<tr><td>{v}</td><td>{h:.2f}</td></tr>" for v, h in env["cruise_max_headwind_mps"].items()
    )
    page = f"""<!doctype html><html><head><meta charset="utf-8">
<title>Wind envelope: {html.escape(env["airframe"])}</title></head><body>
<h1>Wind envelope: {html.escape(env["airframe"])}</h1>
<p>{html.escape(env["method"])}. See docs/envelope.md.</p>
<pre>{html.escape(chr(10).join(summary_lines(env)))}</pre>
<h2>Steady wind in hover</h2>
<table border="1"><tr><th>direction</th><th>max wind (m/s)</th><th>binding limit</th></tr>
{rows}</table>
<img src="data:image/png;base64,{_png_b64(polar)}" alt="polar">
<h2>Cruise</h2><p>Largest airspeed {env["cruise_max_airspeed_mps"]:.2f} m/s
({html.escape(env["cruise_binding_limit"])}).</p>
<table border="1"><tr><th>ground speed (m/s)</th><th>max headwind (m/s)</th></tr>{crows}</table>
<h2>1-cosine gusts from hover</h2>
<table border="1"><tr><th>L (m)</th><th>A (m/s)</th><th>direction</th><th>binding</th></tr>
{grows}</table>
<img src="data:image/png;base64,{_png_b64(gust)}" alt="gusts">
</body></html>
"""
    path = out / "envelope.html"
    path.write_text(page)
    return path


def command(args: argparse.Namespace) -> int:
    """Run ``twin envelope``; returns the exit code (bad input: one line, exit 2)."""
    if args.airframe not in AIRFRAMES:
        bad_input(
            f"field 'airframe': unknown value {args.airframe!r} "
            f"(choose from {', '.join(AIRFRAMES)})"
        )
    out = Path(args.out) if args.out else None
    if out is not None and out.exists() and not out.is_dir():
        bad_input(f"field 'out': {str(out)!r} exists and is not a directory")
    from sim.envelope.compute import compute_envelope

    env = compute_envelope(args.airframe)
    stream = sys.stderr if args.json else sys.stdout
    for line in summary_lines(env):
        print(line, file=stream)
    if out is not None:
        env["report"] = str(write_html(env, out))
        print(f"report: {env['report']}", file=stream)
    if args.json:
        print_json(env)
    return 0
