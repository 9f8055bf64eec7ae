"""MAVLink mission items -> the twin's mission model (the one a REST upload produces).

A MAVLink plan becomes a :class:`~missions.schema.LineMission`, a
:class:`~missions.schema.CircleMission`, a :class:`~missions.schema.WaypointsMission` or a
:class:`~missions.schema.TurbineInspectionMission`; anything those kinds cannot express is
refused with a ``MAV_MISSION_RESULT`` code and a one-line reason
(:class:`PlanRefusedError`), never accepted and ignored. Accepted plans (after dropping a
WPL/MAVProxy home item at seq 0, i.e. a NAV_WAYPOINT followed by a take-off):

- **line**: ``TAKEOFF, WAYPOINT A, [WAYPOINT back at the take-off point], LAND at the
  take-off point (or lat = lon = 0: "here")`` -> take off, fly to A, hover, fly back, hover,
  land (``start_W_m`` the take-off point, ``heading_deg``/``length_m`` from A);
- **circle**: ``TAKEOFF, [WAYPOINT on the circle's east point], LOITER_TURNS (turns =
  param1, an integer >= 1; radius = |param3|, > 0 clockwise as in MAVLink), LAND (here
  or at the east point)`` -> the circle kind, which takes off on the circle at
  ``center + (r, 0)`` (ENU) and lands there after whole laps;
- **waypoints**: any other ``TAKEOFF, {WAYPOINT | LOITER_TURNS | DO_CHANGE_SPEED}, LAND``
  (several waypoints, circles, speeds, each item at its own height) -> one leg per item
  (:func:`_waypoints`);
- **turbine inspection**: ``TAKEOFF, DO_SET_ROI_LOCATION`` per turbine (tower base;
  param2 nacelle yaw, param3 rotor lock, param4 standoff), ``LAND`` or
  ``RETURN_TO_LAUNCH`` -> the ``turbine_inspection`` kind (its planner picks the passes),
  or, with ``MIS_FARM_VEH`` >= 2, the ``farm_inspection`` kind of
  :mod:`missions.farm_schema` flown by that many vehicles (:func:`_farm`); the surfaces are
  ``MIS_TURB_SURF``'s.

Also accepted: ``NAV_VTOL_TAKEOFF``/``NAV_VTOL_LAND`` (same as TAKEOFF/LAND),
``DO_CHANGE_SPEED`` (param2 m/s; line and circle fly one speed, so two speeds make a
waypoints plan), ``DO_VTOL_TRANSITION`` (no-op: the annular wing transitions continuously
with speed, its controller has no mode switch), ``NAV_RETURN_TO_LAUNCH`` as the last item
(= LAND at the take-off point). Unset values come from the vehicle's parameters
(:mod:`server.mavlink.params`).

Each accepted navigation item is mapped to the index of the compiled building block
(:func:`missions.compile.mission_segments`) whose end is the moment the item is reached,
which drives MISSION_CURRENT / MISSION_ITEM_REACHED; a waypoint of a waypoints plan also
carries its point and acceptance radius (:attr:`Converted.targets`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Final, Literal

from pymavlink.dialects.v20 import ardupilotmega as mav

from missions.errors import MissionError
from missions.farm_plan import check_farm_mission
from missions.farm_schema import FarmInspectionMission, parse_farm_mission
from missions.schema import (
    MISSION_FILE_VERSION,
    CircleMission,
    LineMission,
    TurbineInspectionMission,
    TurbineSpec,
    WaypointLeg,
    WaypointsMission,
    parse_mission,
)
from missions.waypoints_plan import TAKEOFF_INDEX, waypoints_plan
from server.mavlink.frames import Home
from server.mavlink.mission_items import AMSL_FRAMES, GLOBAL_FRAMES, MISSION_FRAME, MissionItem
from server.mavlink.params import ParamSet, airframe_of

TAKEOFFS: Final = frozenset({mav.MAV_CMD_NAV_TAKEOFF, mav.MAV_CMD_NAV_VTOL_TAKEOFF})
LANDS: Final = frozenset(
    {mav.MAV_CMD_NAV_LAND, mav.MAV_CMD_NAV_VTOL_LAND, mav.MAV_CMD_NAV_RETURN_TO_LAUNCH}
)
NAV_KNOWN: Final = frozenset(
    {*TAKEOFFS, *LANDS, mav.MAV_CMD_NAV_WAYPOINT, mav.MAV_CMD_NAV_LOITER_TURNS}
)
DO_KNOWN: Final = frozenset({mav.MAV_CMD_DO_CHANGE_SPEED, mav.MAV_CMD_DO_VTOL_TRANSITION})
ROI: Final = mav.MAV_CMD_DO_SET_ROI_LOCATION
"""DO_SET_ROI_LOCATION (195): in this vehicle's plans, one wind turbine to inspect."""
POS_TOL_M: Final = 1.0
"""Two plan positions closer than this are the same point, m."""
ON_CIRCLE_TOL_M: Final = 0.05
"""A waypoint this close to the next loiter circle is on it (two degE7 roundings), m."""
ALT_TOL_M: Final = 0.5
"""Navigation items within this height of each other are at the same altitude, m."""

