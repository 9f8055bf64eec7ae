"""Table 1 check: predicted specific power in hover and steady 10 m/s level flight.

With the one efficiency calibrated to Table 1's 116 W/kg in hover
(:func:`sim.annular.power.calibrate_efficiency`), the 10 m/s level-flight power is a
prediction of the model (not tuned), set beside the measured 139 W/kg (white) and
100 W/kg (blue). The sentence that goes into every report (:func:`explain`) is computed
from these numbers: the difference is shown and the verdict follows from it.
"""

from __future__ import annotations

import math
from typing import Any

from sim.annular.params import AnnularParams
from sim.annular.power import solve_trim

TABLE1_HOVER_W_PER_KG = {"white": 116.0, "blue": 116.0}
TABLE1_10MPS_W_PER_KG = {"white": 139.0, "blue": 100.0}

LEVEL_AGREEMENT_REL = 0.05
"""Relative difference within which the level-flight prediction is said to agree with
Table 1 (the paper gives no uncertainty; 5 % is about the spread between its two runs'
figures read off a table rounded to 1 W/kg and the hover calibration's own ~1 % scatter)."""

MORE_POWER_REASONS = (
    "In the model the axial inflow nearly cancels the rotors' thrust (28), so they must "
    "spin fast; the Table 3 torque map (33) was fitted up to 15 m/s but its mu^2 and "
    "lambda_c^2 terms dominate there, and the one efficiency calibrated in hover (which "
    "also absorbs the scale of the paper's rotor speed, see params.motor_constant_note) is "
    "applied unchanged at a very different operating point of the propeller. The paper's "
    "wind-tunnel tail differed from the flight vehicle (Sec. 2.2.1) and its blue wing "
    "wrinkled in the cold (Sec. 2.1). This is the model error the diagnosis tool should "
    "locate in a real log."
)
"""Why the model may draw more level-flight power than Table 1 (used only when it does)."""


def explain(check: dict[str, Any]) -> str:
    """The Table 1 comparison in words, every verdict computed from ``check``'s numbers.

    Parameters
    ----------
    check : dict
        The output of :func:`table1_check` (without ``explanation``).

    Returns
    -------
    str
        Hover: the calibration and its residual. Level flight: predicted and measured
        specific power, their difference (W/kg and %), and "agrees with" (within
        :data:`LEVEL_AGREEMENT_REL`), "more than" or "less than" from the sign and size
        of that difference; the reasons for a higher prediction only when it is higher.
    """
    hover = (
        f"Hover: the one efficiency ({check['esc_efficiency']:.3f}) is calibrated so that "
        f"hover draws Table 1's {check['table1_hover_W_per_kg']:g} W/kg (calibration "
        f"residual {check['hover_calibration_residual_W_per_kg']:+.1e} W/kg)."
    )
    pred = float(check["level_specific_power_W_per_kg"])
    meas = float(check["table1_level_W_per_kg"])
    v = check["level_speed_mps"]
    if not math.isfinite(meas):
        return hover + f" Table 1 has no level-flight figure for this airframe at {v:g} m/s."
    d = pred - meas
    rel = d / meas
    if abs(rel) <= LEVEL_AGREEMENT_REL:
        verdict = f"agrees with Table 1 within {LEVEL_AGREEMENT_REL:.0%}"
    elif d > 0:
        verdict = "is more than Table 1 measured"
    else:
        verdict = "is less than Table 1 measured"
    level = (
        f" Level flight at {v:g} m/s: the predicted {pred:.1f} W/kg {verdict} "
        f"({meas:g} W/kg; difference {d:+.1f} W/kg, {rel:+.1%}), with the rotors at "
        f"{check['level_rotor_radps']:.0f} rad/s and an axial inflow ratio lambda_c = "
        f"{check['level_inflow_ratio']:.3f}."
    )
    if d > 0 and abs(rel) > LEVEL_AGREEMENT_REL:
        level += " " + MORE_POWER_REASONS
    return hover + level


def table1_check(p: AnnularParams, speed_mps: float = 10.0) -> dict[str, Any]:
    """Hover and level-flight specific power of the plant next to Table 1."""
    hov = solve_trim(p, 0.0)
    lvl = solve_trim(p, speed_mps)
    hover_target = TABLE1_HOVER_W_PER_KG.get(p.airframe_id, math.nan)
    omega_lvl = float(lvl.omega_radps.mean())
    out: dict[str, Any] = {
        "esc_efficiency": p.esc_efficiency,
        "hover_rotor_radps": float(hov.omega_radps.mean()),
        "hover_specific_power_W_per_kg": hov.specific_power_W_per_kg(p.mass_kg),
        "table1_hover_W_per_kg": hover_target,
        "hover_calibration_residual_W_per_kg": hov.specific_power_W_per_kg(p.mass_kg)
        - hover_target,
        "level_speed_mps": speed_mps,
        "level_alpha_deg": math.degrees(lvl.alpha_rad),
        "level_rotor_radps": omega_lvl,
        # (34): lambda_c = -v_z / (Omega R), the airspeed along k_B (V cos alpha) over Omega R
        "level_inflow_ratio": speed_mps * math.cos(lvl.alpha_rad) / (omega_lvl * p.rotor_radius_m),
        "level_specific_power_W_per_kg": lvl.specific_power_W_per_kg(p.mass_kg),
        "table1_level_W_per_kg": TABLE1_10MPS_W_PER_KG.get(p.airframe_id, math.nan),
        "trim_residual": max(hov.residual, lvl.residual),
    }
    out["level_difference_W_per_kg"] = (
        out["level_specific_power_W_per_kg"] - out["table1_level_W_per_kg"]
    )
    out["explanation"] = explain(out)
    return out
