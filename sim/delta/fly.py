"""Delta-wing entry point used by :func:`sim.flight.fly`: plan, fly, scenario metrics.

Missions (``line``) use :mod:`sim.delta.mission` (thrust-supported branch) or, from
``WINGBORNE_MIN_MPS`` up, :mod:`sim.delta.wingborne` (transition to the cruise branch);
the Chapter 5 scenarios (``hover_climb``, ``hover_roll``, ``level_speed_change``) use
:mod:`sim.delta.plan`.
``feedback=False`` flies the feedforward alone (thesis Ch. 4 / Figs. 5.3-5.16).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from pydantic import BaseModel

from missions.errors import MissionError
from missions.schema import (
    HoverClimbMission,
    HoverRollMission,
    LevelSpeedChangeMission,
    LineMission,
    TurbineInspectionMission,
)
from sim.annular.simulate import FlightResult
from sim.delta.attitude import vertical_euler
from sim.delta.mission import (
    HOVER_PITCH_CROSSOVER_SCALE,
    mission_plan,
    mission_reference,
    twin_feedback,
    wingborne_plan,
)
from sim.delta.model import mrp_dcm
from sim.delta.mrp import mrp_from_q_WB
from sim.delta.params import DeltaParams
from sim.delta.plan import CONTROL_RATE_HZ, DeltaPlan, hover_plan, level_plan
from sim.delta.simulate import simulate_plan
from sim.delta.wingborne import WINGBORNE_MIN_MPS, wingborne_reference
from sim.trajectory.reference import ReferenceTrajectory
from sim.wind.kernel import MEAN_SPEED, calm_mean

AnyMission = BaseModel
"""Any validated mission model (the union grows with new kinds); unsupported kinds are refused."""

FF_RESIDUAL_LIMIT = 1e-6
"""A feedforward whose input solve leaves more than this (scaled) is not flyable."""


def build_plan(
    p: DeltaParams,
    mission: AnyMission,
    feedback: bool = True,
    wind_mean: np.ndarray | None = None,
    controller: str = "thesis",
    gust_mps: float = 0.0,
) -> DeltaPlan:
    """The plan of a mission or Chapter 5 scenario (raises MissionError if not flyable).

    ``wind_mean``: the scenario's mean wind (layout ``MEAN_*`` of :mod:`sim.wind.kernel`),
    known before the flight like a forecast. The turbine inspection plans air-relative
    (:mod:`sim.delta.turbine`), and so does the wing-borne line in wind with the twin's
    controller (:mod:`sim.delta.line_wind`: the cruise on the ground line with a crab into
    the wind; "thesis" and calm air keep the ground-referenced line of
    :mod:`sim.delta.wingborne`); the other plans ignore it (hover plans are weathervaned by
    :func:`sim.delta.simulate.simulate_plan`).

    ``controller``: "thesis" (the default here, so the plant-effect proofs of
    :mod:`sim.effects.delta` keep their plans) flies the Chapter 5 scenarios with the
    thesis's hover design; "twin" (the default of :func:`sim.flight.fly`) flies them as
    the missions' hovers are flown: the pitch PID re-tuned for half its crossover
    (:data:`sim.delta.mission.HOVER_PITCH_CROSSOVER_SCALE`; the thesis's design has about
    1 dB of rate-limited pitch gain margin, docs/delta-model.md "Wind, part 2") and the hover
    flatness in the forecast mean wind.

    ``gust_mps``: the forecast gust increment (m/s, :func:`sim.wind.forecast.
    gust_forecast_mps`). With the twin's controller a wing-borne line whose cruise is not
    that far above the stall fold is flown in hover mode (:mod:`sim.delta.line_hover`),
    with or without a mean wind (turbulence alone, e.g. ``light``, is a gust forecast).

    The twin's controller also changes the feedback of every plan with feedback
    (:func:`sim.delta.mission.twin_feedback`: the thrust channel's crossover and the
    propeller floor); "thesis" flies the design's."""
    plan = _plan_of(p, mission, feedback, wind_mean, controller, gust_mps)
    if controller != "thesis" and feedback:
        return twin_feedback(plan)
    return plan


