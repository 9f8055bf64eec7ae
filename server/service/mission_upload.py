"""Decode an uploaded mission (JSON or YAML bytes) into a validated mission model.

Errors become :class:`~server.service.errors.BadInputError` naming the field and the
reason, with the message of :class:`missions.errors.MissionError` (one line).
"""

from __future__ import annotations

from typing import Any

from missions.errors import MissionError
from missions.files import parse_json, parse_yaml
from missions.schema import FlightMission, ThesisScenario, parse_any_mission, parse_mission
from server.service.errors import BadInputError

YAML_TYPES = ("application/yaml", "application/x-yaml", "text/yaml", "text/x-yaml")


def _is_yaml(content_type: str | None) -> bool:
    ct = (content_type or "").split(";")[0].strip().lower()
    return ct in YAML_TYPES


def mission_error(e: MissionError) -> BadInputError:
    return BadInputError(str(e), field=e.field or "body", reason=e.reason)


def decode_mission(body: bytes, content_type: str | None, source: str = "upload") -> FlightMission:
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
        return parse_mission(data, source)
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


def validate_stored_mission(data: Any, source: str = "mission") -> FlightMission | ThesisScenario:
    """Validate a stored mission: a flight mission or a Chapter 5 scenario of the delta wing
    (stored from the examples)."""
    try:
        return parse_any_mission(data, source)
    except MissionError as e:
        raise mission_error(e) from None