# segment indices of missions.compile.mission_segments for each kind
_LINE_SEG: Final = {"takeoff": 1, "out": 3, "back": 5, "land": 7}
_CIRCLE_SEG: Final = {"takeoff": 1, "circle": 3, "land": 5}


class PlanRefusedError(Exception):
    """A plan the vehicle cannot fly: ``code`` is a MAV_MISSION_RESULT, ``seq`` the item."""

    def __init__(self, code: int, reason: str, seq: int | None = None) -> None:
        where = f"item {seq}: " if seq is not None else ""
        super().__init__(f"{where}{reason}")
        self.code = code
        self.seq = seq


class _OtherShapeError(PlanRefusedError):
    """The plan is not of the ``line`` / ``circle`` shape: convert it to ``waypoints``."""


@dataclass(frozen=True)
class Converted:
    """A converted plan: the mission; for each nav item's seq, its segment index; and for
    waypoints, the point (ENU, m) and acceptance radius (m) the vehicle must come within."""

    mission: (
        LineMission
        | CircleMission
        | TurbineInspectionMission
        | WaypointsMission
        | FarmInspectionMission
    )
    reached_segment: dict[int, int] = field(default_factory=dict)
    targets: dict[int, tuple[tuple[float, float, float], float]] = field(default_factory=dict)


@dataclass(frozen=True)
class _Nav:
    item: MissionItem
    xy: tuple[float, float] | None  # None: "here" (lat = lon = 0)
    height_m: float


def _nav(item: MissionItem, home: Home) -> _Nav:
    if item.frame not in GLOBAL_FRAMES:
        raise PlanRefusedError(
            mav.MAV_MISSION_UNSUPPORTED_FRAME,
            f"frame {item.frame} is not supported (use 0, 3, 5, 6, 10 or 11)",
            item.seq,
        )
    if not all(math.isfinite(v) for v in (item.z, item.param1, item.param3)):
        raise PlanRefusedError(mav.MAV_MISSION_INVALID, "non-finite value", item.seq)
    here = item.x == 0 and item.y == 0
    if not here and (abs(item.x) > 900_000_000 or abs(item.y) > 1_800_000_000):
        raise PlanRefusedError(mav.MAV_MISSION_INVALID_PARAM5_X, "latitude out of range", item.seq)
    xy = None if here else home.to_enu(item.x, item.y)
    h = item.z - home.alt_m if item.frame in AMSL_FRAMES else item.z
    return _Nav(item, xy, h)


def _close(a: tuple[float, float], b: tuple[float, float]) -> bool:
    return math.dist(a, b) <= POS_TOL_M


