"""Mission-file models (version 1) and the loader that turns a file into a :data:`Mission`.

A mission file is a JSON or YAML mapping with ``version: 1`` and a ``kind`` that selects
the model: ``line`` (:class:`LineMission`), ``circle`` (:class:`CircleMission`) or
``turbine_inspection`` (:class:`TurbineInspectionMission`, docs/turbine-inspection.md). Defaults
reproduce the outdoor experiments of seed 000 §5: a 60 m line at a top speed of 10 m/s,
and a circle of radius 10 m flown at 10 m/s.

Conventions: world frame W is ENU (x east, y north, z up); lengths in m, speeds in m/s,
angles in degrees only here at the user boundary (``_deg``), measured from +x_W towards
+y_W (counter-clockwise seen from above). Unknown fields, non-finite numbers, booleans or
strings where numbers belong and physically meaningless values are rejected; every
rejection is a one-line :class:`~missions.errors.MissionError`.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Annotated, Any, Final, Literal

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    Strict,
    TypeAdapter,
    ValidationError,
    model_validator,
)

from missions.errors import MissionError, format_value
from missions.files import read_document

MISSION_FILE_VERSION: Final = 1

Num = Annotated[float, Strict()]
"""A finite number (int or float, not bool or str)."""
Point2 = tuple[Num, Num]
"""A horizontal point ``[x, y]`` in the world frame, m."""


class _MissionBase(BaseModel):
    """Fields shared by every mission kind."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)

    version: Literal[1] = Field(default=1, description="Mission file format version.")
    altitude_m: Num = Field(default=10.0, gt=0.0, description="Flight height above ground, m.")
    max_accel_mps2: Num = Field(
        default=3.0, gt=0.0, description="Acceleration limit along the path (tangential), m/s^2."
    )
    jerk_pulse_s: Num = Field(
        default=1.0,
        gt=0.0,
        le=60.0,
        description="Raised-cosine jerk pulse duration T_j of eq. (70), s.",
    )
    hover_s: Num = Field(default=3.0, ge=0.0, le=3600.0, description="Hover time at each stop, s.")
    climb_rate_mps: Num = Field(default=2.0, gt=0.0, description="Take-off vertical speed, m/s.")
    descent_rate_mps: Num = Field(default=1.0, gt=0.0, description="Landing vertical speed, m/s.")
    psi_deg: Num = Field(
        default=0.0, ge=-360.0, le=360.0, description="Twist (yaw) reference about z_W, deg."
    )


class LineMission(_MissionBase):
    """Take off, fly out along a straight line, hover, fly back, hover, land (seed 000 §5)."""

    kind: Literal["line"] = "line"
    name: str = Field(
        default="line", min_length=1, max_length=200, description="Human-readable name."
    )
    start_W_m: Point2 = Field(default=(0.0, 0.0), description="Ground point of take-off [x, y], m.")
    heading_deg: Num = Field(
        default=0.0, ge=-360.0, le=360.0, description="Direction of the line from +x_W (east), deg."
    )
    length_m: Num = Field(default=60.0, gt=0.0, description="Length of the line, m.")
    top_speed_mps: Num = Field(default=10.0, gt=0.0, description="Speed limit along the line, m/s.")


class CircleMission(_MissionBase):
    """Take off on a circle, speed up along it, fly ``laps`` laps at cruise, brake, land."""

    kind: Literal["circle"] = "circle"
    name: str = Field(
        default="circle", min_length=1, max_length=200, description="Human-readable name."
    )
    center_W_m: Point2 = Field(default=(0.0, 0.0), description="Centre of the circle [x, y], m.")
    radius_m: Num = Field(default=10.0, gt=0.0, description="Radius, m.")
    speed_mps: Num = Field(default=10.0, gt=0.0, description="Cruise speed along the circle, m/s.")
    laps: Annotated[int, Strict()] = Field(
        default=3, ge=1, le=1000, description="Full laps flown at cruise speed."
    )
    direction: Literal["ccw", "cw"] = Field(
        default="ccw", description="Sense of rotation seen from above."
    )


