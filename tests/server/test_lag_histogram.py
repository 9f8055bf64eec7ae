"""The loop's lag histogram against numpy on the same samples (a second method)."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from server.realtime.lag_histogram import HI_MS, LO_MS, N_BINS, LagHistogram

BIN_RATIO = (HI_MS / LO_MS) ** (1.0 / N_BINS)  # width of one logarithmic bin


@settings(max_examples=60, deadline=None)
@given(
    st.lists(st.floats(min_value=-5e3, max_value=5e3, allow_nan=False), min_size=1, max_size=400),
    st.sampled_from([1.0, 50.0, 90.0, 99.0, 100.0]),
)
def test_percentile_is_numpys_rounded_up_to_its_bin(samples: list[float], q: float) -> None:
    h = LagHistogram()
    for x in samples:
        h.add(x)
    a = np.abs(np.array(samples))
    exact = float(np.percentile(a, q, method="inverted_cdf"))  # the sample of rank ceil(q n)
    got = h.percentile(q)
    assert got is not None
    assert h.n == len(samples) and h.max_ms == float(a.max())
    if exact < LO_MS:
        assert got <= LO_MS  # the bin below the logarithmic range
    else:
        assert exact <= got * (1 + 1e-12)  # never under-states
        assert got <= exact * BIN_RATIO * (1 + 1e-9)  # by at most one bin


def test_hand_counted_percentiles() -> None:
    """100 samples: 98 of 0.5 ms, one of 3 ms, one of 40 ms. Rank 99 (p99) is the 3 ms
    sample, rank 50 a 0.5 ms one, p100 the maximum exactly."""
    h = LagHistogram()
    for x in [0.5] * 98 + [3.0, -40.0]:
        h.add(x)
    p99, p50 = h.percentile(99), h.percentile(50)
    assert p99 is not None and p50 is not None
    assert 3.0 <= p99 <= 3.0 * BIN_RATIO and 0.5 <= p50 <= 0.5 * BIN_RATIO
    assert h.percentile(100) == 40.0 and LagHistogram().percentile(99) is None
    assert math.isclose(BIN_RATIO, 1.0233, rel_tol=1e-3)  # the 2.3 % the docstring states
