"""The sensor suite a scenario file asks for: its ``sensors`` block -> :class:`SensorSuite`.

The block (``missions/scenarios/schema.py``, :class:`SensorSection`) switches sensors off,
selects the GPS mode and lists timed faults; every other value stays the datasheet value
of :class:`~sim.sensors.params.SensorSuite`. A scenario without the block gives ``None``
(the flight uses the default suite, bit-identical to a flight without a scenario block).
:func:`fault_records` is the JSON form of a suite's switches and faults that the recording
metadata carries (the report shades the fault windows from it).
"""

from __future__ import annotations

from dataclasses import replace
from typing import TYPE_CHECKING, Any

from sim.sensors.params import SENSOR_IDS, SensorFault, SensorSuite

if TYPE_CHECKING:
    from missions.scenarios.schema import SensorSection, WindScenario


def suite_from_section(section: SensorSection, base: SensorSuite | None = None) -> SensorSuite:
    """``base`` (default: the datasheet suite) with the block's switches, GPS mode, faults.

    Parameters
    ----------
    section : SensorSection
        A validated ``sensors`` block.
    base : SensorSuite, optional
        Suite whose noise, rates and latencies are kept.

    Returns
    -------
    SensorSuite
    """
    enabled = tuple(name for name in SENSOR_IDS if getattr(section.enabled, name))
    faults = tuple(
        SensorFault(f.sensor, f.kind, f.start_s, f.end_time_s - f.start_s, f.magnitude)
        for f in section.faults
    )
    return replace(base or SensorSuite(), enabled=enabled, gps_mode=section.gps_mode,
                   faults=faults)  # fmt: skip


def suite_from_scenario(scenario: WindScenario | None) -> SensorSuite | None:
    """The suite of ``scenario``'s ``sensors`` block, or None when it has none."""
    if scenario is None or scenario.sensors is None:
        return None
    return suite_from_section(scenario.sensors)


def fault_records(suite: SensorSuite) -> dict[str, Any]:
    """JSON-ready switches, GPS mode and faults of ``suite`` (times in flight seconds)."""
    return {
        "enabled": list(suite.enabled),
        "gps_mode": suite.gps_mode,
        "faults": [
            {"sensor": f.sensor, "kind": f.kind, "start_s": f.start_s, "end_s": f.end_s,
             "magnitude": f.magnitude}
            for f in suite.faults
        ],
    }  # fmt: skip