class TurbineSpec(BaseModel):
    """One turbine of a ``turbine_inspection`` mission (NREL 5 MW geometry)."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)

    name: str = Field(default="T", min_length=1, max_length=50, description="Label.")
    model: Literal["nrel-5mw"] = Field(default="nrel-5mw", description="Turbine geometry.")
    position_W_m: Point2 = Field(description="Tower-base centre [x, y] in W, m.")
    yaw_deg: Num = Field(
        default=0.0,
        ge=-360.0,
        le=360.0,
        description="Nacelle heading: direction the rotor faces (upwind), from +x_W, deg.",
    )
    rotor_lock: Literal["Y", "inverted-Y"] = Field(
        default="Y", description="Locked rotor: one blade straight up (Y) or down (inverted-Y)."
    )


INSPECTION_SURFACES: Final = (
    "leading_edge",
    "trailing_edge",
    "pressure_side",
    "suction_side",
    "tower",
)
"""Surfaces a ``turbine_inspection`` mission can ask for."""
Surface = Literal["leading_edge", "trailing_edge", "pressure_side", "suction_side", "tower"]
MIN_STANDOFF_M: Final = 3.0
"""Smallest standoff accepted: the usual minimum safety distance (field notes)."""


class TurbineInspectionMission(_MissionBase):
    """Take off, inspect each turbine (tower scan, four passes per blade), transit fast
    between turbines, return and land (issue 9; see docs/turbine-inspection.md).

    ``altitude_m`` is the transit altitude; ``psi_deg`` the twist before the first aim.
    """

    kind: Literal["turbine_inspection"] = "turbine_inspection"
    name: str = Field(
        default="turbine-inspection", min_length=1, max_length=200, description="Name."
    )
    altitude_m: Num = Field(default=40.0, gt=0.0, description="Transit altitude, m.")
    home_W_m: Point2 = Field(default=(0.0, 0.0), description="Take-off/landing point [x, y], m.")
    standoff_m: Num = Field(
        default=8.0, ge=MIN_STANDOFF_M, le=30.0, description="Camera distance to the surface, m."
    )
    clearance_margin_m: Num = Field(
        default=2.0,
        ge=0.0,
        le=10.0,
        description="The reference keeps at least standoff_m - clearance_margin_m, m.",
    )
    inspection_speed_mps: Num = Field(
        default=2.0, gt=0.0, le=5.0, description="Speed along an inspection pass, m/s."
    )
    reposition_speed_mps: Num = Field(
        default=4.0, gt=0.0, le=8.0, description="Speed of moves between passes, m/s."
    )
    transit_speed_mps: Num | None = Field(
        default=None,
        gt=0.0,
        description="Transit speed between turbines, m/s (default: 0.9 x airframe maximum).",
    )
    surfaces: tuple[Surface, ...] = Field(
        default=INSPECTION_SURFACES, description="Surfaces to inspect."
    )
    turbines: tuple[TurbineSpec, ...] = Field(description="Turbines in inspection order.")


Point3 = tuple[Num, Num, Num]
"""A point ``[x, y, z]`` in the world frame (z: height above ground), m."""
LEG_TYPES: Final = ("waypoint", "loiter", "speed", "land")
"""Leg types of a ``waypoints`` mission, selected by each leg's ``type`` field."""


