"""IEC 61400-1 (ed. 3, Annex C) Kaimal turbulence as a rational (sum-of-first-order) model.

Normal turbulence model (NTM, §6.3.1.3) at hub height ``z_hub`` with hub wind ``V_hub``:

    sigma_1 = I_ref (0.75 V_hub + 5.6),  sigma_2 = 0.8 sigma_1,  sigma_3 = 0.5 sigma_1
    Lambda_1 = 0.7 min(z_hub, 60 m),  L_1 = 8.1 Lambda_1,  L_2 = 2.7 Lambda_1,  L_3 = 0.66 Lambda_1
    S_k(f) = 4 sigma_k^2 (L_k / V) / (1 + 6 f L_k / V)^(5/3)        (one-sided, per Hz)

with I_ref = 0.16 / 0.14 / 0.12 for turbulence classes A / B / C. The spectrum is the
standard's Eulerian (fixed-point) one with convection speed V_hub; for a vehicle moving
through the frozen field we use V = V_eff (>= V_hub) in L_k / V, the same rule as for the
MIL models (an approximation: the standard does not define a moving observer).

The -5/3 law is not rational; we represent each component as a sum of independent
Ornstein-Uhlenbeck processes with time constants ``beta_i L_k / V`` and variance fractions
``c_i`` (:data:`OU_BETA`, :data:`OU_FRACTION`, a non-negative least-squares fit of
4 / (1 + 6 x)^(5/3), x = f L / V, on 1e-5 <= x <= 1e4, fractions summing to 1): the fitted
spectrum is within 0.1 dB of Kaimal's over that whole range (tested) and the variance is
exact. Each OU term is then discretised exactly like the MIL filters. The rotational
components use the MIL-F-8785C p, q, r filters on these v, w components with
sigma_w = sigma_3 and L_w = L_3 (IEC 61400-1 defines none).
"""

from __future__ import annotations

import math

import numpy as np

from sim.wind.forms import (
    NOISE_INTENSITY,
    Block,
    StateSpace,
    assemble_forming_filters,
    p_gust_filter,
)

IREF = {"A": 0.16, "B": 0.14, "C": 0.12}
"""Reference turbulence intensity I_ref of the IEC 61400-1 turbulence classes."""
KAIMAL = "kaimal-iec-61400-1"
OU_BETA = tuple(10.0 ** (-5.0 + 0.5 * i) for i in range(13))
OU_FRACTION = (
    2.352791e-04, 3.823444e-04, 8.603957e-04, 1.831460e-03, 3.978082e-03, 8.595414e-03,
    1.894090e-02, 4.323333e-02, 1.084201e-01, 2.941814e-01, 4.106749e-01, 8.943608e-02,
    1.923042e-02,
)  # fmt: skip


def kaimal_parameters(
    turbine_class: str, V_hub_mps: float, z_hub_m: float
) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """``((sigma_1, sigma_2, sigma_3) m/s, (L_1, L_2, L_3) m)`` of the NTM (module docstring)."""
    s1 = IREF[turbine_class] * (0.75 * V_hub_mps + 5.6)
    lam = 0.7 * min(z_hub_m, 60.0)
    return (s1, 0.8 * s1, 0.5 * s1), (8.1 * lam, 2.7 * lam, 0.66 * lam)


def kaimal_psd_one_sided_hz(
    f_hz: np.ndarray, sigma_mps: float, L_m: float, V_mps: float
) -> np.ndarray:
    """IEC 61400-1 Kaimal spectrum S_k(f), one-sided, (m/s)^2/Hz."""
    T = L_m / V_mps
    return 4.0 * sigma_mps**2 * T / (1.0 + 6.0 * np.asarray(f_hz, dtype=float) * T) ** (5.0 / 3.0)


def _ou_sum(sigma: float, L: float, V: float) -> Block:
    """Independent OU terms x_i' = -x_i / tau_i + b_i n_i, y = sum x_i, Var = sigma^2."""
    n = len(OU_BETA)
    A = np.zeros((n, n))
    B = np.zeros((n, n))
    for i, (beta, c) in enumerate(zip(OU_BETA, OU_FRACTION, strict=True)):
        tau = beta * L / V
        A[i, i] = -1.0 / tau
        # stationary variance of the OU term: b^2 q tau / 2 = c sigma^2
        B[i, i] = math.sqrt(2.0 * c * sigma**2 / (NOISE_INTENSITY * tau))
    return A, B, np.ones((1, n))


def kaimal_model(
    turbine_class: str,
    V_hub_mps: float,
    z_hub_m: float,
    V_mps: float,
    span_m: float,
    rotational: bool = True,
) -> StateSpace:
    """State-space Kaimal model: outputs u, v, w (m/s), p, q, r (rad/s) in the turbulence
    frame; ``V_mps`` is the frozen-field speed (>= ``V_hub_mps`` by the V_eff rule)."""
    if V_mps <= 0.0 or span_m <= 0.0:
        raise ValueError("airspeed and span must be > 0")
    sig, L = kaimal_parameters(turbine_class, V_hub_mps, z_hub_m)
    u, v, w = (_ou_sum(s, ell, V_mps) for s, ell in zip(sig, L, strict=True))
    p = p_gust_filter(sig[2], L[2], V_mps, span_m) if rotational else None
    return assemble_forming_filters(u, v, w, p, V_mps, span_m)
