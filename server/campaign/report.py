"""Campaign plots and HTML report: RMS-error histogram and CDF per variant, and the
worst runs' trajectories (re-flown from their seeds: replay is exact)."""

from __future__ import annotations

from html import escape
from pathlib import Path
from typing import Any

import numpy as np

from sim.report.canvas import new_figure, save_png
from sim.report.html import png_data_uri


def distribution_figure(by_variant: dict[str, list[dict[str, Any]]], path: Path) -> Path:
    fig, (ax_h, ax_c) = new_figure(1, 2, width_in=11.0, row_height_in=3.6)
    for label, rows in by_variant.items():
        v = np.array([r["rms_position_error_m"] for r in rows if r["rms_position_error_m"]])
        if v.size == 0:
            continue
        ax_h.hist(v, bins=min(40, max(5, v.size // 4)), alpha=0.5, label=label)
        s = np.sort(v)
        ax_c.step(s, np.arange(1, s.size + 1) / s.size, where="post", label=label)
        ax_c.axvline(float(np.percentile(v, 95)), ls=":", lw=0.8)
    ax_h.set_xlabel("RMS position error [m]")
    ax_h.set_ylabel("runs")
    ax_h.set_title("histogram of RMS position error")
    ax_c.set_xlabel("RMS position error [m]")
    ax_c.set_ylabel("fraction of runs")
    ax_c.set_title("CDF (dotted: 95th percentile)")
    ax_h.legend(fontsize=8)
    ax_c.legend(fontsize=8)
    return save_png(fig, path)


def worst_runs_figure(
    flights: list[tuple[dict[str, Any], dict[str, np.ndarray]]], path: Path
) -> Path:
    """Top view and altitude of re-flown worst runs against their reference.

    ``flights``: (row, recorded columns ``t_s``, ``p_W_m_*``, ``p_ref_W_m_*``) per run."""
    fig, (ax_xy, ax_z) = new_figure(1, 2, width_in=11.0, row_height_in=3.8)
    for i, (row, c) in enumerate(flights):
        color = f"C{i}"
        ax_xy.plot(c["p_W_m_x"], c["p_W_m_y"], color=color, lw=1.0, label=f"seed {row['seed']}")
        ax_z.plot(c["t_s"], c["p_W_m_z"], color=color, lw=1.0, label=f"seed {row['seed']}")
        if i == 0:
            ax_xy.plot(c["p_ref_W_m_x"], c["p_ref_W_m_y"], "k--", lw=0.8, label="reference")
            ax_z.plot(c["t_s"], c["p_ref_W_m_z"], "k--", lw=0.8, label="reference")
    ax_xy.set_xlabel("x (east) [m]")
    ax_xy.set_ylabel("y (north) [m]")
    ax_xy.set_title("worst runs: top view")
    ax_xy.set_aspect("equal", adjustable="datalim")
    ax_z.set_xlabel("time t [s]")
    ax_z.set_ylabel("altitude z [m]")
    ax_z.set_title("worst runs: altitude")
    ax_xy.legend(fontsize=7)
    return save_png(fig, path)


def crash_verdict_html(summary: dict[str, Any]) -> list[str]:
    """HTML of the crashes against the wind envelope: counts and one row per crash."""
    parts: list[str] = []
    for label, crashes in summary.get("crash_verdicts", {}).items():
        agg = summary["variants"].get(label, {})
        parts.append(
            f"<h2>crashes against the wind envelope: {escape(label)}</h2><p>"
            f"inside the envelope (controller): {agg.get('crashes_inside_envelope', 0)}, "
            f"outside the envelope (the air exceeded what the airframe can hold): "
            f"{agg.get('crashes_outside_envelope', 0)} of {agg.get('crashes', 0)} crashes "
            "(twin envelope; docs/envelope.md); not crashed but still in the air when the "
            f"recording ended (landing not finished): {agg.get('runs_ended_in_air', 0)}</p>"
        )
        if not crashes:
            continue
        parts.append(
            "<table><tr><th>seed</th><th>verdict</th><th>exceeded at (s)</th><th>what</th>"
            "<th>crash at (s)</th><th>crash</th><th>saturated</th><th>peak wind (m/s, s)</th>"
            "<th>peak gust (m/s, s)</th></tr>"
        )
        for c in crashes:

            def f(v: Any, fmt: str = ".2f") -> str:
                return "-" if v is None else format(v, fmt)

            sat = c.get("saturated_limit") or "-"
            if c.get("saturated_fraction"):
                sat += f" ({100 * c['saturated_fraction']:.0f} % of the last 2 s)"
            parts.append(
                f"<tr><td>{c['seed']}</td><td>{escape(str(c.get('envelope_verdict')))}</td>"
                f"<td class='num'>{f(c.get('envelope_exceeded_at_s'))}</td>"
                f"<td>{escape(str(c.get('envelope_exceeded_by') or '-'))}</td>"
                f"<td class='num'>{f(c.get('crash_t_s'))} "
                f"({escape(str(c.get('crash_phase')))})</td>"
                f"<td>{escape(str(c.get('crash_reason') or '-'))}</td><td>{escape(sat)}</td>"
                f"<td class='num'>{f(c.get('peak_wind_mps'))} at {f(c.get('peak_wind_t_s'))}</td>"
                f"<td class='num'>{f(c.get('peak_gust_mps'))} at {f(c.get('peak_gust_t_s'))}</td>"
                "</tr>"
            )
        parts.append("</table>")
    return parts


def write_report(
    out_dir: Path, title: str, summary: dict[str, Any], figures: list[tuple[Path, str]]
) -> Path:
    """Self-contained ``report.html`` with the aggregate tables and the figures."""
    parts = [
        "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>",
        f"<title>{escape(title)}</title>",
        "<style>body{font-family:sans-serif;max-width:1100px;margin:2em auto}"
        "td,th{padding:2px 8px;border-bottom:1px solid #ddd}td.num{text-align:right}"
        "</style></head><body>",
        f"<h1>{escape(title)}</h1>",
    ]
    for label, agg in summary["variants"].items():
        parts.append(f"<h2>{escape(label)}</h2><table>")
        for k, v in agg.items():
            txt = f"{v:.4g}" if isinstance(v, float) else escape(str(v))
            parts.append(f"<tr><td>{escape(k)}</td><td class='num'>{txt}</td></tr>")
        parts.append("</table>")
    for label, cmp in summary.get("comparisons", {}).items():
        parts.append(f"<h2>paired: {escape(label)}</h2><table>")
        for k, v in cmp.items():
            txt = f"{v:.4g}" if isinstance(v, float) else escape(str(v))
            parts.append(f"<tr><td>{escape(k)}</td><td class='num'>{txt}</td></tr>")
        parts.append("</table>")
    parts.extend(crash_verdict_html(summary))
    for p, caption in figures:
        parts.append(f"<figure><img src='{png_data_uri(p)}' style='max-width:100%'>")
        parts.append(f"<figcaption>{escape(caption)}</figcaption></figure>")
    parts.append("</body></html>")
    path = out_dir / "report.html"
    path.write_text("\n".join(parts), encoding="utf-8")
    return path