def convert_plan(items: list[MissionItem], home: Home, params: ParamSet) -> Converted:
    """Convert an uploaded plan into the twin's mission model.

    Parameters
    ----------
    items : list of MissionItem
        The plan, in seq order.
    home : Home
        Geodetic origin of W.
    params : ParamSet
        Defaults for values the plan leaves open.

    Returns
    -------
    Converted
        The mission and the nav-item -> segment map.

    Raises
    ------
    PlanRefusedError
        With the MAV_MISSION_RESULT code for the first thing the vehicle cannot fly.
    """
    plan = list(items)
    if any(i.command == ROI for i in plan):
        return _turbine_plan(plan, home, params)
    if (
        len(plan) > 1
        and plan[0].command == mav.MAV_CMD_NAV_WAYPOINT
        and any(i.command in TAKEOFFS for i in plan[1:])
        and plan[1].command not in (mav.MAV_CMD_NAV_WAYPOINT, mav.MAV_CMD_NAV_LOITER_TURNS)
    ):
        plan = plan[1:]  # home at seq 0 (MAVProxy, QGC WPL files)
    speeds: list[tuple[int, float]] = []  # (index among nav items it precedes, speed)
    navs: list[_Nav] = []
    for it in plan:
        if it.command in DO_KNOWN:
            if it.command == mav.MAV_CMD_DO_CHANGE_SPEED:
                if not (math.isfinite(it.param2) and it.param2 > 0.0) and it.param2 != -1:
                    raise PlanRefusedError(mav.MAV_MISSION_INVALID_PARAM2, "bad speed", it.seq)
                if it.param2 > 0.0:
                    speeds.append((len(navs), float(it.param2)))
            continue
        if it.command not in NAV_KNOWN:
            raise PlanRefusedError(
                mav.MAV_MISSION_UNSUPPORTED,
                f"command {it.command} is not supported by this vehicle "
                "(see docs/mavlink.md for the supported items)",
                it.seq,
            )
        if it.frame == MISSION_FRAME:
            raise PlanRefusedError(
                mav.MAV_MISSION_UNSUPPORTED_FRAME, "a navigation item needs a global frame", it.seq
            )
        navs.append(_nav(it, home))
    if len(navs) < 3:
        raise PlanRefusedError(mav.MAV_MISSION_INVALID, "a plan needs take-off, manoeuvre, landing")
    first, last, middle = navs[0], navs[-1], navs[1:-1]
    if first.item.command not in TAKEOFFS:
        raise PlanRefusedError(
            mav.MAV_MISSION_INVALID, "the plan must start with a take-off", first.item.seq
        )
    if last.item.command not in LANDS:
        raise PlanRefusedError(
            mav.MAV_MISSION_INVALID, "the plan must end with a landing", last.item.seq
        )
    if speeds and speeds[-1][0] == len(navs):
        raise PlanRefusedError(
            mav.MAV_MISSION_UNSUPPORTED, "DO_CHANGE_SPEED after the landing would have no effect"
        )
    alt = first.height_m
    common: dict[str, Any] = {
        "altitude_m": alt,
        "max_accel_mps2": params.value("MIS_ACC_MPS2"),
        "jerk_pulse_s": params.value("MIS_JERK_S"),
        "climb_rate_mps": params.value("MIS_CLIMB_MPS"),
        "descent_rate_mps": params.value("MIS_DESC_MPS"),
    }
    one_height = all(abs(n.height_m - alt) <= ALT_TOL_M for n in middle)
    if one_height and len({s for _, s in speeds}) <= 1:
        speed = speeds[0][1] if speeds else params.value("MIS_CRUISE_MPS")
        loiters = [n for n in middle if n.item.command == mav.MAV_CMD_NAV_LOITER_TURNS]
        try:
            if loiters:
                return _circle(first, last, middle, loiters, speed, common, params)
            return _line(first, last, middle, speed, common, params)
        except _OtherShapeError:
            pass  # a general chain: the waypoints kind below
    return _waypoints(navs, speeds, common, params)


