"""The annular wing (seed 000: ``white``, ``blue``) behind the :class:`~sim.airframes.base.Airframe`
interface.

Planning is :func:`missions.compile.compile_mission` against the airframe's envelope; the
session is :class:`sim.annular.simulate.AnnularSession` (Algorithm 1 cascade, eqs. (53)-(71)
of seed 000). The flight regime comes from the tilt of k (eq. (71)), see
:meth:`~sim.annular.simulate.AnnularSession.regime`.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from missions.compile import compile_mission
from missions.errors import MissionError
from missions.scenarios.schema import WindScenario
from missions.schema import TurbineInspectionMission
from sim.airframes.base import (
    FlightPlan,
    MavlinkIdentity,
    MovingPart,
    ParamsBackedAirframe,
    VisualModel,
)
from sim.annular import params as annular_params
from sim.annular.params import AnnularParams
from sim.annular.simulate import AnnularSession, FlightOptions, FlightResult, est_column_names
from sim.estimation.fault_metrics import sensor_fault_metrics
from sim.loop_margins import OperatingPointMargins
from sim.recording.schema import ColumnGroup
from sim.trajectory.reference import ReferenceTrajectory

MISSION_KINDS: tuple[str, ...] = ("line", "circle", "turbine_inspection", "waypoints")
RING_COLOR: dict[str, tuple[int, int, int]] = {"white": (235, 235, 240), "blue": (60, 110, 220)}
MAV_TYPE_VTOL_TAILSITTER_QUADROTOR = 20


def padded(ref: ReferenceTrajectory, extra_s: float) -> ReferenceTrajectory:
    """``ref`` followed by ``extra_s`` of standing at its last sample (derivatives zero)."""
    n_extra = max(0, round(extra_s * ref.rate_hz))
    if n_extra == 0:
        return ref
    idx = np.concatenate([np.arange(len(ref)), np.full(n_extra, len(ref) - 1)])
    zero = np.zeros((n_extra, 3))

    def rest(a: np.ndarray) -> np.ndarray:
        return np.concatenate([a, zero])

    return ReferenceTrajectory(
        np.arange(len(idx)) / ref.rate_hz, ref.p_W_m[idx], rest(ref.v_W_mps),
        rest(ref.a_W_mps2), rest(ref.j_W_mps3), rest(ref.snap_W_mps4), ref.psi_rad[idx],
        ref.phase[idx], ref.rate_hz,
    )  # fmt: skip


def transit_wind_W_mps(wind: WindScenario | None, altitude_m: float) -> tuple[float, float]:
    """The forecast mean wind (m/s, W, horizontal) at ``altitude_m`` of a scenario's
    ``mean`` block (the profile of :mod:`sim.wind.kernel`); (0, 0) without a forecast."""
    if wind is None:
        return (0.0, 0.0)
    from sim.wind import kernel as wk
    from sim.wind.build import mean_parameters, mean_speed_at

    mean = mean_parameters(wind)
    U = mean_speed_at(mean, altitude_m)
    return (float(U * mean[wk.MEAN_DIR_X]), float(U * mean[wk.MEAN_DIR_Y]))


class AnnularAirframe(ParamsBackedAirframe[AnnularParams]):
    """One annular-wing parameter set behind the airframe interface."""

    @property
    def physics_rate_hz(self) -> float:
        return FlightOptions().physics_rate_hz

    @property
    def half_span_m(self) -> float:
        return 0.5 * self._params.wing_diameter_m

    @property
    def mission_kinds(self) -> tuple[str, ...]:
        return MISSION_KINDS

    @property
    def analyses(self) -> tuple[str, ...]:
        """Random upsets (:mod:`sim.annular.upsets`), loop margins (:mod:`sim.annular.margins`)."""
        return ("upsets", "margins")

    def level_flight_power_W(self, speed_mps: float) -> float | None:
        """Trim power (:func:`sim.annular.power.solve_trim`: rotor speeds and motor
        currents that hold the level flight, over the ESC efficiency), W."""
        from sim.annular.power import solve_trim

        return float(solve_trim(self._params, speed_mps).power_W)

    @property
    def controllers(self) -> tuple[str, ...]:
        """The twin's (:mod:`sim.annular.gust`) and seed 000's cascade as published."""
        return ("twin", "paper")

    @property
    def replans_in_flight(self) -> bool:
        return True

    @property
    def slow_planning(self) -> bool:
        return False  # compiling a mission takes milliseconds

    @property
    def reuses_plan(self) -> bool:
        return True

    def plan(
        self,
        mission: Any,
        wind_forecast: WindScenario | None = None,
        *,
        feedback: bool = True,
        padding_s: float = 0.0,
        controller: str = "twin",
    ) -> FlightPlan:
        """Compile the mission (``feedback`` is always on; the plan is the same for both
        controllers: the controller is a flight option). The cascade needs no forecast; a
        turbine inspection's transit legs are timed in the forecast's mean wind at the
        transit altitude (:func:`transit_wind_W_mps`): an upwind leg is flown slower so its
        airspeed stays at the still-air transit speed."""
        if mission.kind not in MISSION_KINDS:
            raise MissionError(
                f"kind '{mission.kind}' is a seed-001 Chapter 5 scenario; fly it with airframe "
                "'delta'",
                field="kind",
                value=mission.kind,
            )
        inspection = None
        if isinstance(mission, TurbineInspectionMission):
            from missions.turbine_plan import plan_mission

            inspection = plan_mission(
                mission, self.envelope, None, transit_wind_W_mps(wind_forecast, mission.altitude_m)
            )
            ref = inspection.reference
        else:
            ref = compile_mission(mission, self.envelope)
        flown = padded(ref, padding_s)
        return FlightPlan(ref, flown, float(mission.altitude_m), inspection, True, flown)

    def session(
        self, plan: FlightPlan, options: FlightOptions, rng: np.random.Generator
    ) -> AnnularSession:
        return AnnularSession(self._params, plan.native, options, rng)

    def column_groups(self, options: FlightOptions) -> tuple[ColumnGroup, ...]:
        """None beyond the standard groups (the EKF's columns when ``estimator="ekf"``,
        :func:`~sim.annular.simulate.est_column_names`, are listed by the session)."""
        return ()

    def warm_up(self) -> None:
        from missions.schema import LineMission

        s = self.session(self.plan(LineMission()), FlightOptions(), np.random.default_rng(0))
        s.step(10)
        s.latest()

    def estimator_columns(self) -> list[str]:
        return est_column_names(self.n_rotors)

    def visual(self) -> VisualModel:
        return VisualModel(
            "annular",
            RING_COLOR.get(self.name, (200, 200, 200)),
            (MovingPart("rotor", self.n_rotors, "rotor_radps"),),
        )

    def mavlink(self) -> MavlinkIdentity:
        return MavlinkIdentity(MAV_TYPE_VTOL_TAILSITTER_QUADROTOR)

    def flight_options(self, requested: FlightOptions) -> FlightOptions:
        return requested

    def trim_report(self, speed_mps: float) -> dict[str, Any]:
        """Trim of the power model (seed 000 eqs. (28)-(33)) beside Table 1."""
        from sim.annular.trim_report import trim_report

        return trim_report(self.params, speed_mps)

    def loop_margins(self) -> list[OperatingPointMargins]:
        """The cascade's five loops in still-air hover (:mod:`sim.annular.margins`); the
        same for ``--controller twin`` and ``paper`` (the twin's additions are bounds that
        are inactive for small signals, docs/controller.md)."""
        from sim.annular.margins import all_margins
        from sim.annular.params import DEFAULT_GAINS

        return [OperatingPointMargins("hover, still air", all_margins(self.params, DEFAULT_GAINS))]

    def envelope_model(self, params: AnnularParams | None = None) -> Any:
        from sim.envelope.annular import airframe_model

        return airframe_model(self.params if params is None else params)

    def diagnosis_model(self) -> tuple[Any, Any]:
        """The twin's own compiled loads (:class:`sim.diagnosis.models.AnnularNominal`)
        and the built-in spec (corrections are written against it)."""
        from sim.diagnosis.models import AnnularNominal
        from sim.effects.override import builtin

        spec = builtin(self.name)
        return AnnularNominal(spec), spec

    def fly_concealed(
        self,
        mission: Any,
        effects: dict[str, dict[str, float]],
        recording: dict[str, dict[str, float]],
        *,
        seed: int = 0,
        wind: WindScenario | None = None,
        sensors: str = "sensors",
        rotor_log: str = "speed",
    ) -> Any:
        from sim.effects.fly import fly_spec
        from sim.effects.override import parse_airframe

        spec = parse_airframe({
            "format": "twin-airframe", "version": 1, "base": self.name,
            "effects": effects, "recording": recording,
        })  # fmt: skip
        return fly_spec(mission, spec, seed=seed, wind=wind, sensors=sensors,
                        rotor_log=rotor_log).recording  # fmt: skip

    def flight_metrics(
        self, plan: FlightPlan, mission: Any, result: FlightResult, options: FlightOptions
    ) -> dict[str, Any]:
        """Sensor-fault metrics; turbine inspection: clearance, coverage, transit energy."""
        m = sensor_fault_metrics(result.columns, options.sensors)
        if isinstance(mission, TurbineInspectionMission):
            from missions.turbine_plan import inspection_flight_metrics

            m.update(
                inspection_flight_metrics(
                    mission, self.envelope, self.half_span_m, result.columns, result.crashed
                )
            )
        return m


def _factory(make_params: Callable[[], Any]) -> Callable[[], AnnularAirframe]:
    return lambda: AnnularAirframe(make_params())


AIRFRAMES: dict[str, Callable[[], AnnularAirframe]] = {
    name: _factory(f) for name, f in annular_params.AIRFRAMES.items()
}
"""Registry entries of this package (name -> factory)."""
