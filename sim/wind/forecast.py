"""What a planner may know of a wind scenario before the flight: its gust forecast.

A weather forecast gives the mean wind and the gusts (a METAR's ``G`` group); the planners
see the scenario's mean (:func:`sim.wind.build.mean_parameters`) and, here, the size of the
wind's excursions from it, never the seeded draw of the flight:

    dV_gust = max discrete-gust amplitude + GUST_SIGMAS sigma_u

with the largest amplitude any of the scenario's 1-cosine gusts can have (its fixed gusts
and the upper end of ``random_gusts.amplitude_mps``) and ``sigma_u`` the longitudinal
turbulence intensity at the flight's height (MIL-F-8785C / MIL-HDBK-1797 scales or
IEC 61400-1 Kaimal, as :func:`sim.wind.build.turbulence_setup` computes it; field notes
"Wind turbulence"). A Gaussian component exceeds 3 sigma on 0.27 % of the samples.
No equations beyond those cited are implemented here.
"""

from __future__ import annotations

from typing import Final

from missions.scenarios.schema import WindScenario
from sim.wind.build import FlightConditions, turbulence_setup

GUST_SIGMAS: Final = 3.0
"""Turbulence intensities counted into the gust forecast."""


def gust_forecast_mps(
    scenario: WindScenario | None, altitude_m: float, airspeed_mps: float
) -> float:
    """Forecast gust increment dV_gust (m/s) of ``scenario`` at ``altitude_m`` (m above
    ground) for a flight at ``airspeed_mps`` (m/s; sets V_eff of the turbulence forms only);
    0 for None, a calm scenario or one with neither turbulence nor gusts (module docstring).
    """
    if scenario is None:
        return 0.0
    amp = max((float(g.amplitude_mps) for g in scenario.gusts), default=0.0)
    rg = scenario.random_gusts
    if rg is not None and rg.count > 0:
        amp = max(amp, float(rg.amplitude_mps[1]))
    cond = FlightConditions(altitude_m=altitude_m, airspeed_mps=airspeed_mps, duration_s=1.0)
    setup = turbulence_setup(scenario, cond)
    sigma_u = 0.0 if setup is None else float(setup.expected["sigma_u_mps"])
    return amp + GUST_SIGMAS * sigma_u
