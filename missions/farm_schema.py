"""The ``farm_inspection`` mission kind: a turbine inspection flown by a fleet (issue 22 item 4).

Every ``turbine_inspection`` field (:class:`~missions.schema.TurbineInspectionMission`) keeps
its meaning, except ``home_W_m`` (unused: each vehicle's pad is chosen by the farm planner,
:mod:`sim.turbine.farm_planner`) and ``altitude_m`` (the lowest transit layer). Fleet fields:
``vehicles``, ``min_separation_m``, ``separation_margin_m``, ``transit_layer_step_m``,
``pack_Wh``, ``energy_reserve_fraction``, ``battery_swap_s``. Loaded by
:func:`load_farm_mission` (a farm is not a single flight, so it is not one of
:data:`missions.schema.Mission`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Final, Literal

from pydantic import Field, TypeAdapter, ValidationError

from missions.errors import MissionError
from missions.files import read_document
from missions.schema import MISSION_FILE_VERSION, Num, TurbineInspectionMission

DEFAULT_PACK_WH: Final = 27.75
"""Pack energy when the mission gives none: 2500 mAh x 11.1 V (3S), an assumption shared
with the MAVLink battery (server/mavlink/vehicle.py), Wh."""


class FarmInspectionMission(TurbineInspectionMission):
    """N vehicles inspect M turbines: shared out, in sorties within the pack, deconflicted."""

    kind: Literal["farm_inspection"] = "farm_inspection"  # type: ignore[assignment]
    name: str = Field(default="farm-inspection", min_length=1, max_length=200, description="Name.")
    vehicles: int = Field(default=3, ge=1, le=8, description="Number of vehicles.")
    min_separation_m: Num = Field(
        default=10.0, ge=10.0, le=500.0, description="Separation kept at every instant, m."
    )
    separation_margin_m: Num = Field(
        default=10.0,
        ge=0.0,
        le=100.0,
        description="Extra separation the plan must prove (for tracking error), m.",
    )
    transit_layer_step_m: Num = Field(
        default=25.0, ge=0.0, le=100.0, description="Transit altitude step between vehicles, m."
    )
    pack_Wh: Num = Field(
        default=DEFAULT_PACK_WH, gt=0.0, le=1000.0, description="Battery pack energy, Wh."
    )
    energy_reserve_fraction: Num = Field(
        default=0.2, ge=0.0, lt=1.0, description="Fraction of the pack a sortie keeps unused."
    )
    battery_swap_s: Num = Field(
        default=120.0, ge=0.0, le=3600.0, description="Time on the pad between sorties, s."
    )


_ADAPTER: Final = TypeAdapter(FarmInspectionMission)


def parse_farm_mission(data: object, source: str = "<mission>") -> FarmInspectionMission:
    """Validate a decoded ``farm_inspection`` document.

    Raises
    ------
    MissionError
        One line naming the first bad field and the reason.
    """
    if not isinstance(data, dict):
        raise MissionError("mission must be a mapping of field names to values", source=source)
    if data.get("version") != MISSION_FILE_VERSION or isinstance(data.get("version"), bool):
        raise MissionError(
            f"must be {MISSION_FILE_VERSION}",
            source=source,
            field="version",
            value=data.get("version"),
        )
    if data.get("kind") != "farm_inspection":
        raise MissionError(
            "must be 'farm_inspection' for a fleet",
            source=source,
            field="kind",
            value=data.get("kind"),
        )
    try:
        m = _ADAPTER.validate_python(data)
    except ValidationError as exc:
        err = exc.errors(include_url=False)[0]
        path = ".".join(str(x) for x in err["loc"])
        msg = str(err.get("msg", "is invalid"))
        if err.get("type") == "extra_forbidden":
            msg = "unknown field for kind 'farm_inspection'"
        raise MissionError(msg[:1].lower() + msg[1:], source=source, field=path or None) from None
    from missions.turbine_checks import check_turbine_layout

    check_turbine_layout(m, source)
    return m


def load_farm_mission(path: str | Path) -> FarmInspectionMission:
    """Load and validate a ``farm_inspection`` file (``.json``, ``.yaml``)."""
    return parse_farm_mission(read_document(path), str(path))
