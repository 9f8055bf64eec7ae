"""The airframe interface: what the server, the console, MAVLink and campaigns may know
about a vehicle.

An :class:`Airframe` is one flyable vehicle (parameters, envelope, planner, stepping
session, recording columns, drawing, MAVLink identity). Each airframe package
(``sim.annular``, ``sim.delta``) implements it once, in ``sim/airframes/<package>.py``, and
:mod:`sim.airframes.registry` maps the command-line names to the implementations. Nothing
outside an airframe's package inspects its parameter class (tests/test_airframe_interface.py).

No equations are implemented here; the flight regimes of :data:`REGIMES` and their
MAVLink ``MAV_VTOL_STATE`` (common.xml) are the tail-sitter's: thrust-borne hover (MC),
wing-borne flight (FW) and the transitions between them.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Generic, Protocol, TypeVar, runtime_checkable

import numpy as np

from missions.scenarios.schema import WindScenario
from sim.airframe import FlightEnvelope
from sim.annular.simulate import FlightOptions, FlightResult
from sim.loop_margins import OperatingPointMargins
from sim.recording.schema import ColumnGroup
from sim.trajectory.reference import ReferenceTrajectory

REGIME_HOVER = "hover"
REGIME_TO_FW = "transition to wing-borne"
REGIME_FW = "wing-borne"
REGIME_TO_MC = "transition to hover"
REGIMES: tuple[str, ...] = (REGIME_HOVER, REGIME_TO_FW, REGIME_FW, REGIME_TO_MC)
"""Flight regimes a session reports in its snapshot (``regime``)."""

# MAV_VTOL_STATE (MAVLink common.xml): MC = 3, TRANSITION_TO_FW = 1, FW = 4,
# TRANSITION_TO_MC = 2 (UNDEFINED = 0)
VTOL_STATE_OF_REGIME: dict[str, int] = {
    REGIME_HOVER: 3,
    REGIME_TO_FW: 1,
    REGIME_FW: 4,
    REGIME_TO_MC: 2,
}


@dataclass(frozen=True)
class FlightPlan:
    """A mission planned for one airframe.

    Attributes
    ----------
    reference : ReferenceTrajectory
        The reference in the twin's frames (W = ENU), at the airframe's control rate; what
        metadata, land-now and the console read.
    native : Any
        What the airframe's session flies (the annular wing: ``reference`` itself; the
        delta wing: its :class:`~sim.delta.plan.DeltaPlan`).
    altitude_m : float
        Mission altitude above ground (for the wind's height profile), m.
    inspection : Any
        The turbine inspection plan on this flight's clock, else None.
    feedback : bool
        False: the plan flies its feedforward alone (the delta wing's Chapter 4 runs).
    padded : ReferenceTrajectory or None
        ``reference`` with the spare standing time the session flies (``padding_s`` of
        :meth:`Airframe.plan`); None: none.
    notes : tuple of str
        What the planner decided that changes how the mission is flown, one sentence each,
        for the user (``twin fly``'s output, the live flight's ``notice``, the recording's
        metadata): e.g. the delta's line flown in hover mode in a gusty forecast.
    """

    reference: ReferenceTrajectory
    native: Any
    altitude_m: float
    inspection: Any = None
    feedback: bool = True
    padded: ReferenceTrajectory | None = None
    notes: tuple[str, ...] = ()

    @property
    def flown(self) -> ReferenceTrajectory:
        """The reference over the session's whole length (with the padding)."""
        return self.reference if self.padded is None else self.padded

    @property
    def duration_s(self) -> float:
        """Length of the reference, s."""
        return float(self.reference.duration_s)


@dataclass(frozen=True)
class MovingPart:
    """A part the console animates from telemetry.

    Attributes
    ----------
    kind : str
        ``rotor`` (spins at ``rotor_radps``) or ``elevon`` (deflects by ``elevon_rad``).
    count : int
        How many the vehicle has.
    column_group : str
        Recording column group that drives it (``rotor_radps``, ``elevon_rad``).
    """

    kind: str
    count: int
    column_group: str


@dataclass(frozen=True)
class VisualModel:
    """What the console draws for an airframe.

    Attributes
    ----------
    model : str
        Scene model: ``annular`` (ring wing with rotors) or ``delta`` (flying wing with
        propellers and elevons).
    color_rgb : tuple of int
        Main colour of the model.
    moving_parts : tuple of MovingPart
        Parts animated live.
    """

    model: str
    color_rgb: tuple[int, int, int]
    moving_parts: tuple[MovingPart, ...] = field(default_factory=tuple)


@dataclass(frozen=True)
class MavlinkIdentity:
    """How the airframe shows to a ground station.

    Attributes
    ----------
    mav_type : int
        ``MAV_TYPE`` of its HEARTBEAT: 20 ``VTOL_TAILSITTER_QUADROTOR`` (older name
        ``VTOL_QUADROTOR``), 19 ``VTOL_TAILSITTER_DUOROTOR`` (``VTOL_DUOROTOR``).
    """

    mav_type: int

    @staticmethod
    def vtol_state(regime: str | None) -> int:
        """``MAV_VTOL_STATE`` of a regime of :data:`REGIMES` (None or unknown: MC)."""
        return VTOL_STATE_OF_REGIME.get(regime or REGIME_HOVER, VTOL_STATE_OF_REGIME[REGIME_HOVER])


class ReplanRefusedError(Exception):
    """A session cannot re-plan now (e.g. the delta wing while wing-borne); ``str(e)`` is one
    line for a person saying why and until when. A server answers it with a temporary
    refusal (HTTP 409, ``MAV_RESULT_TEMPORARILY_REJECTED``)."""


@runtime_checkable
class Session(Protocol):
    """A flight in progress, stepped a few control periods at a time.

    ``rows``/``latest`` return recorded rows in the layout :attr:`column_names`
    (docs/recording-format.md), so the streaming recording, the WebSocket telemetry and
    MAVLink read every airframe alike."""

    params: Any
    column_names: list[str]
    rec_every: int
    n_ctrl: int
    k: int

    @property
    def dt_s(self) -> float: ...

    @property
    def t_s(self) -> float: ...

    @property
    def record_rate_hz(self) -> float: ...

    @property
    def crashed(self) -> bool: ...

    @property
    def crash_reason(self) -> str: ...

    @property
    def done(self) -> bool: ...

    @property
    def landed(self) -> bool: ...

    @property
    def rows_recorded(self) -> int: ...

    def step(self, n_steps: int) -> int: ...

    def run_to_end(self) -> None: ...

    def rows(self, start: int, stop: int | None = None) -> np.ndarray: ...

    def latest(self) -> dict[str, float]: ...

    def regime(self) -> str: ...

    def result(self) -> FlightResult: ...

    def reference_sample(self, k: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, float, int]:
        """(p_W_m, v_W_mps, a_W_mps2, psi_rad, phase) of the reference at step ``k``."""
        ...

    def replan_step(self, action: str = "re-plan", defer: bool = False) -> int:
        """First step a re-plan may change (the current step, or a few control periods
        ahead so nothing jumps); raises :class:`ReplanRefusedError` if it cannot re-plan now
        (``action``, e.g. "land now", names the request in the message). With ``defer``, a
        session that cannot re-plan now may return a later step where it can (the delta
        wing-borne: the first settled hover after its next flare)."""
        ...

    def replace_reference_from_now(
        self, ref: ReferenceTrajectory, k_start: int | None = None
    ) -> None:
        """Fly ``ref`` (W = ENU; sample 0 at step ``k_start``, default the current step, or
        :meth:`replan_step`) from then on."""
        ...


class Airframe(Protocol):
    """One flyable vehicle; see the module docstring and docs/airframes.md."""

    @property
    def name(self) -> str:
        """Registry name (``white``, ``blue``, ``delta``)."""
        ...

    @property
    def params(self) -> Any:
        """The frozen parameter dataclass (read its fields only inside its package)."""
        ...

    @property
    def envelope(self) -> FlightEnvelope: ...

    @property
    def n_rotors(self) -> int: ...

    @property
    def battery_V(self) -> float: ...

    @property
    def physics_rate_hz(self) -> float:
        """Physics step rate of its session, Hz (the wind is sampled at it)."""
        ...

    @property
    def half_span_m(self) -> float:
        """Half the largest horizontal dimension (clearance checks), m."""
        ...

    @property
    def mission_kinds(self) -> tuple[str, ...]:
        """Mission ``kind`` values it can fly."""
        ...

    @property
    def analyses(self) -> tuple[str, ...]:
        """Airframe-specific analyses the command line offers for it: ``"upsets"``
        (``twin upsets``), ``"margins"`` (``twin margins``)."""
        ...

    @property
    def controllers(self) -> tuple[str, ...]:
        """``--controller`` names it flies: ``"twin"`` (the default) and its seed's own."""
        ...

    def level_flight_power_W(self, speed_mps: float) -> float | None:
        """Electrical power in steady level flight at ``speed_mps`` (0: hover), W, from its
        trim; None if it has no steady power model (the farm planner's energy budget)."""
        ...

    @property
    def replans_in_flight(self) -> bool:
        """Whether its session accepts :meth:`Session.replace_reference_from_now`."""
        ...

    @property
    def slow_planning(self) -> bool:
        """Whether planning takes seconds or more (servers plan it off their command
        threads: :meth:`server.service.TwinService.prepare_flight`)."""
        ...

    @property
    def reuses_plan(self) -> bool:
        """Whether one plan may be flown by many sessions (campaign caching)."""
        ...

    def plan(
        self,
        mission: Any,
        wind_forecast: WindScenario | None = None,
        *,
        feedback: bool = True,
        padding_s: float = 0.0,
        controller: str = "twin",
    ) -> FlightPlan:
        """Plan ``mission`` (raises :class:`missions.errors.MissionError` if it cannot
        fly it); ``wind_forecast`` is the scenario known before the flight;
        ``padding_s`` of standing still are appended (spare steps for a land-now);
        ``controller`` is one of :attr:`controllers` (a plan may depend on it)."""
        ...

    def session(
        self, plan: FlightPlan, options: FlightOptions, rng: np.random.Generator
    ) -> Session:
        """A new stepping session of ``plan`` (randomness only from ``rng``)."""
        ...

    def flight_options(self, requested: FlightOptions) -> FlightOptions:
        """The options its session flies with, from the requested ones (options it has no
        use for are reset to their defaults, so recordings state what was flown)."""
        ...

    def column_groups(self, options: FlightOptions) -> tuple[ColumnGroup, ...]:
        """Recording column groups beyond the standard ones."""
        ...

    def warm_up(self) -> None:
        """Load its compiled kernels (fly a few steps of a small plan), so that a real-time
        loop never waits for the compiler."""
        ...

    def visual(self) -> VisualModel: ...

    def mavlink(self) -> MavlinkIdentity: ...

    def flight_metrics(
        self, plan: FlightPlan, mission: Any, result: FlightResult, options: FlightOptions
    ) -> dict[str, Any]:
        """Airframe-specific summary metrics (scenario errors, inspection metrics)."""
        ...

    def trim_report(self, speed_mps: float) -> dict[str, Any]:
        """Its steady trim at ``speed_mps`` (0: hover) beside its seed's printed values
        (``twin trim``): JSON-ready, with ``summary`` (the one line printed) and, where it
        has one, ``explanation``. Raises ``ValueError`` naming the field for a speed it
        cannot trim at."""
        ...

    def loop_margins(self) -> list[OperatingPointMargins]:
        """Gain and phase margins of its control loops, linearised at its operating points
        (``twin margins``; :mod:`sim.loop_margins`); offered where ``"margins"`` is in
        :attr:`analyses`."""
        ...

    def envelope_model(self, params: Any | None = None) -> Any:
        """What the wind envelope needs of it (:class:`sim.envelope.model.AirframeModel`:
        hover trims, authority, cruise, limits); ``params`` replaces its parameter
        dataclass (a cut limit)."""
        ...

    def diagnosis_model(self) -> tuple[Any, Any]:
        """The nominal model the diagnosis compares its recordings with
        (:class:`sim.diagnosis.models.NominalModel`) and, where its plant takes override
        and correction files, the spec (:class:`sim.effects.override.AirframeSpec`; else
        None)."""
        ...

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
        """Fly ``mission`` with plant ``effects`` and recording ``recording`` effects the
        diagnosis is not told about (:mod:`sim.effects`); the recording
        (:class:`sim.recording.Recording`). ``sensors``: ``sensors``, ``ekf`` or ``truth``;
        ``rotor_log``: what the log has of the rotors (``speed``, ``command``, ``duty``).
        Raises ``ValueError`` naming the field for a mode it does not have."""
        ...


class _HasCommonParams(Protocol):
    """The fields every airframe's parameter dataclass carries."""

    @property
    def airframe_id(self) -> str: ...
    @property
    def envelope(self) -> FlightEnvelope: ...
    @property
    def n_rotors(self) -> int: ...
    @property
    def battery_V(self) -> float: ...


P = TypeVar("P", bound=_HasCommonParams)


class ParamsBackedAirframe(Generic[P]):
    """The part of :class:`Airframe` read straight off the parameter dataclass (name,
    parameters, envelope, rotor count, battery voltage); each airframe's class adds the rest."""

    def __init__(self, params: P) -> None:
        self._params = params

    @property
    def name(self) -> str:
        return self._params.airframe_id

    @property
    def params(self) -> P:
        return self._params

    @property
    def envelope(self) -> FlightEnvelope:
        return self._params.envelope

    @property
    def n_rotors(self) -> int:
        return self._params.n_rotors

    @property
    def battery_V(self) -> float:
        return float(self._params.battery_V)
