"""Pydantic request and response models of the REST API (units in the field names)."""

from __future__ import annotations

from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field


class _In(BaseModel):
    model_config = ConfigDict(extra="forbid")


class Problem(BaseModel):
    """Error body: ``detail`` is one line; ``field`` names the offending input."""

    detail: str
    field: str | None = None
    reason: str | None = None
    errors: list[dict[str, Any]] | None = None


class Health(BaseModel):
    status: Literal["ok", "degraded"]
    ready: bool
    version: str
    schema_version: int
    uptime_s: float
    loop_running: bool
    active_flights: int
    default_mission_id: str | None
    default_airframe: str
    estimators: list[str]
    wind_scenarios: list[str]
    interrupted_flights_at_start: int


class MissionRecord(BaseModel):
    id: str
    name: str
    kind: str
    content: dict[str, Any] = Field(description="The mission document (see missions/schema.py).")
    duration_s: float | None
    created_unix_s: float


class FlightStart(_In):
    """Start a live flight of a stored mission (defaults: the server's default mission and
    airframe, calm air, seed 0, true-state feedback, Algorithm 1, real time)."""

    mission_id: str | None = Field(default=None, max_length=64)
    airframe: str | None = Field(default=None, max_length=64, description="white | blue | delta")
    wind_scenario: str = Field(default="calm", max_length=64)
    seed: int = Field(default=0, ge=0, le=2**63 - 1)
    estimator: str = Field(default="truth", max_length=64)
    allocation: str = Field(default="algorithm1", max_length=64, description="algorithm1 | hover")
    aeroelastic_noise: bool = True
    speed_factor: float = Field(default=1.0, ge=0.1, le=10.0, description="Sim s per wall s.")


class SpeedRequest(_In):
    speed_factor: float | None = Field(
        ..., ge=0.1, le=10.0, description="0.1 to 10; null: as fast as possible (replays only)."
    )


class ReplayStart(_In):
    recording_id: str = Field(..., max_length=64)
    speed_factor: float | None = Field(
        default=1.0, ge=0.1, le=10.0, description="null: as fast as possible."
    )


class FlightStatus(BaseModel):
    id: str
    kind: Literal["flight", "replay"]
    state: str = Field(
        description="planning | scheduled (a farm's sortie before take-off) | flying | "
        "paused | landing | landed | crashed | aborted | interrupted | replaying | replayed"
    )
    mission_id: str | None
    mission_name: str
    airframe: str
    wind_scenario: str
    seed: int
    estimator: str
    allocation: str
    recording_id: str | None
    replay_of: str | None
    t_s: float
    duration_s: float
    speed_factor: float | None
    crashed: bool
    crash_reason: str
    created_unix_s: float
    ended_unix_s: float | None
    notice: str | None = Field(
        default=None,
        description="What an accepted command does later, e.g. 'landing after the "
        "back-transition, at t = 23.4 s' (a land asked while the delta is wing-borne)",
    )


class EstimatorHealth(BaseModel):
    """Health of the EKF over the last ``nees_window_s`` (server/service/estimator_health.py)."""

    status: Literal["ok", "inconsistent", "gps_lost"]
    warnings: list[str]
    est_error_m: float | None = Field(description="|true - estimated position|, m")
    est_p_std_m: list[float | None] | None = Field(description="1-sigma position, m (x, y, z)")
    nees_nav: float | None = Field(description="9-state navigation NEES of the latest row")
    nees_dof: int
    nees_bounds: list[float] = Field(description="two-sided 95 % chi-square bounds of one NEES")
    nees_window_s: float
    nees_in_bounds_fraction: float | None
    nees_above_fraction: float | None = Field(description="fraction above the upper bound")
    nees_mean: float | None
    gps: Literal["ok", "lost"] | None
    gps_fix_age_s: float | None = Field(description="age of the newest GPS fix's epoch, s")


class Telemetry(BaseModel):
    """Latest state of a flight or replay (world frame W: ENU, z up; SI units)."""

    flight_id: str
    state: str
    t_s: float | None
    p_W_m: list[float | None] | None = None
    v_W_mps: list[float | None] | None = None
    q_WB_wxyz: list[float | None] | None = None
    w_B_radps: list[float | None] | None = None
    rotor_radps: list[float | None] | None = None
    motor_V: list[float | None] | None = None
    p_ref_W_m: list[float | None] | None = None
    v_ref_W_mps: list[float | None] | None = None
    wind_W_mps: list[float | None] | None = None
    airspeed_mps: float | None = None
    alpha_rad: float | None = None
    power_W: float | None = None
    phase_code: int | None = None
    phase: str | None = None
    contact: bool | None = None
    elevon_rad: list[float | None] | None = Field(
        default=None, description="Elevon deflections (left, right), rad; airframes with elevons"
    )
    regime: str | None = Field(
        default=None,
        description="hover | transition to wing-borne | wing-borne | transition to hover",
    )
    estimator: EstimatorHealth | None = Field(
        default=None, description="EKF health; null when the flight flies on the true state"
    )


