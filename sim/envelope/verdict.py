"""Crash verdicts against the wind envelope: physics (outside) or controller (inside).

The air a run met is the recording's ``wind_W_mps`` (the wind model evaluated at the
vehicle). It is compared with the envelope (:func:`sim.envelope.compute.compute_envelope`)
sample by sample, up to the crash:

- steady part: the wind averaged over :data:`STEADY_WINDOW_S`. While the vehicle hovers
  (ground speed below :data:`HOVER_SPEED_MPS`) its horizontal part must stay within the
  smaller of the broadside and edge-on limits (any heading relative to the body is held
  there), its vertical part within the downdraft (``head``) or updraft (``tail``) limit;
  while it flies faster, the averaged airspeed must stay within the largest cruise
  airspeed.
- gusts: for each row (L, A) of the gust table, a 1-cosine gust of that size rises in
  ``T / 2 = L / (2 A)``; the wind may not change by more than A within that time.

A crashed run is ``outside_envelope`` when the air exceeded the envelope within
:data:`CRASH_WINDOW_S` before the crash (the first such moment in that window and what
exceeded are reported; the first exceedance of the whole run too), else
``inside_envelope``: the
vehicle met air the envelope says it can hold, so the crash is the controller's. The
envelope is a lower bound on what the vehicle can hold (docs/envelope.md), so an
``inside_envelope`` verdict is the one that can be trusted to the letter.

Also reported, whatever the verdict: the actuator limit saturated most in the
:data:`SATURATION_WINDOW_S` before the crash, and the peak wind and gust at the vehicle.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

STEADY_WINDOW_S = 2.0
"""Averaging window of the steady part of the wind, s."""
HOVER_SPEED_MPS = 2.0
"""Below this ground speed a sample is judged against the hover envelope, m/s."""
SATURATION_WINDOW_S = 2.0
"""Window before the crash in which actuator saturation is counted, s."""
CRASH_WINDOW_S = 5.0
"""A crash is put down to the air when the air exceeded the envelope within this time
before it (an exceedance the vehicle flew through long before does not explain it), s."""
SATURATION_FRACTION = 0.98
"""An actuator at or above this fraction of its limit counts as saturated."""


def _vec(c: dict[str, np.ndarray], g: str) -> np.ndarray:
    return np.stack([np.asarray(c[f"{g}_{k}"], dtype=float) for k in "xyz"], axis=1)


def _moving_average(a: np.ndarray, n: int) -> np.ndarray:
    """Causal moving average of the rows of ``a`` over ``n`` samples (shorter at the start)."""
    cs = np.cumsum(np.vstack([np.zeros((1, a.shape[1])), a]), axis=0)
    idx = np.arange(1, len(a) + 1)
    lo = np.maximum(idx - n, 0)
    return (cs[idx] - cs[lo]) / (idx - lo)[:, None]


def air_met(columns: dict[str, np.ndarray]) -> dict[str, Any]:
    """Peak wind and gust (deviation from the steady part) at the vehicle, with times."""
    t = np.asarray(columns["t_s"], dtype=float)
    w = _vec(columns, "wind_W_mps")
    dt = float(np.median(np.diff(t))) if len(t) > 1 else 1.0
    w_lp = _moving_average(w, max(1, round(STEADY_WINDOW_S / dt)))
    sp = np.linalg.norm(w, axis=1)
    g = np.linalg.norm(w - w_lp, axis=1)
    i, j = int(np.argmax(sp)), int(np.argmax(g))
    return {
        "peak_wind_mps": float(sp[i]),
        "peak_wind_t_s": float(t[i]),
        "peak_gust_mps": float(g[j]),
        "peak_gust_t_s": float(t[j]),
    }


def first_exceedance(
    columns: dict[str, np.ndarray], env: dict[str, Any], t_from_s: float = -math.inf
) -> tuple[float, str] | None:
    """(time (s), what exceeded) of the first sample at or after ``t_from_s`` whose air is
    outside ``env``; None if there is none."""
    t = np.asarray(columns["t_s"], dtype=float)
    if len(t) == 0:
        return None
    w = _vec(columns, "wind_W_mps")
    v = _vec(columns, "v_W_mps")
    dt = float(np.median(np.diff(t))) if len(t) > 1 else 1.0
    w_lp = _moving_average(w, max(1, round(STEADY_WINDOW_S / dt)))
    hover = np.linalg.norm(v[:, :2], axis=1) < HOVER_SPEED_MPS
    by = env["hover_max_steady_wind_mps_by_direction"]
    h_lim = min(by["broadside"], by["edge_on"])
    wh = np.linalg.norm(w_lp[:, :2], axis=1)
    events: list[tuple[float, str]] = []

    def first(mask: np.ndarray, value: np.ndarray, what: str) -> None:
        k = np.flatnonzero(mask)
        k = k[t[k] >= t_from_s]
        if k.size:
            events.append((float(t[k[0]]), what.format(float(value[k[0]]))))

    first(
        hover & (wh > h_lim), wh, f"steady horizontal wind {{:.2f}} m/s in hover > {h_lim:.2f} m/s"
    )
    first(hover & (-w_lp[:, 2] > by["head"]), -w_lp[:, 2],
          f"steady downdraft {{:.2f}} m/s in hover > {by['head']:.2f} m/s")  # fmt: skip
    first(hover & (w_lp[:, 2] > by["tail"]), w_lp[:, 2],
          f"steady updraft {{:.2f}} m/s in hover > {by['tail']:.2f} m/s")  # fmt: skip
    air_lp = np.linalg.norm(v - w_lp, axis=1)
    v_max = float(env["cruise_max_airspeed_mps"])
    first(
        ~hover & (air_lp > v_max),
        air_lp,
        f"steady airspeed {{:.2f}} m/s > {v_max:.2f} m/s in cruise",
    )
    for g in env["gust_rejection"]:
        A, L = float(g["amplitude_mps"]), float(g["length_m"])
        if A <= 0.0:
            continue
        lag = max(1, round(L / (2.0 * A) / dt))
        if lag >= len(t):
            continue
        d = np.zeros(len(t))
        d[lag:] = np.linalg.norm(w[lag:, :2] - w[:-lag, :2], axis=1)
        first(d > A, d, f"gust: wind changed by {{:.2f}} m/s within {lag * dt:.2f} s "
                        f"(1-cosine L {L:g} m allows {A:.2f} m/s)")  # fmt: skip
    return min(events, key=lambda e: e[0]) if events else None  # steady before gusts


def saturated_limit(
    columns: dict[str, np.ndarray], env: dict[str, Any], t_end: float
) -> dict[str, Any]:
    """The actuator limit used most in the :data:`SATURATION_WINDOW_S` before ``t_end``:
    name (``rotor_radps``, ``motor_A``, ``elevon_rad``, ``prop_cmd`` or ``none``) and the
    fraction of that window at or above :data:`SATURATION_FRACTION` of it."""
    t = np.asarray(columns["t_s"], dtype=float)
    win = (t >= t_end - SATURATION_WINDOW_S) & (t <= t_end)
    best, frac = "none", 0.0
    if not np.any(win):
        return {"saturated_limit": best, "saturated_fraction": frac}
    for group, lim in env.get("saturation_limits", {}).items():
        cols = [k for k in columns if k.startswith(f"{group}_") and k[len(group) + 1 :].isdigit()]
        if not cols:
            continue
        a = np.max(np.abs(np.stack([np.asarray(columns[k], float)[win] for k in cols])), axis=0)
        f = float(np.mean(a >= SATURATION_FRACTION * lim))
        if f > frac:
            best, frac = group, f
    return {"saturated_limit": best, "saturated_fraction": frac}


def _phase_at_end(columns: dict[str, np.ndarray]) -> str | None:
    """Name of the flight phase of the last recorded sample (None if not recorded)."""
    from sim.trajectory.phases import phase_name

    ph = columns.get("phase")
    if ph is None or len(ph) == 0 or not np.isfinite(ph[-1]):
        return None
    try:
        return phase_name(int(ph[-1]))
    except ValueError:
        return None


def classify(columns: dict[str, np.ndarray], env: dict[str, Any], crashed: bool) -> dict[str, Any]:
    """The envelope verdict of one run (row keys with units; see module doc)."""
    t = np.asarray(columns["t_s"], dtype=float)
    keep = np.isfinite(t)  # rows of a preallocated recording after a crash are NaN
    if not np.all(keep):
        columns = {
            k: np.asarray(v)[keep]
            for k, v in columns.items()
            if np.ndim(v) == 1 and len(v) == len(t)
        }
        t = t[keep]
    t_end = float(t[-1]) if len(t) else math.nan
    out: dict[str, Any] = {"envelope_verdict": None, "envelope_exceeded_at_s": None,
                           "envelope_exceeded_by": None}  # fmt: skip
    out.update(air_met(columns) if len(t) else {})
    ex = first_exceedance(columns, env)
    if ex is not None:
        out["envelope_first_exceeded_at_s"], out["envelope_first_exceeded_by"] = ex
    if crashed:
        near = first_exceedance(columns, env, t_end - CRASH_WINDOW_S) if ex is not None else None
        if near is not None:
            out["envelope_exceeded_at_s"], out["envelope_exceeded_by"] = near
        out["envelope_verdict"] = "outside_envelope" if near is not None else "inside_envelope"
        out["crash_t_s"] = t_end
        out["crash_phase"] = _phase_at_end(columns)
        out.update(saturated_limit(columns, env, t_end))
    return out
