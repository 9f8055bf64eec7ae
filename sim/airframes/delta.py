"""The delta wing (seed 001) behind the :class:`~sim.airframes.base.Airframe` interface.

Planning is :func:`sim.delta.fly.build_plan` (flatness feedforward, Sec. 3.3/3.4; the
unified transition map and the wing-borne manoeuvres; the turbine inspection planned
air-relative to the forecast mean wind); the session is
:class:`sim.delta.session.DeltaSession` (SVD-PID of Sec. 5.1 on (2.63)-(2.66)).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np

from missions.scenarios.schema import WindScenario
from missions.schema import TurbineInspectionMission
from sim.airframes.base import (
    FlightPlan,
    MavlinkIdentity,
    MovingPart,
    ParamsBackedAirframe,
    VisualModel,
)
from sim.annular.simulate import FlightOptions, FlightResult
from sim.delta import params as delta_params
from sim.delta.params import DeltaParams
from sim.loop_margins import OperatingPointMargins
from sim.recording.schema import ColumnGroup

if TYPE_CHECKING:  # the session and its planner (scipy.linalg, scipy.optimize: ~0.8 s of
    # imports) load on the delta wing's first flight, not with the registry
    from sim.delta.session import DeltaSession

MISSION_KINDS: tuple[str, ...] = (
    "line", "turbine_inspection", "hover_climb", "hover_roll", "level_speed_change",
)  # fmt: skip
PHYSICS_RATE_HZ = 1000.0
MAV_TYPE_VTOL_TAILSITTER_DUOROTOR = 19


class DeltaAirframe(ParamsBackedAirframe[DeltaParams]):
    """The delta wing behind the airframe interface."""

    @property
    def physics_rate_hz(self) -> float:
        return PHYSICS_RATE_HZ

    @property
    def half_span_m(self) -> float:
        return 0.5 * self._params.span_m

    @property
    def mission_kinds(self) -> tuple[str, ...]:
        return MISSION_KINDS

    @property
    def analyses(self) -> tuple[str, ...]:
        """Loop margins (:mod:`sim.delta.margins`); no upset campaign yet."""
        return ("margins",)

    def level_flight_power_W(self, speed_mps: float) -> float | None:
        """None: the delta's trims give no electrical power (no motor model)."""
        return None

    @property
    def controllers(self) -> tuple[str, ...]:
        """The twin's plan and gains (docs/controller.md) and seed 001's as published."""
        return ("twin", "thesis")

    @property
    def replans_in_flight(self) -> bool:
        """From hover only (land now, divert: :mod:`sim.delta.replan`); wing-borne, the
        session refuses with the time it is next in hover."""
        return True

    @property
    def slow_planning(self) -> bool:
        return True  # scheduled designs at many points: tens of seconds

    @property
    def reuses_plan(self) -> bool:
        return False  # the plan depends on the wind forecast

    def plan(
        self,
        mission: Any,
        wind_forecast: WindScenario | None = None,
        *,
        feedback: bool = True,
        padding_s: float = 0.0,
        controller: str = "twin",
    ) -> FlightPlan:
        """Plan with :func:`sim.delta.fly.build_plan` for ``controller``, hover plans turned
        edge-on to the forecast mean wind (:func:`sim.delta.weathervane.weathervane_hover`);
        the plan is not changed afterwards. ``padding_s`` of the plan's last row are
        appended (spare steps for a land-now or a divert); ``reference`` is the plan
        without them, ``padded`` with them."""
        from sim.delta.authority import elevon_note, elevon_peak
        from sim.delta.fly import build_plan, reference_of
        from sim.delta.weathervane import weathervane_hover
        from sim.wind.build import mean_parameters
        from sim.wind.forecast import gust_forecast_mps
        from sim.wind.kernel import MEAN_SPEED, calm_mean

        mean = None if wind_forecast is None else mean_parameters(wind_forecast)
        alt = float(getattr(mission, "altitude_m", getattr(mission, "altitude_start_m", 10.0)))
        speed = float(getattr(mission, "top_speed_mps", 0.0) or 0.0)
        gust = gust_forecast_mps(wind_forecast, alt, speed)
        plan = build_plan(self._params, mission, feedback, mean, controller, gust)
        weathervane_hover(plan, calm_mean() if mean is None else mean)
        ref = reference_of(plan)
        notes = plan_notes(plan.info)
        if gust > 0.0 or (mean is not None and float(mean[MEAN_SPEED]) > 0.0):
            # a windy forecast: what the plan leaves of the elevon for its turbulence
            insp = plan.info.get("inspection")
            acts = getattr(insp, "activities", None)
            note = elevon_note(elevon_peak(plan, self._params.elevon_max_rad, acts))
            notes += (note,) if note else ()
        if padding_s <= 0.0:
            return FlightPlan(ref, plan, alt, plan.info.get("inspection"), feedback, notes=notes)
        flown = padded_plan(plan, padding_s)
        return FlightPlan(
            ref, flown, alt, plan.info.get("inspection"), feedback, reference_of(flown), notes
        )

    def session(
        self, plan: FlightPlan, options: FlightOptions, rng: np.random.Generator
    ) -> DeltaSession:
        """The plan's session (deterministic: ``rng`` is not drawn from; the aeroelastic
        noise, allocation and estimator options are the annular wing's)."""
        from sim.delta.session import DeltaSession

        return DeltaSession(
            self._params, plan.native, options.wind, options.record_rate_hz, PHYSICS_RATE_HZ,
            options.timer,
        )

    def column_groups(self, options: FlightOptions) -> tuple[ColumnGroup, ...]:
        """Elevons (applied and feedforward), propeller commands, saturation flag."""
        from sim.delta.simulate import EXTRA_GROUPS

        return EXTRA_GROUPS

    def warm_up(self) -> None:
        """A 0.1 s hover plan (Sec. 3.4 flatness, Sec. 5.1.2 design), 10 steps, one row."""
        from sim.delta.plan import hover_plan
        from sim.delta.session import DeltaSession

        wp = np.array([[0.0, 0.0, -4.0, 0.0], [0.0, 0.0, -4.0, 0.0]])
        plan = hover_plan(self._params, wp, np.array([0.0, 0.1]), 0.1, True, "hover")
        s = DeltaSession(self._params, plan)
        s.step(10)
        s.latest()

    def estimator_columns(self) -> list[str]:
        return []

    def visual(self) -> VisualModel:
        return VisualModel(
            "delta",
            (90, 90, 100),
            (MovingPart("rotor", 2, "rotor_radps"), MovingPart("elevon", 2, "elevon_rad")),
        )

    def mavlink(self) -> MavlinkIdentity:
        return MavlinkIdentity(MAV_TYPE_VTOL_TAILSITTER_DUOROTOR)

    def flight_options(self, requested: FlightOptions) -> FlightOptions:
        """Allocation, record rate and wind as requested; no aeroelastic noise, no EKF (the
        delta wing flies on its true state)."""
        return FlightOptions(
            allocation=requested.allocation, aeroelastic_noise=False,
            record_rate_hz=requested.record_rate_hz, wind=requested.wind, timer=requested.timer,
        )  # fmt: skip

    def trim_report(self, speed_mps: float) -> dict[str, Any]:
        """Hover or level trim (seed 001 Sec. 4.1) beside the thesis's printed values."""
        from sim.delta.trim import trim_summary

        out: dict[str, Any] = dict(trim_summary(self.params, speed_mps))
        th: dict[str, Any] = out["thesis"] or {}
        where = "hover" if speed_mps == 0 else f"level flight at {speed_mps:g} m/s"
        out["summary"] = (
            f"{self.name}: {where}: prop {out['prop_cmd']:.4f} (thesis {th.get('prop_cmd')}), "
            f"elevons {out['elevon_rad']:.4f} rad (thesis {th.get('elevon_rad')}), "
            f"alpha {out['alpha_rad']:.4f} rad (thesis {th.get('alpha_rad')}), "
            f"residual {out['residual']:.1e}"
        )
        return out

    def loop_margins(self) -> list[OperatingPointMargins]:
        """The four SVD-decoupled PIDs of Sec. 5.1 in discrete time, in hover (the
        missions' re-tuned pitch PID, the design's own) and in the 20 m/s cruise
        (:mod:`sim.delta.margins`)."""
        from sim.delta.margins import delta_margins

        return delta_margins(self.params)

    def envelope_model(self, params: DeltaParams | None = None) -> Any:
        from sim.envelope.delta import airframe_model

        return airframe_model(self.params if params is None else params)

    def diagnosis_model(self) -> tuple[Any, Any]:
        """:class:`sim.diagnosis.nominal_delta.DeltaNominal` (the thesis's model); the delta
        takes no override files, so no spec."""
        from sim.diagnosis.nominal_delta import DeltaNominal

        return DeltaNominal(), None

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
        """As :meth:`sim.airframes.Airframe.fly_concealed`; the delta's log has its rotor
        speeds only (``rotor_log`` must be ``speed``) and no EKF."""
        if rotor_log != "speed":
            raise ValueError(
                f"field 'rotor_log': value {rotor_log!r} (the delta wing logs its rotor speeds)"
            )
        from sim.effects.delta import fly_delta_spec

        rec, _result = fly_delta_spec(mission, effects, recording, seed=seed, wind=wind,
                                      sensors=sensors)  # fmt: skip
        return rec

    def flight_metrics(
        self, plan: FlightPlan, mission: Any, result: FlightResult, options: FlightOptions
    ) -> dict[str, Any]:
        """Chapter 5 scenario errors and plan diagnostics; turbine inspection metrics."""
        from sim.delta.fly import scenario_metrics

        m: dict[str, Any] = {"feedback": plan.feedback}
        m.update(scenario_metrics(plan.native, result, options.record_rate_hz))
        if isinstance(mission, TurbineInspectionMission):
            from missions.turbine_plan import inspection_flight_metrics
            from sim.delta.turbine import DELTA_CAMERA

            m.update(
                inspection_flight_metrics(
                    mission, self.envelope, self.half_span_m, result.columns, result.crashed,
                    plan.inspection, DELTA_CAMERA,
                )
            )  # fmt: skip
        return m


