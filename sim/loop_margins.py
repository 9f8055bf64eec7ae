"""Gain and phase margins read off an open loop's frequency response (any airframe).

``margins_from_response(w, L(j w))`` for a single loop ``L`` under negative feedback: the
phase margin at every gain crossover (``|L| = 1``; the smallest is kept), the gain margin
at every phase crossover (phase ``-180 + k 360`` deg) where ``|L| < 1`` (how much the
loop gain may grow) and where ``|L| > 1`` (how much it may shrink: the conditionally
stable loops with integrators). The classic single-loop margins; which loop a response
belongs to and how it was broken is the caller's (:mod:`sim.annular.margins`,
:mod:`sim.delta.margins`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray


@dataclass(frozen=True)
class LoopMargins:
    """Margins of one open loop ``L``.

    Attributes
    ----------
    gain_margin_dB : how much the loop gain may grow before instability (dB; inf if the
        phase never crosses -180 deg where ``|L| < 1``).
    gain_reduction_margin_dB : how much it may shrink (dB, positive; inf if no phase
        crossover lies where ``|L| > 1``).
    phase_margin_deg : smallest phase margin over the gain crossovers (deg; inf if none).
    crossover_radps : the gain crossover frequency of that phase margin (rad/s).
    """

    gain_margin_dB: float
    gain_reduction_margin_dB: float
    phase_margin_deg: float
    crossover_radps: float


@dataclass(frozen=True)
class OperatingPointMargins:
    """The margins of an airframe's loops at one operating point (``twin margins``).

    Attributes
    ----------
    operating_point : description (``hover, still air``, ``cruise 20 m/s``).
    loops : margins per loop name.
    spectral_radius : largest ``|z|`` of the closed loop's non-neutral discrete poles (< 1:
        asymptotically stable); None where the loops are checked one at a time only.
    neutral_modes : closed-loop poles on the unit circle (positions no loop here holds);
        None with ``spectral_radius``.
    """

    operating_point: str
    loops: dict[str, LoopMargins]
    spectral_radius: float | None = None
    neutral_modes: int | None = None


def margins_from_response(w_radps: NDArray[np.float64], H: NDArray[np.complex128]) -> LoopMargins:
    """Margins of the loop whose response at the increasing frequencies ``w_radps``
    (rad/s) is ``H`` (module docstring); linear interpolation between samples."""
    w = np.asarray(w_radps, dtype=np.float64)
    mag_dB = 20.0 * np.log10(np.abs(H))
    ph = np.degrees(np.unwrap(np.angle(H)))
    pm = math.inf
    w_gc = math.nan
    for i in np.flatnonzero(np.sign(mag_dB[:-1]) != np.sign(mag_dB[1:])):
        f = mag_dB[i] / (mag_dB[i] - mag_dB[i + 1])
        phi = ph[i] + f * (ph[i + 1] - ph[i])
        margin = (phi + 180.0) % 360.0
        margin = margin - 360.0 if margin > 180.0 else margin
        if margin < pm:
            pm = margin
            w_gc = float(w[i] + f * (w[i + 1] - w[i]))
    up = math.inf
    down = math.inf
    shifted = (ph + 180.0) / 360.0
    cells = np.floor(shifted)
    for i in np.flatnonzero(cells[:-1] != cells[1:]):
        edge = max(cells[i], cells[i + 1])
        f = (edge - shifted[i]) / (shifted[i + 1] - shifted[i])
        m = mag_dB[i] + f * (mag_dB[i + 1] - mag_dB[i])
        if m < 0.0:
            up = min(up, -m)
        else:
            down = min(down, m)
    return LoopMargins(up, down, float(pm), w_gc)
