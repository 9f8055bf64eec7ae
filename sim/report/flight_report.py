"""Flight report: PNG figures modelled on seed 000 Figs. 14, 17-22 and one self-contained
``report.html``.

Figures of the primary run (the first of ``runs``):

====================  ====================================================  ===========
file                  content                                               paper
====================  ====================================================  ===========
``position.png``      reference vs flown x, y, z and position-error norm    Figs. 17, 20
``tilt.png``          tilt angle eq. (71), arccos(R_22), deg                Figs. 19, 21
``speed.png``         speed reference vs flown                              Fig. 14
``rotor_speeds.png``  rotor speeds measured and commanded                   -
``side_view.png``     altitude vs distance along travel, k axis at 2 Hz     Fig. 18
``top_view.png``      x-y path, k axis at 2 Hz                              Fig. 22
``power.png``         total electrical power                                -
``comparison.png``    speed and position error of all runs (2+ runs only)   Fig. 14
====================  ====================================================  ===========

A figure whose columns are missing (e.g. a log imported from a real flight without
power) is skipped and listed in the page with the reason.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from matplotlib.figure import Figure

from sim.recording import Recording
from sim.report.canvas import save_png
from sim.report.fig_actuators import plot_power, plot_rotor_speeds
from sim.report.fig_attitude import plot_tilt
from sim.report.fig_compare import can_compare, plot_comparison
from sim.report.fig_estimation import (
    has_estimate,
    has_faults,
    plot_consistency,
    plot_estimate_vs_truth,
    plot_fault_response,
)
from sim.report.fig_tracking import plot_position, plot_speed
from sim.report.fig_views import plot_side_view, plot_top_view
from sim.report.html import EmbeddedFigure, TextSection, render_report_html
from sim.report.series import has_power
from sim.report.summary_table import format_value, summary_rows

REPORT_FILE = "report.html"


@dataclass(frozen=True)
class ViewOptions:
    """Options of the k-axis snapshot views.

    Attributes
    ----------
    snapshot_rate_hz : float
        Snapshot rate, Hz (2 Hz in the paper).
    snapshot_window_s : (float, float) or None
        Time window of the snapshots, s; None for the whole flight.
    """

    snapshot_rate_hz: float = 2.0
    snapshot_window_s: tuple[float, float] | None = None


@dataclass(frozen=True)
class FigureSpec:
    """One primary-run figure: file stem, caption, availability check, drawing function.

    ``missing`` returns ``None`` when the figure can be drawn, else the reason.
    """

    name: str
    caption: str
    missing: Callable[[Recording], str | None]
    draw: Callable[[Recording, str, ViewOptions], Figure]


def _needs(
    vecs: Sequence[str] = (), quats: Sequence[str] = (), rotors: Sequence[str] = ()
) -> Callable[[Recording], str | None]:
    def check(rec: Recording) -> str | None:
        absent = [f"{g}_x/y/z" for g in vecs if not rec.has_vec(g)]
        absent += [f"{g}_w/x/y/z" for g in quats if not rec.has_quat(g)]
        absent += [f"{g}_0..{rec.n_rotors - 1}" for g in rotors if not rec.has_per_rotor(g)]
        return f"missing columns {', '.join(absent)}" if absent else None

    return check


def _power_missing(rec: Recording) -> str | None:
    return None if has_power(rec) else "missing columns power_W (or motor_V_i and motor_A_i)"


PRIMARY_FIGURES: tuple[FigureSpec, ...] = (
    FigureSpec(
        "position",
        "Reference (dashed) and flown position components x, y, z in W and the "
        "position-error norm (cf. seed 000 Figs. 17, 20).",
        _needs(vecs=("p_W_m",)),
        lambda r, lab, o: plot_position(r, lab),
    ),
    FigureSpec(
        "tilt",
        "Tilt angle eq. (71), arccos(R_22): angle between the body k axis and world up "
        "(cf. Figs. 19, 21).",
        _needs(quats=("q_WB",)),
        lambda r, lab, o: plot_tilt(r, lab),
    ),
    FigureSpec(
        "speed",
        "Speed |v|, reference (dashed) and flown.",
        _needs(vecs=("v_W_mps",)),
        lambda r, lab, o: plot_speed(r, lab),
    ),
    FigureSpec(
        "rotor_speeds",
        "Rotor speeds, measured (solid) and commanded (dashed).",
        _needs(rotors=("rotor_radps",)),
        lambda r, lab, o: plot_rotor_speeds(r, lab),
    ),
    FigureSpec(
        "side_view",
        "Side view: altitude against distance along the main direction of travel, body k "
        "axis at the snapshots (cf. Fig. 18).",
        _needs(vecs=("p_W_m",), quats=("q_WB",)),
        lambda r, lab, o: plot_side_view(
            r, lab, snapshot_rate_hz=o.snapshot_rate_hz, window_s=o.snapshot_window_s
        ),
    ),
    FigureSpec(
        "top_view",
        "Top view x-y, body k axis projected on the ground plane at the snapshots (cf. Fig. 22).",
        _needs(vecs=("p_W_m",), quats=("q_WB",)),
        lambda r, lab, o: plot_top_view(
            r, lab, snapshot_rate_hz=o.snapshot_rate_hz, window_s=o.snapshot_window_s
        ),
    ),
    FigureSpec(
        "power", "Total electrical power.", _power_missing, lambda r, lab, o: plot_power(r, lab)
    ),
)

OPTIONAL_FIGURES: tuple[FigureSpec, ...] = (
    FigureSpec(
        "estimate",
        "EKF position estimate with its one-sigma band against the truth (cf. Figs. 17, 20).",
        lambda r: None if has_estimate(r) else "flown on the true state",
        lambda r, lab, o: plot_estimate_vs_truth(r, lab),
    ),
    FigureSpec(
        "consistency",
        "NEES of the navigation states and GPS NIS with their 95 % chi-square bounds.",
        lambda r: None if has_estimate(r) else "flown on the true state",
        lambda r, lab, o: plot_consistency(r, lab),
    ),
    FigureSpec(
        "sensor_faults",
        "Sensor-fault response: position and velocity estimation error against the EKF's "
        "1-sigma bound (log scale) and the tracking error, fault windows shaded. During a GPS "
        "outage the filter dead-reckons on IMU, barometer and magnetometer: error and bound "
        "grow together, and both collapse at the first fixes after it.",
        lambda r: None if has_faults(r) else "no sensor faults in the recording",
        lambda r, lab, o: plot_fault_response(r, lab),
    ),
)
"""Figures drawn only when their columns exist (not listed as skipped otherwise)."""

COMPARISON_NAME = "comparison"
COMPARISON_CAPTION = (
    "Speed and position error of all runs on one time axis (cf. Fig. 14: Algorithm 1 "
    "against the hover allocation)."
)

FIGURE_FILES: tuple[str, ...] = (*(f"{s.name}.png" for s in PRIMARY_FIGURES), "comparison.png")
"""Every PNG file the report can write; ``comparison.png`` only for two or more runs."""


@dataclass(frozen=True)
class BuiltFigure:
    """A drawn figure with its file stem and caption."""

    name: str
    caption: str
    figure: Figure


def build_figures(
    runs: Sequence[tuple[str, Recording]], options: ViewOptions | None = None
) -> tuple[list[BuiltFigure], list[tuple[str, str]]]:
    """Draw every figure that the runs' columns allow.

    Parameters
    ----------
    runs : sequence of (label, Recording)
        The first run is the primary one for the single-run figures.
    options : ViewOptions, optional
        Snapshot options of the views.

    Returns
    -------
    (list of BuiltFigure, list of (name, reason))
        The drawn figures and the skipped ones with the reason.
    """
    if not runs:
        raise ValueError("write_flight_report needs at least one run")
    opts = options or ViewOptions()
    label, rec = runs[0]
    built: list[BuiltFigure] = []
    skipped: list[tuple[str, str]] = []
    if rec.n_samples == 0:
        return built, [("all figures", f"run {label!r} has no samples")]
    for spec in PRIMARY_FIGURES:
        reason = spec.missing(rec)
        if reason is None:
            built.append(BuiltFigure(spec.name, spec.caption, spec.draw(rec, label, opts)))
        else:
            skipped.append((spec.name, reason))
    for spec in OPTIONAL_FIGURES:
        if spec.missing(rec) is None:
            built.append(BuiltFigure(spec.name, spec.caption, spec.draw(rec, label, opts)))
    if len(runs) > 1:
        ok = [r.n_samples > 0 and can_compare(r) for _, r in runs]
        usable = [run for run, good in zip(runs, ok, strict=True) if good]
        dropped = [lab for (lab, _), good in zip(runs, ok, strict=True) if not good]
        if len(usable) > 1:
            caption = COMPARISON_CAPTION
            if dropped:
                caption += f" Runs without position/velocity/reference: {', '.join(dropped)}."
            built.append(BuiltFigure(COMPARISON_NAME, caption, plot_comparison(usable)))
        else:
            skipped.append((COMPARISON_NAME, "fewer than two runs have p_W_m, p_ref_W_m, v_W_mps"))
    return built, skipped


RUN_HEADER: tuple[str, ...] = (
    "run",
    "airframe",
    "mission",
    "allocation",
    "wind scenario",
    "wind seed",
    "seed",
    "duration [s]",
    "samples",
    "source",
)


def run_row(label: str, rec: Recording) -> list[str]:
    """Cells of the run table for one run (see :data:`RUN_HEADER`)."""
    meta: Mapping[str, Any] = rec.meta
    mission = meta.get("mission")
    mission_name = mission.get("name") if isinstance(mission, Mapping) else None
    duration = float(rec.t_s[-1] - rec.t_s[0]) if rec.n_samples else 0.0
    return [
        label,
        format_value(meta.get("airframe")),
        format_value(mission_name),
        format_value(meta.get("allocation")),
        format_value(meta.get("wind_scenario")),
        format_value(meta.get("wind_seed")),
        format_value(meta.get("seed")),
        format_value(duration),
        str(rec.n_samples),
        Path(rec.source).name,
    ]


def write_flight_report(
    out_dir: str | os.PathLike[str],
    runs: list[tuple[str, Recording]],
    summary: dict[str, Any],
    title: str,
    *,
    snapshot_rate_hz: float = 2.0,
    snapshot_window_s: tuple[float, float] | None = None,
    sections: Sequence[TextSection] = (),
    extra_figures: Sequence[BuiltFigure] = (),
) -> Path:
    """Write the report's PNG figures and ``report.html`` into ``out_dir``.

    Parameters
    ----------
    out_dir : str or Path
        Output directory, created if needed; existing files of the same names are
        overwritten.
    runs : list of (label, Recording)
        Runs to report; the first is the primary one. Two or more runs add
        ``comparison.png`` (e.g. ``[("algorithm1", a), ("hover", b)]``).
    summary : dict
        Summary values; the unit of each is read from its key's suffix (``_m``,
        ``_mps``, ``_deg``, ``_W_per_kg``, ...). Nested dicts are flattened.
    title : str
        Report title.
    snapshot_rate_hz : float
        Rate of the k-axis snapshots in the side and top views, Hz.
    snapshot_window_s : (float, float), optional
        Time window of those snapshots, s; default the whole flight.
    sections : sequence of TextSection
        Extra prose/table sections shown after the summary.
    extra_figures : sequence of BuiltFigure
        Mission-specific figures drawn by the caller (e.g. the turbine inspection's),
        appended after the standard ones.

    Returns
    -------
    Path
        Path of ``report.html``.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    built, skipped = build_figures(runs, ViewOptions(snapshot_rate_hz, snapshot_window_s))
    built += list(extra_figures)
    embedded = [EmbeddedFigure(save_png(b.figure, out / f"{b.name}.png"), b.caption) for b in built]
    html = render_report_html(
        title,
        [run_row(label, rec) for label, rec in runs],
        RUN_HEADER,
        summary_rows(summary),
        embedded,
        skipped,
        sections,
    )
    path = out / REPORT_FILE
    path.write_text(html, encoding="utf-8")
    return path
