"""Exact (zero-order-hold on the noise covariance) discretisation of a forming filter.

For ``x' = A x + B n`` with white noise of intensity ``q`` (E[n n^T] = q I delta), sampling at
step ``h`` gives exactly ``x[k+1] = Ad x[k] + e[k]`` with ``Ad = exp(A h)`` and
``e[k] ~ N(0, Qd)``, ``Qd = int_0^h exp(A t) q B B^T exp(A^T t) dt``. Both come from one
matrix exponential (C. F. Van Loan, "Computing integrals involving the matrix exponential",
IEEE TAC 23(3), 1978): with ``M = [[-A, q B B^T], [0, A^T]] h``, ``exp(M) = [[., G12], [0, G22]]``,
``Ad = G22^T`` and ``Qd = Ad G12``. The discrete process has, at every sample, exactly the
covariance of the continuous one (no Tustin warping, no dependence on ``h``); its
stationary covariance ``P = Ad P Ad^T + Qd`` equals the continuous ``A P + P A^T + Q = 0``.
For stiff filters (``max|eig(A)| h > 10``, e.g. the fastest Kaimal terms at a coarse step)
the same exact pair is computed as ``Ad = exp(A h)``, ``Qd = P - Ad P Ad^T``
(:func:`lyapunov_form`), because Van Loan's block exponential overflows there.

``scipy.linalg`` is imported by the functions that use it, not with the module: a filter
already discretised by an earlier process is read from the memo directory
(:mod:`sim.memo`), so a campaign's workers fly without importing it (~0.3 s).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sim.memo import memoized
from sim.wind.forms import NOISE_INTENSITY, StateSpace


def _sqrt_psd(S: np.ndarray) -> np.ndarray:
    """A square root ``L`` with ``L L^T = S`` of a symmetric positive semi-definite matrix."""
    S = 0.5 * (S + S.T)
    lam, V = np.linalg.eigh(S)
    return V * np.sqrt(np.clip(lam, 0.0, None))


@dataclass(frozen=True)
class DiscreteFilter:
    """A forming filter sampled at ``dt_s``: ``x[k+1] = Ad x[k] + L z[k]``, ``y = C x``,
    ``z[k] ~ N(0, I)``; ``L0 z`` draws a stationary initial state.

    Attributes
    ----------
    Ad, L, C, L0 : ndarray
        Transition, noise square root, output, and stationary-state square root.
    dt_s : float
        Sample step, s.
    outputs : tuple of str
        Output names.
    """

    Ad: np.ndarray
    L: np.ndarray
    C: np.ndarray
    L0: np.ndarray
    dt_s: float
    outputs: tuple[str, ...]

    @property
    def n_states(self) -> int:
        return int(self.Ad.shape[0])

    def stationary_output_covariance(self) -> np.ndarray:
        """Covariance of the outputs of the stationary discrete process, (k, k)."""
        P = self.L0 @ self.L0.T
        return self.C @ P @ self.C.T


def van_loan(A: np.ndarray, Qc: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray]:
    """``(Ad, Qd)`` of ``x' = A x + noise(Qc)`` over a step ``h`` (s); see module docstring."""
    from scipy.linalg import expm

    n = A.shape[0]
    M = np.zeros((2 * n, 2 * n))
    M[:n, :n] = -A
    M[:n, n:] = Qc
    M[n:, n:] = A.T
    G = expm(M * h)
    Ad = G[n:, n:].T
    Qd = Ad @ G[:n, n:]
    return Ad, 0.5 * (Qd + Qd.T)


_CACHE: dict[bytes, DiscreteFilter] = {}
_CACHE_MAX = 64


def discretise(ss: StateSpace, dt_s: float) -> DiscreteFilter:
    """Exact discretisation of ``ss`` (noise intensity :data:`NOISE_INTENSITY`) at ``dt_s``.

    Results are memoised on the exact bytes of (A, B, C, dt): a campaign's thousands of
    flights share one filter (a pure cache; it never changes a result), and in the memo
    directory (:func:`sim.memo.memoized`: the pickled arrays, bit for bit), so a new
    process reads it instead of importing ``scipy.linalg`` and solving again."""
    if not dt_s > 0.0:
        raise ValueError("dt_s must be > 0")
    key = (
        b"|".join([ss.A.tobytes(), ss.B.tobytes(), ss.C.tobytes(), np.float64(dt_s).tobytes()])
        + repr((ss.A.shape, ss.B.shape, ss.outputs)).encode()
    )
    hit = _CACHE.get(key)
    if hit is not None:
        return hit
    if len(_CACHE) >= _CACHE_MAX:
        _CACHE.clear()
    _CACHE[key] = out = _discretise(ss, dt_s)
    return out


def lyapunov_form(A: np.ndarray, Qc: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray]:
    """``(Ad, Qd)`` from ``Ad = exp(A h)`` and ``Qd = P - Ad P Ad^T`` with ``A P + P A^T + Qc = 0``.

    The same exact result as :func:`van_loan` for a stable ``A`` (stationarity of the
    sampled process), and safe for stiff systems with ``|lambda| h >> 1`` where Van Loan's
    block exponential (which contains ``exp(-A h)``) overflows."""
    from scipy.linalg import expm, solve_continuous_lyapunov

    Ad = expm(A * h)
    P = solve_continuous_lyapunov(A, -Qc)
    Qd = P - Ad @ P @ Ad.T
    return Ad, 0.5 * (Qd + Qd.T)


VAN_LOAN_MAX_STIFFNESS = 10.0
"""Largest ``max|eig(A)| h`` for which Van Loan's exponential is used."""


@memoized
def _discretise(ss: StateSpace, dt_s: float) -> DiscreteFilter:
    from scipy.linalg import solve_discrete_lyapunov

    Qc = NOISE_INTENSITY * ss.B @ ss.B.T
    if np.max(np.abs(np.linalg.eigvals(ss.A))) * dt_s <= VAN_LOAN_MAX_STIFFNESS:
        Ad, Qd = van_loan(ss.A, Qc, dt_s)
    else:
        Ad, Qd = lyapunov_form(ss.A, Qc, dt_s)
    P = solve_discrete_lyapunov(Ad, Qd)
    # C order whether computed here or read back from the memo (a pickled non-contiguous
    # view comes back C-ordered): one compiled specialisation of the propagation
    return DiscreteFilter(
        np.ascontiguousarray(Ad), _sqrt_psd(Qd), ss.C.copy(), _sqrt_psd(P), float(dt_s), ss.outputs
    )
