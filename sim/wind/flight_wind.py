"""The wind of a mission flight: flight conditions from the reference, seeded generation.

The wind stream of a flight with seed ``N`` is ``default_rng(SeedSequence(N,
spawn_key=(WIND_STREAM,)))``, independent of the aeroelastic-noise stream
``default_rng(N)``: the same seed flown in a different scenario keeps its aeroelastic
noise, and the same mission + scenario + seed + airframe always gives the same wind.
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any

import numpy as np

from missions.scenarios.schema import WindScenario
from sim.trajectory.reference import ReferenceTrajectory
from sim.wind.build import FlightConditions, build_wind
from sim.wind.input import WindInput

WIND_STREAM = 0x57494E44
"""Spawn key of the wind stream ("WIND")."""


def wind_rng(seed: int) -> np.random.Generator:
    """The wind generator of flight seed ``seed`` (module docstring)."""
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(WIND_STREAM,)))


def conditions_from_reference(
    ref: ReferenceTrajectory, altitude_m: float, span_m: float, dt_s: float
) -> FlightConditions:
    """Flight conditions of a compiled mission: nominal airspeed = the reference's top
    speed (the mission's top/cruise speed), heading = direction of flight at that speed,
    duration = the reference's length, phase start times by name."""
    v = np.asarray(ref.v_W_mps)
    speed = np.linalg.norm(v, axis=1)
    k = int(np.argmax(speed)) if len(speed) else 0
    heading = math.atan2(float(v[k, 1]), float(v[k, 0])) if len(speed) and speed[k] > 0 else 0.0
    # first sample of each phase code, in one pass (a search per phase name cost ~1 ms)
    codes, first = np.unique(np.asarray(ref.phase), return_index=True)
    first_of = dict(zip(codes.tolist(), first.tolist(), strict=True))
    starts: dict[str, float] = {
        name: float(first_of[code]) / ref.rate_hz
        for code, name in ref.phase_names.items()
        if code in first_of
    }
    return FlightConditions(
        altitude_m=altitude_m,
        airspeed_mps=float(speed.max()) if len(speed) else 0.0,
        duration_s=len(ref) / ref.rate_hz,
        dt_s=dt_s,
        span_m=span_m,
        heading_rad=heading,
        phase_start_s=starts,
    )


WIND_RATE_HZ = 1000.0
"""Rate at which a flight's stochastic wind is drawn, Hz (:func:`flight_wind`)."""


def wind_for_flight(
    scenario: WindScenario,
    ref: ReferenceTrajectory,
    *,
    altitude_m: float,
    span_m: float,
    dt_s: float,
    seed: int,
) -> tuple[WindInput, dict[str, Any]]:
    """WindInput and description of ``scenario`` for the flight of ``ref`` with ``seed``."""
    cond = conditions_from_reference(ref, altitude_m, span_m, dt_s)
    return build_wind(scenario, cond, wind_rng(seed), seed)


def span_of(params: Any) -> float:
    """Wingspan b of an airframe's parameters for the rotational turbulence, m: its
    ``wingspan_m`` if it has one, else the annular wing's diameter (0.70 m)."""
    b = getattr(params, "wingspan_m", None)
    return float(params.wing_diameter_m if b is None else b)


def flight_wind(
    scenario: WindScenario | None,
    ref: ReferenceTrajectory,
    altitude_m: float,
    params: Any,
    physics_rate_hz: float,
    seed: int,
) -> tuple[WindInput | None, dict[str, Any]]:
    """:func:`wind_for_flight` for :func:`sim.flight.fly`; ``(None, {})`` without a scenario.

    The wind is drawn at :data:`WIND_RATE_HZ` whatever the physics step and sampled at the
    physics steps (every k-th row when ``physics_rate_hz`` divides it; the samples of an
    exactly discretised process are its exact discretisation at the coarser step), so a
    scenario and seed give the same gusts to every integrator step."""
    if scenario is None:
        return None, {}
    k = round(WIND_RATE_HZ / physics_rate_hz)
    if k < 1 or abs(k * physics_rate_hz - WIND_RATE_HZ) > 1e-6:
        k = 1
    w, info = wind_for_flight(
        scenario,
        ref,
        altitude_m=altitude_m,
        span_m=span_of(params),
        dt_s=1.0 / (k * physics_rate_hz),
        seed=seed,
    )
    if k > 1 and w.seq.shape[0] > 1:
        w = replace(w, seq=np.ascontiguousarray(w.seq[::k]))
    return w, info
