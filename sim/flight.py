"""Fly a mission with a named airframe and summarise the flight.

This is the airframe-independent entry point used by ``twin fly``, the benchmarks and the
tests: it resolves the airframe by name, compiles the mission against that airframe's
flight envelope, flies it closed loop with a ``numpy.random.Generator`` seeded from
``seed``, and computes the summary metrics of issue 2 from the recorded columns.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from missions.compile import compile_mission
from missions.errors import MissionError
from missions.scenarios.schema import WindScenario
from missions.schema import (
    CircleMission,
    LineMission,
    ThesisScenario,
    TurbineInspectionMission,
    WaypointsMission,
)
from sim.annular import params as annular_params
from sim.annular.simulate import ALLOCATIONS, FlightOptions, FlightResult, simulate
from sim.delta import params as delta_params
from sim.delta.params import DeltaParams
from sim.estimation.fault_metrics import sensor_fault_metrics
from sim.estimation.metrics import estimation_metrics
from sim.rotations import body_k_axis_W, tilt_angle_rad
from sim.sensors.params import SensorSuite
from sim.sensors.scenario import suite_from_scenario
from sim.trajectory.reference import (
    PHASE_CRUISE,
    PHASE_GROUND,
    PHASE_HOVER,
    PHASE_LANDED,
    PHASE_NAMES,
    ReferenceTrajectory,
)
from sim.wind.flight_wind import flight_wind

Mission = (
    LineMission | CircleMission | TurbineInspectionMission | WaypointsMission | ThesisScenario
)

AirframeParams = annular_params.AnnularParams | DeltaParams

AIRFRAMES: dict[str, Callable[[], AirframeParams]] = {
    **annular_params.AIRFRAMES,
    **delta_params.AIRFRAMES,
}


class AirframeError(ValueError):
    """Unknown airframe name, with a one-line message naming the field and the choices."""


def get_airframe(name: str) -> AirframeParams:
    """The parameter set of airframe ``name`` (``white``, ``blue``, ``delta``)."""
    try:
        return AIRFRAMES[name]()
    except KeyError:
        raise AirframeError(
            f"field 'airframe': value {name!r} is not a known airframe "
            f"(known: {', '.join(sorted(AIRFRAMES))})"
        ) from None


def check_allocation(name: str) -> str:
    if name not in ALLOCATIONS:
        raise ValueError(
            f"field 'allocation': value {name!r} is not known (known: {', '.join(ALLOCATIONS)})"
        )
    return name


CONTROLLERS = {
    "twin": "the twin's default (annular: sim.annular.gust; delta: air-relative line plan)",
    "paper": "annular wing: seed 000's cascade (Gill & D'Andrea) as published",
    "thesis": "delta wing: seed 001's plan and controller (Pasquali) as published",
}
"""``--controller`` names; "paper" is the annular wing's seed, "thesis" the delta wing's."""


def check_controller(name: str, airframe: str) -> str:
    """``name`` if it is a controller of ``airframe``, else ValueError naming the field."""
    own = ("twin", "thesis") if airframe == "delta" else ("twin", "paper")
    if name not in own:
        raise ValueError(
            f"field 'controller': value {name!r} is not a controller of airframe "
            f"{airframe!r} (known: {', '.join(own)})"
        )
    return name


@dataclass
class Flight:
    """One flown mission: inputs, reference, raw result and summary."""

    airframe: AirframeParams
    mission: Mission
    reference: ReferenceTrajectory
    options: FlightOptions
    seed: int
    result: FlightResult
    metrics: dict[str, Any]
    wind_info: dict[str, Any] = field(default_factory=dict)
    # turbine_inspection: the inspection plan on this flight's clock (InspectionPlan)
    inspection: Any = None


@dataclass(frozen=True)
class PreparedMission:
    """An airframe's parameters and a mission compiled for it, see :func:`prepare`."""

    params: AirframeParams
    reference: ReferenceTrajectory | None  # None: compiled per flight (the delta wing)


def prepare(mission: Mission, airframe: str) -> PreparedMission:
    """Resolve ``airframe`` and compile ``mission`` for it once, for the many :func:`fly`
    calls of one (mission, airframe) in a campaign worker; ``fly(..., prepared=...)`` then
    skips both (a pure cache: the flight is bit-identical). Pass it only with the same
    ``mission`` and ``airframe``."""
    params = get_airframe(airframe)
    if isinstance(params, DeltaParams) or isinstance(mission, ThesisScenario):
        return PreparedMission(params, None)
    return PreparedMission(params, compile_mission(mission, params.envelope))


