"""Errors of the service layer; the HTTP layer maps each class to one status code."""

from __future__ import annotations


class ServiceError(Exception):
    """Base class; ``str(e)`` is one line for a person."""

    def __init__(self, message: str, *, field: str | None = None, reason: str | None = None):
        super().__init__(message)
        self.message = message
        self.field = field
        self.reason = reason or message


class NotFoundError(ServiceError):
    """No mission, flight, recording or campaign with that id (HTTP 404)."""


class ConflictError(ServiceError):
    """The request does not fit the current state, e.g. abort a landed flight (HTTP 409)."""


class TemporaryConflictError(ConflictError):
    """Refused in the current state but may be accepted later, e.g. a land-now while the
    delta wing is wing-borne (HTTP 409; MAVLink ``MAV_RESULT_TEMPORARILY_REJECTED``)."""


class BadInputError(ServiceError):
    """Input that fails validation; names the field (HTTP 422)."""


class LimitError(ServiceError):
    """A configured limit would be exceeded: upload size, mission length, flights (HTTP 413/429)."""

    def __init__(self, message: str, *, field: str | None = None, status: int = 429) -> None:
        super().__init__(message, field=field)
        self.status = status
