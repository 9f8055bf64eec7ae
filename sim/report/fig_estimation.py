"""Estimator figures: estimate vs truth with one-sigma bands (seed 000 Figs. 17, 20), the
NEES / NIS consistency plots, and the response to sensor faults such as a GPS outage
(issue 10), with the fault windows shaded from the recording's ``extra.sensors.faults``
metadata (written by ``twin fly``, :func:`sim.sensors.scenario.fault_records`)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from scipy.stats import chi2

from sim.recording import Recording
from sim.report.canvas import TIME_LABEL, new_figure
from sim.report.decorations import mark_phases

NAV_DOF = 9


FAULT_COLOR = "C3"


def has_estimate(rec: Recording) -> bool:
    return rec.has_vec("est_p_W_m") and rec.has("nees_nav")


def fault_windows(rec: Recording) -> list[tuple[str, float, float]]:
    """``(label, start_s, end_s)`` of the sensor faults in the recording's metadata."""
    extra = rec.meta.get("extra")
    sensors = extra.get("sensors") if isinstance(extra, Mapping) else None
    faults = sensors.get("faults") if isinstance(sensors, Mapping) else None
    out: list[tuple[str, float, float]] = []
    for f in faults if isinstance(faults, Sequence) else ():
        if isinstance(f, Mapping):
            out.append((f"{f.get('sensor')} {f.get('kind')}", float(f["start_s"]),
                        float(f["end_s"])))  # fmt: skip
    return out


def has_faults(rec: Recording) -> bool:
    return has_estimate(rec) and rec.has_vec("est_p_std_m") and bool(fault_windows(rec))


def shade_faults(ax: Axes, windows: Sequence[tuple[str, float, float]], *, label: bool) -> None:
    """Shade each fault window; with ``label`` the legend names it once per kind."""
    seen: set[str] = set()
    for name, t0, t1 in windows:
        lab = name if label and name not in seen else None
        seen.add(name)
        ax.axvspan(t0, t1, color=FAULT_COLOR, alpha=0.12, lw=0, zorder=0, label=lab)


def plot_estimate_vs_truth(rec: Recording, label: str) -> Figure:
    """Per axis: truth, estimate and the estimate's +-1 sigma band; bottom: error norm."""
    fig, axes = new_figure(4, row_height_in=2.0)
    t = rec.t_s
    p = rec.vec("p_W_m")
    pe = rec.vec("est_p_W_m")
    sd = rec.vec("est_p_std_m")
    windows = fault_windows(rec)
    for ax in axes:
        shade_faults(ax, windows, label=ax is axes[3])
    for i, ax in enumerate(axes[:3]):
        ax.fill_between(t, pe[:, i] - sd[:, i], pe[:, i] + sd[:, i], color="C1", alpha=0.35,
                        lw=0, label="estimate +- 1 sigma")  # fmt: skip
        ax.plot(t, p[:, i], "k-", lw=0.9, label="truth")
        ax.plot(t, pe[:, i], color="C1", lw=0.9, label="EKF estimate")
        ax.set_ylabel(f"{'xyz'[i]}_W [m]")
        mark_phases(ax, rec, annotate=(i == 0))
    axes[0].legend(loc="upper right", fontsize="small")
    err = np.linalg.norm(p - pe, axis=1)
    sd_n = np.linalg.norm(sd, axis=1)
    axes[3].plot(t, err, color="C3", lw=1.0, label="|p - p_est|")
    axes[3].plot(t, sd_n, "k--", lw=0.8, label="|sigma_p|")
    axes[3].set_ylabel("estimation error [m]")
    axes[3].set_xlabel(TIME_LABEL)
    axes[3].legend(loc="upper right", fontsize="small")
    axes[0].set_title(f"Estimated vs true position ({label})")
    return fig