def _hold_s(n: _Nav, params: ParamSet) -> float:
    p1 = n.item.param1
    return float(p1) if math.isfinite(p1) and p1 > 0.0 else params.value("MIS_HOLD_S")


def _line(
    first: _Nav,
    last: _Nav,
    middle: list[_Nav],
    speed: float,
    common: dict[str, Any],
    params: ParamSet,
) -> Converted:
    start = first.xy or (0.0, 0.0)
    if not 1 <= len(middle) <= 2 or any(n.item.command != mav.MAV_CMD_NAV_WAYPOINT for n in middle):
        raise _OtherShapeError(
            mav.MAV_MISSION_UNSUPPORTED,
            "only one waypoint out (and optionally one back at the take-off point) can be "
            "flown without a circle",
        )
    a = middle[0]
    if a.xy is None or _close(a.xy, start):
        raise _OtherShapeError(
            mav.MAV_MISSION_INVALID_PARAM5_X,
            "the waypoint must be away from the take-off point",
            a.item.seq,
        )
    if len(middle) == 2 and (middle[1].xy is None or not _close(middle[1].xy, start)):
        raise _OtherShapeError(
            mav.MAV_MISSION_UNSUPPORTED,
            "the second waypoint must be back at the take-off point",
            middle[1].item.seq,
        )
    if last.xy is not None and not _close(last.xy, start):
        raise _OtherShapeError(
            mav.MAV_MISSION_INVALID_PARAM5_X, "landing must be at the take-off point", last.item.seq
        )
    if (
        last.xy is None
        and len(middle) == 1
        and last.item.command != mav.MAV_CMD_NAV_RETURN_TO_LAUNCH
    ):
        raise _OtherShapeError(
            mav.MAV_MISSION_UNSUPPORTED,
            "landing 'here' after the waypoint cannot be flown: this vehicle's "
            "line returns to the take-off point",
            last.item.seq,
        )
    dx, dy = a.xy[0] - start[0], a.xy[1] - start[1]
    m = LineMission(
        name="mavlink-line",
        start_W_m=start,
        heading_deg=math.degrees(math.atan2(dy, dx)),
        length_m=math.hypot(dx, dy),
        top_speed_mps=speed,
        hover_s=_hold_s(a, params),
        **common,
    )
    reached = {first.item.seq: _LINE_SEG["takeoff"], a.item.seq: _LINE_SEG["out"]}
    if len(middle) == 2:
        reached[middle[1].item.seq] = _LINE_SEG["back"]
    reached[last.item.seq] = _LINE_SEG["land"]
    return Converted(m, reached)


def _loiter(lo: _Nav) -> tuple[tuple[float, float], float, int, Literal["cw", "ccw"]]:
    """Centre (ENU, m), radius (m), whole turns and direction of a LOITER_TURNS item
    (param1 turns, param3 radius: > 0 clockwise as in MAVLink)."""
    it = lo.item
    if lo.xy is None:
        raise PlanRefusedError(
            mav.MAV_MISSION_INVALID_PARAM5_X, "LOITER_TURNS needs a centre", it.seq
        )
    turns = it.param1
    if not (turns >= 1 and turns == round(turns) and turns <= 1000):
        raise PlanRefusedError(
            mav.MAV_MISSION_INVALID_PARAM1, f"turns {turns:g} must be a whole number >= 1", it.seq
        )
    radius = abs(it.param3)
    if not radius > 0.0:
        raise PlanRefusedError(mav.MAV_MISSION_INVALID_PARAM3, "radius must be > 0", it.seq)
    return lo.xy, float(radius), int(turns), "cw" if it.param3 > 0 else "ccw"


