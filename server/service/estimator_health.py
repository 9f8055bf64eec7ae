"""Estimator health of a flight on the EKF, from the last rows of its recording.

A flight flown with ``estimator='ekf'`` records the estimate, its standard deviations,
the 9-state navigation NEES and the sensor samples (``sim.estimation.loop.
est_record_layout``). :func:`estimator_health` judges the last :attr:`HealthLimits.window_s`
of those rows, as the telemetry snapshot carries it (``snapshot["estimator"]``):

- estimation error: ``|p_W_m - est_p_W_m|`` of the latest row (the twin knows the truth);
- consistency: the 9-state navigation NEES against the two-sided 95 % chi-square bounds
  of one sample (``sim.estimation.metrics.nees_bounds``, 9 dof: [2.70, 19.02]). The
  hazard is an *over-confident* filter (the estimate worse than its covariance says),
  so the filter is called *inconsistent* when the NEES lies above the upper bound in
  more than :attr:`HealthLimits.max_nees_above_fraction` of the window (expected 2.5 %
  for a consistent filter). Samples 10 ms apart are strongly correlated and the EKF has
  episodes of a few seconds above the bound in healthy flights, hence the long window
  (measured in docs/console.md: 2 of 26 healthy flights warned, 7.7 s in all; a 0.1 m
  GPS bias step is flagged 3.5 s after it starts). The fraction inside the bounds is
  reported too;
- GPS: the age of the newest fix's measurement epoch, ``t - gps_epoch_step dt``
  (100 ms latency + up to one 200 ms period when healthy); *lost* beyond
  :attr:`HealthLimits.gps_lost_after_s`.

Pure functions of arrays: no clock, no state.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from sim.estimation.metrics import NAV_DOF, nees_bounds


def _f(unit: str, source: str, default: float) -> Any:
    return field(default=default, metadata={"unit": unit, "source": source})


@dataclass(frozen=True)
class HealthLimits:
    """When the console calls the estimator unhealthy (SI units)."""

    window_s: float = _f(
        "s", "judgement window (500 rows at 100 Hz); choice measured in docs/console.md", 5.0
    )
    max_nees_above_fraction: float = _f(
        "-",
        "above it the filter is over-confident; 26 healthy flights (line, circle, seeds "
        "1-13) exceed it in 2, for 7.7 s in all (docs/console.md)",
        0.7,
    )
    gps_lost_after_s: float = _f(
        "s",
        "5 missed fixes of the 5 Hz M8P (sim.sensors.params.gps_rate_hz) after its 0.1 s latency",
        1.1,
    )
    nees_level: float = _f("-", "two-sided confidence of the single-sample NEES bounds", 0.95)


DEFAULT_LIMITS = HealthLimits()
STATUS_OK = "ok"
STATUS_INCONSISTENT = "inconsistent"
STATUS_GPS_LOST = "gps_lost"


def _vec(c: Mapping[str, np.ndarray], group: str, suffixes: str = "xyz") -> np.ndarray | None:
    names = [f"{group}_{s}" for s in suffixes]
    if not all(n in c for n in names):
        return None
    return np.stack([np.asarray(c[n], dtype=float) for n in names], axis=1)


def _num(v: float) -> float | None:
    return float(v) if math.isfinite(v) else None


def estimator_health(
    columns: Mapping[str, np.ndarray],
    control_dt_s: float,
    limits: HealthLimits = DEFAULT_LIMITS,
) -> dict[str, Any] | None:
    """Health of the EKF over the rows in ``columns`` (the last ``window_s`` of a flight).

    Parameters
    ----------
    columns : mapping str -> array
        Recording columns (docs/recording-format.md) of the window, oldest row first.
    control_dt_s : float
        Control period, s (``gps_epoch_step`` counts control steps).
    limits : HealthLimits
        Thresholds.

    Returns
    -------
    dict or None
        ``None`` if the rows carry no estimate (a flight on the true state). Otherwise
        ``status`` (``ok``, ``inconsistent``, ``gps_lost``), ``warnings`` (one line
        each), ``est_error_m``, ``est_p_std_m`` [3], ``nees_nav``, ``nees_dof``,
        ``nees_bounds`` [lo, hi], ``nees_window_s``, ``nees_in_bounds_fraction``,
        ``nees_above_fraction``, ``nees_mean``, ``gps`` (``ok``/``lost``/``null`` if unknown) and
        ``gps_fix_age_s``; ``null`` where not finite.
    """
    pe = _vec(columns, "est_p_W_m")
    if pe is None or len(pe) == 0:
        return None
    p = _vec(columns, "p_W_m")
    std = _vec(columns, "est_p_std_m")
    err = float(np.linalg.norm(p[-1] - pe[-1])) if p is not None else math.nan
    nees = np.asarray(columns.get("nees_nav", np.full(len(pe), np.nan)), dtype=float)
    ok = np.isfinite(nees)
    lo, hi = nees_bounds(NAV_DOF, limits.nees_level)
    good = nees[ok]
    frac = float(np.mean((good > lo) & (good < hi))) if ok.any() else math.nan
    above = float(np.mean(good > hi)) if ok.any() else math.nan
    mean = float(np.mean(good)) if ok.any() else math.nan
    warnings: list[str] = []
    status = STATUS_OK
    if math.isfinite(above) and above > limits.max_nees_above_fraction:
        status = STATUS_INCONSISTENT
        warnings.append(
            f"EKF over-confident: NEES above its 95 % bound ({hi:.1f}) in {100 * above:.0f} % "
            f"of the last {limits.window_s:g} s (mean {mean:.1f}, {NAV_DOF} dof)"
        )
    gps: str | None = None
    age = math.nan
    t = columns.get("t_s")
    ep = columns.get("gps_epoch_step")
    if t is not None and ep is not None and len(t) and math.isfinite(float(ep[-1])):
        age = float(t[-1]) - float(ep[-1]) * control_dt_s
        gps = "lost" if age > limits.gps_lost_after_s else "ok"
        if gps == "lost":
            status = STATUS_GPS_LOST
            warnings.append(f"GPS lost: no fix for {age:.1f} s (flying on the IMU)")
    return {
        "status": status,
        "warnings": warnings,
        "est_error_m": _num(err),
        "est_p_std_m": None if std is None else [_num(float(s)) for s in std[-1]],
        "nees_nav": _num(float(nees[-1])),
        "nees_dof": NAV_DOF,
        "nees_bounds": [lo, hi],
        "nees_window_s": limits.window_s,
        "nees_in_bounds_fraction": _num(frac),
        "nees_above_fraction": _num(above),
        "nees_mean": _num(mean),
        "gps": gps,
        "gps_fix_age_s": _num(age),
    }


def window_rows(record_rate_hz: float, limits: HealthLimits = DEFAULT_LIMITS) -> int:
    """Rows in the judgement window at ``record_rate_hz``."""
    return max(1, round(limits.window_s * record_rate_hz))


def run_estimator_health(run: Any, limits: HealthLimits = DEFAULT_LIMITS) -> dict[str, Any] | None:
    """:func:`estimator_health` of the last window of a live flight or a replay
    (:class:`server.realtime.runs.FlightRun` / ``ReplayRun``); ``None`` on the true state."""
    session = getattr(run, "session", None)
    if session is not None:  # live flight
        est = getattr(session, "est", None)  # sessions without an estimator fly the truth
        if est is None or not est.on:
            return None
        n = session.rows_recorded
        if n == 0:
            return None
        w = window_rows(session.opts.record_rate_hz, limits)
        rows = session.rows(max(0, n - w), n)
        cols = {name: rows[:, j] for j, name in enumerate(session.column_names)}
        return estimator_health(cols, session.dt_s, limits)
    rec = getattr(run, "recording", None)  # replay: the rows up to the replayed one
    if rec is None or "est_p_W_m_x" not in rec.columns or rec.n_samples == 0:
        return None
    ctrl = rec.meta.get("control_rate_hz")
    dt_row = np.diff(rec.t_s[:2]) if rec.n_samples > 1 else np.zeros(0)
    rate = rec.meta.get("record_rate_hz") or (1.0 / float(dt_row[0]) if dt_row.size else None)
    if not ctrl or not rate:
        return None
    k = min(int(run.k), rec.n_samples - 1)
    w = window_rows(float(rate), limits)
    cols = {name: v[max(0, k + 1 - w) : k + 1] for name, v in rec.columns.items()}
    return estimator_health(cols, 1.0 / float(ctrl), limits)