class _LegBase(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class WaypointLeg(_LegBase):
    """Fly straight to a point, arrive at rest, hover ``hold_s`` (stop-and-go corner)."""

    type: Literal["waypoint"] = "waypoint"
    position_W_m: Point3 = Field(description="Waypoint [x, y, z] in W (z above ground), m.")
    speed_mps: Num | None = Field(
        default=None, gt=0.0, description="Speed of the leg to this point (default: current), m/s."
    )
    hold_s: Num = Field(default=0.0, ge=0.0, le=3600.0, description="Hover at the point, s.")
    acceptance_m: Num = Field(
        default=1.0, gt=0.0, le=50.0, description="Radius within which it counts as reached, m."
    )


class LoiterLeg(_LegBase):
    """Fly to the nearest point of a horizontal circle, arrive at rest, speed up along the
    tangent, fly ``turns`` laps at ``speed_mps``, brake to rest on the circle."""

    type: Literal["loiter"] = "loiter"
    center_W_m: Point3 = Field(description="Centre [x, y, z] in W (z: circle height), m.")
    radius_m: Num = Field(gt=0.0, description="Radius, m.")
    turns: Annotated[int, Strict()] = Field(
        default=1, ge=1, le=1000, description="Full laps at cruise speed."
    )
    speed_mps: Num | None = Field(
        default=None, gt=0.0, description="Speed along the circle (default: current), m/s."
    )
    direction: Literal["ccw", "cw"] = Field(default="ccw", description="Seen from above.")


class SpeedLeg(_LegBase):
    """Change the current speed for the legs that follow (MAVLink DO_CHANGE_SPEED)."""

    type: Literal["speed"] = "speed"
    speed_mps: Num = Field(gt=0.0, description="New current speed, m/s.")


class LandLeg(_LegBase):
    """The last leg: fly level to ``position_W_m`` (if given), hover ``hover_s``, land."""

    type: Literal["land"] = "land"
    position_W_m: Point2 | None = Field(
        default=None, description="Landing point [x, y] (default: where the vehicle is), m."
    )


Leg = Annotated[WaypointLeg | LoiterLeg | SpeedLeg | LandLeg, Field(discriminator="type")]
"""One leg of a ``waypoints`` mission, selected by its ``type`` field."""


class WaypointsMission(_MissionBase):
    """Take off to ``altitude_m``, hover, fly the ``legs`` in order, land (docs/missions.md).

    Straight legs are rest-to-rest moves (stop-and-go at every waypoint); a loiter is
    entered at rest at its nearest point and left at rest where its braking ends.
    """

    kind: Literal["waypoints"] = "waypoints"
    name: str = Field(
        default="waypoints", min_length=1, max_length=200, description="Human-readable name."
    )
    start_W_m: Point2 = Field(default=(0.0, 0.0), description="Ground point of take-off [x, y], m.")
    cruise_speed_mps: Num = Field(
        default=5.0, gt=0.0, description="Speed of legs before any speed change, m/s."
    )
    legs: tuple[Leg, ...] = Field(min_length=1, description="Legs in flight order; last: land.")

    @model_validator(mode="after")
    def _check_legs(self) -> WaypointsMission:
        """Structure: exactly one ``land`` leg, last; no waypoint within its own
        ``acceptance_m`` of the previous point unless it is that point (a hold)."""
        for i, leg in enumerate(self.legs):
            if isinstance(leg, LandLeg) and i != len(self.legs) - 1:
                raise MissionError(
                    "is only allowed as the last leg", field=f"legs[{i}].type", value="land"
                )
        if not isinstance(self.legs[-1], LandLeg):
            raise MissionError(
                f"must end with a 'land' leg (the last one is a '{self.legs[-1].type}' leg)",
                field="legs",
            )
        prev: tuple[float, ...] | None = (*self.start_W_m, self.altitude_m)
        for i, leg in enumerate(self.legs):
            if isinstance(leg, WaypointLeg):
                d = math.inf if prev is None else math.dist(prev, leg.position_W_m)
                if 1e-6 < d < leg.acceptance_m:
                    raise MissionError(
                        f"is {d:.3g} m from the previous point, within its acceptance_m "
                        f"{format_value(float(leg.acceptance_m))} m: it would count as reached "
                        "before the vehicle moves (repeat the previous point exactly to hover "
                        "there)",
                        field=f"legs[{i}].position_W_m",
                        value=list(leg.position_W_m),
                    )
                prev = leg.position_W_m
            elif isinstance(leg, LoiterLeg):
                prev = None  # the circle ends where its braking does (compiler)
        return self


class _ScenarioBase(BaseModel):
    """Fields shared by the seed-001 Chapter 5 scenarios (delta wing only).

    These start and end in the air (as in the thesis): the vehicle is initialised in trim
    at the first reference point; times are on the flight's own clock from t = 0.
    """

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)

    version: Literal[1] = Field(default=1, description="Mission file format version.")
    duration_s: Num = Field(default=60.0, gt=0.0, le=600.0, description="Flight length, s.")
    t_start_s: Num = Field(default=10.0, ge=0.0, description="Start of the manoeuvre, s.")
    t_end_s: Num = Field(default=40.0, gt=0.0, description="End of the manoeuvre, s.")


