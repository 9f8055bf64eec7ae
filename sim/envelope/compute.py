"""The wind envelope of an airframe: steady wind in hover and cruise, 1-cosine gusts.

Method (docs/envelope.md):

- **Steady hover wind, per direction** (:func:`hover_limit`): continuation of the plant's
  steady hover trim (:mod:`sim.envelope.annular`, :mod:`sim.envelope.delta`) in wind speed
  along one direction relative to the hover body, in steps of :data:`SCAN_STEP_MPS`; the
  first trim that needs more than an actuator limit (or has no solution) is bracketed and
  the edge found by bisection to :data:`BISECT_TOL_MPS`. The limit used first is the
  binding one.
- **Cruise** (:func:`cruise_limit`): the largest airspeed at which the plant's level trim
  keeps every actuator inside its limits; the largest headwind at ground speed V is that
  airspeed minus V (a headwind U at ground speed V is level flight at airspeed V + U).
- **1-cosine gust from hover** (:func:`gust_limit`), quasi-static bound: a horizontal gust
  ``w(t) = A/2 (1 - cos(2 pi t / T))`` is rejected when (i) its peak A is inside the steady
  envelope of its direction, and (ii) the vehicle can follow the trim tilt theta(w(t))
  with the angular acceleration its actuators have left: ``|theta'(w)| w'' +
  |theta''(w)| w'^2 <= alpha_avail(w)`` at the worst points (``w'' <= A/2 (2 pi / T)^2``,
  ``w' <= A/2 (2 pi / T)``), and (delta) the elevons can follow the trim elevon within
  their rate limit. The gust of length L passes a hovering vehicle in ``T = L / A`` (it
  is carried by its own air). A lower bound: a gust inside it can be held by following
  the trims; a gust outside it may still be ridden out.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import numpy as np

from sim.envelope.limits import HoverTrim
from sim.envelope.model import AirframeModel

SCAN_STEP_MPS = 0.5
"""Continuation step of the steady-wind scans, m/s."""
BISECT_TOL_MPS = 0.01
"""Width of the bracket at which the bisection of an envelope edge stops, m/s."""
SCAN_MAX_MPS = 40.0
"""Scans stop here (reported as a lower bound with binding limit 'scan_end')."""
GUST_LENGTHS_M = (2.0, 5.0, 10.0, 20.0, 50.0, 100.0, 200.0)
"""1-cosine gust lengths L of the gust table, m (a span of the MIL-F-8785C discrete-gust
lengths scaled to a small UAS)."""
HORIZONTAL = ("broadside", "edge_on")
"""Hover directions gusts are evaluated in (horizontal winds, which need a tilt)."""


def model_of(airframe: str, params: Any | None = None) -> AirframeModel:
    """The :class:`AirframeModel` of ``airframe`` (a registered name: ``white``, ``blue``,
    ``delta``), from its :meth:`sim.airframes.Airframe.envelope_model`; ``params``
    overrides its parameter dataclass (e.g. a cut limit).

    Raises
    ------
    ValueError
        Unknown airframe (one line naming the field).
    """
    from sim.airframes import AirframeError, airframe_names, get_airframe

    try:
        af = get_airframe(airframe)
    except AirframeError:
        raise ValueError(
            f"field 'airframe': unknown value {airframe!r} (choose from "
            f"{', '.join(airframe_names())})"
        ) from None
    model: AirframeModel = af.envelope_model(params)
    return model


@dataclass(frozen=True)
class HoverLimit:
    """Steady-wind edge of one hover direction and the trims on the way to it."""

    direction: str
    max_wind_mps: float
    binding: str
    trims: list[HoverTrim]  # increasing wind, all inside the limits (the last at the edge)


def hover_limit(m: AirframeModel, direction: str) -> HoverLimit:
    """Largest steady wind along ``direction`` the plant holds in hover (see module doc)."""
    trims: list[HoverTrim] = []
    guess = None
    U = 0.0
    bad: tuple[float, str] | None = None
    while U <= SCAN_MAX_MPS + 1e-9:
        t = m.trim(m.params, m.wind_of(direction, U), guess)
        if t is None or not t.usage.within:
            bad = (U, "no_trim" if t is None else t.usage.worst[0])
            break
        trims.append(t)
        guess = t.z
        U += SCAN_STEP_MPS
    if bad is None:
        return HoverLimit(direction, trims[-1].wind_mps, "scan_end", trims)
    if not trims:
        return HoverLimit(direction, 0.0, bad[1], trims)
    lo, hi, binding = trims[-1].wind_mps, bad[0], bad[1]
    while hi - lo > BISECT_TOL_MPS:
        mid = 0.5 * (lo + hi)
        t = m.trim(m.params, m.wind_of(direction, mid), trims[-1].z)
        if t is not None and t.usage.within:
            lo = mid
            trims.append(t)
        else:
            hi = mid
            binding = "no_trim" if t is None else t.usage.worst[0]
    return HoverLimit(direction, lo, binding, trims)


def cruise_limit(m: AirframeModel) -> tuple[float, str]:
    """(largest level-flight airspeed (m/s) inside every limit, the limit that binds)."""
    v0 = m.cruise_speeds_mps[0] if m.cruise_speeds_mps else 1.0
    U = v0
    lo = math.nan
    binding = "scan_end"
    while U <= SCAN_MAX_MPS + 1e-9:
        us, res = m.cruise(m.params, U)
        if not (us.within and res < 1e-6):
            binding = "no_trim" if not math.isfinite(res) or res >= 1e-6 else us.worst[0]
            break
        lo = U
        U += 1.0
    else:
        return lo, binding
    if not math.isfinite(lo):
        return 0.0, binding
    hi = U
    while hi - lo > BISECT_TOL_MPS:
        mid = 0.5 * (lo + hi)
        us, res = m.cruise(m.params, mid)
        if us.within and res < 1e-6:
            lo = mid
        else:
            hi = mid
            binding = "no_trim" if not math.isfinite(res) or res >= 1e-6 else us.worst[0]
    return lo, binding


def _axis(m: AirframeModel, direction: str) -> np.ndarray:
    return np.cross(np.asarray(m.up_B), np.asarray(m.directions[direction]))


def gust_profile(hl: HoverLimit, m: AirframeModel) -> dict[str, np.ndarray]:
    """Tilt (rad), its slopes in wind speed, angular acceleration left (rad/s^2) and the
    actuator-rate slopes along the trims of ``hl`` (sorted by wind)."""
    tr = sorted(hl.trims, key=lambda t: t.wind_mps)
    # keep the regular scan grid (bisection points cluster at the edge)
    grid = [
        t for t in tr if abs(t.wind_mps / SCAN_STEP_MPS - round(t.wind_mps / SCAN_STEP_MPS)) < 1e-9
    ]
    if len(grid) < 3:
        grid = tr
    U = np.array([t.wind_mps for t in grid])
    th = np.array([t.tilt_rad for t in grid])
    axis = _axis(m, hl.direction)
    alpha = np.array(
        [m.authority(m.params, t, m.wind_of(hl.direction, t.wind_mps), axis) for t in grid]
    )
    out = {"wind_mps": U, "tilt_rad": th, "alpha_radps2": alpha}
    if len(U) >= 3:
        out["dtilt"] = np.abs(np.gradient(th, U))
        out["d2tilt"] = np.abs(np.gradient(np.gradient(th, U), U))
        for key in m.rate_limits:
            vals = np.array([np.max(np.abs(t.actuators[key])) for t in grid])
            out[f"d_{key}"] = np.abs(np.gradient(vals, U))
    else:
        out["dtilt"] = np.zeros_like(U)
        out["d2tilt"] = np.zeros_like(U)
        for key in m.rate_limits:
            out[f"d_{key}"] = np.zeros_like(U)
    return out


def _gust_ok(
    A: float, L: float, hl: HoverLimit, prof: dict[str, np.ndarray], m: AirframeModel
) -> tuple[bool, str]:
    if A > hl.max_wind_mps:
        return False, f"steady:{hl.binding}"
    sel = prof["wind_mps"] <= A + SCAN_STEP_MPS  # the trims the gust passes through
    T = L / A
    wd = 0.5 * A * 2.0 * math.pi / T
    wdd = 0.5 * A * (2.0 * math.pi / T) ** 2
    need = float(np.max(prof["dtilt"][sel]) * wdd + np.max(prof["d2tilt"][sel]) * wd * wd)
    if need > float(np.min(prof["alpha_radps2"][sel])):
        return False, "authority"
    for key, rate in m.rate_limits.items():
        if float(np.max(prof[f"d_{key}"][sel])) * wd > rate:
            return False, f"{key.split('_')[0]}_rate"
    return True, ""


def gust_limit(
    L: float, hl: HoverLimit, prof: dict[str, np.ndarray], m: AirframeModel
) -> tuple[float, str]:
    """Largest 1-cosine gust amplitude (m/s) of length ``L`` (m) rejected in ``hl``'s
    direction (module doc), and the criterion that binds above it."""
    if hl.max_wind_mps <= 0.0:
        return 0.0, f"steady:{hl.binding}"
    lo, hi = 0.0, hl.max_wind_mps
    ok, why = _gust_ok(hi, L, hl, prof, m)
    if ok:
        return hi, f"steady:{hl.binding}"
    while hi - lo > BISECT_TOL_MPS:
        mid = 0.5 * (lo + hi)
        ok, w = _gust_ok(mid, L, hl, prof, m)
        if ok:
            lo = mid
        else:
            hi, why = mid, w
    return lo, why


def _binding_text(hl: HoverLimit) -> str:
    """The binding limit; for 'no_trim' (the trim family ends) also the limit used most at
    the edge, e.g. ``no_trim (elevon at 99 %)``."""
    if hl.binding != "no_trim" or not hl.trims:
        return hl.binding
    name, frac = max(hl.trims, key=lambda t: t.wind_mps).usage.worst
    return f"no_trim ({name} at {100 * frac:.0f} %)"


def compute_envelope(airframe: str, params: Any | None = None) -> dict[str, Any]:
    """The envelope of ``airframe`` as a JSON-ready dict (keys in docs/envelope.md)."""
    m = model_of(airframe, params)
    limits = {d: hover_limit(m, d) for d in m.directions}
    by_dir = {d: hl.max_wind_mps for d, hl in limits.items()}
    by_dir["vertical"] = min(by_dir["head"], by_dir["tail"])
    binding = {d: _binding_text(hl) for d, hl in limits.items()}
    binding["vertical"] = binding["head"] if by_dir["head"] <= by_dir["tail"] else binding["tail"]
    tilt = {
        d: math.degrees(hl.trims[-1].tilt_rad) if hl.trims else math.nan for d, hl in limits.items()
    }
    worst = min(m.directions, key=lambda d: by_dir[d])
    v_air, cruise_binding = cruise_limit(m)
    gusts = []
    profiles = {d: gust_profile(limits[d], m) for d in HORIZONTAL}
    for L in GUST_LENGTHS_M:
        cands = [(gust_limit(L, limits[d], profiles[d], m), d) for d in HORIZONTAL]
        (A, why), d = min(cands, key=lambda c: c[0][0])
        gusts.append({"length_m": L, "amplitude_mps": A, "direction": d, "binding_limit": why})
    hover0 = limits[worst].trims[0] if limits[worst].trims else None
    return {
        "airframe": airframe,
        "hover_max_steady_wind_mps": by_dir[worst],
        "hover_worst_direction": worst,
        "hover_binding_limit": binding[worst],
        "hover_max_steady_wind_mps_by_direction": by_dir,
        "hover_binding_limit_by_direction": binding,
        "hover_tilt_deg_at_max_by_direction": tilt,
        "hover_usage_at_max_by_direction": {
            d: dict(max(hl.trims, key=lambda t: t.wind_mps).usage.fractions) if hl.trims else {}
            for d, hl in limits.items()
        },
        "hover_still_air_actuators": None if hover0 is None else hover0.actuators,
        "cruise_max_airspeed_mps": v_air,
        "cruise_binding_limit": cruise_binding,
        "cruise_max_headwind_mps": {f"{v:g}": max(0.0, v_air - v) for v in m.cruise_speeds_mps},
        "gust_rejection": gusts,
        "saturation_limits": dict(m.saturation_limits),
        "gust_convection": "T = L / A (carried past the hovering vehicle by its own air)",
        "method": "steady trims of the plant with actuator limits (continuation + bisection); "
        "gusts: quasi-static tilt-following bound (docs/envelope.md)",
    }


@lru_cache(maxsize=8)
def envelope_of(airframe: str) -> dict[str, Any]:
    """:func:`compute_envelope` of a stock airframe, memoised per process (campaigns)."""
    return compute_envelope(airframe)