def _waypoints(
    navs: list[_Nav], speeds: list[tuple[int, float]], common: dict[str, Any], params: ParamSet
) -> Converted:
    """Any take-off, WAYPOINT / LOITER_TURNS / DO_CHANGE_SPEED chain, landing ->
    ``waypoints``: each WAYPOINT at its own height (lat = lon = 0: where the previous leg
    ended), param1 hold time (s; 0: ``MIS_HOLD_S``), param2 acceptance radius (m; 0: 1 m); a
    point within its acceptance radius of the previous one is that point (a hover there);
    each DO_CHANGE_SPEED becomes a ``speed`` leg at its place in the plan."""
    first, last = navs[0], navs[-1]
    start = first.xy or (0.0, 0.0)
    default_acc = float(WaypointLeg.model_fields["acceptance_m"].default)
    cruise = params.value("MIS_CRUISE_MPS")
    legs: list[dict[str, Any]] = []
    targets: dict[int, tuple[tuple[float, float, float], float]] = {}
    leg_seq: list[int | None] = []  # the nav item of each leg (None: a speed leg)
    prev: tuple[float, float, float] | None = (start[0], start[1], first.height_m)
    prev_leg: int | None = None  # index in legs of the waypoint at prev
    for j, n in enumerate(navs[1:], start=1):
        for _, v in (sp for sp in speeds if sp[0] == j):
            legs.append({"type": "speed", "speed_mps": v})
            leg_seq.append(None)
        it = n.item
        if n is last:
            break
        if it.command == mav.MAV_CMD_NAV_LOITER_TURNS:
            c, r, turns, direction = _loiter(n)
            if prev_leg is not None and prev is not None:  # a waypoint on the circle: put it
                d = math.hypot(prev[0] - c[0], prev[1] - c[1])  # exactly there (degE7 rounding)
                if 0.0 < abs(d - r) <= ON_CIRCLE_TOL_M and abs(prev[2] - n.height_m) <= 1e-6:
                    on = (c[0] + r * (prev[0] - c[0]) / d, c[1] + r * (prev[1] - c[1]) / d, prev[2])
                    legs[prev_leg]["position_W_m"] = list(on)
                    seq_prev = leg_seq[prev_leg]
                    assert seq_prev is not None
                    targets[seq_prev] = (on, targets[seq_prev][1])
            legs.append({"type": "loiter", "center_W_m": [c[0], c[1], n.height_m],
                         "radius_m": r, "turns": turns, "direction": direction})  # fmt: skip
            leg_seq.append(it.seq)
            prev, prev_leg = None, None  # the circle ends where its braking does
            continue
        if not (math.isfinite(it.param1) and it.param1 >= 0.0):
            raise PlanRefusedError(
                mav.MAV_MISSION_INVALID_PARAM1, "hold time must be >= 0 s", it.seq
            )
        hold_s = _hold_s(n, params)
        acc = float(it.param2) if math.isfinite(it.param2) and it.param2 > 0 else default_acc
        xy = n.xy if n.xy is not None else (prev[:2] if prev is not None else None)
        if xy is None:
            raise PlanRefusedError(
                mav.MAV_MISSION_INVALID_PARAM5_X,
                "a WAYPOINT after LOITER_TURNS needs a position",
                it.seq,
            )
        p = (float(xy[0]), float(xy[1]), float(n.height_m))
        if prev is not None and math.dist(p, prev) < acc:
            p = prev  # within the acceptance radius of where the vehicle already is
        legs.append({"type": "waypoint", "position_W_m": list(p), "hold_s": hold_s,
                     "acceptance_m": acc})  # fmt: skip
        leg_seq.append(it.seq)
        targets[it.seq] = (p, acc)
        prev, prev_leg = p, len(legs) - 1
    land: dict[str, Any] = {"type": "land"}
    if last.item.command == mav.MAV_CMD_NAV_RETURN_TO_LAUNCH:
        land["position_W_m"] = list(start)
    elif last.xy is not None:
        land["position_W_m"] = list(last.xy)
    legs.append(land)
    leg_seq.append(last.item.seq)
    first_speed = [v for j, v in speeds if j == 0]
    data = {
        "version": 1,
        "kind": "waypoints",
        "name": "mavlink-waypoints",
        "start_W_m": list(start),
        "cruise_speed_mps": first_speed[-1] if first_speed else cruise,
        "hover_s": params.value("MIS_HOLD_S"),
        "legs": legs,
        **common,
    }
    try:
        m = parse_mission(data, "plan")
    except MissionError as e:
        raise PlanRefusedError(mav.MAV_MISSION_INVALID, str(e)) from None
    assert isinstance(m, WaypointsMission)
    env = airframe_of(params.airframe).envelope
    _, leg_block = waypoints_plan(m, env)
    reached = {first.item.seq: TAKEOFF_INDEX}
    for i, seq in enumerate(leg_seq):
        if seq is not None and i in leg_block:
            reached[seq] = leg_block[i]
    return Converted(m, reached, targets)


