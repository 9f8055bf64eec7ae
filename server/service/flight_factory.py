"""Build a live flight: plan the mission, create the session, open its recording.

Everything airframe-specific goes through the airframe interface (:mod:`sim.airframes`):
the plan (:meth:`~sim.airframes.base.Airframe.plan`), the session, the recording's
columns. An airframe that can re-plan in flight (the annular wing) gets a reference of
the mission plus :func:`land_now_margin_s` of standing on the ground, so that "land now"
issued late in a mission still has steps to fly its full descent; the flight itself ends
at the end of the mission's reference (or of the land-now reference). Plans are cached
(:class:`PlanCache`): the delta wing's planner designs its scheduled feedback at many
points (tens of seconds), so a second flight of the same mission, airframe and wind
forecast starts at once. The recording's metadata is built as by ``twin fly``
(:mod:`server.cli.fly_common`).
"""

from __future__ import annotations

import collections
import json
import threading
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

import sim
from missions.errors import MissionError
from missions.scenarios import load_scenario, scenario_names
from missions.scenarios.schema import WindScenario
from server.realtime.clock import RunClock
from server.realtime.runs import FlightRun
from server.service.errors import BadInputError
from server.service.mission_upload import mission_error
from sim import airframes
from sim.airframes import Airframe, AirframeError, FlightPlan
from sim.annular.simulate import ESTIMATORS as SESSION_ESTIMATORS
from sim.annular.simulate import FlightOptions
from sim.flight import check_allocation
from sim.recording import RecordingWriter, make_metadata
from sim.sensors.scenario import suite_from_scenario
from sim.trajectory.reference import ReferenceTrajectory
from sim.wind.flight_wind import flight_wind

ESTIMATORS: tuple[str, ...] = tuple(SESSION_ESTIMATORS)
"""``truth``: fly on the true state; ``ekf``: sensors + EKF (sim.estimation)."""
FARM_KIND = "farm_inspection"
"""Kind of the fleet missions (:mod:`missions.farm_schema`), flown by the farm runner."""
PLAN_CACHE_SIZE = 8
"""Plans kept by :class:`PlanCache` (the delta wing's turbine inspection is ~0.6 GB)."""


def wind_scenarios() -> list[str]:
    """Names accepted for ``wind_scenario``: ``calm`` and the shipped scenarios
    (``missions/scenarios/*.yaml``). Only names: a request can never name a file."""
    return sorted({"calm", *scenario_names()})


def check_wind_scenario(name: str) -> None:
    """Raise :class:`BadInputError` naming ``wind_scenario`` unless ``name`` is known."""
    if name not in wind_scenarios():
        raise BadInputError(
            f"field 'wind_scenario': value {name!r} is not known "
            f"(known: {', '.join(wind_scenarios())})",
            field="wind_scenario",
        )


@dataclass(frozen=True)
class FlightSpec:
    """What to fly (validated by :func:`build_flight_run`); ``mission`` is any mission
    model (:data:`missions.schema.FlightMission` or a Chapter 5 scenario)."""

    mission: Any
    airframe: str = "white"
    wind_scenario: str = "calm"
    seed: int = 0
    estimator: str = "truth"
    allocation: str = "algorithm1"
    aeroelastic_noise: bool = True
    speed_factor: float | None = 1.0


def land_now_margin_s(mission: Any) -> float:
    """Spare reference time for a land-now from the mission altitude, s (a Chapter 5
    scenario of the delta wing: its highest altitude, at the line's descent rate)."""
    alt = max(
        float(getattr(mission, name, 0.0) or 0.0)
        for name in ("altitude_m", "altitude_start_m", "altitude_end_m")
    )
    return alt / float(getattr(mission, "descent_rate_mps", 1.0)) + 30.0