class HoverClimbMission(_ScenarioBase):
    """Vertical climb in hover (seed 001 Sec. 4.2.2 eq. (4.22), Sec. 5.3.1)."""

    kind: Literal["hover_climb"] = "hover_climb"
    name: str = Field(default="hover-climb", min_length=1, max_length=200)
    altitude_start_m: Num = Field(default=4.0, gt=0.0, le=120.0, description="Start height, m.")
    altitude_end_m: Num = Field(default=8.0, gt=0.0, le=120.0, description="End height, m.")


class HoverRollMission(_ScenarioBase):
    """Roll (vertical Euler phi, about the up-pointing nose) in hover (eq. (4.21), Sec. 5.3.2)."""

    kind: Literal["hover_roll"] = "hover_roll"
    name: str = Field(default="hover-roll", min_length=1, max_length=200)
    altitude_m: Num = Field(default=4.0, gt=0.0, le=120.0, description="Hover height, m.")
    roll_end_deg: Num = Field(default=45.0, ge=-180.0, le=180.0, description="Final roll, deg.")


class LevelSpeedChangeMission(_ScenarioBase):
    """Level flight from one trim speed to another (Sec. 4.2.1, Sec. 5.2).

    Default times are listing A.3 l.100 (tPts = [10, 50]; the prose of Sec. 4.2.1 says
    [10, 40]; the listing is ground truth).
    """

    kind: Literal["level_speed_change"] = "level_speed_change"
    name: str = Field(default="level-speed-change", min_length=1, max_length=200)
    altitude_m: Num = Field(default=4.0, gt=0.0, le=120.0, description="Flight height, m.")
    speed_start_mps: Num = Field(default=20.0, gt=0.0, le=30.0, description="Initial airspeed.")
    speed_end_mps: Num = Field(default=25.0, gt=0.0, le=30.0, description="Final airspeed.")
    t_end_s: Num = Field(default=50.0, gt=0.0, description="End of the manoeuvre, s.")


ThesisScenario = HoverClimbMission | HoverRollMission | LevelSpeedChangeMission
FlightMission = LineMission | CircleMission | TurbineInspectionMission | WaypointsMission
"""Missions every airframe flies from the ground (take-off to landing)."""
"""Chapter 5 scenarios of seed 001 (delta wing)."""
THESIS_KINDS: Final = ("hover_climb", "hover_roll", "level_speed_change")

Mission = Annotated[
    LineMission | CircleMission | TurbineInspectionMission | WaypointsMission,
    Field(discriminator="kind"),
]
"""Any mission, selected by its ``kind`` field."""

AnyMission = Annotated[
    LineMission
    | CircleMission
    | TurbineInspectionMission
    | WaypointsMission
    | HoverClimbMission
    | HoverRollMission
    | LevelSpeedChangeMission,
    Field(discriminator="kind"),
]
"""Any mission or Chapter 5 scenario."""

_ADAPTER: Final[TypeAdapter[FlightMission]] = TypeAdapter(Mission)
_ANY_ADAPTER: Final[TypeAdapter[FlightMission | ThesisScenario]] = TypeAdapter(
    AnyMission
)
_MODELS: Final[dict[str, type[BaseModel]]] = {
    "line": LineMission,
    "circle": CircleMission,
    "turbine_inspection": TurbineInspectionMission,
    "waypoints": WaypointsMission,
    "hover_climb": HoverClimbMission,
    "hover_roll": HoverRollMission,
    "level_speed_change": LevelSpeedChangeMission,
}

_LEG_MODELS: Final[dict[str, type[BaseModel]]] = {
    "waypoint": WaypointLeg,
    "loiter": LoiterLeg,
    "speed": SpeedLeg,
    "land": LandLeg,
}


def _field_path(loc: Sequence[int | str]) -> str:
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += f".{part}" if out else part
    return out


