"""Significance of a residual in frequency bands (motor lag, latency: a few Hz).

The 1 s low-pass of :mod:`sim.diagnosis.locate` judges the slow residual; a first-order
motor lag or a latency of tens of ms leaves a residual ``-tau dF/dt`` that lives where the
thrust changes, at 1-20 Hz, and averages out over 1 s. Each axis's residual is band-passed
(zero-phase 4th-order Butterworth, ``BANDS_HZ`` = 1-5 Hz and 5-20 Hz) and compared with its
own noise level in that band:

- the band-passed residual's mean power is cut into ``WINDOW_S`` = 2 s windows;
- noise level = the power of the quietest windows (the ``QUIET_QUANTILE`` = 20 % quantile
  of the window powers, divided by the same quantile of a chi-square variable with the
  window's degrees of freedom ``2 B T``, so a stationary noise has z ~ 1): noise is there in
  every window, a manoeuvre-driven residual only where the manoeuvres are;
- ``z = sqrt(mean power / noise power)``; z > 3 is significant (as the low-pass test).

A residual that is equally strong all the time is judged by the low-pass test, not here
(this test is conservative for it); a band above the Nyquist frequency is skipped.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from scipy.signal import butter, sosfiltfilt
from scipy.stats import chi2

BANDS_HZ: tuple[tuple[float, float], ...] = ((1.0, 5.0), (5.0, 20.0))
WINDOW_S = 2.0
QUIET_QUANTILE = 0.2


def band_label(band: tuple[float, float]) -> str:
    return f"{band[0]:g}-{band[1]:g} Hz"


def bandpass(y: NDArray[np.float64], dt_s: float, band: tuple[float, float]) -> NDArray:
    """Zero-phase Butterworth band-pass along axis 0 (``band`` in Hz)."""
    sos = butter(4, band, btype="bandpass", fs=1.0 / dt_s, output="sos")
    return sosfiltfilt(sos, y, axis=0)


def band_z(r: NDArray[np.float64], dt_s: float, band: tuple[float, float]) -> NDArray | None:
    """(n_axes,) significance of ``r`` (N, n_axes) in ``band`` (module docstring), or None
    when the band is not resolved (above Nyquist) or the recording is shorter than five
    windows."""
    fs = 1.0 / dt_s
    nw = round(WINDOW_S / dt_s)
    if band[1] >= 0.45 * fs or r.shape[0] < 5 * nw:
        return None
    x = bandpass(r, dt_s, band)
    n = (x.shape[0] // nw) * nw
    p = np.mean(x[:n].reshape(-1, nw, x.shape[1]) ** 2, axis=1)  # (windows, axes)
    dof = max(2.0 * (band[1] - band[0]) * WINDOW_S, 1.0)
    q = float(chi2.ppf(QUIET_QUANTILE, dof) / dof)
    noise = np.maximum(np.quantile(p, QUIET_QUANTILE, axis=0) / q, 1e-300)
    return np.sqrt(np.mean(x**2, axis=0) / noise)


def band_significance(r: NDArray[np.float64], dt_s: float) -> dict[str, list[float]]:
    """Band label -> per-axis z for every resolved band."""
    out = {}
    for b in BANDS_HZ:
        z = band_z(r, dt_s, b)
        if z is not None:
            out[band_label(b)] = [float(v) for v in z]
    return out
