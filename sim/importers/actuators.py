"""Actuator and battery columns of the CSV contract from logged PWM outputs and voltage.

Shared by the ULog and dataflash/tlog importers: ``rotor_cmd_<i>`` = (PWM - 1000 us) /
1000 us clipped to [0, 1] (the standard 1000-2000 us ESC range), ``battery_V`` as logged,
both resampled onto the recording's time grid.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from sim.importers.resample import interp

PWM_MIN_US = 1000.0  # ESC command at zero throttle
PWM_SPAN_US = 1000.0  # full-throttle PWM minus PWM_MIN_US


def add_actuator_columns(
    t: NDArray[np.float64], sig: dict[str, Any], cols: dict[str, NDArray[np.float64]]
) -> int:
    """Write ``rotor_cmd_<i>`` from ``sig["cmd"]`` and ``battery_V`` from ``sig["bat"]``
    (each a ``(t, y)`` pair) into ``cols``, where present. Returns the number of command
    channels (0 if none)."""
    n = 0
    if "cmd" in sig:
        cmd = interp(t, *sig["cmd"])
        n = cmd.shape[1]
        for i in range(n):
            cols[f"rotor_cmd_{i}"] = np.clip((cmd[:, i] - PWM_MIN_US) / PWM_SPAN_US, 0.0, 1.0)
    if "bat" in sig:
        cols["battery_V"] = interp(t, *sig["bat"])
    return n
