"""Fly a mission with an airframe spec (built-in or file) and return what it recorded.

Same path as :func:`sim.flight.fly` (compile the mission against the envelope, the wind
scenario generated from ``seed``, a Generator seeded with ``seed``) plus the spec's plant
effects (unknown to the controller), its recording effects, and sensor noise or the EKF.
The mission may also be an :class:`~sim.effects.excitation.Excitation` flight, and the
log may carry measured rotor speeds, only speed commands or only duties
(:data:`sim.effects.recording.ROTOR_LOGS`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

import sim
from missions.compile import compile_mission
from missions.scenarios.schema import WindScenario
from sim.annular.model import pack
from sim.annular.simulate import FlightOptions, FlightResult, simulate
from sim.effects.excitation import Excitation
from sim.effects.override import AirframeSpec
from sim.effects.recording import (
    add_sensor_noise,
    apply_recording_effects,
    ekf_columns,
    rotor_log_columns,
)
from sim.recording import Recording, make_metadata
from sim.wind.flight_wind import flight_wind
from sim.wind.input import WindInput

SENSOR_MODES = ("sensors", "ekf", "truth")


@dataclass
class SpecFlight:
    recording: Recording
    result: FlightResult
    wind_info: dict[str, Any]


def _steady(wind: WindInput | None, v: tuple[float, float, float]) -> WindInput:
    if wind is None:
        return WindInput.constant(v)
    mean = np.array(wind.mean, dtype=np.float64).copy()
    const = WindInput.constant(v).mean
    mean[:3] = mean[:3] + np.asarray(const)[:3]
    return WindInput(mean, wind.seq, wind.scenario, wind.seed)


def fly_spec(
    mission: Any,
    spec: AirframeSpec,
    *,
    seed: int = 0,
    wind: WindScenario | None = None,
    sensors: str = "sensors",
    record_rate_hz: float = 100.0,
    rotor_log: str = "speed",
) -> SpecFlight:
    """Fly ``mission`` with ``spec``; ``sensors``: ``"sensors"`` (noise on the truth),
    ``"ekf"`` (fly on the EKF and record its outputs) or ``"truth"`` (ideal signals);
    ``rotor_log``: ``"speed"``, ``"command"`` or ``"duty"`` (what the log has of the rotors)."""
    if sensors not in SENSOR_MODES:
        raise ValueError(f"field 'sensors': value {sensors!r} (known: {', '.join(SENSOR_MODES)})")
    params = spec.params
    if isinstance(mission, Excitation):
        ref = mission.reference(params.envelope)
    else:
        ref = compile_mission(mission, params.envelope)
    wind_input, wind_info = flight_wind(
        wind, ref, mission.altitude_m, params, FlightOptions().physics_rate_hz, seed
    )
    if "steady_wind" in spec.recording:
        w = spec.recording["steady_wind"]
        wind_input = _steady(
            wind_input, (w.get("v_x_mps", 0.0), w.get("v_y_mps", 0.0), w.get("v_z_mps", 0.0))
        )
    opts = FlightOptions(
        record_rate_hz=record_rate_hz,
        wind=wind_input,
        estimator="ekf" if sensors == "ekf" else "truth",
        effects=spec.fx(),
    )
    rng = np.random.default_rng(seed)
    res = simulate(params, ref, opts, rng)
    cols = {k: v for k, v in res.columns.items() if not k.startswith("eta_wing")}
    if sensors == "ekf":
        cols = ekf_columns(cols)
    elif sensors == "sensors":
        cols = add_sensor_noise(cols, np.random.default_rng([seed, 7]), record_rate_hz)
    cols = rotor_log_columns(cols, rotor_log, pack(params, spec.fx()), params.n_rotors)
    cols = apply_recording_effects(cols, spec.recording)
    meta = make_metadata(
        airframe=spec.base,
        n_rotors=params.n_rotors,
        software_version=sim.__version__,
        mission_name=mission.name,
        mission_content=mission.model_dump(mode="json"),
        wind_scenario=(wind.name if wind is not None else "calm"),
        wind_seed=seed if wind is not None else None,
        seed=seed,
        allocation=opts.allocation,
        physics_rate_hz=opts.physics_rate_hz,
        control_rate_hz=ref.rate_hz,
        record_rate_hz=record_rate_hz,
        phase_names=dict(ref.phase_names),
        extra={"sensors": sensors, "rotor_log": rotor_log, "crashed": res.crashed},
    )
    return SpecFlight(Recording.from_columns(meta, cols), res, wind_info)
