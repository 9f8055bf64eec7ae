"""Compile a validated mission into a sampled reference trajectory (ReferenceTrajectory).

Every mission is flown as a chain of rest-to-rest building blocks (translations use the
harmonic-jerk profile of seed 000 §3.8 eq. (70)), so the reference is continuous in
position, velocity, acceleration, jerk and snap everywhere:

1. :data:`GROUND_IDLE_S` on the ground at the envelope's ``rest_height_m`` (PHASE_GROUND);
2. vertical take-off to ``altitude_m`` at ``climb_rate_mps`` (PHASE_TAKEOFF);
3. hover ``hover_s`` (PHASE_HOVER);
4. the manoeuvre:

   - ``line``: out ``length_m`` along ``heading_deg``, hover, back to the start, hover;
   - ``circle``: start at ``center + (r, 0)`` (polar angle 0), speed up along the circle,
     ``laps`` full laps at ``speed_mps`` (laps are counted at cruise only), brake, hover;
   - ``waypoints``: the legs in order (:mod:`missions.waypoints_plan`,
     :mod:`sim.trajectory.waypoints`): stop-and-go straight moves, loiter circles entered
     at rest at their nearest point, a level move to the landing point, hover;

5. vertical landing to ``rest_height_m`` at ``descent_rate_mps`` (PHASE_LANDING);
6. :data:`LANDED_S` on the ground (PHASE_LANDED).

Take-off and landing use the mission's ``max_accel_mps2`` and ``jerk_pulse_s`` too.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Final

from missions.envelope import CENTRIPETAL_ACCEL_LIMIT_MPS2
from missions.envelope import check_envelope as _check_kind_envelope
from missions.errors import MissionError
from missions.schema import (
    CircleMission,
    FlightMission,
    LineMission,
    ThesisScenario,
    TurbineInspectionMission,
    WaypointsMission,
)
from sim.airframe import FlightEnvelope
from sim.trajectory.reference import (
    PHASE_GROUND,
    PHASE_HOVER,
    PHASE_LANDED,
    ReferenceTrajectory,
    Segment,
    circle,
    hold,
    landing,
    sample_segments,
    straight_move,
    takeoff,
)
from sim.trajectory.segment import Vec3

__all__ = [
    "CENTRIPETAL_ACCEL_LIMIT_MPS2",
    "GROUND_IDLE_S",
    "LANDED_S",
    "check_envelope",
    "compile_mission",
    "mission_segments",
]

GROUND_IDLE_S: Final = 1.0
"""Time on the ground before take-off, s."""
LANDED_S: Final = 2.0
"""Time on the ground after landing, s."""


def _line_manoeuvre(m: LineMission, p_air: Vec3, psi_rad: float) -> list[Segment]:
    h = math.radians(m.heading_deg)
    far: Vec3 = (
        p_air[0] + m.length_m * math.cos(h),
        p_air[1] + m.length_m * math.sin(h),
        p_air[2],
    )
    v, a, tj = m.top_speed_mps, m.max_accel_mps2, m.jerk_pulse_s
    return [
        straight_move(p_air, far, v, a, tj, psi_rad),
        hold(far, m.hover_s, PHASE_HOVER, psi_rad),
        straight_move(far, p_air, v, a, tj, psi_rad),
        hold(p_air, m.hover_s, PHASE_HOVER, psi_rad),
    ]


def _circle_manoeuvre(m: CircleMission, center: Vec3, psi_rad: float) -> list[Segment]:
    arc = circle(
        center,
        m.radius_m,
        m.speed_mps,
        m.max_accel_mps2,
        m.jerk_pulse_s,
        m.laps,
        m.direction,
        theta0_rad=0.0,
        psi_rad=psi_rad,
    )
    return [arc, hold(arc.end_W_m, m.hover_s, PHASE_HOVER, psi_rad)]


def check_envelope(
    mission: FlightMission | ThesisScenario,
    envelope: FlightEnvelope,
    source: str | Path | None = None,
) -> None:
    """Raise if the mission asks for more than the airframe can fly.

    :func:`missions.envelope.check_envelope` for ``line``, ``circle`` and
    ``turbine_inspection``; :func:`missions.waypoints_plan.check_waypoints_envelope` for
    ``waypoints``. The :class:`MissionError` names the field, the value and the limit.
    The delta wing's Chapter 5 scenarios (:data:`missions.schema.ThesisScenario`) have no
    field the envelope bounds: nothing to check (their plan is the airframe's own).
    """
    if not isinstance(mission, FlightMission):
        return
    if isinstance(mission, WaypointsMission):
        from missions.waypoints_plan import check_waypoints_envelope

        check_waypoints_envelope(mission, envelope, source)
        return
    _check_kind_envelope(mission, envelope, source)


def mission_segments(
    mission: LineMission | CircleMission | WaypointsMission, envelope: FlightEnvelope
) -> list[Segment]:
    """Building blocks of a mission in flight order (not checked against the envelope).

    Parameters
    ----------
    mission : LineMission, CircleMission or WaypointsMission
        A validated mission.
    envelope : FlightEnvelope
        Supplies ``rest_height_m``, the height of the first and last samples.

    Returns
    -------
    list of Segment
        Ground idle, take-off, hover, manoeuvre, landing, landed.
    """
    if isinstance(mission, WaypointsMission):
        from missions.waypoints_plan import waypoints_plan

        return waypoints_plan(mission, envelope)[0]
    psi = math.radians(mission.psi_deg)
    z0, alt = envelope.rest_height_m, mission.altitude_m
    if isinstance(mission, LineMission):
        x0, y0 = mission.start_W_m
        center: Vec3 = (x0, y0, alt)
    elif isinstance(mission, CircleMission):
        cx, cy = mission.center_W_m
        center = (cx, cy, alt)
        x0, y0 = cx + mission.radius_m, cy
    else:  # pragma: no cover - future kinds must add a branch
        raise MissionError(f"mission kind {mission.kind!r} cannot be compiled yet")
    ground: Vec3 = (x0, y0, z0)
    air: Vec3 = (x0, y0, alt)
    tj, a = mission.jerk_pulse_s, mission.max_accel_mps2
    segs: list[Segment] = [
        hold(ground, GROUND_IDLE_S, PHASE_GROUND, psi),
        takeoff(ground, alt, mission.climb_rate_mps, a, tj, psi),
        hold(air, mission.hover_s, PHASE_HOVER, psi),
    ]
    if isinstance(mission, LineMission):
        segs += _line_manoeuvre(mission, air, psi)
    else:
        segs += _circle_manoeuvre(mission, center, psi)
    last = segs[-1].end_W_m
    segs += [
        landing(last, z0, mission.descent_rate_mps, a, tj, psi),
        hold((last[0], last[1], z0), LANDED_S, PHASE_LANDED, psi),
    ]
    return segs


def compile_mission(
    mission: LineMission | CircleMission | TurbineInspectionMission | WaypointsMission,
    envelope: FlightEnvelope,
    rate_hz: float = 500.0,
) -> ReferenceTrajectory:
    """Check a mission against the airframe and sample its reference trajectory.

    Parameters
    ----------
    mission : LineMission, CircleMission, TurbineInspectionMission or WaypointsMission
        A validated mission (see :func:`missions.schema.load_mission`).
    envelope : FlightEnvelope
        Limits and rest height of the airframe.
    rate_hz : float, optional
        Sample rate, Hz (default 500, the controller rate of seed 000 §4).

    Returns
    -------
    ReferenceTrajectory
        Reference from the ground idle to the end of the landed phase.

    Raises
    ------
    MissionError
        If the mission violates the envelope (:func:`check_envelope`).
    """
    if isinstance(mission, TurbineInspectionMission):
        # the inspection planner (sim.turbine.planner) builds, checks and samples it
        from missions.turbine_plan import plan_mission

        return plan_mission(mission, envelope).reference
    check_envelope(mission, envelope)
    return sample_segments(mission_segments(mission, envelope), rate_hz)