def _circle(
    first: _Nav,
    last: _Nav,
    middle: list[_Nav],
    loiters: list[_Nav],
    speed: float,
    common: dict[str, Any],
    params: ParamSet,
) -> Converted:
    if len(loiters) > 1:
        raise _OtherShapeError(
            mav.MAV_MISSION_UNSUPPORTED, "only one LOITER_TURNS per plan", loiters[1].item.seq
        )
    lo = loiters[0]
    it = lo.item
    center, radius, turns, direction = _loiter(lo)
    entry = (center[0] + radius, center[1])
    before = middle[: middle.index(lo)]
    after = middle[middle.index(lo) + 1 :]
    if after:
        raise _OtherShapeError(
            mav.MAV_MISSION_UNSUPPORTED,
            "nothing can be flown between the circle and the landing",
            after[0].item.seq,
        )
    if len(before) > 1 or (before and (before[0].xy is None or not _close(before[0].xy, entry))):
        raise _OtherShapeError(
            mav.MAV_MISSION_UNSUPPORTED,
            "the circle is entered at its east point (centre + radius towards east): at most "
            "one waypoint, there, before LOITER_TURNS",
            before[0].item.seq,
        )
    for n, what in ((first, "take-off"), (last, "landing")):
        if n.xy is not None and not _close(n.xy, entry):
            raise _OtherShapeError(
                mav.MAV_MISSION_INVALID_PARAM5_X,
                f"{what} must be at the circle's east point or 'here'",
                n.item.seq,
            )
    m = CircleMission(
        name="mavlink-circle",
        center_W_m=center,
        radius_m=radius,
        speed_mps=speed,
        laps=turns,
        direction=direction,
        hover_s=params.value("MIS_HOLD_S"),
        **common,
    )
    reached = {first.item.seq: _CIRCLE_SEG["takeoff"]}
    if before:
        reached[before[0].item.seq] = _CIRCLE_SEG["takeoff"]
    reached[it.seq] = _CIRCLE_SEG["circle"]
    reached[last.item.seq] = _CIRCLE_SEG["land"]
    return Converted(m, reached)


