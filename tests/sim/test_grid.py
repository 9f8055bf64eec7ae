"""Grid and fold decisions (sim/grid.py) do not hang on the last bit of a float: a value a few
ulps either side of a grid point, block boundary, fold or half gives the answer of the exact
value, which each test states by hand."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from sim.grid import (
    bin_index,
    block_index,
    index_at,
    round_half_up,
    samples_in_span,
    samples_to_cover,
    wrap_from,
)

RATES_HZ = st.sampled_from([1.0, 2.0, 10.0, 50.0, 100.0, 250.0, 500.0, 1000.0])
ULPS = st.integers(min_value=-4, max_value=4)


def ulps(x: float, n: int) -> float:
    """``x`` moved by ``n`` ulps (negative: down)."""
    for _ in range(abs(n)):
        x = float(np.nextafter(x, math.inf if n > 0 else -math.inf))
    return x


@settings(max_examples=300, deadline=None)
@given(k=st.integers(0, 3_600_000), rate=RATES_HZ, n=ULPS)
def test_a_span_of_k_periods_has_k_plus_one_points_whatever_its_last_bit(
    k: int, rate: float, n: int
) -> None:
    span = ulps(k / rate, n)
    assert samples_in_span(span, rate) == k + 1
    assert samples_to_cover(span, rate) == k + 1
    assert index_at(span, rate) == k


def test_sums_of_decimal_durations_land_on_their_grid_point() -> None:
    # 0.1 + 0.2 = 0.30000000000000004 and 0.7 - 0.4 = 0.29999999999999993 are both three
    # periods at 10 Hz: four grid points 0, 0.1, 0.2, 0.3; the last sample index is 3
    for span in (0.1 + 0.2, 0.7 - 0.4, 0.3):
        assert samples_in_span(span, 10.0) == 4
        assert samples_to_cover(span, 10.0) == 4
        assert index_at(span, 10.0) == 3
    # clearly between grid points nothing changes: 0.35 s at 10 Hz
    assert samples_in_span(0.35, 10.0) == 4
    assert samples_to_cover(0.35, 10.0) == 5


@settings(max_examples=200, deadline=None)
@given(k=st.integers(-1000, 1000), n=ULPS, width=st.sampled_from([0.5, 1.0, 2.0, 0.1]))
def test_a_value_on_a_bin_edge_opens_its_bin(k: int, n: int, width: float) -> None:
    assert int(bin_index([ulps(k * width, n)], width)[0]) == k


@settings(max_examples=200, deadline=None)
@given(
    durations=st.lists(st.sampled_from([0.1, 0.2, 0.3, 1.5, 2.7, 10.0]), min_size=2, max_size=8),
    n=ULPS,
)
def test_a_time_on_a_block_start_belongs_to_the_block_it_opens(
    durations: list[float], n: int
) -> None:
    starts = np.concatenate([[0.0], np.cumsum(durations)])[:-1]
    for i, s in enumerate(starts):
        assert int(block_index(starts, [ulps(float(s), n)])[0]) == i
        # the middle of the block, clearly inside
        assert int(block_index(starts, [float(s) + 0.5 * durations[i]])[0]) == i
    assert int(block_index(starts, [-1.0])[0]) == -1


@settings(max_examples=200, deadline=None)
@given(n=ULPS, k=st.integers(-3, 3))
def test_wrap_resolves_the_fold_to_its_lower_end(n: int, k: int) -> None:
    # [-pi/2, pi/2) with period pi: +pi/2 (+ whole periods), a few ulps either side, folds to
    # -pi/2 up to those ulps, never to +pi/2
    x = ulps(math.pi / 2 + k * math.pi, n)
    y = wrap_from(x, -math.pi / 2, math.pi)
    assert abs(y + math.pi / 2) < 1e-12
    # well inside, it is the plain fold: 0.3 + k pi -> 0.3
    assert abs(wrap_from(0.3 + k * math.pi, -math.pi / 2, math.pi) - 0.3) < 1e-12


@settings(max_examples=200, deadline=None)
@given(k=st.integers(-1000, 1000), n=ULPS)
def test_a_half_rounds_up_whatever_its_last_bit(k: int, n: int) -> None:
    # the same quotient the planner forms: (k + 1/2) turns of 2 pi divided by 2 pi
    x = ulps(((k + 0.5) * 2.0 * math.pi) / (2.0 * math.pi), n)
    assert round_half_up(x) == k + 1
    assert round_half_up(k + 0.3) == k
    assert round_half_up(k + 0.7) == k + 1
