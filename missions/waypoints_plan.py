"""A ``waypoints`` mission as building blocks, and its check against the flight envelope.

Flight order (:func:`waypoints_segments`): ground idle, vertical take-off to
``altitude_m`` at ``start_W_m``, hover ``hover_s``, the legs (:mod:`sim.trajectory.waypoints`:
stop-and-go straight moves, loiter circles entered at rest on their nearest point), for
the ``land`` leg a level move to its point (if given), hover ``hover_s``, vertical landing,
landed. ``speed`` legs change the current speed of the legs that follow (start:
``cruise_speed_mps``); a leg's own ``speed_mps`` applies to that leg only.

Envelope (:func:`check_waypoints_envelope`), each violation naming its field:

- every speed (``cruise_speed_mps``, each leg's ``speed_mps``) <= ``max_speed_mps``;
- ``max_accel_mps2``, ``climb_rate_mps``, ``descent_rate_mps`` within the airframe's;
- every height (``altitude_m``, waypoint and loiter-centre z) in (rest height, ceiling];
- a loiter's centripetal acceleration ``v^2 / r`` <= the 2 g bound of the ``circle`` kind
  (:data:`missions.envelope.CENTRIPETAL_ACCEL_LIMIT_MPS2`).
"""

from __future__ import annotations

import math
from pathlib import Path

from missions.compile import GROUND_IDLE_S, LANDED_S
from missions.envelope import CENTRIPETAL_ACCEL_LIMIT_MPS2, centripetal_exceeds
from missions.errors import MissionError, format_value
from missions.schema import LandLeg, LoiterLeg, SpeedLeg, WaypointLeg, WaypointsMission
from sim.airframe import FlightEnvelope
from sim.trajectory.reference import (
    PHASE_GROUND,
    PHASE_HOVER,
    PHASE_LANDED,
    Segment,
    hold,
    landing,
    straight_move,
    takeoff,
)
from sim.trajectory.segment import Vec3
from sim.trajectory.waypoints import GoTo, Loiter, RouteLeg, RouteLimits, leg_speed_mps, route

TAKEOFF_INDEX = 1
"""Index of the take-off block in :func:`waypoints_segments`."""


def _route_legs(m: WaypointsMission) -> tuple[list[RouteLeg], list[int]]:
    """Route legs and, for each, the index of the mission leg it comes from."""
    speed = float(m.cruise_speed_mps)
    out: list[RouteLeg] = []
    src: list[int] = []
    for i, leg in enumerate(m.legs):
        if isinstance(leg, SpeedLeg):
            speed = float(leg.speed_mps)
        elif isinstance(leg, WaypointLeg):
            v = speed if leg.speed_mps is None else float(leg.speed_mps)
            p: Vec3 = (float(leg.position_W_m[0]), float(leg.position_W_m[1]),
                       float(leg.position_W_m[2]))  # fmt: skip
            out.append(GoTo(p, v, float(leg.hold_s)))
            src.append(i)
        elif isinstance(leg, LoiterLeg):
            v = speed if leg.speed_mps is None else float(leg.speed_mps)
            c: Vec3 = (float(leg.center_W_m[0]), float(leg.center_W_m[1]),
                       float(leg.center_W_m[2]))  # fmt: skip
            out.append(Loiter(c, float(leg.radius_m), int(leg.turns), v, leg.direction))
            src.append(i)
    return out, src


def _land_speed_mps(m: WaypointsMission) -> float:
    speed = float(m.cruise_speed_mps)
    for leg in m.legs:
        if isinstance(leg, SpeedLeg):
            speed = float(leg.speed_mps)
    return speed


