"""A fixed-memory histogram of |lag| samples, exact in count over a whole run.

The real-time loop takes one lag sample per run per tick: 20 flights at 250 ticks/s are
5000 samples a second, 1.5 million in a 300 s benchmark, too many to keep. The histogram
has :data:`N_BINS` logarithmic bins from :data:`LO_MS` to :data:`HI_MS` (plus one below
and one above); a percentile is the upper edge of the bin holding that rank (so it never
under-states the lag, and over-states it by at most one bin width, a factor
``(HI_MS / LO_MS) ** (1 / N_BINS)``, 2.3 % here).
"""

from __future__ import annotations

import math
from typing import Final

LO_MS: Final = 1e-3
"""Lower edge of the first logarithmic bin, ms (1 us)."""
HI_MS: Final = 1e4
"""Upper edge of the last logarithmic bin, ms (10 s)."""
N_BINS: Final = 700
_LOG_LO: Final = math.log(LO_MS)
_SCALE: Final = N_BINS / (math.log(HI_MS) - math.log(LO_MS))


class LagHistogram:
    """Counts of |lag| samples (ms) in logarithmic bins; the exact maximum beside them."""

    def __init__(self) -> None:
        self.counts = [0] * (N_BINS + 2)  # [0]: below LO_MS, [N_BINS + 1]: above HI_MS
        self.n = 0
        self.max_ms = 0.0

    def add(self, lag_ms: float) -> None:
        """Count one sample (its absolute value), ms."""
        a = abs(lag_ms)
        if a > self.max_ms:
            self.max_ms = a
        if a < LO_MS:
            i = 0
        else:
            i = min(N_BINS + 1, 1 + int((math.log(a) - _LOG_LO) * _SCALE))
            if i <= N_BINS and a > self.upper_edge_ms(i):  # rounding at a bin edge
                i += 1
        self.counts[i] += 1
        self.n += 1

    @staticmethod
    def upper_edge_ms(i: int) -> float:
        """Upper edge of bin ``i``, ms (``LO_MS`` for the bin below the range)."""
        return LO_MS * math.exp(i / _SCALE)

    def percentile(self, q: float) -> float | None:
        """The ``q``-th percentile (0..100) of |lag|, ms, rounded up to its bin's upper
        edge and capped at the maximum seen; ``None`` without samples."""
        if self.n == 0:
            return None
        rank = max(1, math.ceil(q / 100.0 * self.n))
        seen = 0
        for i, c in enumerate(self.counts):
            seen += c
            if seen >= rank:
                return min(self.upper_edge_ms(i), self.max_ms)
        return self.max_ms
