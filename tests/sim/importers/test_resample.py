"""Common time grid of logged signals (sim/importers/resample.py ``time_grid``)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sim.importers.resample import time_grid


@pytest.mark.parametrize("n_ulps", [-4, -1, 0, 1, 4])
@pytest.mark.parametrize(("t0_s", "t1_s", "rate_hz", "n"), [
    (0.0, 0.1 + 0.2, 10.0, 4),      # 0.30000000000000004 s: 3 periods -> 4 points
    (0.4, 0.7, 10.0, 4),            # 0.7 - 0.4 = 0.29999999999999993 s: also 4
    (12.34, 72.34, 50.0, 3001),     # a minute at 50 Hz
])  # fmt: skip
def test_overlap_of_whole_periods_ends_on_its_last_sample(
    n_ulps: int, t0_s: float, t1_s: float, rate_hz: float, n: int
) -> None:
    # GIVEN signals overlapping on [t0, t1], a whole number of periods long up to rounding,
    # with the end nudged a few ulps; THEN the grid has the hand-counted points, starts at t0
    # and its last point is t1 to far better than a period
    t1 = t1_s
    for _ in range(abs(n_ulps)):
        t1 = float(np.nextafter(t1, math.inf if n_ulps > 0 else -math.inf))
    t = time_grid([t0_s, t0_s - 1.0], [t1, t1 + 1.0], rate_hz)
    assert t.size == n
    assert t[0] == t0_s
    assert abs(t[-1] - t1_s) < 1e-9


def test_a_partial_period_at_the_end_is_dropped() -> None:
    # 0.35 s at 10 Hz: points at 0, 0.1, 0.2, 0.3 only
    assert time_grid([0.0], [0.35], 10.0).size == 4
