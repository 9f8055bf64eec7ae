"""Compile a ``turbine_inspection`` mission with the inspection planner of :mod:`sim.turbine`.

The mission's turbines become a :class:`~sim.turbine.geometry.Farm` (NREL 5 MW geometry,
yaw and rotor lock from the file), its fields an
:class:`~sim.turbine.planner.InspectionSettings`; the transit speed defaults to
:data:`TRANSIT_SPEED_FRACTION` of the airframe's maximum speed (10.8 m/s for the annular
wing, whose envelope tops out at 12 m/s). Planner refusals become one-line
:class:`~missions.errors.MissionError` naming the field to change.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Final

from missions.errors import MissionError, format_value
from missions.schema import TurbineInspectionMission
from sim.airframe import FlightEnvelope
from sim.turbine.geometry import Farm, PlacedTurbine, rotor_lock_azimuth_rad
from sim.turbine.params import NREL_5MW
from sim.turbine.planner import InspectionPlan, InspectionSettings, PlanError, plan_inspection

TRANSIT_SPEED_FRACTION: Final = 0.9
"""Default transit speed as a fraction of the envelope's maximum speed."""


def mission_farm(m: TurbineInspectionMission) -> Farm:
    """The mission's turbines, placed in W."""
    return Farm(
        tuple(
            PlacedTurbine(
                (float(t.position_W_m[0]), float(t.position_W_m[1]), 0.0),
                math.radians(t.yaw_deg),
                rotor_lock_azimuth_rad(t.rotor_lock),
                NREL_5MW,
                t.name,
            )
            for t in m.turbines
        )
    )


def transit_speed_mps(m: TurbineInspectionMission, envelope: FlightEnvelope) -> float:
    """Transit speed: the mission's, or the default fraction of the envelope maximum, m/s."""
    if m.transit_speed_mps is not None:
        return float(m.transit_speed_mps)
    return TRANSIT_SPEED_FRACTION * envelope.max_speed_mps


def mission_settings(
    m: TurbineInspectionMission,
    envelope: FlightEnvelope,
    transit_wind_W_mps: tuple[float, float] = (0.0, 0.0),
) -> InspectionSettings:
    """Planner settings of a mission for an airframe.

    ``transit_wind_W_mps``: the forecast mean wind at the transit altitude (m/s, W); when it
    is not zero the transit legs' ground speed is cut so their airspeed stays at most the
    still-air transit speed (at least the default fraction of the envelope maximum,
    :func:`sim.turbine.planner.transit_ground_speed_mps`)."""
    speed = transit_speed_mps(m, envelope)
    wind = (float(transit_wind_W_mps[0]), float(transit_wind_W_mps[1]))
    max_air = (
        max(speed, TRANSIT_SPEED_FRACTION * envelope.max_speed_mps)
        if wind != (0.0, 0.0)
        else math.inf
    )
    return InspectionSettings(
        home_W_m=(float(m.home_W_m[0]), float(m.home_W_m[1])),
        altitude_m=float(m.altitude_m),
        standoff_m=float(m.standoff_m),
        clearance_margin_m=float(m.clearance_margin_m),
        inspection_speed_mps=float(m.inspection_speed_mps),
        reposition_speed_mps=float(m.reposition_speed_mps),
        transit_speed_mps=speed,
        transit_wind_W_mps=wind,
        transit_max_airspeed_mps=max_air,
        max_accel_mps2=float(m.max_accel_mps2),
        jerk_pulse_s=float(m.jerk_pulse_s),
        climb_rate_mps=float(m.climb_rate_mps),
        descent_rate_mps=float(m.descent_rate_mps),
        hover_s=float(m.hover_s),
        psi0_rad=math.radians(m.psi_deg),
        surfaces=frozenset(m.surfaces),
    )


def check_turbine_envelope(
    m: TurbineInspectionMission, envelope: FlightEnvelope, source: str | Path | None = None
) -> None:
    """Speeds, rates and the transit altitude against the airframe's envelope."""
    src = None if source is None else str(source)
    checks = (
        ("transit_speed_mps", transit_speed_mps(m, envelope), envelope.max_speed_mps, "m/s"),
        ("inspection_speed_mps", m.inspection_speed_mps, envelope.max_speed_mps, "m/s"),
        ("reposition_speed_mps", m.reposition_speed_mps, envelope.max_speed_mps, "m/s"),
        ("max_accel_mps2", m.max_accel_mps2, envelope.max_accel_mps2, "m/s^2"),
        ("climb_rate_mps", m.climb_rate_mps, envelope.max_climb_rate_mps, "m/s"),
        ("descent_rate_mps", m.descent_rate_mps, envelope.max_climb_rate_mps, "m/s"),
        ("altitude_m", m.altitude_m, envelope.max_altitude_m, "m"),
    )
    for name, value, limit, unit in checks:
        if value > limit:
            raise MissionError(
                f"exceeds the limit {format_value(float(limit))} {unit} of airframe "
                f"'{envelope.airframe_id}'",
                source=src,
                field=name,
                value=value,
            )
    if m.altitude_m <= envelope.rest_height_m:
        raise MissionError(
            f"must be above the rest height {format_value(float(envelope.rest_height_m))} m",
            source=src,
            field="altitude_m",
            value=m.altitude_m,
        )


def plan_mission(
    m: TurbineInspectionMission,
    envelope: FlightEnvelope,
    source: str | Path | None = None,
    transit_wind_W_mps: tuple[float, float] = (0.0, 0.0),
) -> InspectionPlan:
    """Check and plan a mission (cached: the same mission and envelope plan once).
    ``transit_wind_W_mps``: see :func:`mission_settings`.

    Raises
    ------
    MissionError
        Envelope violations, or a plan that cannot keep the required clearance
        (refused before any flight).
    """
    check_turbine_envelope(m, envelope, source)
    try:
        return plan_inspection(
            mission_farm(m), mission_settings(m, envelope, transit_wind_W_mps), envelope
        )
    except PlanError as e:
        value = getattr(m, e.field, None)
        raise MissionError(
            f"cannot be flown safely: {e.reason}",
            source=None if source is None else str(source),
            field=e.field,
            value=value,
        ) from None


def inspection_flight_metrics(
    m: TurbineInspectionMission,
    envelope: FlightEnvelope,
    vehicle_radius_m: float,
    columns: dict[str, Any],
    crashed: bool,
    plan: InspectionPlan | None = None,
    camera: Any = None,
) -> dict[str, Any]:
    """Turbine metrics of a flown mission (:func:`sim.turbine.metrics.turbine_flight_metrics`)
    plus ``failed`` / ``failure_reason``: a crash or a clearance below 3 m fails the flight.

    ``plan``: the inspection plan on the flight's clock (None: :func:`plan_mission`, the
    annular wing's); ``camera``: a :class:`~sim.turbine.camera.CameraModel` (None: the
    annular wing's)."""
    from sim.turbine.metrics import turbine_flight_metrics

    pl = plan_mission(m, envelope) if plan is None else plan
    out = turbine_flight_metrics(columns, pl, vehicle_radius_m, camera)
    reason = ""
    if crashed:
        reason = "crashed"
    elif out["clearance_violation"]:
        reason = (
            f"clearance {out['min_clearance_m']:.2f} m to the {out['min_clearance_part']} at "
            f"t = {out['min_clearance_t_s']:.1f} s is below {out['clearance_required_m']:g} m"
        )
    out["failed"] = bool(reason)
    out["failure_reason"] = reason
    return out
