"""``twin wind-check SCENARIO``: verify a scenario's turbulence against the analytic spectra.

Generates a long record at the physics step with the same forming filters a flight uses
(:mod:`sim.wind.check`), prints sigma against the MIL-F-8785C / IEC 61400-1 values, the
variance error with its standard error, the worst band deviation of the Welch PSD in dB,
and writes a PSD plot. With ``--json`` the last stdout line holds the numbers
(``sigma_u_mps``, ``sigma_w_mps``, ``expected_sigma_u_mps``, ``expected_sigma_w_mps``,
``psd_max_dev_db``, ...).
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

from server.cli.output import bad_input, finish, human_console, progress_bar

if TYPE_CHECKING:
    from rich.console import Console

DEFAULT_ALTITUDE_M = 50.0  # the field notes' reference altitude (h = 50 m)
DEFAULT_AIRSPEED_MPS = 10.0  # the annular wing's cruise speed (seed 000 experiments)


def register(sub: Any) -> argparse.ArgumentParser:
    """Add ``wind-check`` to the ``twin`` sub-parsers; its parser."""
    w = sub.add_parser("wind-check", help="turbulence variance and PSD vs the analytic spectra")
    w.add_argument("scenario", help="wind scenario name or file")
    w.add_argument("--altitude-m", type=float, default=None, help="default: scenario or 50 m")
    w.add_argument("--airspeed-mps", type=float, default=None, help="default: scenario or 10")
    w.add_argument("--duration-s", type=float, default=20000.0, help="record length, s")
    w.add_argument("--dt-s", type=float, default=1e-3, help="sample step (physics step), s")
    w.add_argument("--span-m", type=float, default=0.70, help="wingspan b for p, q, r, m")
    w.add_argument("--seed", type=int, default=0)
    w.add_argument("--out", default=None, help="directory of the PSD plot (default out/)")
    w.add_argument("--json", action="store_true")
    return w


def command(args: argparse.Namespace) -> int:
    """Check the input (one line and exit 2 if bad), run the check, print the result."""
    from missions.errors import MissionError
    from missions.scenarios import load_scenario

    try:
        scenario = load_scenario(args.scenario)
    except MissionError as e:
        bad_input(str(e))
    if scenario.turbulence is None:
        bad_input(f"field 'turbulence': scenario {scenario.name!r} has no turbulence to check")
    checks = [
        ("altitude_m", args.altitude_m, 0.0, 1000.0),
        ("airspeed_mps", args.airspeed_mps, 0.0, 100.0),
        ("duration_s", args.duration_s, 0.0, 1e7),
        ("dt_s", args.dt_s, 0.0, 1.0),
        ("span_m", args.span_m, 0.0, 100.0),
    ]
    for name, v, lo, hi in checks:
        if v is not None and not (math.isfinite(v) and lo < v <= hi):
            bad_input(f"field '{name}': value {v:g} must be within ({lo:g}, {hi:g}]")
    if args.seed < 0:
        bad_input(f"field 'seed': value {args.seed} must be >= 0")
    try:
        out = run_wind_check(scenario, args)
    except ValueError as e:
        bad_input(str(e))
    return finish(out, args.json)


def run_wind_check(scenario: Any, args: argparse.Namespace) -> dict[str, Any]:
    """Generate the record, compare with the analytic spectra, plot; the summary."""
    import numpy as np

    from sim.report.canvas import new_figure, save_png
    from sim.wind.build import FlightConditions
    from sim.wind.check import check_turbulence

    t = scenario.turbulence
    h = args.altitude_m or (t.altitude_m if t.altitude_m else DEFAULT_ALTITUDE_M)
    V = args.airspeed_mps or (t.airspeed_mps if t.airspeed_mps else DEFAULT_AIRSPEED_MPS)
    cond = FlightConditions(h, V, args.duration_s, args.dt_s, args.span_m)
    with progress_bar(f"wind-check {scenario.name}", transient=True) as update:
        res = check_turbulence(scenario, cond, np.random.default_rng(args.seed), progress=update)
    out_dir = Path(args.out) if args.out else Path("out") / f"wind-check-{scenario.name}"
    out_dir.mkdir(parents=True, exist_ok=True)
    fig, axes = new_figure(2, 3, width_in=12.0, row_height_in=3.0)
    lo, hi = res.band_hz
    for i, (c, ax) in enumerate(zip(("u", "v", "w", "p", "q", "r"), axes, strict=True)):
        sel = (res.f_hz > 0) & (res.f_hz <= res.f_hz[-1])
        ax.loglog(res.f_hz[sel], res.psd[sel, i], lw=0.6, color="0.6", label="Welch")
        fb = [res.f_hz[b].mean() for b in res.bands]
        ax.loglog(fb, [res.psd[b, i].mean() for b in res.bands], "o", ms=3, label="band mean")
        ax.loglog(res.f_hz[sel], res.psd_ref[sel, i], "k-", lw=1.0, label="analytic")
        ax.axvspan(lo, hi, color="tab:green", alpha=0.06)
        unit = "(m/s)^2/Hz" if c in "uvw" else "(rad/s)^2/Hz"
        ax.set_title(
            f"{c}: sigma {res.sigma_mps[c]:.3g} (expected {res.expected_sigma[c]:.3g}), "
            f"max dev {res.psd_max_dev_db[c]:.2f} dB",
            fontsize=8,
        )
        ax.set_xlabel("f [Hz]")
        ax.set_ylabel(f"PSD [{unit}]")
    axes[0].legend(fontsize=7)
    fig.suptitle(
        f"{scenario.name}: {res.model}, h = {res.altitude_m:g} m, V_eff = {res.V_eff_mps:g} m/s, "
        f"{res.duration_s:g} s at {res.dt_s:g} s (green: resolved band)",
        fontsize=9,
    )
    plot = save_png(fig, out_dir / "psd.png")
    summary: dict[str, Any] = {
        "scenario": scenario.name,
        "model": res.model,
        "altitude_m": res.altitude_m,
        "V_eff_mps": res.V_eff_mps,
        "duration_s": res.duration_s,
        "dt_s": res.dt_s,
        "seed": args.seed,
    }
    for c in ("u", "v", "w", "p", "q", "r"):
        unit = "mps" if c in "uvw" else "radps"
        summary[f"sigma_{c}_{unit}"] = res.sigma_mps[c]
        summary[f"expected_sigma_{c}_{unit}"] = res.expected_sigma[c]
        summary[f"variance_rel_error_{c}"] = res.variance_rel_error[c]
        summary[f"psd_max_dev_db_{c}"] = res.psd_max_dev_db[c]
    summary["variance_rel_standard_error"] = res.variance_rel_se
    summary["psd_max_dev_db"] = max(res.psd_max_dev_db[c] for c in ("u", "v", "w"))
    summary["psd_max_dev_db_rotational"] = max(res.psd_max_dev_db[c] for c in ("p", "q", "r"))
    summary["psd_band_hz"] = list(res.band_hz)
    if res.rational_vs_exact_db:
        summary["rational_vs_exact_von_karman_db"] = res.rational_vs_exact_db
    summary["plot"] = str(plot)
    _print_table(human_console(args.json), summary, res)
    return summary


def _print_table(con: Console, s: dict[str, Any], res: Any) -> None:
    from rich.table import Table

    tab = Table(
        title=f"wind-check {s['scenario']} ({s['model']}, h {s['altitude_m']:g} m, "
        f"V_eff {s['V_eff_mps']:g} m/s, {s['duration_s']:g} s)"
    )
    for col in ("component", "sigma", "expected", "variance error", "+-1 s.e.", "PSD max dev"):
        tab.add_column(col, justify="right")
    se = res.variance_rel_se
    for c in ("u", "v", "w", "p", "q", "r"):
        unit = "m/s" if c in "uvw" else "rad/s"
        tab.add_row(
            c,
            f"{res.sigma_mps[c]:.4f} {unit}",
            f"{res.expected_sigma[c]:.4f}",
            f"{100 * res.variance_rel_error[c]:+.2f} %",
            f"{100 * se[c]:.1f} %" if c in se else "",
            f"{res.psd_max_dev_db[c]:.2f} dB",
        )
    con.print(tab)
    con.print(
        f"resolved band {s['psd_band_hz'][0]:.3g}-{s['psd_band_hz'][1]:.3g} Hz; plot: {s['plot']}"
    )
