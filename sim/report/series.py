"""Derived time series for the flight report (seed 000, Section 5).

- position error norm ``|p_W - p_ref_W|`` (m) and speed ``|v_W|`` (m/s);
- tilt angle eq. (71), ``arccos(R_22)`` in degrees: the angle between the body k axis
  and world up;
- body k axis in W (third column of ``R_WB``), for the k-axis snapshots of Figs. 18, 22;
- snapshot indices at a fixed rate (2 Hz in the paper);
- the main horizontal direction of travel and the distance along it (side view, Fig. 18);
- total electrical power, from ``power_W`` or from ``motor_V_i * motor_A_i``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from sim.grid import samples_in_span
from sim.recording import Recording
from sim.rotations import body_k_axis_W, tilt_angle_rad


def position_error_m(rec: Recording) -> NDArray[np.float64]:
    """``|p_W_m - p_ref_W_m|`` per sample, m, shape (N,)."""
    return np.asarray(np.linalg.norm(rec.vec("p_W_m") - rec.vec("p_ref_W_m"), axis=1))


def speed_mps(rec: Recording, group: str = "v_W_mps") -> NDArray[np.float64]:
    """Norm of a velocity group (``v_W_mps`` or ``v_ref_W_mps``), m/s, shape (N,)."""
    return np.asarray(np.linalg.norm(rec.vec(group), axis=1))


def tilt_deg(rec: Recording, group: str = "q_WB") -> NDArray[np.float64]:
    """Tilt angle eq. (71), ``arccos(R_22)`` of ``R(q_WB)``, degrees, shape (N,)."""
    return np.degrees(tilt_angle_rad(rec.quat(group)))


def k_axis_W(rec: Recording, group: str = "q_WB") -> NDArray[np.float64]:
    """Body k axis (thrust axis) in W coordinates, unit vectors, shape (N, 3)."""
    return body_k_axis_W(rec.quat(group))


def total_power_W(rec: Recording) -> NDArray[np.float64]:
    """Total electrical power, W, shape (N,).

    Uses the ``power_W`` column, else ``sum_i motor_V_i * motor_A_i``.

    Raises
    ------
    MissingColumnError
        If neither is available.
    """
    if rec.has("power_W"):
        return rec.columns["power_W"]
    return np.asarray(np.sum(rec.per_rotor("motor_V") * rec.per_rotor("motor_A"), axis=1))


def has_power(rec: Recording) -> bool:
    """Whether :func:`total_power_W` can be computed."""
    return rec.has("power_W") or (rec.has_per_rotor("motor_V") and rec.has_per_rotor("motor_A"))


def snapshot_indices(
    t_s: NDArray[np.float64],
    rate_hz: float = 2.0,
    t_start_s: float | None = None,
    t_end_s: float | None = None,
) -> NDArray[np.intp]:
    """Indices of the samples nearest to snapshot times ``t_start + k / rate_hz``.

    Parameters
    ----------
    t_s : ndarray, shape (N,)
        Increasing sample times, s.
    rate_hz : float
        Snapshot rate, Hz (2 Hz in Figs. 18 and 22 of seed 000).
    t_start_s, t_end_s : float, optional
        Window, s; default the whole recording. Snapshot times are
        ``t_start_s, t_start_s + 1/rate_hz, ...`` up to and including ``t_end_s``.

    Returns
    -------
    ndarray of int
        Strictly increasing sample indices (duplicates removed when the samples are
        sparser than the snapshots; samples farther than half a snapshot period from
        every snapshot time are not used).
    """
    if rate_hz <= 0:
        raise ValueError(f"rate_hz must be positive, got {rate_hz}")
    t = np.asarray(t_s, dtype=np.float64)
    if t.size == 0:
        return np.empty(0, dtype=np.intp)
    t0 = float(t[0]) if t_start_s is None else float(t_start_s)
    t1 = float(t[-1]) if t_end_s is None else float(t_end_s)
    if t1 < t0:
        return np.empty(0, dtype=np.intp)
    period = 1.0 / rate_hz
    n = samples_in_span(t1 - t0, rate_hz)
    targets = t0 + period * np.arange(n)
    right = np.clip(np.searchsorted(t, targets), 0, t.size - 1)
    left = np.clip(right - 1, 0, t.size - 1)
    nearest = np.where(np.abs(t[left] - targets) <= np.abs(t[right] - targets), left, right)
    close = np.abs(t[nearest] - targets) <= 0.5 * period
    return np.unique(nearest[close]).astype(np.intp)


def main_travel_direction(p_W: NDArray[np.float64]) -> NDArray[np.float64]:
    """Unit horizontal direction (2,) along which the path extends most (x-y PCA).

    The sign is chosen so that the point farthest from the start has a positive
    coordinate; for a path with no horizontal extent the x axis is returned.
    """
    xy = np.asarray(p_W, dtype=np.float64)[:, :2]
    xy = xy[np.all(np.isfinite(xy), axis=1)]
    if xy.shape[0] < 2:
        return np.array([1.0, 0.0])
    centred = xy - xy.mean(axis=0)
    if float(np.max(np.abs(centred))) < 1e-9:
        return np.array([1.0, 0.0])
    _, _, vt = np.linalg.svd(centred, full_matrices=False)
    d = vt[0] / np.linalg.norm(vt[0])
    rel = xy - xy[0]
    far = rel[int(np.argmax(np.linalg.norm(rel, axis=1)))]
    if float(far @ d) < 0.0:
        d = -d
    return np.asarray(d)


def along_track_m(
    p_W: NDArray[np.float64], direction: NDArray[np.float64], origin_xy: NDArray[np.float64]
) -> NDArray[np.float64]:
    """Horizontal distance along ``direction`` from ``origin_xy``, m, shape (N,)."""
    return np.asarray((np.asarray(p_W)[:, :2] - origin_xy) @ direction)