_NO_VALUE: Final = object()
_POINT2: Final = "must be a list of 2 numbers [x, y]"
_BOUNDS: Final = {
    "greater_than": ("gt", ">"),
    "greater_than_equal": ("ge", ">="),
    "less_than": ("lt", "<"),
    "less_than_equal": ("le", "<="),
}


def _kinds() -> str:
    return ", ".join(f"'{k}'" for k in _MODELS if k not in THESIS_KINDS)


def _translate(err: Mapping[str, Any], data: Mapping[str, Any]) -> tuple[str, str, object]:
    """Turn one pydantic error into ``(field path, reason, offending value or _NO_VALUE)``."""
    kind = data.get("kind")
    loc: list[int | str] = list(err["loc"])
    if loc and isinstance(kind, str) and loc[0] == kind:
        loc = loc[1:]  # the discriminated union prefixes the tag
    typ: str = err["type"]
    ctx: Mapping[str, Any] = err.get("ctx") or {}
    value: object = err.get("input", _NO_VALUE)
    leg_type: str | None = None
    if len(loc) >= 3 and loc[0] == "legs" and isinstance(loc[1], int) and loc[2] in LEG_TYPES:
        leg_type = str(loc[2])
        loc = [*loc[:2], *loc[3:]]  # the legs' discriminated union prefixes their tag too
    if typ in ("union_tag_not_found", "union_tag_invalid") and loc:
        types = ", ".join(f"'{t}'" for t in LEG_TYPES)
        if typ == "union_tag_not_found":
            return _field_path([*loc, "type"]), f"missing (required; one of {types})", _NO_VALUE
        reason = f"is not a known leg type (expected one of {types})"
        return _field_path([*loc, "type"]), reason, ctx.get("tag", _NO_VALUE)
    if typ == "union_tag_not_found":
        return "kind", f"missing (required; one of {_kinds()})", _NO_VALUE
    if typ == "union_tag_invalid":
        return "kind", f"is not a known mission kind (expected one of {_kinds()})", kind
    if typ == "value_error" and isinstance(ctx.get("error"), MissionError):
        e: MissionError = ctx["error"]  # raised by a model validator (cross-field check)
        return e.field or _field_path(loc), e.reason, e.value if e.has_value else _NO_VALUE
    in_3d_leg = leg_type in ("waypoint", "loiter")  # their points are [x, y, z]
    point = "must be a list of 3 numbers [x, y, z]" if in_3d_leg else _POINT2
    if loc and isinstance(loc[-1], int) and typ in ("missing", "too_long", "too_short"):
        return _field_path(loc[:-1]), point, value
    path = _field_path(loc)
    if typ in ("tuple_type", "too_long", "too_short"):
        if loc == ["legs"]:
            return path, "must be a list of at least one leg", value
        return path, point, value
    if typ == "missing":
        return path, "missing (required)", _NO_VALUE
    if typ == "extra_forbidden":
        model = _MODELS.get(kind) if isinstance(kind, str) else None
        if leg_type is not None:
            leg_model = _LEG_MODELS[leg_type]
            close = difflib.get_close_matches(str(loc[-1]), list(leg_model.model_fields), n=1)
            hint = f"; did you mean '{close[0]}'?" if close else ""
            return path, f"unknown field for a '{leg_type}' leg{hint}", _NO_VALUE
        if model is None:
            return path, "unknown field", _NO_VALUE
        close = difflib.get_close_matches(str(loc[-1]), list(model.model_fields), n=1)
        hint = f"; did you mean '{close[0]}'?" if close else ""
        return path, f"unknown field for kind '{kind}'{hint}", _NO_VALUE
    if typ in _BOUNDS:
        key, op = _BOUNDS[typ]
        return path, f"must be {op} {format_value(ctx[key])}", value
    if typ in ("float_type", "float_parsing", "finite_number"):
        return path, "must be a finite number", value
    if typ in ("int_type", "int_parsing", "int_from_float"):
        return path, "must be an integer", value
    if typ == "literal_error":
        return path, f"must be {ctx['expected']}", value
    if typ == "string_type":
        return path, "must be a string", value
    if typ == "string_too_short":
        return path, "must not be empty", value
    if typ == "string_too_long":
        return path, f"must be at most {ctx['max_length']} characters", value
    msg = str(err.get("msg", "is invalid"))
    return path, msg[:1].lower() + msg[1:], value


