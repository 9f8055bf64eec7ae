"""Actuator, battery and ground-contact columns of the CSV contract from a flight log.

Shared by the ULog and dataflash/tlog importers:

- ``rotor_cmd_<i>`` = (PWM - PWM_min_i) / (PWM_max_i - PWM_min_i) clipped to [0, 1], with the
  per-output limits the log's own parameters give (PX4 ``PWM_MAIN_MIN<n>/MAX<n>``,
  ``PWM_MAIN_MIN/MAX``, ``PWM_MIN/MAX``; ArduPilot ``MOT_PWM_MIN/MAX`` or the throttle
  channel's ``RC<n>_MIN/MAX``), 1000-2000 us only when the log has none;
- ``battery_V`` and ``battery_A`` as logged;
- ``contact`` (1 on the ground or disarmed, 0 airborne) from the vehicle's own land detector
  and arming state, held between their (event-driven) messages;

all resampled onto the recording's time grid.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from sim.importers.resample import interp, interp_hold

PWM_MIN_US = 1000.0  # ESC command at zero throttle when the log gives no limit
PWM_MAX_US = 2000.0  # full throttle when the log gives no limit


def pwm_to_command(
    pwm_us: NDArray[np.float64], pwm_min_us: NDArray[np.float64], pwm_max_us: NDArray[np.float64]
) -> NDArray[np.float64]:
    """(N, k) PWM (us) -> normalised command in [0, 1] with per-output limits (k,) in us."""
    lo = np.asarray(pwm_min_us, dtype=np.float64)[None, :]
    hi = np.asarray(pwm_max_us, dtype=np.float64)[None, :]
    if np.any(hi <= lo):
        raise ValueError(f"PWM limits: max {hi.ravel().tolist()} must exceed min "
                         f"{lo.ravel().tolist()} us")  # fmt: skip
    return np.asarray(np.clip((np.asarray(pwm_us, dtype=np.float64) - lo) / (hi - lo), 0.0, 1.0))


def add_actuator_columns(
    t: NDArray[np.float64], sig: dict[str, Any], cols: dict[str, NDArray[np.float64]]
) -> int:
    """Write ``rotor_cmd_<i>`` from ``sig["cmd"]`` (a ``(t, pwm)`` pair; limits
    ``sig["pwm_limits"] = (min (k,), max (k,))`` in us, default 1000/2000), ``battery_V`` /
    ``battery_A`` from ``sig["bat"]`` / ``sig["bat_A"]`` and ``contact`` from
    ``sig["contact"]`` (``(t, 0/1)`` events, held) into ``cols``, where present.
    Returns the number of command channels (0 if none)."""
    n = 0
    if "cmd" in sig:
        pwm = interp(t, *sig["cmd"])
        if pwm.ndim == 1:
            pwm = pwm[:, None]
        n = pwm.shape[1]
        lo, hi = sig.get("pwm_limits", (np.full(n, PWM_MIN_US), np.full(n, PWM_MAX_US)))
        cmd = pwm_to_command(pwm, lo, hi)
        for i in range(n):
            cols[f"rotor_cmd_{i}"] = cmd[:, i]
    if "bat" in sig:
        cols["battery_V"] = interp(t, *sig["bat"])
    if "bat_A" in sig:
        cols["battery_A"] = interp(t, *sig["bat_A"])
    if "contact" in sig:
        tc, yc, before = sig["contact"]
        cols["contact"] = interp_hold(t, tc, yc, before)
    return n


def contact_from_states(
    t_events: NDArray[np.float64],
    states: dict[str, tuple[NDArray[np.float64], NDArray[np.float64], float]],
) -> tuple[NDArray[np.float64], NDArray[np.float64], float]:
    """Combine event-driven boolean states (each ``(t, value, value before the first
    event)``; 1 = on the ground, e.g. ``landed``, ``maybe_landed``, ``ground_contact``,
    ``disarmed``) into one ``contact`` event series: 1 where any of them is 1."""
    t_all = np.unique(np.concatenate([np.asarray(s[0], dtype=np.float64) for s in states.values()]
                                     + [np.asarray(t_events, dtype=np.float64)]))  # fmt: skip
    on = np.zeros(len(t_all))
    before = 0.0
    for tk, yk, bk in states.values():
        on = np.maximum(on, interp_hold(t_all, tk, yk, bk))
        before = max(before, bk)
    return t_all, on, before
