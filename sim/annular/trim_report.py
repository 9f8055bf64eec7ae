"""``twin trim`` of an annular wing: its steady hover / level-flight trim (the power model of
:mod:`sim.annular.power`, eqs. (28)-(33) of seed 000) beside Table 1's specific power.

Pure: a function of the parameters and the speed.
"""

from __future__ import annotations

import math
from typing import Any

from sim.annular.params import AnnularParams
from sim.annular.power import solve_trim
from sim.annular.table1 import TABLE1_10MPS_W_PER_KG, TABLE1_HOVER_W_PER_KG


def trim_report(p: AnnularParams, speed_mps: float) -> dict[str, Any]:
    """JSON-ready trim of ``p`` at ``speed_mps`` (0: hover), with Table 1 where it has the
    speed (hover and 10 m/s) and ``summary``, the one line ``twin trim`` prints.

    Returns
    -------
    dict
        ``alpha_rad``, ``bank_rad``, ``rotor_radps``, ``motor_V``, ``motor_A``,
        ``power_W``, ``specific_power_W_per_kg`` (W/kg), ``table1_specific_power_W_per_kg``
        and ``table1_difference_W_per_kg`` (None off Table 1), ``residual``, ``summary``.
    """
    t = solve_trim(p, speed_mps)
    sp = t.specific_power_W_per_kg(p.mass_kg)
    table = TABLE1_HOVER_W_PER_KG if speed_mps == 0.0 else TABLE1_10MPS_W_PER_KG
    t1 = table.get(p.airframe_id) if speed_mps in (0.0, 10.0) else None
    where = "hover" if speed_mps == 0 else f"level flight at {speed_mps:g} m/s"
    table_text = (
        f" (Table 1: {t1:g} W/kg; difference {sp - t1:+.1f} W/kg, {(sp - t1) / t1:+.1%})"
        if t1
        else ""
    )
    summary = (
        f"{p.airframe_id}: {where}: alpha {math.degrees(t.alpha_rad):.2f} deg, "
        f"rotors {', '.join(f'{w:.1f}' for w in t.omega_radps)} rad/s, "
        f"{t.power_W:.1f} W = {sp:.1f} W/kg{table_text}, residual {t.residual:.1e}"
    )
    return {
        "airframe": p.airframe_id,
        "speed_mps": speed_mps,
        "alpha_rad": t.alpha_rad,
        "alpha_deg": math.degrees(t.alpha_rad),
        "bank_rad": t.bank_rad,
        "rotor_radps": t.omega_radps.tolist(),
        "motor_V": t.motor_V.tolist(),
        "motor_A": t.motor_A.tolist(),
        "power_W": t.power_W,
        "specific_power_W_per_kg": sp,
        "table1_specific_power_W_per_kg": t1,
        "residual": t.residual,
        "table1_difference_W_per_kg": sp - t1 if t1 else None,
        "summary": summary,
    }