def _from_validation_error(
    exc: ValidationError, data: Mapping[str, Any], source: str
) -> MissionError:
    errors = exc.errors(include_url=False)
    path, reason, value = _translate(errors[0], data)
    if len(errors) > 1:
        more = len(errors) - 1
        reason = f"{reason} (and {more} more problem{'s' if more > 1 else ''})"
    field = path or None
    if value is _NO_VALUE:
        return MissionError(reason, source=source, field=field)
    return MissionError(reason, source=source, field=field, value=value)


def parse_mission(data: object, source: str = "<mission>") -> FlightMission:
    """Validate decoded mission data (a mapping) into a mission model.

    Parameters
    ----------
    data : object
        Decoded JSON/YAML document.
    source : str, optional
        Name used in error messages (usually the file path).

    Returns
    -------
    LineMission or CircleMission
        The validated mission.

    Raises
    ------
    MissionError
        One line naming ``source``, the field path, the offending value and the reason.
        Only the first problem is described; the count of further ones is appended.
    """
    if not isinstance(data, dict):
        got = "an empty document" if data is None else f"a {type(data).__name__}"
        raise MissionError(
            f"mission must be a mapping of field names to values, got {got}", source=source
        )
    if "version" not in data:
        raise MissionError(
            f"missing (required; this twin reads version {MISSION_FILE_VERSION})",
            source=source,
            field="version",
        )
    version = data["version"]
    if isinstance(version, bool) or version != MISSION_FILE_VERSION:
        raise MissionError(
            f"is not a supported mission file version (expected {MISSION_FILE_VERSION})",
            source=source,
            field="version",
            value=version,
        )
    if data.get("kind") in THESIS_KINDS:
        raise MissionError(
            "is a seed-001 Chapter 5 scenario that only the delta airframe flies "
            "(twin fly FILE --airframe delta)",
            source=source,
            field="kind",
            value=data.get("kind"),
        )
    try:
        mission = _ADAPTER.validate_python(data)
    except ValidationError as exc:
        raise _from_validation_error(exc, data, source) from None
    if isinstance(mission, TurbineInspectionMission):
        from missions.turbine_checks import check_turbine_layout

        check_turbine_layout(mission, source)
    return mission


def parse_any_mission(
    data: object, source: str = "<mission>"
) -> FlightMission | ThesisScenario:
    """As :func:`parse_mission`, also accepting the Chapter 5 scenario kinds."""
    if isinstance(data, dict) and data.get("kind") in THESIS_KINDS and data.get("version") == 1:
        try:
            m = _ANY_ADAPTER.validate_python(data)
        except ValidationError as exc:
            raise _from_validation_error(exc, data, source) from None
        if isinstance(m, HoverClimbMission | HoverRollMission | LevelSpeedChangeMission) and (
            m.t_end_s <= m.t_start_s or m.t_end_s > m.duration_s
        ):
            raise MissionError(
                "must be after t_start_s and not after duration_s",
                source=source,
                field="t_end_s",
                value=m.t_end_s,
            )
        return m
    return parse_mission(data, source)


def load_any_mission(path: str | Path) -> FlightMission | ThesisScenario:
    """As :func:`load_mission`, also accepting the Chapter 5 scenario kinds."""
    return parse_any_mission(read_document(path), str(path))


def load_mission(path: str | Path) -> FlightMission:
    """Load and validate a mission file (``.json``, ``.yaml`` or ``.yml``).

    Parameters
    ----------
    path : str or Path
        Mission file.

    Returns
    -------
    LineMission or CircleMission
        The validated mission (see :data:`Mission`). Airframe limits are checked
        separately by :func:`missions.compile.check_envelope`.

    Raises
    ------
    MissionError
        One line: unreadable file, malformed JSON/YAML (with line and column), or a
        field that fails validation, e.g.
        ``missions/bad.json: field 'radius_m': value -1 must be > 0``.
    """
    source = str(path)
    return parse_mission(read_document(path), source)
