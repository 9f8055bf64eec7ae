"""Decisions on a sampling grid that do not hang on the last bit of a float.

Times are sums and products of binary fractions (``k / rate_hz``, cumulative block durations),
so a value that is a grid point or a block boundary in exact arithmetic lands a few ulps either
side of it, and ``floor``, ``ceil`` or ``searchsorted`` would decide on that last bit -- which
differs between CPUs, libm builds and SIMD paths (the blade-surface split of issue 19). Every
such decision in the twin goes through this module and resolves a tie the same way on every
machine: a value within :data:`GRID_TOL` sample periods (or :data:`TIME_TOL_S` seconds) of a grid
point or boundary counts as exactly on it.

The tolerances are 1e-6 of a period and 1 us: a time of an hour at 1 kHz is 3.6e6 periods with
an ulp of 4.7e-10 periods, so they stand ~2000 ulps clear of rounding (sums of a few thousand
block durations included), and they are far below any physical gap (1 ns at 1 kHz; 1 us
against a 2 ms control period). A tie at that scale is meaningless; only its resolution matters.
No equation of the seeds is implemented here.
"""

from __future__ import annotations

import math
from typing import Final

import numpy as np
from numpy.typing import ArrayLike, NDArray

GRID_TOL: Final = 1e-6
"""Fraction of a sample period within which a value counts as on a grid point."""

TIME_TOL_S: Final = 1e-6
"""Seconds within which a time counts as on a block boundary."""


def samples_in_span(span_s: float, rate_hz: float) -> int:
    """Number of grid points ``0, 1/rate_hz, ...`` in the closed interval ``[0, span_s]``.

    Parameters
    ----------
    span_s : float
        Length of the span, s (>= 0).
    rate_hz : float
        Sample rate, Hz.

    Returns
    -------
    int
        ``floor(span_s * rate_hz) + 1``, a span that is a whole number of periods up to
        rounding including its end point.
    """
    return math.floor(span_s * rate_hz + GRID_TOL) + 1


def samples_to_cover(span_s: float, rate_hz: float) -> int:
    """Number of grid points from 0 needed to reach or pass ``span_s`` (``ceil + 1``).

    A span that is a whole number of periods up to rounding ends on its last point instead of
    adding one more.
    """
    return math.ceil(span_s * rate_hz - GRID_TOL) + 1


def index_at(t_s: float, rate_hz: float) -> int:
    """Index of the last grid point at or before ``t_s`` (a time on a grid point is on it)."""
    return math.floor(t_s * rate_hz + GRID_TOL)


def bin_index(x: ArrayLike, width: float) -> NDArray[np.int64]:
    """``floor(x / width)``, a value on a bin edge (up to rounding) in the bin it opens."""
    return np.floor(np.asarray(x, dtype=float) / width + GRID_TOL).astype(np.int64)


def block_index(starts_s: ArrayLike, t_s: ArrayLike) -> NDArray[np.int64]:
    """Index of the block active at each time, blocks starting at the sorted ``starts_s``.

    A time within :data:`TIME_TOL_S` of a block's start belongs to that block (the block it
    opens), whichever side of the boundary rounding put it. Times before the first start give
    -1 (callers clamp).
    """
    starts = np.asarray(starts_s, dtype=float)
    idx = np.searchsorted(starts, np.asarray(t_s, dtype=float) + TIME_TOL_S, side="right") - 1
    return np.asarray(idx, dtype=np.int64)


ANGLE_TOL_RAD: Final = 1e-9
"""Radians within which two angles, or an angle and a fold boundary, count as equal."""


def wrap_from(x_rad: float, lo_rad: float, period_rad: float) -> float:
    """``x`` shifted by whole periods into ``[lo, lo + period)``, ties at the top going down.

    A value within :data:`ANGLE_TOL_RAD` below the top ``lo + period`` (where ``%`` would
    decide on the last bit between the top and ``lo``) is returned just below ``lo``
    instead, so both sides of the boundary map to the same end; the result is then in
    ``[lo - ANGLE_TOL_RAD, lo + period - ANGLE_TOL_RAD]``.
    """
    y = (x_rad - lo_rad) % period_rad
    if y > period_rad - ANGLE_TOL_RAD:
        y -= period_rad
    return lo_rad + y


def round_half_up(x: float) -> int:
    """Nearest integer to ``x``, a half (up to rounding, :data:`GRID_TOL`) rounding up.

    Python's ``round`` rounds an exact half to even and a half off by one ulp either way,
    so the choice between two equally near integers would hang on the last bit.
    """
    return math.floor(x + 0.5 + GRID_TOL)
