"""Fly a mission with a named airframe and summarise the flight.

This is the airframe-independent entry point used by ``twin fly``, the benchmarks and the
tests: it resolves the airframe by name (:mod:`sim.airframes`), plans the mission with it
(:meth:`~sim.airframes.base.Airframe.plan`), flies it closed loop in the airframe's session
with a ``numpy.random.Generator`` seeded from ``seed``, and computes the summary metrics of
issue 2 from the recorded columns plus the airframe's own
(:meth:`~sim.airframes.base.Airframe.flight_metrics`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from missions.scenarios.schema import WindScenario
from missions.schema import (
    CircleMission,
    LineMission,
    ThesisScenario,
    TurbineInspectionMission,
    WaypointsMission,
)
from sim import airframes
from sim.airframes import FlightPlan
from sim.airframes.registry import AirframeError
from sim.annular.params import AnnularParams
from sim.annular.simulate import ALLOCATIONS, FlightOptions, FlightResult
from sim.delta.params import DeltaParams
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

Mission = LineMission | CircleMission | TurbineInspectionMission | WaypointsMission | ThesisScenario

AirframeParams = AnnularParams | DeltaParams
"""Parameter classes of the registered airframes (type hints of the command modules)."""

__all__ = ["AirframeError"]


def _params_factory(name: str) -> Callable[[], Any]:
    return lambda: airframes.get_airframe(name).params


AIRFRAMES: dict[str, Callable[[], Any]] = {
    name: _params_factory(name) for name in airframes.airframe_names()
}
"""Name -> parameter factory of every registered airframe (:mod:`sim.airframes.registry`)."""


def get_airframe(name: str) -> Any:
    """The parameter set of airframe ``name`` (``white``, ``blue``, ``delta``); the
    interface itself is :func:`sim.airframes.get_airframe`."""
    return airframes.get_airframe(name).params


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
    own = airframes.get_airframe(airframe).controllers
    if name not in own:
        raise ValueError(
            f"field 'controller': value {name!r} is not a controller of airframe "
            f"{airframe!r} (known: {', '.join(own)})"
        )
    return name


@dataclass
class Flight:
    """One flown mission: inputs, reference, raw result and summary."""

    airframe: Any  # the airframe's parameters
    mission: Mission
    reference: ReferenceTrajectory
    options: FlightOptions
    seed: int
    result: FlightResult
    metrics: dict[str, Any]
    wind_info: dict[str, Any] = field(default_factory=dict)
    # turbine_inspection: the inspection plan on this flight's clock (InspectionPlan)
    inspection: Any = None
    # the planner's decisions the user should know (FlightPlan.notes)
    notes: tuple[str, ...] = ()


@dataclass(frozen=True)
class PreparedMission:
    """An airframe's parameters and a mission planned for it, see :func:`prepare`."""

    params: Any
    plan: FlightPlan | None  # None: planned per flight
    name: str = ""
    wind: WindScenario | None = None  # the forecast the plan was made with
    controller: str = "twin"  # the controller the plan was made for


def prepare(
    mission: Mission, airframe: str, wind: WindScenario | None = None, controller: str = "twin"
) -> PreparedMission:
    """Resolve ``airframe`` and plan ``mission`` for it once, for the many :func:`fly`
    calls of one (mission, airframe, wind, controller) in a campaign worker;
    ``fly(..., prepared=...)`` then skips both (a pure cache: the flight is bit-identical).
    A plan that depends on the wind forecast (the delta wing's) is used only by flights in
    the same ``wind``, and a plan is used only by flights of the controller it was made for."""
    af = airframes.get_airframe(airframe)
    plan = (
        af.plan(mission, wind, controller=controller) if mission.kind in af.mission_kinds else None
    )
    return PreparedMission(af.params, plan, airframe, wind, controller)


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
    timer: Callable[[], float] | None = None,
) -> Flight:
    """Plan ``mission`` for ``airframe`` and fly it; see module docstring.

    ``wind``: a wind scenario (:mod:`missions.scenarios`), generated for this flight from
    ``seed`` (:mod:`sim.wind.flight_wind`); None is still air; the airframe's planner sees
    it as a forecast. ``sensors``: the sensor suite of an ``estimator="ekf"`` flight; None
    takes the scenario's ``sensors`` block (:mod:`sim.sensors.scenario`), else the datasheet
    suite. ``feedback=False`` flies the delta wing's feedforward alone. ``prepared``: the
    :func:`prepare` of this ``mission`` and ``airframe`` (None: done here). ``timer``: a
    clock of the caller's (``time.perf_counter``) the stepping is timed with, for the
    ``real_time_factor`` metric (None: not timed, the metric is None)."""
    af = airframes.get_airframe(airframe)
    check_allocation(allocation)
    check_controller(controller, airframe)
    if (
        prepared is not None
        and prepared.plan is not None
        and feedback
        and prepared.controller == controller
        and prepared.wind == wind  # the annular wing's turbine transits see the forecast
    ):
        plan = prepared.plan
    else:
        plan = af.plan(mission, wind, feedback=feedback, controller=controller)
    wind_input, wind_info = flight_wind(
        wind, plan.reference, plan.altitude_m, af.params, af.physics_rate_hz, seed
    )
    if sensors is None:
        sensors = suite_from_scenario(wind)
    opts = af.flight_options(
        FlightOptions(
            allocation=allocation,
            aeroelastic_noise=aeroelastic_noise,
            record_rate_hz=record_rate_hz,
            wind=wind_input,
            estimator=estimator,
            sensors=sensors,
            wind_observer=wind_observer,
            controller=controller,
            timer=timer,
        )
    )
    rng = np.random.default_rng(seed)
    session = af.session(plan, opts, rng)
    session.run_to_end()
    result = session.result()
    metrics = flight_metrics(result, af.params.mass_kg, mission)
    metrics.update(af.flight_metrics(plan, mission, result, opts))
    return Flight(
        af.params, mission, plan.reference, opts, seed, result, metrics, wind_info,
        plan.inspection, plan.notes,
    )  # fmt: skip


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
        else None,  # not timed (FlightOptions.timer)
    }
    m["ended_on_ground"] = ended_on_ground(result)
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


LANDED_HEIGHT_TOLERANCE_M = 0.1
"""A flight whose reference ends landed is on the ground if its last recorded height is
within this of the reference's (the rest height on the ground), m."""


def ended_on_ground(result: FlightResult) -> bool | None:
    """Whether a flight whose reference ends on the ground (``landed``: a line, a circle, a
    turbine inspection) is on the ground at its last recorded row: not crashed and within
    :data:`LANDED_HEIGHT_TOLERANCE_M` of the reference's height. A gust-aware landing that
    waited too long (the white's, docs/controller.md) is still in the air when the
    recording ends: not a crash, but not a finished mission either. (Its speed is not
    asked: in 7-9 m/s of wind a ring standing on its tail is pushed along the ground at
    0.3-1 m/s, `moderate` seeds 6, 37, 142, 153.) None for a reference that ends in the air
    (the thesis's hover scenarios)."""
    c = result.columns
    if len(c["t_s"]) == 0 or int(c["phase"][-1]) != PHASE_LANDED:
        return None
    if result.crashed:
        return False
    dz = abs(float(c["p_W_m_z"][-1]) - float(c["p_ref_W_m_z"][-1]))
    return dz <= LANDED_HEIGHT_TOLERANCE_M


def phase_names() -> dict[int, str]:
    return dict(PHASE_NAMES)
