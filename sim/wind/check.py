"""Verification of generated turbulence against the analytic spectra (``twin wind-check``).

A long record is generated chunk by chunk at the requested step with the scenario's
forming filters (the very code a flight uses) and reduced on the fly to

- the sample variance of each output, compared with sigma^2 (the variance's relative
  standard error for a record of length T is about sqrt(2 tau / T), tau = L / V);
- a Welch PSD (Hann window, 50 % overlap, segments of at least 32 tau_u), one-sided per Hz,
  averaged in logarithmic bands of at least 8 bins over the resolved band
  ``[4 / T_seg, fs / 20]`` and compared in dB with the textbook spectrum of the model
  (Dryden or exact von Karman of MIL-F-8785C, IEC 61400-1 Kaimal) averaged over the same
  bins. The rotational components are compared with their forming filters' spectra.

For von Karman the generator is checked against the MIL rational forms it realises; how
far those forms are from the exact (irrational) spectrum is reported separately
(``rational_vs_exact_db``, up to L_u Omega = 10: the rational forms fall as Omega^-2
instead of Omega^-5/3 beyond that).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from missions.scenarios.schema import WindScenario
from sim.grid import samples_to_cover
from sim.wind.build import FlightConditions, TurbulenceSetup, turbulence_setup
from sim.wind.forms import (
    DRYDEN_1797,
    DRYDEN_8785C,
    VON_KARMAN_1797,
    dryden_psd_one_sided_hz,
    von_karman_psd_one_sided_hz,
)
from sim.wind.kaimal import KAIMAL, kaimal_psd_one_sided_hz
from sim.wind.turbulence import TurbulenceGenerator

LINEAR = ("u", "v", "w")
ROTATIONAL = ("p", "q", "r")


class StreamingWelch:
    """Welch PSD (Hann, 50 % overlap, constant detrend, one-sided density) of a stream."""

    def __init__(self, nperseg: int, fs_hz: float, n_channels: int) -> None:
        self.nperseg = nperseg
        self.hop = nperseg // 2
        self.fs = fs_hz
        self.win = np.hanning(nperseg + 1)[:-1]  # periodic Hann, as scipy.signal.welch
        self.scale = 1.0 / (fs_hz * np.sum(self.win**2))
        self.buf = np.empty((0, n_channels))
        self.acc = np.zeros((nperseg // 2 + 1, n_channels))
        self.count = 0

    def feed(self, x: np.ndarray) -> None:
        self.buf = np.concatenate([self.buf, x]) if self.buf.size else x.copy()
        while self.buf.shape[0] >= self.nperseg:
            seg = self.buf[: self.nperseg]
            seg = seg - seg.mean(axis=0)
            X = np.fft.rfft(seg * self.win[:, None], axis=0)
            self.acc += np.abs(X) ** 2
            self.count += 1
            self.buf = self.buf[self.hop :]

    def result(self) -> tuple[np.ndarray, np.ndarray]:
        """(f_hz, psd) with psd shape (n_freq, n_channels)."""
        if self.count == 0:
            raise ValueError("record shorter than one Welch segment")
        p = self.acc / self.count * self.scale
        p[1:-1] *= 2.0
        return np.fft.rfftfreq(self.nperseg, 1.0 / self.fs), p


def log_bands(f_hz: np.ndarray, f_lo: float, f_hi: float, per_decade: int = 5, min_bins: int = 8):
    """Index arrays of logarithmic bands over [f_lo, f_hi], each with >= min_bins bins."""
    edges = np.logspace(math.log10(f_lo), math.log10(f_hi), 1 + per_decade * 6)
    edges = edges[edges <= f_hi * 1.0000001]
    bands: list[np.ndarray] = []
    start = f_lo
    for e in edges[1:]:
        idx = np.flatnonzero((f_hz >= start) & (f_hz < e))
        if idx.size >= min_bins:
            bands.append(idx)
            start = e
    return bands


def analytic_psd(
    setup: TurbulenceSetup, model_name: str, f_hz: np.ndarray, exact_von_karman: bool = False
) -> np.ndarray:
    """Reference one-sided PSD per Hz, shape (len(f), 6): u, v, w from the textbook spectra
    (Dryden, Kaimal; von Karman: the MIL rational forms, or with ``exact_von_karman`` the
    exact irrational spectrum), p, q, r from their forming filters."""
    e = setup.expected
    V = setup.V_eff_mps
    out = setup.model.psd_one_sided_hz(f_hz)
    for i, c in enumerate(LINEAR):
        sig = e[f"sigma_{c}_mps"]
        L = e[f"L_{c}_m"]
        if model_name == KAIMAL:
            out[:, i] = kaimal_psd_one_sided_hz(f_hz, sig, L, V)
            continue
        if model_name in (DRYDEN_1797, VON_KARMAN_1797) and c != "u":
            L = 2.0 * L  # 1797 lengths are half the 8785C ones for v, w
        if model_name in (DRYDEN_8785C, DRYDEN_1797):
            out[:, i] = dryden_psd_one_sided_hz(c, f_hz, sig, L, V)
        elif exact_von_karman:
            out[:, i] = von_karman_psd_one_sided_hz(c, f_hz, sig, L, V)
        # else von Karman: the rational forms' own spectrum (already in ``out``)
    return out


@dataclass
class CheckResult:
    """Numbers of one verification run (SI units)."""

    model: str
    V_eff_mps: float
    altitude_m: float
    dt_s: float
    duration_s: float
    sigma_mps: dict[str, float]
    expected_sigma: dict[str, float]
    model_sigma: dict[str, float]
    variance_rel_error: dict[str, float]
    variance_rel_se: dict[str, float]
    psd_max_dev_db: dict[str, float]
    band_hz: tuple[float, float]
    rational_vs_exact_db: dict[str, float]
    f_hz: np.ndarray = field(repr=False)
    psd: np.ndarray = field(repr=False)
    psd_ref: np.ndarray = field(repr=False)
    bands: list[np.ndarray] = field(repr=False)


def check_turbulence(
    scenario: WindScenario,
    cond: FlightConditions,
    rng: np.random.Generator,
    *,
    chunk: int = 1 << 20,
    progress=None,
) -> CheckResult:
    """Generate ``cond.duration_s`` of the scenario's turbulence at ``cond.dt_s`` and compare
    variance and Welch PSD with the analytic spectra (module docstring)."""
    setup = turbulence_setup(scenario, cond)
    if setup is None or scenario.turbulence is None:
        raise ValueError(f"field 'turbulence': scenario {scenario.name!r} has no turbulence")
    name = scenario.turbulence.model
    fs = 1.0 / cond.dt_s
    tau_u = setup.expected["L_u_m"] / setup.V_eff_mps
    nperseg = 1 << max(8, math.ceil(math.log2(32.0 * tau_u * fs)))
    n_total = samples_to_cover(cond.duration_s, fs) - 1  # ceil, a whole number not rounded up
    if n_total < 2 * nperseg:
        raise ValueError(
            f"field 'duration_s': value {cond.duration_s:g} is too short "
            f"(need >= {2 * nperseg / fs:.0f} s for segments of 32 L_u / V)"
        )
    gen = TurbulenceGenerator(setup.model, cond.dt_s, rng)
    welch = StreamingWelch(nperseg, fs, 6)
    s1 = np.zeros(6)
    s2 = np.zeros(6)
    done = 0
    while done < n_total:
        m = min(chunk, n_total - done)
        y = gen.draw(m)
        s1 += y.sum(axis=0)
        s2 += (y * y).sum(axis=0)
        welch.feed(y)
        done += m
        if progress is not None:
            progress(done, n_total)
    mean = s1 / n_total
    var = s2 / n_total - mean**2
    f, P = welch.result()
    f_lo, f_hi = 4.0 * fs / nperseg, fs / 20.0
    bands = log_bands(f, f_lo, f_hi)
    ref = analytic_psd(setup, name, f)
    model_cov = np.diag(gen.filter.stationary_output_covariance())
    names = gen.outputs
    dev: dict[str, float] = {}
    for i, c in enumerate(names):
        d = [10.0 * math.log10(P[b, i].mean() / ref[b, i].mean()) for b in bands]
        dev[c] = float(np.max(np.abs(d))) if d else math.nan
    approx: dict[str, float] = {}
    if name.startswith("von-karman"):
        # how far the MIL rational forms are from the exact spectrum, up to L_u Omega = 10
        exact = analytic_psd(setup, name, f, exact_von_karman=True)
        f_vk = min(f_hi, 10.0 * setup.V_eff_mps / (2.0 * math.pi * setup.expected["L_u_m"]))
        for i, c in enumerate(LINEAR):
            d = [
                10.0 * math.log10(ref[b, i].mean() / exact[b, i].mean())
                for b in bands
                if f[b].max() <= f_vk
            ]
            approx[c] = float(np.max(np.abs(d))) if d else math.nan
    exp_sig = {c: setup.expected[f"sigma_{c}_mps"] for c in LINEAR}
    for i, c in enumerate(names[3:], start=3):
        exp_sig[c] = float(math.sqrt(model_cov[i]))
    taus = {
        "u": tau_u,
        "v": setup.expected["L_v_m"] / setup.V_eff_mps,
        "w": setup.expected["L_w_m"] / setup.V_eff_mps,
    }
    return CheckResult(
        model=name,
        V_eff_mps=setup.V_eff_mps,
        altitude_m=setup.altitude_m,
        dt_s=cond.dt_s,
        duration_s=n_total / fs,
        sigma_mps={c: float(math.sqrt(var[i])) for i, c in enumerate(names)},
        expected_sigma=exp_sig,
        model_sigma={c: float(math.sqrt(model_cov[i])) for i, c in enumerate(names)},
        variance_rel_error={c: float(var[i] / exp_sig[c] ** 2 - 1.0) for i, c in enumerate(names)},
        variance_rel_se={c: math.sqrt(2.0 * t / (n_total / fs)) for c, t in taus.items()},
        psd_max_dev_db=dev,
        band_hz=(f_lo, f_hi),
        rational_vs_exact_db=approx,
        f_hz=f,
        psd=P,
        psd_ref=ref,
        bands=bands,
    )
