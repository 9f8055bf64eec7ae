"""The forming filters' state-space realisation (sim.wind.forms._ss).

GIVEN a strictly proper transfer function num(s)/den(s)
WHEN it is realised by ``_ss``
THEN (A, B, C) equal scipy.signal.tf2ss's controllable canonical form and
C (sI - A)^-1 B reproduces num(s)/den(s) at every frequency.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.signal import tf2ss

from sim.wind.forms import _ss

coef = st.floats(0.05, 20.0)


@settings(max_examples=60, deadline=None)
@given(n=st.integers(1, 4), data=st.data())
def test_realisation_matches_tf2ss_and_the_transfer_function(n: int, data: st.DataObject) -> None:
    poles = [-data.draw(coef) for _ in range(n)]  # stable, as every forming filter is
    den = list(np.poly(poles)[::-1] * data.draw(coef))  # ascending powers of s
    num = [data.draw(coef) for _ in range(data.draw(st.integers(1, n)))]
    A, B, C = _ss(num, den)
    A0, B0, C0, D0 = tf2ss(np.array(num[::-1]), np.array(den[::-1]))
    np.testing.assert_allclose(A, A0, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(B, B0, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(C, C0, rtol=1e-12, atol=1e-12)
    assert np.all(D0 == 0.0)
    for w in (0.01, 0.3, 1.0, 7.0):
        s = 1j * w
        H = (C @ np.linalg.solve(s * np.eye(n) - A, B))[0, 0]
        H0 = np.polyval(num[::-1], s) / np.polyval(den[::-1], s)
        assert H == pytest.approx(H0, rel=1e-9)


def test_improper_filter_is_refused() -> None:
    with pytest.raises(ValueError, match="strictly proper"):
        _ss([1.0, 2.0], [1.0, 3.0])
