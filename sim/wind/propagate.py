"""Run a discretised forming filter over pre-drawn standard normals (compiled loop).

``y[k] = C x[k]``, ``x[k+1] = Ad x[k] + L z[k]``: the only randomness is ``z``, drawn by the
caller from the scenario's seeded ``numpy.random.Generator`` (:mod:`sim.wind.turbulence`).
Zero entries of the (block-diagonal) matrices are skipped.
"""

from __future__ import annotations

import numpy as np

from sim.jit import kernel


@kernel
def propagate(Ad, L, C, x, z, y) -> None:
    """Fill ``y`` (N, k) from state ``x`` (n,) and normals ``z`` (N, n); ``x`` is advanced
    in place to the state after the last sample."""
    n = x.shape[0]
    k = C.shape[0]
    N = z.shape[0]
    # sparse (row, col, value) triplets of the three matrices
    ai = np.nonzero(Ad)
    li = np.nonzero(L)
    ci = np.nonzero(C)
    a_r, a_c = ai[0], ai[1]
    l_r, l_c = li[0], li[1]
    c_r, c_c = ci[0], ci[1]
    a_v = np.empty(a_r.shape[0])
    for t in range(a_r.shape[0]):
        a_v[t] = Ad[a_r[t], a_c[t]]
    l_v = np.empty(l_r.shape[0])
    for t in range(l_r.shape[0]):
        l_v[t] = L[l_r[t], l_c[t]]
    c_v = np.empty(c_r.shape[0])
    for t in range(c_r.shape[0]):
        c_v[t] = C[c_r[t], c_c[t]]
    xn = np.empty(n)
    for s in range(N):
        for j in range(k):
            y[s, j] = 0.0
        for t in range(c_r.shape[0]):
            y[s, c_r[t]] += c_v[t] * x[c_c[t]]
        for i in range(n):
            xn[i] = 0.0
        for t in range(a_r.shape[0]):
            xn[a_r[t]] += a_v[t] * x[a_c[t]]
        for t in range(l_r.shape[0]):
            xn[l_r[t]] += l_v[t] * z[s, l_c[t]]
        for i in range(n):
            x[i] = xn[i]
