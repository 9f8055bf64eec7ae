"""Build a live flight: compile the mission, create the session, open its recording.

The session's reference is the mission's plus :func:`land_now_margin_s` of standing on the
ground, so that "land now" issued late in a mission still has steps to fly its full
descent; the flight itself ends at the end of the mission's reference (or of the land-now
reference). The recording's metadata is built as by ``twin fly``
(:func:`server.cli.fly_annular.write_flight_recording`).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

import sim
from missions.compile import compile_mission
from missions.errors import MissionError
from missions.scenarios import load_scenario, scenario_names
from missions.schema import FlightMission
from server.realtime.clock import RunClock
from server.realtime.runs import FlightRun
from server.service.errors import BadInputError
from server.service.mission_upload import mission_error
from sim.annular.params import AnnularParams
from sim.annular.simulate import ESTIMATORS as SESSION_ESTIMATORS
from sim.annular.simulate import AnnularSession, FlightOptions, WindInput
from sim.flight import AirframeError, check_allocation, get_airframe
from sim.recording import RecordingWriter, make_metadata
from sim.sensors.scenario import suite_from_scenario
from sim.trajectory.reference import ReferenceTrajectory
from sim.wind.flight_wind import flight_wind

ESTIMATORS: tuple[str, ...] = tuple(SESSION_ESTIMATORS)
"""``truth``: fly on the true state; ``ekf``: sensors + EKF (sim.estimation)."""


def wind_scenarios() -> list[str]:
    """Names accepted for ``wind_scenario``: ``calm`` and the shipped scenarios
    (``missions/scenarios/*.yaml``). Only names: a request can never name a file."""
    return sorted({"calm", *scenario_names()})


@dataclass(frozen=True)
class FlightSpec:
    """What to fly (validated by :func:`build_flight_run`)."""

    mission: FlightMission
    airframe: str = "white"
    wind_scenario: str = "calm"
    seed: int = 0
    estimator: str = "truth"
    allocation: str = "algorithm1"
    aeroelastic_noise: bool = True
    speed_factor: float | None = 1.0


def land_now_margin_s(mission: FlightMission) -> float:
    """Spare reference time for a land-now from the mission altitude, s."""
    return mission.altitude_m / mission.descent_rate_mps + 30.0


def _padded(ref: ReferenceTrajectory, extra_s: float) -> ReferenceTrajectory:
    n_extra = round(extra_s * ref.rate_hz)
    idx = np.concatenate([np.arange(len(ref)), np.full(n_extra, len(ref) - 1)])
    zero = np.zeros((n_extra, 3))

    def rest(a: np.ndarray) -> np.ndarray:  # derivatives are zero while standing
        return np.concatenate([a, zero])

    return ReferenceTrajectory(
        np.arange(len(idx)) / ref.rate_hz,
        ref.p_W_m[idx],
        rest(ref.v_W_mps),
        rest(ref.a_W_mps2),
        rest(ref.j_W_mps3),
        rest(ref.snap_W_mps4),
        ref.psi_rad[idx],
        ref.phase[idx],
        ref.rate_hz,
    )


def check_spec(spec: FlightSpec) -> None:
    """Raise :class:`BadInputError` naming the field for anything that cannot be flown."""
    try:
        get_airframe(spec.airframe)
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
    if spec.wind_scenario not in wind_scenarios():
        raise BadInputError(
            f"field 'wind_scenario': value {spec.wind_scenario!r} is not known "
            f"(known: {', '.join(wind_scenarios())})",
            field="wind_scenario",
        )
    params = get_airframe(spec.airframe)
    if not isinstance(params, AnnularParams):
        raise BadInputError(
            f"field 'airframe': value {spec.airframe!r} cannot be flown in real time yet "
            "(the server steps the annular-wing session only)",
            field="airframe",
        )


def compile_for(spec: FlightSpec) -> ReferenceTrajectory:
    check_spec(spec)
    try:
        return compile_mission(spec.mission, get_airframe(spec.airframe).envelope)
    except MissionError as e:
        raise mission_error(e) from None


def build_flight_run(
    spec: FlightSpec,
    flight_id: str,
    recording_path: Path,
    *,
    wall_s: float,
    flush_period_s: float,
    extra_meta: dict[str, Any] | None = None,
) -> FlightRun:
    """Compile, create the session and the streaming recording, and wrap them in a run."""
    ref = compile_for(spec)
    params = get_airframe(spec.airframe)
    assert isinstance(params, AnnularParams)  # check_spec
    padded = _padded(ref, land_now_margin_s(spec.mission))
    physics_rate_hz = FlightOptions().physics_rate_hz
    wind_info: dict[str, Any] = {}
    wind: WindInput | None = None
    scenario = None
    if spec.wind_scenario != "calm":  # "calm" is still air, nothing to generate
        scenario = load_scenario(spec.wind_scenario)
        wind, wind_info = flight_wind(
            scenario, padded, spec.mission.altitude_m, params, physics_rate_hz, spec.seed
        )
    opts = FlightOptions(
        allocation=spec.allocation,
        aeroelastic_noise=spec.aeroelastic_noise,
        wind=wind,
        estimator=spec.estimator,
        # the scenario's sensors block (switches, GPS mode, faults), as `twin fly` applies it
        sensors=suite_from_scenario(scenario),
    )
    session = AnnularSession(params, padded, opts, np.random.default_rng(spec.seed))
    meta = make_metadata(
        airframe=params.airframe_id,
        n_rotors=params.n_rotors,
        software_version=sim.__version__,
        mission_name=spec.mission.name,
        mission_content=spec.mission.model_dump(mode="json"),
        wind_scenario=spec.wind_scenario,
        wind_seed=spec.seed if wind is not None else None,
        seed=spec.seed,
        allocation=spec.allocation,
        physics_rate_hz=opts.physics_rate_hz,
        control_rate_hz=ref.rate_hz,
        record_rate_hz=opts.record_rate_hz,
        phase_names=dict(ref.phase_names),
        extra={
            "aeroelastic_noise": spec.aeroelastic_noise,
            "estimator": spec.estimator,
            "flight_id": flight_id,
            "source": "twin serve",
            **({"wind": wind_info} if wind_info else {}),
            **(extra_meta or {}),
        },
    )
    writer = RecordingWriter(recording_path, meta, session.column_names)
    clock = RunClock(session.dt_s, wall_s, 0, spec.speed_factor)
    return FlightRun(
        flight_id, session, writer, len(ref), clock, ref.phase_names, flush_period_s=flush_period_s
    )