def padded_plan(plan: Any, padding_s: float) -> Any:
    """``plan`` (a :class:`~sim.delta.plan.DeltaPlan`) with ``padding_s`` of its last row
    appended (the phase and the reference held; zero reference acceleration)."""
    from dataclasses import replace

    from sim.delta.plan import CONTROL_RATE_HZ

    n_pad = round(padding_s * CONTROL_RATE_HZ)
    n = plan.ref.shape[0]
    last = np.repeat(plan.ref[-1:], n_pad, axis=0)
    return replace(
        plan,
        t_s=np.arange(n + n_pad) / CONTROL_RATE_HZ + float(plan.t_s[0]),
        ref=np.concatenate([plan.ref, last]),
        a_ref_I=np.concatenate([plan.a_ref_I, np.zeros((n_pad, 3))]),
        phase=np.concatenate([plan.phase, np.repeat(plan.phase[-1:], n_pad)]),
    )


def _factory(make_params: Callable[[], Any]) -> Callable[[], DeltaAirframe]:
    return lambda: DeltaAirframe(make_params())


AIRFRAMES: dict[str, Callable[[], DeltaAirframe]] = {
    name: _factory(f) for name, f in delta_params.AIRFRAMES.items()
}
"""Registry entries of this package (name -> factory)."""


def plan_notes(info: dict[str, Any]) -> tuple[str, ...]:
    """The planner's decisions the user should know, from a delta plan's ``info``
    (:class:`~sim.airframes.base.FlightPlan` ``notes``)."""
    if not info.get("hover_mode_line"):
        return ()
    return (
        f"line flown in hover mode at {info['line_speed_mps']:g} m/s: the forecast gust "
        f"({info['gust_forecast_mps']:.2f} m/s) exceeds the cruise's margin above the stall "
        f"speed ({info['stall_margin_mps']:.2f} m/s; sim/delta/line_hover.py)",
    )
