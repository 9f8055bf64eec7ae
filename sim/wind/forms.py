"""Forming filters of the standard turbulence models as continuous state-space systems.

Every model is a linear system ``x' = A x + B n``, ``y = C x`` driven by independent white
noises ``n`` of two-sided intensity ``pi`` (E[n(t) n(s)] = pi delta(t - s)); with that drive
the MIL transfer functions below give output variances sigma^2 (field notes: driving the
pi-form gains with unit noise instead is the common x0.564 mistake). Outputs, in the
turbulence frame T (x_T along the vehicle's motion through the air, z_T up):
``u, v, w`` (m/s) and the rotational components ``p, q, r`` (rad/s).

Dryden, MIL-F-8785C (L_v = L_u, L_w = h):
    H_u = sigma_u sqrt(2 L_u / (pi V)) / (1 + (L_u/V) s)
    H_v = sigma_v sqrt(L_v / (pi V)) (1 + sqrt(3) (L_v/V) s) / (1 + (L_v/V) s)^2   (same for w)
Dryden, MIL-HDBK-1797 (L_v = L_u/2, L_w = h/2):
    H_v = sigma_v sqrt(2 L_v / (pi V)) (1 + 2 sqrt(3) (L_v/V) s) / (1 + 2 (L_v/V) s)^2
von Karman rational approximations (MIL-HDBK-1797 / MIL-F-8785C), with L' = L (8785C) or
2 L (1797) in the v, w forms:
    H_u = sigma_u sqrt(2 L_u/(pi V)) (1 + 0.25 (L_u/V) s)
          / (1 + 1.357 (L_u/V) s + 0.1987 (L_u/V)^2 s^2)
    H_v = sigma_v sqrt(L'/(pi V)) (1 + 2.7478 (L'/V) s + 0.3398 (L'/V)^2 s^2)
          / (1 + 2.9958 (L'/V) s + 1.9754 (L'/V)^2 s^2 + 0.1539 (L'/V)^3 s^3)
    (gains scaled by VK_U_GAIN, VK_VW_GAIN so that the variance is exactly sigma^2)
Rotational components (both standards; b the wingspan, L_w' = L_w (8785C) or 2 L_w (1797)):
    H_p = sigma_w sqrt(0.8 / V) (pi / (4 b))^(1/6) / (L_w'^(1/3) (1 + (4 b / (pi V)) s))
    q = -(s / V) / (1 + (4 b / (pi V)) s) w,      r = +(s / V) / (1 + (3 b / (pi V)) s) v
The signs of q and r follow from the frozen field (d/dx = (1/V) d/dt along x_T) and the
rigid-rotation reading of the air's rotation that the vehicle models use
(v_air(r) = v_air(0) + w_air x r gives w_air_y = -dw/dx, w_air_z = +dv/dx). Each derivative
filter is realised without differentiating noise: s / (1 + T s) = (1 - 1 / (1 + T s)) / T.

The two standards' forms describe the same spectra (tested); both are offered because
tools and papers quote either. The IEC 61400-1 Kaimal model is built in
:mod:`sim.wind.kaimal` from the same pieces.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sim.wind.mil import TurbulenceScales

NOISE_INTENSITY = math.pi
"""Two-sided intensity of every driving white noise (see module docstring)."""
OUTPUTS = ("u", "v", "w", "p", "q", "r")

DRYDEN_8785C = "dryden-mil-f-8785c"
DRYDEN_1797 = "dryden-mil-hdbk-1797"
VON_KARMAN_8785C = "von-karman-mil-f-8785c"
VON_KARMAN_1797 = "von-karman-mil-hdbk-1797"
MIL_MODELS = (DRYDEN_8785C, DRYDEN_1797, VON_KARMAN_8785C, VON_KARMAN_1797)

VK_U_GAIN = 1.0 / math.sqrt(0.968713735819303)
"""The von Karman rational forms have output variance 0.9687 sigma_u^2 (u) and
0.9623 sigma^2 (v, w) (integral of |H|^2, computed once by quadrature; tested): we scale
their gains by these factors so the variance is exactly sigma^2. The spectral shape is
unchanged (it stays within ~1 dB of the exact von Karman spectrum, tested)."""
VK_VW_GAIN = 1.0 / math.sqrt(0.962335912414614)


Block = tuple[np.ndarray, np.ndarray, np.ndarray]
"""(A, B, C) of one forming filter."""


@dataclass(frozen=True)
class StateSpace:
    """``x' = A x + B n``, ``y = C x``; ``n`` white, intensity :data:`NOISE_INTENSITY` each.

    Attributes
    ----------
    A : ndarray (n, n)
    B : ndarray (n, m)
    C : ndarray (k, n)
    outputs : tuple of str
        Names of the k outputs.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    outputs: tuple[str, ...]

    @property
    def n_states(self) -> int:
        return int(self.A.shape[0])

    def frequency_response(self, omega_radps: np.ndarray) -> np.ndarray:
        """H(j omega) of every output to every noise input, shape (len(omega), k, m)."""
        n = self.n_states
        out = np.empty((len(omega_radps), self.C.shape[0], self.B.shape[1]), dtype=complex)
        eye = np.eye(n)
        for i, w in enumerate(omega_radps):
            out[i] = self.C @ np.linalg.solve(1j * w * eye - self.A, self.B)
        return out

    def psd_one_sided_hz(self, f_hz: np.ndarray) -> np.ndarray:
        """One-sided PSD of each output in units^2/Hz (integrates to the variance over
        f >= 0), shape (len(f), k): ``2 * intensity * sum_m |H_km(j 2 pi f)|^2``.

        (Two-sided in omega the output PSD is ``intensity |H|^2`` with the variance
        ``(1/2pi) int S d omega``; folding negative frequencies and changing to Hz gives
        the factor 2.)"""
        H = self.frequency_response(2.0 * math.pi * np.asarray(f_hz, dtype=float))
        return 2.0 * NOISE_INTENSITY * np.sum(np.abs(H) ** 2, axis=2)


