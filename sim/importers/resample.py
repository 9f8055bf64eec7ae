"""Put signals logged at different rates onto one time grid (linear interpolation).

Quaternions are interpolated component-wise after sign alignment and renormalised (nlerp),
accurate to second order in the rotation between samples (< 1e-4 rad at 25 Hz logs of a
multirotor).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from sim.grid import samples_in_span
from sim.importers.frames import make_continuous


def time_grid(t_starts: list[float], t_ends: list[float], rate_hz: float) -> NDArray[np.float64]:
    """Uniform grid over the overlap of every signal's span, s.

    A span that is a whole number of sample periods (``t1 - t0 = k / rate_hz`` up to rounding)
    ends on its last sample whatever the last bit of the subtraction: an end within
    :data:`sim.grid.GRID_TOL` periods of a sample counts as reaching it (the last grid point
    may then lie that little past ``t1``, where interpolation holds the end value).
    """
    t0 = max(t_starts)
    t1 = min(t_ends)
    if not t1 > t0:
        raise ValueError("the logged signals do not overlap in time")
    n = samples_in_span(t1 - t0, rate_hz)
    return t0 + np.arange(n) / rate_hz


def interp(t_new: NDArray[np.float64], t: NDArray[np.float64], y: NDArray[np.float64]):
    """Interpolate columns of ``y`` (N,) or (N, k) at ``t_new``; ``t`` must be increasing."""
    t = np.asarray(t, dtype=np.float64)
    order = np.argsort(t, kind="stable")
    t = t[order]
    y = np.asarray(y, dtype=np.float64)[order]
    keep = np.concatenate([[True], np.diff(t) > 0])
    t, y = t[keep], y[keep]
    if y.ndim == 1:
        return np.interp(t_new, t, y)
    return np.stack([np.interp(t_new, t, y[:, j]) for j in range(y.shape[1])], axis=1)


def interp_quat(t_new, t, q_wxyz):
    """nlerp of (N, 4) quaternions at ``t_new``."""
    q = interp(t_new, t, make_continuous(q_wxyz))
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def interp_hold(
    t_new: NDArray[np.float64], t: NDArray[np.float64], y: NDArray[np.float64], before: float
) -> NDArray[np.float64]:
    """Zero-order hold of an event-driven state ``y`` (logged only when it changes) at
    ``t_new``: the last value at or before each time, ``before`` ahead of the first event."""
    t = np.asarray(t, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    order = np.argsort(t, kind="stable")
    t, y = t[order], y[order]
    t_new = np.asarray(t_new, dtype=np.float64)
    if len(t) == 0:
        return np.full(t_new.shape, float(before))
    i = np.searchsorted(t, t_new, side="right") - 1
    return np.where(i >= 0, y[np.clip(i, 0, None)], float(before)).astype(np.float64)


def topic_rate_hz(t: NDArray[np.float64]) -> float:
    """Mean logging rate of a topic from its sample times (s): (n - 1) / span, Hz."""
    t = np.asarray(t, dtype=np.float64)
    span = float(t.max() - t.min()) if len(t) > 1 else 0.0
    return round((len(t) - 1) / span, 2) if span > 0 else 0.0
