"""Decode an uploaded mission (JSON or YAML bytes) into a validated mission model.

A stored mission is a single-flight mission (:data:`missions.schema.FlightMission`), a
Chapter 5 scenario of the delta wing, or a ``farm_inspection`` mission (flown by a fleet,
:mod:`server.service.farm_runs`; :class:`missions.farm_schema.FarmInspectionMission`).
Errors become :class:`~server.service.errors.BadInputError` naming the field and the
reason, with the message of :class:`missions.errors.MissionError` (one line).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from missions.errors import MissionError
from missions.farm_schema import FarmInspectionMission, parse_farm_mission
from missions.files import parse_json, parse_yaml, read_document
from missions.schema import FlightMission, ThesisScenario, parse_any_mission, parse_mission
from server.service.errors import BadInputError

FARM_KIND = "farm_inspection"
StoredMission = FlightMission | ThesisScenario | FarmInspectionMission
YAML_TYPES = ("application/yaml", "application/x-yaml", "text/yaml", "text/x-yaml")


def _is_yaml(content_type: str | None) -> bool:
    ct = (content_type or "").split(";")[0].strip().lower()
    return ct in YAML_TYPES


def mission_error(e: MissionError) -> BadInputError:
    return BadInputError(str(e), field=e.field or "body", reason=e.reason)


def is_farm(data: Any) -> bool:
    """Whether decoded mission ``data`` is of kind ``farm_inspection``."""
    return isinstance(data, dict) and data.get("kind") == FARM_KIND


def parse_stored(data: Any, source: str = "mission") -> StoredMission:
    """Validate any storable mission (raises :class:`~missions.errors.MissionError`)."""
    return parse_farm_mission(data, source) if is_farm(data) else parse_any_mission(data, source)


def load_stored(path: Path) -> StoredMission:
    """Load and validate a storable mission file (an example, ``--mission``)."""
    return parse_stored(read_document(path), str(path))


def decode_mission(
    body: bytes, content_type: str | None, source: str = "upload"
) -> FlightMission | FarmInspectionMission:
    """Parse and validate an uploaded mission document.

    Parameters
    ----------
    body : bytes
        The request body, UTF-8 JSON or YAML.
    content_type : str, optional
        ``application/yaml`` (or ``text/yaml``) selects YAML, anything else JSON.
    source : str
        Name for messages.

    Raises
    ------
    BadInputError
        Not UTF-8, malformed JSON/YAML, or a field that fails validation.
    """
    try:
        text = body.decode("utf-8")
    except UnicodeDecodeError:
        raise BadInputError(
            f"{source}: body is not UTF-8 text", field="body", reason="not UTF-8"
        ) from None
    try:
        data: Any = parse_yaml(text, source) if _is_yaml(content_type) else parse_json(text, source)
        return parse_farm_mission(data, source) if is_farm(data) else parse_mission(data, source)
    except MissionError as e:
        raise mission_error(e) from None
    except (RecursionError, ValueError) as e:  # pathological documents
        raise BadInputError(f"{source}: {e}", field="body", reason=str(e)) from None


def validate_mission_data(data: Any, source: str = "mission") -> FlightMission:
    """Validate an already decoded mission (e.g. inline in a campaign request)."""
    try:
        return parse_mission(data, source)
    except MissionError as e:
        raise mission_error(e) from None


def validate_stored_mission(data: Any, source: str = "mission") -> StoredMission:
    """Validate a stored mission: a flight mission, a Chapter 5 scenario of the delta wing
    (stored from the examples) or a farm (a start of it as one flight is refused by
    :func:`~server.service.flight_factory.check_spec`, naming ``mission_id``)."""
    try:
        return parse_stored(data, source)
    except MissionError as e:
        raise mission_error(e) from None