def plot_consistency(rec: Recording, label: str) -> Figure:
    """NEES of the 9 navigation states with its two-sided 95 % chi-square bounds, and the
    GPS NIS (6 dof) at the fixes."""
    fig, (a1, a2) = new_figure(2, row_height_in=2.4)
    t = rec.t_s
    nees = rec.column("nees_nav")
    lo, hi = chi2.ppf(0.025, NAV_DOF), chi2.ppf(0.975, NAV_DOF)
    inside = float(np.mean((nees > lo) & (nees < hi)))
    a1.semilogy(t, np.maximum(nees, 1e-3), lw=0.7, color="C0", label="NEES")
    a1.axhline(lo, color="k", ls="--", lw=0.8, label="95 % bounds")
    a1.axhline(hi, color="k", ls="--", lw=0.8)
    a1.axhline(NAV_DOF, color="C2", ls=":", lw=0.8, label=f"dof = {NAV_DOF}")
    a1.set_ylabel("NEES (p, v, attitude)")
    a1.legend(loc="upper right", fontsize="small")
    a1.set_title(f"Filter consistency ({label}): {100 * inside:.1f} % of samples inside")
    nis = rec.column("nis_gps")
    ok = nis >= 0
    a2.semilogy(t[ok], np.maximum(nis[ok], 1e-3), ".", ms=2.5, color="C1", label="GPS NIS")
    a2.axhline(chi2.ppf(0.025, 6), color="k", ls="--", lw=0.8, label="95 % bounds (6 dof)")
    a2.axhline(chi2.ppf(0.975, 6), color="k", ls="--", lw=0.8)
    a2.set_ylabel("NIS")
    a2.set_xlabel(TIME_LABEL)
    a2.legend(loc="upper right", fontsize="small")
    return fig


def plot_fault_response(rec: Recording, label: str) -> Figure:
    """Estimation error against the EKF's own 1-sigma bound, with the fault windows shaded.

    Top: position estimation error ``|p - p_est|`` and the 1-sigma bound
    ``sqrt(trace P_pp)`` (log scale): while the GPS is out the filter dead-reckons and both
    grow; when the fixes return both drop within a fix or two. Middle: the same for
    velocity. Bottom: the tracking error ``|p - p_ref|`` the controller sees through the
    estimate. Ticks along the bottom of the top axes mark the GPS fixes.
    """
    fig, axes = new_figure(3, row_height_in=2.3)
    t = rec.t_s
    windows = fault_windows(rec)
    p = rec.vec("p_W_m")
    e = np.linalg.norm(p - rec.vec("est_p_W_m"), axis=1)
    s = np.linalg.norm(rec.vec("est_p_std_m"), axis=1)
    ax = axes[0]
    shade_faults(ax, windows, label=True)
    ax.semilogy(t, np.maximum(e, 1e-4), color="C0", lw=0.9, label="|p - p_est|")
    ax.semilogy(t, np.maximum(s, 1e-4), "k--", lw=0.9, label="1 sigma, sqrt(tr P_pp)")
    if rec.has("gps_new"):
        fix = t[rec.column("gps_new") > 0]
        ax.plot(fix, np.full(fix.shape, 0.04), "|", color="C2", ms=6, mew=0.6,
                transform=ax.get_xaxis_transform(), label="GPS fix received")  # fmt: skip
    ax.set_ylabel("position est. error [m]")
    ax.legend(loc="upper left", fontsize="small")
    mark_phases(ax, rec, annotate=True)
    ax.set_title(f"Sensor-fault response ({label})")
    ax = axes[1]
    shade_faults(ax, windows, label=False)
    if rec.has_vec("est_v_W_mps") and rec.has_vec("v_W_mps"):
        ev = np.linalg.norm(rec.vec("v_W_mps") - rec.vec("est_v_W_mps"), axis=1)
        ax.semilogy(t, np.maximum(ev, 1e-4), color="C1", lw=0.9, label="|v - v_est|")
    if rec.has_vec("est_v_std_mps"):
        sv = np.linalg.norm(rec.vec("est_v_std_mps"), axis=1)
        ax.semilogy(t, np.maximum(sv, 1e-4), "k--", lw=0.9, label="1 sigma, sqrt(tr P_vv)")
    ax.set_ylabel("velocity est. error [m/s]")
    ax.legend(loc="upper left", fontsize="small")
    mark_phases(ax, rec)
    ax = axes[2]
    shade_faults(ax, windows, label=False)
    if rec.has_vec("p_ref_W_m"):
        d = np.linalg.norm(p - rec.vec("p_ref_W_m"), axis=1)
        ax.plot(t, d, color="C3", lw=0.9, label="|p - p_ref| (truth vs reference)")
        ax.legend(loc="upper left", fontsize="small")
    ax.set_ylabel("position error [m]")
    ax.set_xlabel(TIME_LABEL)
    mark_phases(ax, rec)
    return fig