class PlanCache:
    """Plans by (airframe, mission content, wind scenario, padding), least recently used
    dropped beyond ``size``. Plans are never modified after planning, so one plan serves
    any number of sessions. Thread-safe; a key being planned is planned once (other
    callers wait for it); :meth:`plan_in_background` plans on a daemon thread."""

    def __init__(self, size: int = PLAN_CACHE_SIZE) -> None:
        self.size = size
        self._plans: collections.OrderedDict[tuple[str, ...], FlightPlan] = (
            collections.OrderedDict()
        )
        self._planning: dict[tuple[str, ...], threading.Event] = {}
        self._lock = threading.Lock()

    @staticmethod
    def key(af: Airframe, mission: Any, scenario_name: str, padding_s: float) -> tuple[str, ...]:
        return (af.name, json.dumps(mission.model_dump(mode="json"), sort_keys=True),
                scenario_name, repr(padding_s))  # fmt: skip

    def ready(self, key: tuple[str, ...]) -> bool:
        with self._lock:
            return key in self._plans

    def get(
        self, af: Airframe, mission: Any, scenario_name: str, scenario: WindScenario | None,
        padding_s: float,
    ) -> FlightPlan:  # fmt: skip
        key = self.key(af, mission, scenario_name, padding_s)
        while True:
            with self._lock:
                plan = self._plans.get(key)
                if plan is not None:
                    self._plans.move_to_end(key)
                    return plan
                busy = self._planning.get(key)
                if busy is None:
                    busy = self._planning[key] = threading.Event()
                    break
            busy.wait()  # planned by another thread: then read it (or plan if it failed)
        try:
            plan = af.plan(mission, scenario, padding_s=padding_s)
            with self._lock:
                self._plans[key] = plan
                while len(self._plans) > self.size:
                    self._plans.popitem(last=False)
            return plan
        finally:
            with self._lock:
                self._planning.pop(key, None)
            busy.set()

    def plan_in_background(
        self, af: Airframe, mission: Any, scenario_name: str, scenario: WindScenario | None,
        padding_s: float,
    ) -> None:  # fmt: skip
        """Start planning on a daemon thread (errors are left for the flight's start)."""

        def work() -> None:
            try:
                self.get(af, mission, scenario_name, scenario, padding_s)
            except Exception:
                pass

        threading.Thread(target=work, name=f"twin-plan-{af.name}", daemon=True).start()


PLANS = PlanCache()


def check_spec(spec: FlightSpec) -> Airframe:
    """The spec's airframe; raises :class:`BadInputError` naming the field for anything
    that cannot be flown (unknown names, a mission kind the airframe does not fly)."""
    try:
        af = airframes.get_airframe(spec.airframe)
    except AirframeError as e:
        raise BadInputError(str(e), field="airframe") from None
    try:
        check_allocation(spec.allocation)
    except ValueError as e:
        raise BadInputError(str(e), field="allocation") from None
    if spec.estimator not in ESTIMATORS:
        raise BadInputError(
            f"field 'estimator': value {spec.estimator!r} is not known "
            f"(known: {', '.join(ESTIMATORS)})",
            field="estimator",
        )
    check_wind_scenario(spec.wind_scenario)
    kind = spec.mission.kind
    if kind == FARM_KIND:
        raise BadInputError(
            "field 'mission_id': a farm_inspection mission is flown by a fleet: start it "
            "with POST /api/v1/farms (the console's Start does)",
            field="mission_id",
        )
    if kind not in af.mission_kinds:
        raise BadInputError(
            f"field 'airframe': {spec.airframe!r} cannot fly a mission of kind {kind!r} "
            f"(it flies: {', '.join(af.mission_kinds)})",
            field="airframe",
        )
    return af


def _plan_args(spec: FlightSpec) -> tuple[Airframe, WindScenario | None, float]:
    af = check_spec(spec)
    scenario = None if spec.wind_scenario == "calm" else load_scenario(spec.wind_scenario)
    padding = land_now_margin_s(spec.mission) if af.replans_in_flight else 0.0
    return af, scenario, padding


def plan_for(spec: FlightSpec) -> tuple[Airframe, FlightPlan, WindScenario | None]:
    """Check ``spec`` and plan its mission (cached); returns the airframe, the plan and
    the wind scenario (None for ``calm``)."""
    af, scenario, padding = _plan_args(spec)
    try:
        plan = PLANS.get(af, spec.mission, spec.wind_scenario, scenario, padding)
    except MissionError as e:
        raise mission_error(e) from None
    return af, plan, scenario