def fly(
    mission: Mission,
    airframe: str,
    *,
    allocation: str = "algorithm1",
    seed: int = 0,
    aeroelastic_noise: bool = True,
    record_rate_hz: float = 100.0,
    wind: WindScenario | None = None,
    estimator: str = "truth",
    sensors: SensorSuite | None = None,
    feedback: bool = True,
    prepared: PreparedMission | None = None,
    wind_observer: bool = True,
    controller: str = "twin",
) -> Flight:
    """Compile ``mission`` for ``airframe`` and fly it; see module docstring.

    ``wind``: a wind scenario (:mod:`missions.scenarios`), generated for this flight from
    ``seed`` (:mod:`sim.wind.flight_wind`); None is still air. ``sensors``: the sensor suite
    of an ``estimator="ekf"`` flight; None takes the scenario's ``sensors`` block
    (:mod:`sim.sensors.scenario`), else the datasheet suite. ``prepared``: the
    :func:`prepare` of this ``mission`` and ``airframe`` (None: done here)."""
    params = get_airframe(airframe) if prepared is None else prepared.params
    check_allocation(allocation)
    check_controller(controller, airframe)
    if isinstance(params, DeltaParams):
        return _fly_delta(
            params, mission, seed, record_rate_hz, wind, allocation, feedback, controller
        )
    if not isinstance(
        mission, LineMission | CircleMission | TurbineInspectionMission | WaypointsMission
    ):
        raise MissionError(
            f"kind '{mission.kind}' is a seed-001 Chapter 5 scenario; fly it with airframe "
            "'delta'",
            field="kind",
            value=mission.kind,
        )
    if prepared is not None and prepared.reference is not None:
        ref = prepared.reference
    else:
        ref = compile_mission(mission, params.envelope)
    wind_input, wind_info = flight_wind(
        wind, ref, mission.altitude_m, params, FlightOptions().physics_rate_hz, seed
    )
    if sensors is None:
        sensors = suite_from_scenario(wind)
    opts = FlightOptions(
        allocation=allocation,
        aeroelastic_noise=aeroelastic_noise,
        record_rate_hz=record_rate_hz,
        wind=wind_input,
        estimator=estimator,
        sensors=sensors,
        wind_observer=wind_observer,
        controller=controller,
    )
    rng = np.random.default_rng(seed)
    result = simulate(params, ref, opts, rng)
    metrics = flight_metrics(result, params.mass_kg, mission)
    metrics.update(sensor_fault_metrics(result.columns, sensors))
    inspection = None
    if isinstance(mission, TurbineInspectionMission):  # clearance, coverage, transit energy
        from missions.turbine_plan import inspection_flight_metrics, plan_mission

        inspection = plan_mission(mission, params.envelope)
        metrics.update(
            inspection_flight_metrics(
                mission, params.envelope, 0.5 * params.wing_diameter_m, result.columns,
                result.crashed,
            )
        )  # fmt: skip
    return Flight(params, mission, ref, opts, seed, result, metrics, wind_info, inspection)


def _fly_delta(
    params: DeltaParams,
    mission: Mission,
    seed: int,
    record_rate_hz: float,
    wind: WindScenario | None,
    allocation: str,
    feedback: bool,
    controller: str = "twin",
) -> Flight:
    """The delta wing (seed 001): flatness feedforward + SVD-PID (:mod:`sim.delta.fly`)."""
    from sim.delta.fly import build_plan, reference_of, scenario_metrics
    from sim.delta.simulate import simulate_plan
    from sim.wind.build import mean_parameters

    plan = build_plan(
        params, mission, feedback, None if wind is None else mean_parameters(wind), controller
    )
    ref = reference_of(plan)
    alt = float(getattr(mission, "altitude_m", getattr(mission, "altitude_start_m", 10.0)))
    wind_input, wind_info = flight_wind(wind, ref, alt, params, 1000.0, seed)
    opts = FlightOptions(
        allocation=allocation, aeroelastic_noise=False, record_rate_hz=record_rate_hz,
        wind=wind_input,
    )  # fmt: skip
    result = simulate_plan(
        params, plan, None if wind_input is None else wind_input.mean,
        None if wind_input is None else wind_input.seq, record_rate_hz,
    )  # fmt: skip
    metrics = flight_metrics(result, params.mass_kg, mission)
    metrics["feedback"] = feedback
    metrics.update(scenario_metrics(plan, result, record_rate_hz))
    if isinstance(mission, TurbineInspectionMission):  # clearance, coverage, transit energy
        from missions.turbine_plan import inspection_flight_metrics
        from sim.delta.turbine import DELTA_CAMERA

        metrics.update(
            inspection_flight_metrics(
                mission, params.envelope, 0.5 * params.span_m, result.columns, result.crashed,
                plan.info["inspection"], DELTA_CAMERA,  # type: ignore[arg-type]
            )
        )  # fmt: skip
    inspection = plan.info.get("inspection")
    return Flight(params, mission, ref, opts, seed, result, metrics, wind_info, inspection)