def waypoints_plan(
    m: WaypointsMission, envelope: FlightEnvelope
) -> tuple[list[Segment], dict[int, int]]:
    """Building blocks of the mission and, for each leg index, the block index at whose
    end it is reached (waypoint, loiter, land; speed legs have none).

    Parameters
    ----------
    m : WaypointsMission
        A validated mission.
    envelope : FlightEnvelope
        Supplies ``rest_height_m`` (first and last samples).

    Returns
    -------
    tuple of list of Segment and dict of int to int
        Blocks in flight order (zero-duration ones included) and leg -> block index.
    """
    psi = math.radians(m.psi_deg)
    z0, alt = envelope.rest_height_m, float(m.altitude_m)
    tj, a = float(m.jerk_pulse_s), float(m.max_accel_mps2)
    x0, y0 = float(m.start_W_m[0]), float(m.start_W_m[1])
    ground: Vec3 = (x0, y0, z0)
    air: Vec3 = (x0, y0, alt)
    segs: list[Segment] = [
        hold(ground, GROUND_IDLE_S, PHASE_GROUND, psi),
        takeoff(ground, alt, m.climb_rate_mps, a, tj, psi),
        hold(air, m.hover_s, PHASE_HOVER, psi),
    ]
    lim = RouteLimits(a, tj, float(m.climb_rate_mps), float(m.descent_rate_mps))
    legs, src = _route_legs(m)
    r = route(air, legs, lim, psi)
    offset = len(segs)
    reached = {i: offset + k for i, k in zip(src, r.arrival_index, strict=True)}
    segs += r.segments
    last = r.end_W_m
    land = m.legs[-1]
    assert isinstance(land, LandLeg)  # schema: the last leg is 'land'
    if land.position_W_m is not None:
        goal: Vec3 = (float(land.position_W_m[0]), float(land.position_W_m[1]), last[2])
        if math.dist(goal, last) > 1e-9:
            v = leg_speed_mps(last, goal, _land_speed_mps(m), lim)
            segs.append(straight_move(last, goal, v, a, tj, psi))
            last = goal
    segs += [
        hold(last, m.hover_s, PHASE_HOVER, psi),
        landing(last, z0, m.descent_rate_mps, a, tj, psi),
    ]
    reached[len(m.legs) - 1] = len(segs) - 1
    segs.append(hold((last[0], last[1], z0), LANDED_S, PHASE_LANDED, psi))
    return segs, reached


def _limit(field: str, value: float, limit: float, unit: str, env: FlightEnvelope,
           src: str | None) -> None:  # fmt: skip
    if value > limit:
        raise MissionError(
            f"exceeds the limit {format_value(float(limit))} {unit} of airframe "
            f"'{env.airframe_id}'",
            source=src,
            field=field,
            value=value,
        )


def _height(field: str, z: float, env: FlightEnvelope, src: str | None) -> None:
    if not env.rest_height_m < z <= env.max_altitude_m:
        raise MissionError(
            f"height z must be above the rest height {format_value(float(env.rest_height_m))} m "
            f"and at most {format_value(float(env.max_altitude_m))} m (airframe "
            f"'{env.airframe_id}')",
            source=src,
            field=field,
            value=z,
        )


def check_waypoints_envelope(
    m: WaypointsMission, envelope: FlightEnvelope, source: str | Path | None = None
) -> None:
    """Raise a one-line :class:`MissionError` for the first limit the mission violates
    (module docstring), naming the field, the value and the limit."""
    src = None if source is None else str(source)
    env = envelope
    _limit("cruise_speed_mps", m.cruise_speed_mps, env.max_speed_mps, "m/s", env, src)
    _limit("max_accel_mps2", m.max_accel_mps2, env.max_accel_mps2, "m/s^2", env, src)
    _limit("climb_rate_mps", m.climb_rate_mps, env.max_climb_rate_mps, "m/s", env, src)
    _limit("descent_rate_mps", m.descent_rate_mps, env.max_climb_rate_mps, "m/s", env, src)
    _height("altitude_m", m.altitude_m, env, src)
    speed = float(m.cruise_speed_mps)
    for i, leg in enumerate(m.legs):
        if isinstance(leg, LandLeg):
            continue
        if leg.speed_mps is not None:
            _limit(f"legs[{i}].speed_mps", leg.speed_mps, env.max_speed_mps, "m/s", env, src)
        if isinstance(leg, SpeedLeg):
            speed = float(leg.speed_mps)
        elif isinstance(leg, WaypointLeg):
            _height(f"legs[{i}].position_W_m", leg.position_W_m[2], env, src)
        else:
            _height(f"legs[{i}].center_W_m", leg.center_W_m[2], env, src)
            v = speed if leg.speed_mps is None else float(leg.speed_mps)
            a_c = v * v / leg.radius_m
            if centripetal_exceeds(v, leg.radius_m):
                r_min = v * v / CENTRIPETAL_ACCEL_LIMIT_MPS2
                raise MissionError(
                    f"is too small for {format_value(v)} m/s: the centripetal acceleration "
                    f"v^2/r = {a_c:.3g} m/s^2 exceeds the limit "
                    f"{CENTRIPETAL_ACCEL_LIMIT_MPS2:.3g} m/s^2 (2 g); at this speed the "
                    f"radius must be at least {r_min:.3g} m",
                    source=src,
                    field=f"legs[{i}].radius_m",
                    value=leg.radius_m,
                )
