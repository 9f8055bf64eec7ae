"""Turn a wind scenario into the :class:`~sim.wind.input.WindInput` of one flight.

Pure function of the scenario, the flight conditions (altitude, nominal airspeed,
duration, physics step, wingspan, heading, phase start times) and a seeded
``numpy.random.Generator``; the generator is split with ``Generator.spawn`` into one stream
for the turbulence and one for the random gusts, so adding gusts never changes the
turbulence realisation of a seed.

Approximations (documented, as the standards make them):

- Frozen field with ``V_eff = max(nominal airspeed, U(h))`` (field notes: the model
  degenerates as the airspeed goes to zero, e.g. in hover), floored at 1 m/s; the
  nominal airspeed is the mission's top/cruise speed. The whole flight uses one V_eff.
- Scales and intensities are those at the mission altitude (``h`` in feet inside the MIL
  formulas, :mod:`sim.wind.mil`); the mean wind's shear, by contrast, is evaluated in the
  physics loop at the vehicle's altitude (:mod:`sim.wind.kernel`).
- Turbulence frame: x_T along the vehicle's motion through the air, taken as the mission
  heading when the nominal airspeed dominates, else upwind; z_T up.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from missions.scenarios.schema import WindScenario
from sim.grid import samples_to_cover
from sim.wind import kernel as wk
from sim.wind.forms import StateSpace, mil_model
from sim.wind.gusts import Gust, add_gusts, direction_from_deg
from sim.wind.input import WindInput
from sim.wind.kaimal import KAIMAL, kaimal_model, kaimal_parameters
from sim.wind.mil import KT_MPS, scales_1797, scales_8785c, w20_from_intensity
from sim.wind.turbulence import TurbulenceGenerator

V_EFF_MIN_MPS = 1.0
"""Floor of the frozen-field speed, m/s (still air and a hovering vehicle)."""


@dataclass(frozen=True)
class FlightConditions:
    """What the wind generator needs to know about the flight (SI units).

    Attributes
    ----------
    altitude_m : float
        Mission altitude above ground (turbulence scales are evaluated here), m.
    airspeed_mps : float
        Nominal airspeed (mission top/cruise speed), m/s.
    duration_s : float
        Flight length, s.
    dt_s : float
        Physics step, s (one wind row per step).
    span_m : float
        Wingspan b for the rotational turbulence (annular wing: its 0.70 m diameter), m.
    heading_rad : float
        Direction of flight from +x_W, rad.
    phase_start_s : dict
        First time of each mission phase by name, s (for gusts ``after_phase``).
    """

    altitude_m: float
    airspeed_mps: float
    duration_s: float
    dt_s: float = 1e-3
    span_m: float = 0.70
    heading_rad: float = 0.0
    phase_start_s: dict[str, float] = field(default_factory=dict)


def mean_parameters(scenario: WindScenario) -> np.ndarray:
    """Mean-profile array (layout ``kernel.MEAN_*``) of the scenario's ``mean`` block."""
    m = scenario.mean
    a = wk.calm_mean()
    a[wk.MEAN_SPEED] = m.speed_mps
    th = math.radians(m.toward_deg)
    a[wk.MEAN_DIR_X] = math.cos(th)
    a[wk.MEAN_DIR_Y] = math.sin(th)
    a[wk.MEAN_Z_REF] = m.reference_height_m
    profiles = {"uniform": wk.PROFILE_UNIFORM, "power": wk.PROFILE_POWER, "log": wk.PROFILE_LOG}
    a[wk.MEAN_PROFILE] = profiles[m.profile]
    a[wk.MEAN_ALPHA] = m.shear_exponent
    a[wk.MEAN_Z0] = m.roughness_length_m
    a[wk.MEAN_Z_MIN] = m.min_height_m
    return a


def mean_speed_at(mean: np.ndarray, z_m: float) -> float:
    """U(z) of the profile, m/s (the same formula as the compiled kernel)."""
    return float(wk.mean_speed_at(mean, z_m))


@dataclass(frozen=True)
class TurbulenceSetup:
    """The turbulence model of a scenario in given flight conditions."""

    model: StateSpace
    V_eff_mps: float
    altitude_m: float
    heading_T_rad: float
    expected: dict[str, float]