class DiagnosisInfo(BaseModel):
    """A diagnosis of a recording (``<data dir>/diagnoses/<id>/``, twin diagnose's outputs)."""

    id: str
    recording_id: str | None
    state: Literal["running", "done", "failed", "interrupted"]
    created_unix_s: float
    ended_unix_s: float | None
    summary: str | None = Field(description="one-line result of the diagnosis")
    findings: list[str | None] = Field(description="effects named, strongest first")
    unexplained: int = Field(description="residual axes the catalogue cannot explain")
    report_available: bool
    error: str | None


class RecordingInfo(BaseModel):
    id: str
    flight_id: str | None
    airframe: str
    mission_name: str
    complete: bool
    recording: bool = Field(description="Still being written by a running flight.")
    size_bytes: int
    created_unix_s: float


class RecordingMetadata(RecordingInfo):
    metadata: dict[str, Any] | None
    columns: list[str]


class SimStatus(BaseModel):
    loop_running: bool
    tick_period_s: float
    active_runs: list[str]
    paused_runs: list[str]
    ticks: int
    steps: int
    skipped_steps: int
    late_ticks: int
    lag_samples: int
    lag_p50_ms: float | None
    lag_p99_ms: float | None
    lag_max_ms: float | None
    wake_lag_p99_ms: float | None
    max_tick_work_ms: float
    runs: dict[str, dict[str, float]] = Field(
        default_factory=dict,
        description="Per run id: steps, skipped_steps, lag_max_ms (since the last reset).",
    )
    gc_collections: list[int] = Field(
        default_factory=lambda: [0, 0, 0],
        description="Garbage collections per generation (0, 1, 2) since the server started.",
    )
    gc_max_pause_ms: list[float] = Field(
        default_factory=lambda: [0.0, 0.0, 0.0],
        description="Longest collection pause per generation, ms (every thread stops in it).",
    )
    gc_frozen_objects: int = Field(
        default=0, description="Objects in the collector's permanent generation (never scanned)."
    )
    gc_recent_full: list[dict[str, float]] = Field(
        default_factory=list,
        description="The last full collections: unix_s (its end), pause_ms, collected.",
    )


class CampaignSubmit(_In):
    mission_id: str | None = Field(default=None, max_length=64)
    airframe: str | None = Field(default=None, max_length=64)
    n_runs: int = Field(default=10, ge=1, le=100_000)
    seed0: int = Field(default=0, ge=0, le=2**62)
    allocation: str = Field(default="algorithm1", max_length=64)
    aeroelastic_noise: bool = True
    wind_scenario: str = Field(default="calm", max_length=64, description="A scenario name.")


class CampaignProgress(BaseModel):
    id: str
    state: str
    mission_id: str | None
    airframe: str | None
    wind_scenario: str
    n_runs: int
    runs_done: int
    progress_fraction: float
    created_unix_s: float


class CampaignResults(CampaignProgress):
    summary: dict[str, Any]
    runs: list[dict[str, Any]]


class FarmStart(_In):
    """Fly a stored ``farm_inspection`` mission live with a fleet (``mission_id``), or one
    of the shipped farm examples (``example``: ``farm_inspection.json``, the default, or
    ``farm_inspection_fast.json``); one vehicle per live flight."""

    mission_id: str | None = Field(default=None, max_length=64)
    example: str | None = Field(
        default=None, max_length=200, description="farm_inspection.json | farm_inspection_fast.json"
    )
    airframe: str = Field(default="white", max_length=64, description="white | blue")
    wind_scenario: str = Field(default="calm", max_length=64)
    seed: int = Field(default=0, ge=0, le=2**62)
    speed_factor: float = Field(default=1.0, ge=0.1, le=10.0, description="Sim s per wall s.")


class FarmVehicle(BaseModel):
    name: str
    sortie: int = Field(description="Sortie flying or next, 1-based (n_sorties when done)")
    n_sorties: int
    sorties_flown: int
    state: str = Field(
        description="waiting | flying | paused | landing | battery swap | done | crashed | aborted"
    )
    flight_id: str | None = Field(description="Its flight now (flying or scheduled)")
    flight_ids: list[str] = Field(description="Every sortie's flight (= recording) id so far")


class FarmStatus(BaseModel):
    id: str
    state: Literal["planning", "flying", "paused", "reporting", "done", "aborted", "failed"]
    mission_id: str
    mission_name: str
    airframe: str
    wind_scenario: str
    seed: int
    speed_factor: float | None
    n_vehicles: int
    n_turbines: int
    fleet_t_s: float = Field(description="Time on the fleet clock of the plan, s")
    planned_farm_time_s: float | None
    single_vehicle_time_s: float | None = Field(
        description="The planner's estimate for one vehicle doing every package, s"
    )
    plan_wall_s: float | None
    fly_wall_s: float | None = Field(description="Wall time from the first take-off to the end")
    vehicles: list[FarmVehicle]
    error: dict[str, Any] | None = Field(description="Why a farm failed: {detail, field}")
    report: dict[str, Any] | None = Field(
        description="The fleet report once every vehicle is done (the keys of `twin farm "
        "--json`, built from the live recordings)"
    )
    created_unix_s: float
    ended_unix_s: float | None
