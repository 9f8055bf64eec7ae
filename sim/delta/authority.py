"""How much elevon a delta plan leaves to the feedback: the peak of the planned (feedforward)
deflection in the forecast mean wind, and where in the plan it is.

The hover work's feedforward (the hover flatness of seed 001 Sec. 3.4 solved for the
air-relative velocity, :func:`sim.delta.flatness.hover_feedforward`) trims the wing's
pitching moment in the forecast mean wind with the elevons; what is left of the deflection
limit is all the feedback has for turbulence and gusts. Before the flight that is the
plan's honest statement of its authority: ``missions/turbine_inspection.json`` in
``turbine-kaimal`` planned 28-29.9 deg of the 30 deg on the tower scans and the blade passes
while the belly carried the camera and faced across the 6-8 m/s mean wind (at most 5.2 deg
since the camera's gimbal pans and the wing stays edge-on, :data:`sim.delta.turbine.
DELTA_CAMERA`), in ``paper-outdoor`` at most 10.5 deg then (docs/turbine-inspection.md).
The airframe adds the note to plans made for a windy forecast only
(:meth:`sim.airframes.delta.DeltaAirframe.plan`): in calm air the manoeuvres' own designed
margin (the low-speed flare's ~6 deg,
:data:`sim.delta.wingborne.ELEVON_MARGIN_RAD`) is the planner's decision, not the air's.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Final

import numpy as np

from sim.delta import closed_loop as cl
from sim.delta.plan import DeltaPlan

NOTE_FRACTION: Final = 0.5
"""A plan whose feedforward uses more than this fraction of the elevon deflection limit
somewhere gets a plan note (``FlightPlan.notes``): with class-B turbulence at 8 m/s
(sigma_u = 1.62 m/s) a moment trimmed by ``delta`` grows by ~``2 delta sigma_u / V`` per
sigma, 0.4 ``delta`` here, so above half the limit one sigma already saturates it."""


@dataclass(frozen=True)
class ElevonPeak:
    """The largest planned elevon deflection of a plan (rows with feedback)."""

    deflection_rad: float
    limit_rad: float
    t_s: float
    where: str | None  # the inspection activity (kind: label), None without one

    @property
    def fraction(self) -> float:
        return self.deflection_rad / self.limit_rad


def elevon_peak(plan: DeltaPlan, limit_rad: float, activities: Any = None) -> ElevonPeak | None:
    """The plan's peak feedforward elevon deflection (rad) over its rows with feedback, the
    time and, with the inspection's ``activities`` (``t0_s``, ``t1_s``, ``kind``,
    ``label``), the activity it falls in; None for a plan without feedback rows."""
    fb = plan.ref[:, cl.R_FB] > 0.0
    if not fb.any():
        return None
    ff = np.abs(plan.ref[:, cl.R_UFF : cl.R_UFF + 2]).max(axis=1)
    ff = np.where(fb, ff, 0.0)
    k = int(np.argmax(ff))
    t = float(plan.t_s[k])
    where = None
    for a in activities or ():
        if a.t0_s <= t <= a.t1_s:
            where = f"{a.kind}: {a.label}"
            break
    return ElevonPeak(float(ff[k]), float(limit_rad), t, where)


def elevon_note(peak: ElevonPeak | None) -> str | None:
    """The plan note for a peak above :data:`NOTE_FRACTION` of the limit, else None."""
    if peak is None or peak.fraction <= NOTE_FRACTION:
        return None
    at = f"'{peak.where}' ({peak.t_s:.1f} s)" if peak.where else f"{peak.t_s:.1f} s"
    left = np.degrees(peak.limit_rad - peak.deflection_rad)
    return (
        f"the plan's elevon feedforward in the forecast mean wind reaches "
        f"{np.degrees(peak.deflection_rad):.1f} deg of the {np.degrees(peak.limit_rad):.0f} "
        f"deg limit ({100 * peak.fraction:.0f} %) at {at}: {left:.1f} deg left to the "
        "feedback for turbulence and gusts there (sim/delta/authority.py)"
    )