def _plan_of(
    p: DeltaParams,
    mission: AnyMission,
    feedback: bool,
    wind_mean: np.ndarray | None,
    controller: str,
    gust_mps: float,
) -> DeltaPlan:
    """:func:`build_plan` before the twin's feedback changes."""
    twin = controller != "thesis"
    hover_kw: dict[str, Any] = {}
    if twin:
        hover_kw = {"pitch_crossover_scale": HOVER_PITCH_CROSSOVER_SCALE, "wind_mean": wind_mean}
    if isinstance(mission, HoverClimbMission):
        wp = np.array([[0.0, 0.0, -mission.altitude_start_m, 0.0],
                       [0.0, 0.0, -mission.altitude_end_m, 0.0]])  # fmt: skip
        return hover_plan(p, wp, np.array([mission.t_start_s, mission.t_end_s]),
                          mission.duration_s, feedback, "hover_climb", **hover_kw)  # fmt: skip
    if isinstance(mission, HoverRollMission):
        phi = math.radians(mission.roll_end_deg)
        wp = np.array([[0.0, 0.0, -mission.altitude_m, 0.0],
                       [0.0, 0.0, -mission.altitude_m, phi]])  # fmt: skip
        return hover_plan(p, wp, np.array([mission.t_start_s, mission.t_end_s]),
                          mission.duration_s, feedback, "hover_roll", **hover_kw)  # fmt: skip
    if isinstance(mission, LevelSpeedChangeMission):
        m = mission
        return level_plan(p, m.speed_start_mps, m.speed_end_mps, m.t_start_s, m.t_end_s,
                          m.duration_s, m.altitude_m, feedback)  # fmt: skip
    if isinstance(mission, LineMission) and mission.top_speed_mps >= WINGBORNE_MIN_MPS:
        windy = wind_mean is not None and float(wind_mean[MEAN_SPEED]) > 0.0
        if twin and (windy or gust_mps > 0.0):
            from sim.delta.line_hover import plan_line_in_hover, wingborne_holds_gusts
            from sim.delta.line_wind import plan_line_in_wind

            if not wingborne_holds_gusts(p, float(mission.top_speed_mps), gust_mps):
                mean = calm_mean() if wind_mean is None else wind_mean
                return plan_line_in_hover(p, mission, feedback, mean, gust_mps)
            if wind_mean is not None and windy:
                return plan_line_in_wind(p, mission, feedback, wind_mean)
        return wingborne_plan(p, wingborne_reference(p, mission), feedback)
    if isinstance(mission, LineMission):
        ref = mission_reference(p, mission)
        plan = mission_plan(p, ref, feedback)
        res = float(plan.info["ff_residual_max"])  # type: ignore[arg-type]
        if res > FF_RESIDUAL_LIMIT:
            raise MissionError(
                f"has no feasible delta-wing feedforward (unified transition map residual "
                f"{res:.3g}); the trim family folds at the stall",
                field="top_speed_mps",
                value=mission.top_speed_mps,
            )
        return plan
    if isinstance(mission, TurbineInspectionMission):
        from sim.delta.turbine import plan_delta_inspection

        di = plan_delta_inspection(p, mission, feedback, wind_mean)
        di.plan.info["inspection"] = di.inspection
        return di.plan
    kind = getattr(mission, "kind", "?")
    raise MissionError(
        f"kind '{kind}' is not supported by airframe 'delta' yet (line, "
        "turbine_inspection and the Chapter 5 scenarios are)",
        field="kind",
        value=kind,
    )


def reference_of(plan: DeltaPlan) -> ReferenceTrajectory:
    """The plan's reference as a ReferenceTrajectory (ENU) for reports and metadata."""
    r = plan.ref
    P = r[:, 0:3]
    V = r[:, 3:6]

    def enu(a: np.ndarray) -> np.ndarray:
        return np.stack([a[:, 1], a[:, 0], -a[:, 2]], 1)

    n = P.shape[0]
    z = np.zeros((n, 3))
    return ReferenceTrajectory(
        plan.t_s.copy(), enu(P), enu(V), enu(plan.a_ref_I), z.copy(), z.copy(), np.zeros(n),
        plan.phase.astype(np.int8), CONTROL_RATE_HZ,
    )  # fmt: skip


def _vertical_roll(c: dict[str, np.ndarray]) -> np.ndarray:
    out = np.empty(len(c["t_s"]))
    for i in range(out.size):
        s = mrp_from_q_WB(c["q_WB_w"][i], c["q_WB_x"][i], c["q_WB_y"][i], c["q_WB_z"][i])
        R = np.array(mrp_dcm(*s)).reshape(3, 3).T
        out[i] = vertical_euler(tuple(R.ravel()))[0]
    return out


def scenario_metrics(
    plan: DeltaPlan, result: FlightResult, record_rate_hz: float
) -> dict[str, Any]:
    """RMS errors named in issue 6 (over the whole scenario) plus the plan's diagnostics."""
    c = result.columns
    every = max(1, round(CONTROL_RATE_HZ / record_rate_hz))
    m: dict[str, Any] = {}
    n = len(c["t_s"])
    if "altitude_ref_m" in plan.targets:
        zr = plan.targets["altitude_ref_m"][::every][:n]
        m["rms_altitude_error_m"] = float(np.sqrt(np.mean((c["p_W_m_z"] - zr) ** 2)))
    if plan.kind == "hover_roll":
        rr = plan.targets["roll_ref_rad"][::every][:n]
        err = (_vertical_roll(c) - rr + math.pi) % (2 * math.pi) - math.pi
        m["rms_roll_error_deg"] = float(np.degrees(np.sqrt(np.mean(err**2))))
    if "airspeed_ref_mps" in plan.targets:
        vr = plan.targets["airspeed_ref_mps"][::every][:n]
        m["rms_airspeed_error_mps"] = float(np.sqrt(np.mean((c["airspeed_mps"] - vr) ** 2)))
    for k, v in plan.info.items():
        if isinstance(v, float | int):
            m[f"plan_{k}"] = v
    return m


def fly_delta(
    p: DeltaParams,
    mission: AnyMission,
    feedback: bool = True,
    wind_mean: np.ndarray | None = None,
    wind_seq: np.ndarray | None = None,
    record_rate_hz: float = 100.0,
) -> tuple[DeltaPlan, ReferenceTrajectory, FlightResult, dict[str, Any]]:
    """Plan and fly; returns (plan, reference, result, scenario metrics)."""
    plan = build_plan(p, mission, feedback)
    res = simulate_plan(p, plan, wind_mean, wind_seq, record_rate_hz)
    r = FlightResult(res.columns, res.crashed, res.crash_reason, res.crash_time_s,
                     res.max_impact_speed_mps, res.sim_time_s, res.wall_time_s)  # fmt: skip
    return plan, reference_of(plan), r, scenario_metrics(plan, r, record_rate_hz)