def _turbine_plan(plan: list[MissionItem], home: Home, params: ParamSet) -> Converted:
    """``TAKEOFF`` (home point and transit height), one ``DO_SET_ROI_LOCATION`` per
    turbine (x/y: tower base; param2: nacelle yaw, deg from east counter-clockwise; param3:
    rotor lock, 0 Y / 1 inverted-Y; param4 of the first: standoff, m, 0 = default), then
    ``LAND`` or ``RETURN_TO_LAUNCH`` at the take-off point -> ``turbine_inspection``
    (the inspection planner chooses the passes; nothing else may be in the plan)."""
    if plan and plan[0].command == mav.MAV_CMD_NAV_WAYPOINT and len(plan) > 1:
        plan = plan[1:]  # home at seq 0
    if len(plan) < 3 or plan[0].command not in TAKEOFFS or plan[-1].command not in LANDS:
        raise PlanRefusedError(
            mav.MAV_MISSION_INVALID,
            "a turbine inspection is TAKEOFF, one DO_SET_ROI_LOCATION per turbine, LAND",
        )
    first = _nav(plan[0], home)
    start = first.xy or (0.0, 0.0)
    last = _nav(plan[-1], home)
    if last.xy is not None and not _close(last.xy, start):
        raise PlanRefusedError(
            mav.MAV_MISSION_INVALID_PARAM5_X, "landing must be at the take-off point", last.item.seq
        )
    turbines: list[TurbineSpec] = []
    standoff: float | None = None
    for it in plan[1:-1]:
        if it.command != ROI:
            raise PlanRefusedError(
                mav.MAV_MISSION_UNSUPPORTED,
                "only DO_SET_ROI_LOCATION items between take-off and landing of an inspection",
                it.seq,
            )
        n = _nav(it, home)
        if n.xy is None:
            raise PlanRefusedError(mav.MAV_MISSION_INVALID_PARAM5_X, "turbine needs a position",
                                   it.seq)  # fmt: skip
        lock = it.param3
        if lock not in (0.0, 1.0):
            raise PlanRefusedError(mav.MAV_MISSION_INVALID_PARAM3, "rotor lock 0 (Y) or 1", it.seq)
        if not (math.isfinite(it.param2) and -360.0 <= it.param2 <= 360.0):
            raise PlanRefusedError(mav.MAV_MISSION_INVALID_PARAM2, "yaw in [-360, 360]", it.seq)
        if standoff is None and math.isfinite(it.param4) and it.param4 > 0.0:
            standoff = float(it.param4)
        turbines.append(
            TurbineSpec(
                name=f"T{len(turbines) + 1}",
                position_W_m=n.xy,
                yaw_deg=float(it.param2),
                rotor_lock="Y" if lock == 0.0 else "inverted-Y",
            )
        )
    extra: dict[str, Any] = {} if standoff is None else {"standoff_m": standoff}
    common: dict[str, Any] = {
        "altitude_m": first.height_m,
        "climb_rate_mps": params.value("MIS_CLIMB_MPS"),
        "descent_rate_mps": params.value("MIS_DESC_MPS"),
        "max_accel_mps2": params.value("MIS_ACC_MPS2"),
        "jerk_pulse_s": params.value("MIS_JERK_S"),
        "surfaces": params.surfaces,
        **extra,
    }
    if params.farm_vehicles >= 2:
        return Converted(_farm(turbines, common, params))
    try:
        m = TurbineInspectionMission(
            name="mavlink-turbine-inspection", home_W_m=start, turbines=tuple(turbines), **common
        )
    except ValueError as e:  # pydantic: e.g. standoff below the safety minimum
        raise PlanRefusedError(mav.MAV_MISSION_INVALID, str(e).splitlines()[0]) from None
    return Converted(m, {})


def _farm(
    turbines: list[TurbineSpec], common: dict[str, Any], params: ParamSet
) -> FarmInspectionMission:
    """The turbines as a ``farm_inspection`` of ``MIS_FARM_VEH`` vehicles (every other
    fleet field at the schema's default; the take-off point is not used: the farm planner
    puts each vehicle's pad near its turbines, and the take-off height is the lowest
    transit layer), checked as far as it can be without planning (schema, layout,
    envelope, power model, transit layers under the ceiling): refused ``INVALID`` with the
    check's one-line message."""
    data = {
        "version": MISSION_FILE_VERSION,
        "kind": "farm_inspection",
        "name": "mavlink-farm-inspection",
        "vehicles": params.farm_vehicles,
        **common,
        "surfaces": list(common["surfaces"]),
        "turbines": [t.model_dump(mode="json") for t in turbines],
    }
    try:
        m = parse_farm_mission(data, "plan")
        check_farm_mission(m, params.airframe)
    except MissionError as e:
        raise PlanRefusedError(mav.MAV_MISSION_INVALID, str(e)) from None
    return m
