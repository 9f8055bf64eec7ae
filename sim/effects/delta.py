"""Concealed effects on the delta wing (seed 001): fly the plant with changed parameters
while the plan (flatness feedforward, SVD-PID gains) is built from the nominal ones.

The delta's controller reads no aerodynamic parameter at run time (only g and the actuator
limits, :mod:`sim.delta.closed_loop`), and :func:`sim.delta.simulate.simulate_plan` takes the
plant's parameters, so an effect is a plant parameter change, with the same canonical
parameterisation as :mod:`sim.effects.layout`:

=========================  ===========================  =====================================
effect id                  parameter(s)                 delta-wing parameter (listing A.2)
=========================  ===========================  =====================================
mass_error                 delta                        mass_kg x (1 + delta)
inertia_error              delta_x, delta_y, delta_z    Ixx, Iyy, Izz x (1 + delta_i)
thrust_coefficient_error   delta                        C_prop x (1 + delta): T (2.46)
torque_coefficient_error   delta                        k_T_p x (1 + delta): roll torque (2.48)
wing_lift_error            delta                        c1, c2 x (1 + delta): C_L (2.26)-(2.30)
wing_drag_error            delta                        C_D_alpha x (1 + delta) (C_D_0 = 0)
wing_moment_error          d_c_p_alpha                  C_m_alpha + d (the pitch-moment slope)
=========================  ===========================  =====================================

Recording effects (``imu_bias``, ``sensor_latency``, ``steady_wind``) are those of
:mod:`sim.effects.recording`. Sensor noise as for the annular wing; the delta has no EKF.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np

import sim
from sim.delta.params import DeltaParams
from sim.effects.recording import add_sensor_noise, apply_recording_effects
from sim.recording import Recording, make_metadata

DELTA_PLANT: dict[str, tuple[str, ...]] = {
    "mass_error": ("delta",),
    "inertia_error": ("delta_x", "delta_y", "delta_z"),
    "thrust_coefficient_error": ("delta",),
    "torque_coefficient_error": ("delta",),
    "wing_lift_error": ("delta",),
    "wing_drag_error": ("delta",),
    "wing_moment_error": ("d_c_p_alpha",),
}
"""Plant effects the delta wing can fly with (parameter names as :mod:`sim.effects.layout`)."""


def delta_plant(p: DeltaParams, effects: dict[str, dict[str, float]]) -> DeltaParams:
    """The plant's parameters: ``p`` with ``effects`` applied (table in the module doc)."""
    ch: dict[str, Any] = {}
    for eid, v in effects.items():
        if eid not in DELTA_PLANT:
            raise ValueError(
                f"field 'effects.{eid}': not flyable on the delta wing "
                f"(known: {', '.join(DELTA_PLANT)})"
            )
        d = float(v.get("delta", 0.0))
        if eid == "mass_error":
            ch["mass_kg"] = p.mass_kg * (1.0 + d)
        elif eid == "inertia_error":
            ch["Ixx_kgm2"] = p.Ixx_kgm2 * (1.0 + v.get("delta_x", 0.0))
            ch["Iyy_kgm2"] = p.Iyy_kgm2 * (1.0 + v.get("delta_y", 0.0))
            ch["Izz_kgm2"] = p.Izz_kgm2 * (1.0 + v.get("delta_z", 0.0))
        elif eid == "thrust_coefficient_error":
            ch["C_prop"] = p.C_prop * (1.0 + d)
        elif eid == "torque_coefficient_error":
            ch["k_T_p_Nms2"] = p.k_T_p_Nms2 * (1.0 + d)
        elif eid == "wing_lift_error":
            ch["c1_lift"] = p.c1_lift * (1.0 + d)
            ch["c2_lift"] = p.c2_lift * (1.0 + d)
        elif eid == "wing_drag_error":
            ch["C_D_alpha"] = p.C_D_alpha * (1.0 + d)
        else:
            ch["C_m_alpha"] = p.C_m_alpha + float(v.get("d_c_p_alpha", 0.0))
    return replace(p, **ch)


def fly_delta_spec(
    mission: Any,
    effects: dict[str, dict[str, float]],
    recording: dict[str, dict[str, float]],
    *,
    seed: int = 0,
    wind: Any = None,
    sensors: str = "sensors",
    record_rate_hz: float = 100.0,
) -> tuple[Recording, Any]:
    """Fly a delta mission (line or Chapter 5 scenario) with concealed ``effects``; returns
    the recording (sensor noise unless ``sensors == "truth"``) and the flight result."""
    from sim.delta.fly import build_plan, reference_of
    from sim.delta.simulate import simulate_plan
    from sim.wind.flight_wind import flight_wind
    from sim.wind.input import WindInput

    if sensors not in ("sensors", "truth"):
        raise ValueError(f"field 'sensors': value {sensors!r} (the delta wing has no EKF: "
                         "sensors or truth)")  # fmt: skip
    from sim.wind.build import mean_parameters

    p = DeltaParams()
    plan = build_plan(p, mission, True, None if wind is None else mean_parameters(wind))
    ref = reference_of(plan)
    alt = float(getattr(mission, "altitude_m", getattr(mission, "altitude_start_m", 10.0)))
    wind_input, _info = flight_wind(wind, ref, alt, p, 1000.0, seed)
    if "steady_wind" in recording:
        w = recording["steady_wind"]
        v = (w.get("v_x_mps", 0.0), w.get("v_y_mps", 0.0), w.get("v_z_mps", 0.0))
        if wind_input is None:
            wind_input = WindInput.constant(v)
        else:
            mean = np.array(wind_input.mean, dtype=np.float64).copy()
            mean[:3] += np.asarray(WindInput.constant(v).mean)[:3]
            wind_input = WindInput(mean, wind_input.seq, wind_input.scenario, wind_input.seed)
    res = simulate_plan(
        delta_plant(p, effects), plan,
        None if wind_input is None else wind_input.mean,
        None if wind_input is None else wind_input.seq, record_rate_hz,
    )  # fmt: skip
    cols = dict(res.columns)
    if sensors == "sensors":
        cols = add_sensor_noise(cols, np.random.default_rng([seed, 7]), record_rate_hz)
    cols = apply_recording_effects(cols, recording)
    meta = make_metadata(
        airframe="delta", n_rotors=2, software_version=sim.__version__,
        mission_name=mission.name, mission_content=mission.model_dump(mode="json"),
        wind_scenario=(wind.name if wind is not None else "calm"),
        wind_seed=seed if wind is not None else None, seed=seed, allocation="delta",
        physics_rate_hz=1000.0, control_rate_hz=ref.rate_hz, record_rate_hz=record_rate_hz,
        phase_names=dict(ref.phase_names),
        extra={"sensors": sensors, "crashed": res.crashed},
    )  # fmt: skip
    return Recording.from_columns(meta, cols), res