def turbulence_setup(scenario: WindScenario, cond: FlightConditions) -> TurbulenceSetup | None:
    """Forming filters, V_eff and expected intensities, or None without turbulence.

    Raises
    ------
    ValueError
        One line naming the field, e.g. a Kaimal model without a hub wind speed.
    """
    t = scenario.turbulence
    if t is None:
        return None
    mean = mean_parameters(scenario)
    h = t.altitude_m if t.altitude_m is not None else cond.altitude_m
    V_nom = t.airspeed_mps if t.airspeed_mps is not None else cond.airspeed_mps
    U = mean_speed_at(mean, h)
    V_eff = max(V_nom, U, V_EFF_MIN_MPS)
    expected: dict[str, float]
    if t.model == KAIMAL:
        z_hub = t.hub_height_m if t.hub_height_m is not None else h
        V_hub = t.hub_speed_mps if t.hub_speed_mps is not None else mean_speed_at(mean, z_hub)
        if V_hub <= 0.0:
            raise ValueError(
                "field 'turbulence.hub_speed_mps': required when the mean wind at the hub is 0"
            )
        assert t.turbine_class is not None
        V_eff = max(V_eff, V_hub)
        model = kaimal_model(t.turbine_class, V_hub, z_hub, V_eff, cond.span_m, t.rotational)
        sig, L = kaimal_parameters(t.turbine_class, V_hub, z_hub)
        expected = {
            "sigma_u_mps": sig[0], "sigma_v_mps": sig[1], "sigma_w_mps": sig[2],
            "L_u_m": L[0], "L_v_m": L[1], "L_w_m": L[2],
        }  # fmt: skip
    else:
        w20 = w20_from_intensity(t.intensity) if t.intensity else float(t.w20_kt or 0.0) * KT_MPS
        sc = scales_8785c(h, w20) if "8785c" in t.model else scales_1797(h, w20)
        model = mil_model(t.model, sc, V_eff, cond.span_m, t.rotational)
        expected = {
            "sigma_u_mps": sc.sigma_u_mps, "sigma_v_mps": sc.sigma_v_mps,
            "sigma_w_mps": sc.sigma_w_mps, "L_u_m": sc.L_u_m, "L_v_m": sc.L_v_m,
            "L_w_m": sc.L_w_m,
        }  # fmt: skip
    if V_nom >= U or U <= 0.0:
        heading_T = cond.heading_rad
    else:
        heading_T = math.atan2(mean[wk.MEAN_DIR_Y], mean[wk.MEAN_DIR_X]) + math.pi
    return TurbulenceSetup(model, V_eff, h, heading_T, expected)


def _gusts(scenario: WindScenario, cond: FlightConditions, rng: np.random.Generator) -> list[Gust]:
    def t0(after: str | None, start: float) -> float:
        # a gust tied to a phase the mission does not have never arrives
        return start + (cond.phase_start_s.get(after, math.inf) if after else 0.0)

    out = [
        Gust(
            g.amplitude_mps,
            g.length_m,
            direction_from_deg(g.azimuth_deg, g.elevation_deg),
            t0(g.after_phase, g.start_s),
            g.shape,
        )
        for g in scenario.gusts
    ]
    rg = scenario.random_gusts
    if rg is not None and rg.count > 0:
        u = rng.random((rg.count, 5))

        def pick(col: int, r: tuple[float, float]) -> np.ndarray:
            return r[0] + (r[1] - r[0]) * u[:, col]

        amp = pick(0, rg.amplitude_mps)
        length = pick(1, rg.length_m)
        az = pick(2, rg.azimuth_deg)
        el = pick(3, rg.elevation_deg)
        st = pick(4, rg.start_s)
        for i in range(rg.count):
            out.append(
                Gust(
                    float(amp[i]),
                    float(length[i]),
                    direction_from_deg(float(az[i]), float(el[i])),
                    t0(rg.after_phase, float(st[i])),
                    rg.shape,
                )
            )
    return [g for g in out if math.isfinite(g.start_s)]


def _rot_z(psi: float) -> np.ndarray:
    c, s = math.cos(psi), math.sin(psi)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def build_wind(
    scenario: WindScenario,
    cond: FlightConditions,
    rng: np.random.Generator,
    seed: int | None = None,
) -> tuple[WindInput, dict[str, Any]]:
    """The flight's wind and a description of what was generated.

    Parameters
    ----------
    scenario : WindScenario
        Validated scenario.
    cond : FlightConditions
        Flight conditions.
    rng : numpy.random.Generator
        The scenario's seeded generator (all randomness comes from it).
    seed : int, optional
        Recorded with the wind (metadata only).

    Returns
    -------
    (WindInput, dict)
        The kernel input, and a JSON-ready description (V_eff, expected intensities and
        scales, gusts with their start times).
    """
    turb_rng, gust_rng = rng.spawn(2)
    mean = mean_parameters(scenario)
    setup = turbulence_setup(scenario, cond)
    gusts = _gusts(scenario, cond, gust_rng)
    n = samples_to_cover(cond.duration_s, 1.0 / cond.dt_s)  # a whole number of steps: no extra
    info: dict[str, Any] = {"scenario": scenario.name, "scenario_sha256": scenario.content_sha256()}
    V_gust = max(cond.airspeed_mps, mean_speed_at(mean, cond.altitude_m), V_EFF_MIN_MPS)
    if setup is None and not gusts:
        return WindInput(mean, np.zeros((1, 6)), scenario.name, seed), info
    seq = np.zeros((n, 6))
    if setup is not None:
        y = TurbulenceGenerator(setup.model, cond.dt_s, turb_rng).draw(n)
        R = _rot_z(setup.heading_T_rad)
        seq[:, 0:3] = y[:, 0:3] @ R.T
        seq[:, 3:6] = y[:, 3:6] @ R.T
        V_gust = setup.V_eff_mps
        info.update(
            {
                "turbulence_model": scenario.turbulence.model if scenario.turbulence else None,
                "V_eff_mps": setup.V_eff_mps,
                "turbulence_altitude_m": setup.altitude_m,
                "turbulence_heading_deg": math.degrees(setup.heading_T_rad),
                **{f"expected_{k}": v for k, v in setup.expected.items()},
            }
        )
    add_gusts(seq, gusts, cond.dt_s, V_gust)
    info["gusts"] = [
        {
            "amplitude_mps": g.amplitude_mps,
            "length_m": g.length_m,
            "direction_W": list(g.direction_W),
            "start_s": g.start_s,
            "shape": g.shape,
        }
        for g in gusts
    ]
    info["gust_convection_speed_mps"] = V_gust
    return WindInput(mean, seq, scenario.name, seed), info
