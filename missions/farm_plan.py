"""Plan a ``farm_inspection`` mission with :func:`sim.turbine.farm_planner.plan_farm`.

The mission's turbines and inspection fields become the farm and
:class:`~sim.turbine.planner.InspectionSettings` as for one vehicle
(:mod:`missions.turbine_plan`); the fleet fields a
:class:`~sim.turbine.farm_planner.FleetSettings`; the power curve is the airframe's steady
level-flight trim power (``Airframe.level_flight_power_W``; the annular wing's
:func:`sim.annular.power.solve_trim`, seed 000 §4) at
:data:`POWER_CURVE_SPEEDS_MPS`. Planner refusals become one-line
:class:`~missions.errors.MissionError` naming the field to change.
"""

from __future__ import annotations

import functools
from pathlib import Path
from typing import Final

from missions.errors import MissionError
from missions.farm_schema import FarmInspectionMission
from missions.turbine_plan import check_turbine_envelope, mission_farm, mission_settings
from sim.airframes import get_airframe
from sim.turbine.farm_planner import FarmPlan, FleetSettings, PowerCurve, check_fleet, plan_farm
from sim.turbine.planner import PlanError

POWER_CURVE_SPEEDS_MPS: Final = (0.0, 2.0, 4.0, 6.0, 8.0, 10.0, 11.0, 12.0)
"""Speeds at which the steady power is solved, m/s."""


def fleet_settings(m: FarmInspectionMission) -> FleetSettings:
    """The mission's fleet fields."""
    return FleetSettings(
        n_vehicles=int(m.vehicles),
        min_separation_m=float(m.min_separation_m),
        separation_margin_m=float(m.separation_margin_m),
        transit_layer_step_m=float(m.transit_layer_step_m),
        pack_Wh=float(m.pack_Wh),
        energy_reserve_fraction=float(m.energy_reserve_fraction),
        battery_swap_s=float(m.battery_swap_s),
    )


@functools.lru_cache(maxsize=4)
def power_curve(airframe: str) -> PowerCurve:
    """Steady electrical power against speed of an annular-wing airframe.

    Raises
    ------
    MissionError
        ``field="airframe"`` for an airframe without a trim solver (the delta wing).
    """
    af = get_airframe(airframe)
    if af.level_flight_power_W(0.0) is None:
        raise MissionError(
            "has no steady power model for the farm planner (use an annular wing: white, blue)",
            field="airframe",
            value=airframe,
        )
    speeds = tuple(s for s in POWER_CURVE_SPEEDS_MPS if s <= af.envelope.max_speed_mps)
    return PowerCurve(speeds, tuple(float(af.level_flight_power_W(s) or 0.0) for s in speeds))


def check_farm_mission(
    m: FarmInspectionMission, airframe: str, source: str | Path | None = None
) -> None:
    """The checks of :func:`plan_farm_mission` that take no planning (milliseconds): the
    envelope (:func:`~missions.turbine_plan.check_turbine_envelope`), the airframe's power
    model and the fleet's transit layers under the ceiling
    (:func:`sim.turbine.farm_planner.check_fleet`).

    Raises
    ------
    MissionError
        Naming the field.
    """
    env = get_airframe(airframe).envelope
    check_turbine_envelope(m, env, source)
    power_curve(airframe)
    try:
        check_fleet(float(m.altitude_m), env, fleet_settings(m))
    except PlanError as e:
        raise _refusal(e, m, source) from None


def _refusal(e: PlanError, m: FarmInspectionMission, source: str | Path | None) -> MissionError:
    return MissionError(
        f"cannot be flown safely: {e.reason}",
        source=None if source is None else str(source),
        field=e.field,
        value=getattr(m, e.field, None),
    )


def plan_farm_mission(
    m: FarmInspectionMission, airframe: str, source: str | Path | None = None
) -> FarmPlan:
    """Check and plan a farm mission for ``airframe``.

    Raises
    ------
    MissionError
        Envelope violations, or a plan that cannot keep the clearance, the pack or the
        separation (refused before any flight), naming the field.
    """
    check_farm_mission(m, airframe, source)
    env = get_airframe(airframe).envelope
    power = power_curve(airframe)
    try:
        return plan_farm(mission_farm(m), mission_settings(m, env), env, fleet_settings(m), power)
    except PlanError as e:
        raise _refusal(e, m, source) from None