def _vec(cols: dict[str, np.ndarray], group: str, comps: str = "xyz") -> np.ndarray:
    return np.stack([cols[f"{group}_{c}"] for c in comps], axis=1)


def flight_metrics(result: FlightResult, mass_kg: float, mission: Mission) -> dict[str, Any]:
    """Summary of a flight (units in the key names).

    Position errors are taken over the airborne part of the mission (every phase but
    ground idle and landed). ``specific_power_hover_W_per_kg`` is the mean electrical
    power over the hover phases (their first second, where the vehicle settles, left out)
    divided by the mass, comparable with Table 1's 116 W/kg.
    """
    c = result.columns
    t = c["t_s"]
    phase = c["phase"].astype(int)
    airborne = (phase != PHASE_GROUND) & (phase != PHASE_LANDED)
    p = _vec(c, "p_W_m")
    p_ref = _vec(c, "p_ref_W_m")
    v = _vec(c, "v_W_mps")
    q = _vec(c, "q_WB", "wxyz")
    err = np.linalg.norm(p - p_ref, axis=1)
    speed = np.linalg.norm(v, axis=1)
    tilt_deg = np.degrees(tilt_angle_rad(q))
    dt = float(np.median(np.diff(t))) if len(t) > 1 else 0.0
    power = c["power_W"]
    hover = phase == PHASE_HOVER
    steady_hover = hover.copy()
    # drop the first second of every hover stretch
    starts = np.flatnonzero(np.diff(np.concatenate([[0], hover.astype(int)])) == 1)
    n_skip = round(1.0 / dt) if dt > 0 else 0
    for s in starts:
        steady_hover[s : s + n_skip] = False
    m: dict[str, Any] = {
        "crashed": bool(result.crashed),
        "crash_reason": result.crash_reason,
        "flight_time_s": float(result.sim_time_s),
        "rms_position_error_m": float(np.sqrt(np.mean(err[airborne] ** 2)))
        if airborne.any()
        else math.nan,
        "max_position_error_m": float(err[airborne].max()) if airborne.any() else math.nan,
        "max_speed_mps": float(speed.max()),
        "max_tilt_deg": float(tilt_deg[airborne].max()) if airborne.any() else 0.0,
        "specific_power_hover_W_per_kg": float(power[steady_hover].mean() / mass_kg)
        if steady_hover.any()
        else math.nan,
        "energy_Wh": float(np.sum(power) * dt / 3600.0),
        "max_rotor_radps": float(max(c[k].max() for k in c if k.startswith("rotor_radps_"))),
        "motor_saturation_fraction": float(np.mean(c["motor_saturated"][airborne] > 0))
        if airborne.any()
        else 0.0,
        "max_impact_speed_mps": float(result.max_impact_speed_mps),
        "real_time_factor": float(result.sim_time_s / result.wall_time_s)
        if result.wall_time_s > 0
        else math.inf,
    }
    cruise = phase == PHASE_CRUISE
    if isinstance(mission, CircleMission) and cruise.any():
        center = np.array([*mission.center_W_m])
        radius = np.linalg.norm(p[cruise, :2] - center, axis=1)
        k_W = body_k_axis_W(q[cruise])
        v_hat = v[cruise] / np.maximum(speed[cruise], 1e-9)[:, None]
        ang = np.degrees(np.arccos(np.clip(np.sum(k_W * v_hat, axis=1), -1.0, 1.0)))
        # angle of k to the tangent in the horizontal plane (Figure 22's top view)
        k_h = k_W[:, :2] / np.maximum(np.linalg.norm(k_W[:, :2], axis=1), 1e-9)[:, None]
        v_h = v_hat[:, :2] / np.maximum(np.linalg.norm(v_hat[:, :2], axis=1), 1e-9)[:, None]
        ang_h = np.degrees(np.arccos(np.clip(np.sum(k_h * v_h, axis=1), -1.0, 1.0)))
        m.update(
            {
                "circle_speed_mean_mps": float(speed[cruise].mean()),
                "circle_speed_min_mps": float(speed[cruise].min()),
                "circle_speed_max_mps": float(speed[cruise].max()),
                "circle_radius_mean_m": float(radius.mean()),
                "k_axis_to_tangent_deg": float(ang.mean()),
                "k_axis_to_tangent_top_view_deg": float(ang_h.mean()),
            }
        )
    if cruise.any():
        m["cruise_speed_mean_mps"] = float(speed[cruise].mean())
    m.update(estimation_metrics(c))
    return m


def phase_names() -> dict[int, str]:
    return dict(PHASE_NAMES)
