"""Fly a planned farm offline: every sortie of every vehicle, closed loop, one after another.

Each sortie is its own flight (its own session and recording: ``run_segment`` latches the
touchdown, so one reference cannot hold two landings) flown as :func:`sim.flight.fly`
flies a mission, but on the sortie's already planned and proved reference (the farm
planner's :class:`~sim.turbine.farm_planner.SortiePlan`): the airframe's session with a
``numpy.random.Generator`` seeded per sortie, the wind of :func:`sim.wind.flight_wind.flight_wind`.
What the fleet report needs is kept (:class:`~sim.turbine.fleet_report.SortieFlown`); the
recording columns are dropped after each sortie unless ``keep_columns``.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from missions.scenarios.schema import WindScenario
from sim import airframes
from sim.airframes import FlightPlan
from sim.annular.simulate import FlightOptions
from sim.sensors.scenario import suite_from_scenario
from sim.turbine.camera import CameraModel
from sim.turbine.farm_planner import FarmPlan, SortiePlan
from sim.turbine.fleet_report import SortieFlown, sortie_flown
from sim.wind.flight_wind import flight_wind


def sortie_seed(seed: int, vehicle: int, sortie: int) -> int:
    """Seed of one sortie's noise and wind: distinct per vehicle and sortie."""
    return seed + 1000 * vehicle + sortie


def sortie_flight_plan(sortie: SortiePlan) -> FlightPlan:
    """The airframe-interface plan of one planned sortie: its proved reference flown as
    is (no padding), the inspection plan for the metrics, feedback on."""
    ref = sortie.plan.reference
    return FlightPlan(ref, ref, float(sortie.plan.settings.altitude_m), sortie.plan, True, ref)


def fly_sortie(
    sortie: SortiePlan,
    airframe: str,
    *,
    seed: int = 0,
    wind: WindScenario | None = None,
    record_rate_hz: float = 100.0,
) -> tuple[dict[str, np.ndarray], bool, str]:
    """Fly one planned sortie; its recorded columns, whether it crashed and why."""
    af = airframes.get_airframe(airframe)
    plan = sortie_flight_plan(sortie)
    wind_input, _ = flight_wind(
        wind, plan.reference, plan.altitude_m, af.params, af.physics_rate_hz, seed
    )
    opts = af.flight_options(
        FlightOptions(
            record_rate_hz=record_rate_hz, wind=wind_input, sensors=suite_from_scenario(wind)
        )
    )
    session = af.session(plan, opts, np.random.default_rng(seed))
    session.run_to_end()
    res = session.result()
    return res.columns, bool(res.crashed), str(res.crash_reason)


def fly_farm(
    farm_plan: FarmPlan,
    airframe: str,
    *,
    seed: int = 0,
    wind: WindScenario | None = None,
    camera: CameraModel | None = None,
    progress: Callable[[str], Any] | None = None,
) -> list[list[SortieFlown]]:
    """Fly every sortie of every vehicle; per vehicle, what each sortie flew.

    ``camera``: the inspection camera (None: the annular wing's,
    :class:`~sim.turbine.camera.CameraModel`); clearances are to the airframe's bounding
    sphere (``half_span_m``)."""
    af = airframes.get_airframe(airframe)
    cam = camera or CameraModel()
    out: list[list[SortieFlown]] = []
    for vi, v in enumerate(farm_plan.vehicles):
        flown = []
        for s in v.sorties:
            if progress is not None:
                progress(f"{v.name} sortie {s.index + 1}/{len(v.sorties)}")
            cols, crashed, why = fly_sortie(
                s, airframe, seed=sortie_seed(seed, vi, s.index), wind=wind
            )
            flown.append(sortie_flown(s, cols, crashed, why, af.half_span_m, cam))
        out.append(flown)
    return out
