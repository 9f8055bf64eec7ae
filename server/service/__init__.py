"""The service layer: one object (:class:`TwinService`) that owns missions, flights,
telemetry, recordings, replays and campaigns. REST handlers, the browser console and the
MAVLink endpoint all call it; it knows nothing about HTTP."""

from server.service.errors import (
    BadInputError,
    ConflictError,
    LimitError,
    NotFoundError,
    ServiceError,
    TemporaryConflictError,
)
from server.service.twin_service import TwinService

__all__ = [
    "BadInputError",
    "ConflictError",
    "LimitError",
    "NotFoundError",
    "ServiceError",
    "TemporaryConflictError",
    "TwinService",
]
