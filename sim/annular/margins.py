"""Gain and phase margins of each loop of the annular-wing cascade, linearised in hover.

The loops of seed 000 Section 3 (Figure 10), linearised about the hover trim of the model
(no wind, level, every rotor at ``Omega_0 = sqrt(m g / (n k c_PT,0 R^2))`` of (28)):

- **motor speed** (69) on the motor (9): ``J_P dOmega/dt = (K_m / R_m)(u - K_m Omega) - Q(Omega)``
  with ``dQ/dOmega = 2 k c_PQ,0 R^3 Omega_0`` (33). The PI ``k_p + k_i / s`` is the loop;
  the feedforward ``K_m Omega_cmd + (R_m / K_m) Q(Omega_cmd)`` only shapes the closed
  loop ``G_m(s) = Omega / Omega_cmd``.
- **tilt** (48), per axis: ``J s^2 theta = tau``; the tilt part of the quaternion error is
  ``sin(theta / 2) ~ theta / 2`` (A12), so ``C(s) = k_tilt / 2 + K_D s``; the allocation is
  static, the rotors follow through ``G_m`` and the controller's zero-order hold through a
  one-period delay ``exp(-s T)`` (second-order Pade).
- **twist** (48) about k: the same with ``k_psi / 2`` and ``K_D,z``, ``J_zz``.
- **horizontal position** (36): ``a = g theta``, the tilt command is ``a_cmd / g``, so the
  loop is ``(k_d s^2 + k_p s + k_i) / s^3`` times the closed tilt loop.
- **vertical position** (36): ``m a = delta T``, the thrust through ``G_m`` and the delay.

Each loop is broken at its actuator input (the classic single-loop margins).
``loop_margins`` reads the margins off the frequency response (scipy.signal,
:func:`sim.loop_margins.margins_from_response`): the phase margin at every gain crossover
(the smallest), the gain margin at every phase crossover above the gain crossover (how
much the gain may grow) and below it (how much it may shrink, for the conditionally
stable position loops with their integrators).
"""

from __future__ import annotations

import math

import numpy as np
from scipy import signal

from sim.annular.params import AnnularGains, AnnularParams
from sim.loop_margins import LoopMargins, margins_from_response

Poly = np.ndarray


def _pade_delay(T_s: float) -> tuple[Poly, Poly]:
    """Second-order Pade approximant of ``exp(-s T)``: (num, den), highest power first."""
    return (
        np.array([T_s * T_s / 12.0, -T_s / 2.0, 1.0]),
        np.array([T_s * T_s / 12.0, T_s / 2.0, 1.0]),
    )


def _mul(*tfs: tuple[Poly, Poly]) -> tuple[Poly, Poly]:
    num = np.array([1.0])
    den = np.array([1.0])
    for n, d in tfs:
        num = np.polymul(num, n)
        den = np.polymul(den, d)
    return num, den


def _closed(L: tuple[Poly, Poly]) -> tuple[Poly, Poly]:
    """``L / (1 + L)``."""
    n, d = L
    return n, np.polyadd(d, n)


def hover_rotor_speed_radps(p: AnnularParams) -> float:
    """``Omega_0`` of (28) in still-air hover: each rotor carries ``m g / n`` (rad/s)."""
    k = 0.5 * p.rho_kgpm3 * (math.pi * p.rotor_radius_m) ** 2
    n = len(p.rotor_spin)
    return math.sqrt(p.mass_kg * p.g_mps2 / (n * k * p.rotor.c_PT_0 * p.rotor_radius_m**2))


def loop_transfer_functions(p: AnnularParams, g: AnnularGains) -> dict[str, tuple[Poly, Poly]]:
    """Open loops (num, den polynomials in s, highest power first) named by loop."""
    k = 0.5 * p.rho_kgpm3 * (math.pi * p.rotor_radius_m) ** 2
    om0 = hover_rotor_speed_radps(p)
    dQ = 2.0 * k * p.rotor.c_PQ_0 * p.rotor_radius_m**3 * om0  # dQ/dOmega of (33), N m s
    a = p.K_m_Vs_per_rad / p.R_m_ohm  # N m / V
    damp = a * p.K_m_Vs_per_rad + dQ  # back-EMF and drag damping of (9), N m s
    J_P = p.J_P_kgm2
    T = 1.0 / g.control_rate_hz
    delay = _pade_delay(T)
    motor = (np.array([a * g.k_p_omega, a * g.k_i_omega]), np.array([J_P, damp, 0.0]))
    # closed speed loop with the feedforward: (a (k_p s + k_i) + damp s) / (J_P s^2 + ...)
    g_m = (
        np.array([a * g.k_p_omega + damp, a * g.k_i_omega]),
        np.array([J_P, damp + a * g.k_p_omega, a * g.k_i_omega]),
    )
    Jxx, _Jyy, Jzz = p.J_B_kgm2
    tilt = _mul((np.array([g.K_D_Nms[0], 0.5 * g.k_p_tilt]), np.array([Jxx, 0.0, 0.0])), g_m, delay)
    twist = _mul((np.array([g.K_D_Nms[2], 0.5 * g.k_p_psi]), np.array([Jzz, 0.0, 0.0])), g_m, delay)
    pid = (np.array([g.k_pd, g.k_pp, g.k_pi]), np.array([1.0, 0.0, 0.0, 0.0]))
    horizontal = _mul(pid, _closed(tilt))
    vertical = _mul(pid, g_m, delay)
    return {
        "motor_speed": motor,
        "tilt": tilt,
        "twist": twist,
        "position_horizontal": horizontal,
        "position_vertical": vertical,
    }


def loop_margins(num: Poly, den: Poly, w_radps: np.ndarray | None = None) -> LoopMargins:
    """Gain and phase margins of ``L(s) = num / den`` from its frequency response
    (:func:`sim.loop_margins.margins_from_response`)."""
    w = np.logspace(-3, 5, 40000) if w_radps is None else w_radps
    _, H = signal.freqresp(signal.TransferFunction(num, den), w)
    return margins_from_response(w, H)


def all_margins(p: AnnularParams, g: AnnularGains) -> dict[str, LoopMargins]:
    """:func:`loop_margins` of every loop of :func:`loop_transfer_functions`."""
    return {name: loop_margins(*tf) for name, tf in loop_transfer_functions(p, g).items()}