def _ss(num: list[float], den: list[float]) -> Block:
    """Controllable canonical realisation of num(s)/den(s) (ascending powers of s), strictly
    proper: the realisation ``scipy.signal.tf2ss`` returns (tested against it), written
    out because importing scipy.signal costs ~0.6 s of every campaign's start-up."""
    n = len(den) - 1
    if n < 1 or len(num) > n:
        raise ValueError("forming filter must be strictly proper")
    a = np.array(den[::-1], dtype=float)  # descending powers
    a = a / a[0]
    b = np.zeros(n)
    b[n - len(num) :] = np.array(num[::-1], dtype=float) / den[-1]
    A = np.zeros((n, n))
    A[0, :] = -a[1:]
    A[1:, :-1] = np.eye(n - 1)
    B = np.zeros((n, 1))
    B[0, 0] = 1.0
    return A, B, b.reshape(1, n)


def _with_derivative(A: np.ndarray, B: np.ndarray, C: np.ndarray, T_s: float, gain: float) -> Block:
    """Append z' = (y - z)/T to the system of y; returns (A, B, C) with C rows [y, d]
    where d = gain (y - z) / T = gain s / (1 + T s) y."""
    n = A.shape[0]
    Aa = np.zeros((n + 1, n + 1))
    Aa[:n, :n] = A
    Aa[n, :n] = C[0] / T_s
    Aa[n, n] = -1.0 / T_s
    Ba = np.vstack([B, np.zeros((1, B.shape[1]))])
    Ca = np.zeros((2, n + 1))
    Ca[0, :n] = C[0]
    Ca[1, :n] = gain * C[0] / T_s
    Ca[1, n] = -gain / T_s
    return Aa, Ba, Ca


def _block_diag(blocks: list[Block]) -> Block:
    n = sum(b[0].shape[0] for b in blocks)
    m = sum(b[1].shape[1] for b in blocks)
    k = sum(b[2].shape[0] for b in blocks)
    A = np.zeros((n, n))
    B = np.zeros((n, m))
    C = np.zeros((k, n))
    i = j = r = 0
    for a, b, c in blocks:
        ni, mi, ki = a.shape[0], b.shape[1], c.shape[0]
        A[i : i + ni, i : i + ni] = a
        B[i : i + ni, j : j + mi] = b
        C[r : r + ki, i : i + ni] = c
        i, j, r = i + ni, j + mi, r + ki
    return A, B, C


def assemble_forming_filters(
    u: Block,
    v: Block,
    w: Block,
    p: Block | None,
    V_mps: float,
    span_m: float,
) -> StateSpace:
    """Stack u, v(+r), w(+q), p into one system with outputs u, v, w, p, q, r."""
    if p is None:
        A, B, C = _block_diag([u, v, w])
        C6 = np.zeros((6, C.shape[1]))
        C6[:3] = C
        return StateSpace(A, B, C6, OUTPUTS)
    vr = _with_derivative(*v, T_s=3.0 * span_m / (math.pi * V_mps), gain=1.0 / V_mps)
    wq = _with_derivative(*w, T_s=4.0 * span_m / (math.pi * V_mps), gain=-1.0 / V_mps)
    A, B, C = _block_diag([u, vr, wq, p])
    # block output rows: u, v, r, w, q, p -> reorder to u, v, w, p, q, r
    order = [0, 1, 3, 5, 4, 2]
    return StateSpace(A, B, C[order], OUTPUTS)


def p_gust_filter(sigma_w: float, L_w_eff: float, V: float, b: float) -> Block:
    """Forming filter of the roll-rate gust p (module docstring; ``L_w_eff`` = L_w', m; V, m/s;
    wingspan b, m)."""
    g = sigma_w * math.sqrt(0.8 / V) * (math.pi / (4.0 * b)) ** (1.0 / 6.0) / L_w_eff ** (1 / 3)
    return _ss([g], [1.0, 4.0 * b / (math.pi * V)])