def plan_ready(spec: FlightSpec, background: bool = True) -> bool:
    """Whether ``spec``'s plan is ready (checked, cached). An airframe whose planning is
    quick is planned here; a slow one (:attr:`~sim.airframes.base.Airframe.slow_planning`)
    is started on a background thread when ``background`` and reported not ready."""
    af, scenario, padding = _plan_args(spec)
    if not af.slow_planning:
        plan_for(spec)
        return True
    if PLANS.ready(PlanCache.key(af, spec.mission, spec.wind_scenario, padding)):
        return True
    if background:
        PLANS.plan_in_background(af, spec.mission, spec.wind_scenario, scenario, padding)
    return False


def compile_for(spec: FlightSpec) -> ReferenceTrajectory:
    """The mission's reference for ``spec``'s airframe (checks and plans, cached)."""
    return plan_for(spec)[1].reference


def build_flight_run(
    spec: FlightSpec,
    flight_id: str,
    recording_path: Path,
    *,
    wall_s: float,
    flush_period_s: float,
    extra_meta: dict[str, Any] | None = None,
    flush_phase_s: float = 0.0,
) -> FlightRun:
    """Plan, create the session and the streaming recording, and wrap them in a run."""
    af, plan, scenario = plan_for(spec)
    return run_of_plan(
        spec, af, plan, scenario, flight_id, recording_path, wall_s=wall_s,
        flush_period_s=flush_period_s, extra_meta=extra_meta, flush_phase_s=flush_phase_s,
    )  # fmt: skip


def run_of_plan(
    spec: FlightSpec,
    af: Airframe,
    plan: FlightPlan,
    scenario: WindScenario | None,
    flight_id: str,
    recording_path: Path,
    *,
    wall_s: float,
    flush_period_s: float,
    extra_meta: dict[str, Any] | None = None,
    flush_phase_s: float = 0.0,
    mission_name: str | None = None,
) -> FlightRun:
    """The run of an already planned flight (``plan`` for ``af``; e.g. a farm's sortie,
    :mod:`server.service.farm_runs`): the session seeded with ``spec.seed``, the wind of
    ``scenario`` over ``plan.flown``, the recording (``mission_name``: its name, default
    the mission's)."""
    ref = plan.reference
    wind_info: dict[str, Any] = {}
    wind = None
    if scenario is not None:  # "calm" is still air, nothing to generate
        wind, wind_info = flight_wind(
            scenario, plan.flown, plan.altitude_m, af.params, af.physics_rate_hz, spec.seed
        )
    opts = af.flight_options(
        FlightOptions(
            allocation=spec.allocation,
            aeroelastic_noise=spec.aeroelastic_noise,
            wind=wind,
            estimator=spec.estimator,
            # the scenario's sensors block (switches, GPS mode, faults), as `twin fly` does
            sensors=suite_from_scenario(scenario),
        )
    )
    session = af.session(plan, opts, np.random.default_rng(spec.seed))
    meta = make_metadata(
        airframe=af.name,
        n_rotors=af.n_rotors,
        software_version=sim.__version__,
        mission_name=mission_name or spec.mission.name,
        mission_content=spec.mission.model_dump(mode="json"),
        wind_scenario=spec.wind_scenario,
        wind_seed=spec.seed if wind is not None else None,
        seed=spec.seed,
        allocation=spec.allocation,
        physics_rate_hz=af.physics_rate_hz,
        control_rate_hz=ref.rate_hz,
        record_rate_hz=session.record_rate_hz,
        phase_names=dict(ref.phase_names),
        extra={
            "aeroelastic_noise": opts.aeroelastic_noise,
            "estimator": opts.estimator,
            "flight_id": flight_id,
            "source": "twin serve",
            **({"wind": wind_info} if wind_info else {}),
            **({"plan_notes": list(plan.notes)} if plan.notes else {}),
            **(extra_meta or {}),
        },
    )
    writer = RecordingWriter(recording_path, meta, session.column_names)
    clock = RunClock(session.dt_s, wall_s, 0, spec.speed_factor)
    run = FlightRun(
        flight_id, session, writer, len(ref), clock, ref.phase_names,
        flush_period_s=flush_period_s, airframe=af, flush_phase_s=flush_phase_s,
    )  # fmt: skip
    run.notice = "; ".join(plan.notes) or None  # e.g. the delta's line in hover mode
    return run
