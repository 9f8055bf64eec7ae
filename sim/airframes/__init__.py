"""One interface for every airframe (:class:`Airframe`) and the registry of names.

See :mod:`sim.airframes.base` for the interface, :mod:`sim.airframes.registry` for the
names, and docs/airframes.md for adding an airframe.
"""

from sim.airframes.base import (
    REGIMES,
    Airframe,
    FlightPlan,
    MavlinkIdentity,
    MovingPart,
    Session,
    VisualModel,
)
from sim.airframes.registry import AirframeError, airframe_names, get_airframe

__all__ = [
    "REGIMES",
    "Airframe",
    "AirframeError",
    "FlightPlan",
    "MavlinkIdentity",
    "MovingPart",
    "Session",
    "VisualModel",
    "airframe_names",
    "get_airframe",
]