def mil_model(
    model: str,
    scales: TurbulenceScales,
    V_mps: float,
    span_m: float,
    rotational: bool = True,
) -> StateSpace:
    """Forming filters of a MIL turbulence model (names :data:`MIL_MODELS`).

    Parameters
    ----------
    model : str
        One of :data:`MIL_MODELS`.
    scales : TurbulenceScales
        Intensities and lengths **in that model's convention** (``scales_8785c`` for the
        ``-mil-f-8785c`` forms, ``scales_1797`` for the ``-mil-hdbk-1797`` forms).
    V_mps : float
        Frozen-field airspeed, m/s (> 0).
    span_m : float
        Wingspan b for the rotational components, m (> 0).
    rotational : bool
        Include p, q, r (else those outputs are zero).

    Returns
    -------
    StateSpace
        Outputs u, v, w (m/s), p, q, r (rad/s) in the turbulence frame.
    """
    if V_mps <= 0.0 or span_m <= 0.0:
        raise ValueError("airspeed and span must be > 0")
    V = V_mps
    s = scales
    Tu = s.L_u_m / V
    if model in (DRYDEN_8785C, DRYDEN_1797):
        u = _ss([s.sigma_u_mps * math.sqrt(2.0 * s.L_u_m / (math.pi * V))], [1.0, Tu])
        lat = []
        for sig, L in ((s.sigma_v_mps, s.L_v_m), (s.sigma_w_mps, s.L_w_m)):
            Lp = L if model == DRYDEN_8785C else 2.0 * L
            T = Lp / V
            g = sig * math.sqrt(Lp / (math.pi * V))
            lat.append(_ss([g, g * math.sqrt(3.0) * T], [1.0, 2.0 * T, T * T]))
    elif model in (VON_KARMAN_8785C, VON_KARMAN_1797):
        g = VK_U_GAIN * s.sigma_u_mps * math.sqrt(2.0 * s.L_u_m / (math.pi * V))
        u = _ss([g, 0.25 * g * Tu], [1.0, 1.357 * Tu, 0.1987 * Tu * Tu])
        lat = []
        for sig, L in ((s.sigma_v_mps, s.L_v_m), (s.sigma_w_mps, s.L_w_m)):
            Lp = L if model == VON_KARMAN_8785C else 2.0 * L
            T = Lp / V
            g = VK_VW_GAIN * sig * math.sqrt(Lp / (math.pi * V))
            lat.append(
                _ss(
                    [g, 2.7478 * g * T, 0.3398 * g * T * T],
                    [1.0, 2.9958 * T, 1.9754 * T * T, 0.1539 * T**3],
                )
            )
    else:
        raise ValueError(f"unknown turbulence model {model!r}")
    p = None
    if rotational:
        L_w_eff = s.L_w_m if model in (DRYDEN_8785C, VON_KARMAN_8785C) else 2.0 * s.L_w_m
        p = p_gust_filter(s.sigma_w_mps, L_w_eff, V, span_m)
    return assemble_forming_filters(u, lat[0], lat[1], p, V, span_m)


def dryden_psd_one_sided_hz(
    component: str, f_hz: np.ndarray, sigma_mps: float, L_m: float, V_mps: float
) -> np.ndarray:
    """Textbook Dryden spectrum (MIL-F-8785C convention), one-sided in Hz, (m/s)^2/Hz.

    Phi_u(Omega) = sigma^2 (2L/pi) / (1 + (L Omega)^2),
    Phi_v,w(Omega) = sigma^2 (L/pi) (1 + 3 (L Omega)^2) / (1 + (L Omega)^2)^2, Omega = 2 pi f / V,
    one-sided in Omega; per Hz: P(f) = (2 pi / V) Phi(2 pi f / V).
    """
    Om = 2.0 * math.pi * np.asarray(f_hz, dtype=float) / V_mps
    x = (L_m * Om) ** 2
    if component == "u":
        phi = sigma_mps**2 * (2.0 * L_m / math.pi) / (1.0 + x)
    else:
        phi = sigma_mps**2 * (L_m / math.pi) * (1.0 + 3.0 * x) / (1.0 + x) ** 2
    return 2.0 * math.pi / V_mps * phi


def von_karman_psd_one_sided_hz(
    component: str, f_hz: np.ndarray, sigma_mps: float, L_m: float, V_mps: float
) -> np.ndarray:
    """Textbook von Karman spectrum (MIL-F-8785C convention), one-sided in Hz, (m/s)^2/Hz.

    Phi_u = sigma^2 (2L/pi) / (1 + (1.339 L Omega)^2)^(5/6),
    Phi_v,w = sigma^2 (L/pi) (1 + 8/3 (1.339 L Omega)^2) / (1 + (1.339 L Omega)^2)^(11/6).
    """
    Om = 2.0 * math.pi * np.asarray(f_hz, dtype=float) / V_mps
    x = (1.339 * L_m * Om) ** 2
    if component == "u":
        phi = sigma_mps**2 * (2.0 * L_m / math.pi) / (1.0 + x) ** (5.0 / 6.0)
    else:
        phi = sigma_mps**2 * (L_m / math.pi) * (1.0 + 8.0 / 3.0 * x) / (1.0 + x) ** (11.0 / 6.0)
    return 2.0 * math.pi / V_mps * phi
