"""Check a validated mission against an airframe's :class:`~sim.airframe.FlightEnvelope`.

Limits (all in SI units):

- path speed (line ``top_speed_mps``, circle ``speed_mps``) <= ``max_speed_mps``;
- tangential acceleration ``max_accel_mps2`` <= ``max_accel_mps2`` of the envelope;
- circle centripetal acceleration ``v^2 / r`` <= :data:`CENTRIPETAL_ACCEL_LIMIT_MPS2`
  (2 g; exceeded only by more than rounding, :func:`centripetal_exceeds`). This is a
  separate, generous bound: the paper's circle (r = 10 m at 10 m/s, seed 000 §5) needs
  10 m/s^2, more than a typical tangential limit, and the annular wing supplies much of it
  as lift (§5, Figure 22). While speeding up or braking on the circle
  the total horizontal acceleration is ``sqrt((v^2/r)^2 + a_t^2)``, bounded by the two;
- ``climb_rate_mps`` and ``descent_rate_mps`` <= ``max_climb_rate_mps``;
- ``rest_height_m < altitude_m <= max_altitude_m``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Final

from missions.errors import MissionError, format_value
from missions.schema import CircleMission, LineMission, TurbineInspectionMission
from sim.airframe import FlightEnvelope

STANDARD_GRAVITY_MPS2: Final = 9.80665
CENTRIPETAL_ACCEL_LIMIT_MPS2: Final = 2.0 * STANDARD_GRAVITY_MPS2
"""Bound on the circle's centripetal acceleration ``v^2 / r`` (2 g = 19.6 m/s^2)."""

LIMIT_REL_TOL: Final = 1e-9
"""Relative margin of a *computed* quantity over its limit before it counts as exceeding it
(a circle at exactly the 2 g bound up to rounding is accepted on every machine)."""


def centripetal_exceeds(speed_mps: float, radius_m: float) -> bool:
    """Whether ``v^2 / r`` exceeds :data:`CENTRIPETAL_ACCEL_LIMIT_MPS2` by more than rounding.

    Parameters
    ----------
    speed_mps : float
        Speed on the circle, m/s.
    radius_m : float
        Circle radius, m (> 0).

    Returns
    -------
    bool
        True if ``v^2 / r > limit (1 + LIMIT_REL_TOL)``: a radius of exactly ``v^2 / limit``
        (the minimum the error message quotes) passes whatever the last bit of the division.
    """
    a_c = speed_mps * speed_mps / radius_m
    return a_c > CENTRIPETAL_ACCEL_LIMIT_MPS2 * (1.0 + LIMIT_REL_TOL)


def _limit(
    field: str, value: float, limit: float, unit: str, env: FlightEnvelope, source: str | None
) -> None:
    if value > limit:
        raise MissionError(
            f"exceeds the limit {format_value(float(limit))} {unit} "
            f"of airframe '{env.airframe_id}'",
            source=source,
            field=field,
            value=value,
        )


def check_envelope(
    mission: LineMission | CircleMission | TurbineInspectionMission,
    envelope: FlightEnvelope,
    source: str | Path | None = None,
) -> None:
    """Raise if the mission asks for more than the airframe can fly.

    Parameters
    ----------
    mission : LineMission or CircleMission
        A validated mission.
    envelope : FlightEnvelope
        Limits of the airframe that will fly it.
    source : str or Path, optional
        Mission file name, to prefix the error message.

    Raises
    ------
    MissionError
        For the first violated limit, naming the field, the value and the limit, e.g.
        ``missions/bad.json: field 'top_speed_mps': value 40 exceeds the limit 15 m/s of
        airframe 'white'``.
    """
    src = None if source is None else str(source)
    if isinstance(mission, TurbineInspectionMission):
        # speeds and rates, then the plan itself: a plan that cannot keep clear of the
        # structure is refused here, before any flight (missions.turbine_plan)
        from missions.turbine_plan import plan_mission

        plan_mission(mission, envelope, src)
        return
    if isinstance(mission, LineMission):
        speed_field, speed = "top_speed_mps", mission.top_speed_mps
    else:
        speed_field, speed = "speed_mps", mission.speed_mps
    _limit(speed_field, speed, envelope.max_speed_mps, "m/s", envelope, src)
    _limit(
        "max_accel_mps2", mission.max_accel_mps2, envelope.max_accel_mps2, "m/s^2", envelope, src
    )
    if isinstance(mission, CircleMission):
        a_c = mission.speed_mps**2 / mission.radius_m
        if centripetal_exceeds(mission.speed_mps, mission.radius_m):
            raise MissionError(
                f"on radius_m {format_value(mission.radius_m)} gives a centripetal "
                f"acceleration v^2/r = {a_c:.3g} m/s^2, exceeding the limit "
                f"{CENTRIPETAL_ACCEL_LIMIT_MPS2:.3g} m/s^2 (2 g)",
                source=src,
                field="speed_mps",
                value=mission.speed_mps,
            )
    rate = envelope.max_climb_rate_mps
    _limit("climb_rate_mps", mission.climb_rate_mps, rate, "m/s", envelope, src)
    _limit("descent_rate_mps", mission.descent_rate_mps, rate, "m/s", envelope, src)
    _limit("altitude_m", mission.altitude_m, envelope.max_altitude_m, "m", envelope, src)
    if mission.altitude_m <= envelope.rest_height_m:
        raise MissionError(
            f"must be above the rest height {format_value(float(envelope.rest_height_m))} m "
            f"of airframe '{envelope.airframe_id}'",
            source=src,
            field="altitude_m",
            value=mission.altitude_m,
        )
