"""How a flight on the EKF rides through its sensor faults (e.g. a GPS outage).

The fault window is ``[t0, t1)``: from the earliest start to the latest end of the suite's
faults that begin before the flight ends (:class:`~sim.sensors.params.SensorFault`).
With the estimation error ``e(t) = |p_W - p_est_W|``, the 1-sigma position bound
``s(t) = sqrt(sigma_x^2 + sigma_y^2 + sigma_z^2) = sqrt(trace P_pp)`` and the tracking error
``d(t) = |p_W - p_ref_W|`` (all in m, at the recorded samples):

- ``*_before_fault_m``: max over ``[t0 - pre_window_s, t0)``;
- ``max_*_during_fault_m``: max over ``[t0, t1)``;
- ``max_position_error_after_fault_m``: max of ``d`` over ``[t1, t1 + post_window_s)``;
- ``estimation_error_recovered_s`` / ``position_error_recovered_s``: ``t_r - t1`` for the
  first sample ``t_r >= t1`` from which the error stays at or below its ``*_before_fault_m``
  value for ``hold_s`` (or to the end of the flight, if that is sooner); NaN if never.

A dead-reckoning outage shows as ``max_estimation_error_during_fault_m`` well above
``estimation_error_before_fault_m`` with ``max_position_std_during_fault_m`` growing with it
(the covariance grows while only the IMU, barometer and magnetometer are fused), and a short
recovery time once the fixes return.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from sim.grid import TIME_TOL_S
from sim.sensors.params import SensorSuite


@dataclass(frozen=True)
class FaultMetricOptions:
    """Windows of the fault metrics (see module docstring)."""

    pre_window_s: float = field(
        default=5.0, metadata={"unit": "s", "source": "choice: the flight before the fault"}
    )
    post_window_s: float = field(
        default=5.0, metadata={"unit": "s", "source": "choice: the transient after the fault"}
    )
    hold_s: float = field(
        default=1.0, metadata={"unit": "s", "source": "choice: how long 'recovered' must last"}
    )


def fault_window_s(suite: SensorSuite, t_end_s: float) -> tuple[float, float] | None:
    """``(t0, t1)`` of the faults starting before ``t_end_s``; None if there are none."""
    active = [f for f in suite.faults if f.start_s < t_end_s]
    if not active:
        return None
    return min(f.start_s for f in active), max(f.end_s for f in active)


def recovery_time_s(
    t: np.ndarray, err: np.ndarray, t1: float, bound: float, hold_s: float
) -> float:
    """``t_r - t1`` for the first ``t_r >= t1`` after which ``err <= bound`` for ``hold_s``.

    Parameters
    ----------
    t : ndarray
        Sample times, s, increasing.
    err : ndarray
        Error at the samples (any unit; the same as ``bound``).
    t1 : float
        End of the fault, s.
    bound : float
        The level the error must return to.
    hold_s : float
        How long it must stay there, s (cut at the end of the samples).

    Returns
    -------
    float
        Seconds after ``t1``; NaN if the error never settles below ``bound``.
    """
    idx = np.flatnonzero(t >= t1 - TIME_TOL_S)  # a sample at t1 up to rounding is at t1
    if idx.size == 0 or not math.isfinite(bound):
        return math.nan
    tt = t[idx]
    above = np.concatenate([[0], np.cumsum(~(err[idx] <= bound))])  # NaN counts as above
    # the window is [t, t + hold): a sample at t + hold up to rounding (the usual case on a
    # uniform grid with a whole-sample hold) is outside it on every machine (sim.grid)
    stop = np.searchsorted(tt, tt + hold_s - TIME_TOL_S, side="left")
    ok = (above[stop] - above[: tt.size]) == 0
    first = np.flatnonzero(ok)
    return float(tt[first[0]] - t1) if first.size else math.nan


def _max(x: np.ndarray, mask: np.ndarray) -> float:
    return float(np.nanmax(x[mask])) if mask.any() and np.isfinite(x[mask]).any() else math.nan


def sensor_fault_metrics(
    c: dict[str, np.ndarray],
    suite: SensorSuite | None,
    options: FaultMetricOptions | None = None,
) -> dict[str, Any]:
    """Fault-window summary of a flight (keys in the module docstring; units in the names).

    Parameters
    ----------
    c : dict of ndarray
        Recorded columns (``t_s``, ``p_W_m_*``, ``p_ref_W_m_*``; ``est_p_W_m_*`` and
        ``est_p_std_m_*`` when the flight ran on the EKF).
    suite : SensorSuite or None
        The flight's sensor suite; None or no faults gives ``{}``.
    options : FaultMetricOptions, optional

    Returns
    -------
    dict
        ``sensor_faults_applied`` is False (and nothing else is given) when the flight ran
        on the true state: its sensors were not simulated, so the faults had no effect.
    """
    if suite is None or not suite.faults:
        return {}
    if "est_p_W_m_x" not in c:
        return {"sensor_faults_applied": False}
    o = options or FaultMetricOptions()
    t = c["t_s"]
    win = fault_window_s(suite, float(t[-1]) if t.size else 0.0)
    if win is None:
        return {"sensor_faults_applied": False}
    t0, t1 = win

    def vec(g: str) -> np.ndarray:
        return np.stack([c[f"{g}_{a}"] for a in "xyz"], 1)

    p = vec("p_W_m")
    e = np.linalg.norm(p - vec("est_p_W_m"), axis=1)
    s = np.linalg.norm(vec("est_p_std_m"), axis=1)
    d = np.linalg.norm(p - vec("p_ref_W_m"), axis=1)
    pre = (t >= t0 - o.pre_window_s) & (t < t0)
    during = (t >= t0) & (t < t1)
    post = (t >= t1) & (t < t1 + o.post_window_s)
    e_pre, d_pre = _max(e, pre), _max(d, pre)
    return {
        "sensor_faults_applied": True,
        "sensor_fault_start_s": t0,
        "sensor_fault_end_s": t1,
        "estimation_error_before_fault_m": e_pre,
        "max_estimation_error_during_fault_m": _max(e, during),
        "position_std_before_fault_m": _max(s, pre),
        "max_position_std_during_fault_m": _max(s, during),
        "estimation_error_recovered_s": recovery_time_s(t, e, t1, e_pre, o.hold_s),
        "position_error_before_fault_m": d_pre,
        "max_position_error_during_fault_m": _max(d, during),
        "max_position_error_after_fault_m": _max(d, post),
        "position_error_recovered_s": recovery_time_s(t, d, t1, d_pre, o.hold_s),
    }
