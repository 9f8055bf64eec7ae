"""One telemetry snapshot (JSON, units in the names) from one recorded row.

Live flights and replays both publish rows in the recording's column layout
(docs/recording-format.md), so the same function serves the REST snapshot, the WebSocket
stream, the viewer and MAVLink. Columns a recording lacks come out as ``null``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any


def _num(v: float | None) -> float | None:
    return None if v is None or not math.isfinite(v) else float(v)


def _group(row: Mapping[str, float], group: str, suffixes: str) -> list[float | None] | None:
    names = [f"{group}_{s}" for s in suffixes]
    if not all(n in row for n in names):
        return None
    return [_num(row[n]) for n in names]


def _indexed(row: Mapping[str, float], group: str, n: int) -> list[float | None] | None:
    names = [f"{group}_{i}" for i in range(n)]
    if n == 0 or not all(nm in row for nm in names):
        return None
    return [_num(row[nm]) for nm in names]


def make_snapshot(
    row: Mapping[str, float], n_rotors: int, phase_names: Mapping[int, str]
) -> dict[str, Any]:
    """Telemetry of one row.

    Parameters
    ----------
    row : mapping
        Column name -> value of one recorded row (empty before the first row).
    n_rotors : int
        Number of rotors of the airframe.
    phase_names : mapping int -> str
        Names of the ``phase`` codes.

    Returns
    -------
    dict
        ``t_s``, ``p_W_m``, ``v_W_mps``, ``q_WB_wxyz``, ``w_B_radps``, ``rotor_radps``,
        ``motor_V``, ``p_ref_W_m``, ``v_ref_W_mps``, ``wind_W_mps``, ``airspeed_mps``,
        ``alpha_rad``, ``power_W``, ``phase``, ``phase_code``, ``contact``, ``elevon_rad``
        (left, right; airframes with elevons), ``regime`` (hover, transition to
        wing-borne, wing-borne, transition to hover: live flights set it,
        :meth:`sim.airframes.base.Session.regime`); ``null`` where unknown.
    """
    if not row:
        return {"t_s": None}
    code = row.get("phase")
    code_i = int(code) if code is not None and math.isfinite(code) else None
    contact = row.get("contact")
    return {
        "t_s": _num(row.get("t_s")),
        "p_W_m": _group(row, "p_W_m", "xyz"),
        "v_W_mps": _group(row, "v_W_mps", "xyz"),
        "q_WB_wxyz": _group(row, "q_WB", "wxyz"),
        "w_B_radps": _group(row, "w_B_radps", "xyz"),
        "rotor_radps": _indexed(row, "rotor_radps", n_rotors),
        "motor_V": _indexed(row, "motor_V", n_rotors),
        "p_ref_W_m": _group(row, "p_ref_W_m", "xyz"),
        "v_ref_W_mps": _group(row, "v_ref_W_mps", "xyz"),
        "wind_W_mps": _group(row, "wind_W_mps", "xyz"),
        "airspeed_mps": _num(row.get("airspeed_mps")),
        "alpha_rad": _num(row.get("alpha_rad")),
        "power_W": _num(row.get("power_W")),
        "phase_code": code_i,
        "phase": phase_names.get(code_i, None) if code_i is not None else None,
        "contact": None if contact is None or not math.isfinite(contact) else bool(contact > 0.5),
        "elevon_rad": _indexed(row, "elevon_rad", 2),
        "regime": None,
    }
