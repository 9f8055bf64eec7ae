"""Closed-loop regression: the delta wing's first flare of the turbine inspection in
``turbine-kaimal`` (IEC 61400-1 class B Kaimal turbulence, 8 m/s at the 90 m hub).

Seed 0 with the design's gains: the transit to T1 flies into a 2.5 m/s lull, sags 3.3 m
below its reference in cruise (the outer loop's 0.5 g limit is ~0.7 deg of pitch there),
catches up in the climbing flare and overshoots its top by ~0.6 m at 93.8 s; the thrust
channel (~20 propeller-command units per metre) cuts both propellers to 0 for 1.5 s while
the air is at 2-4 m/s, the elevons lose the slipstream and saturate, the wing tumbles and
the flight is aborted at 50 m of position error at 99.3 s (docs/turbine-inspection.md).
With the twin's feedback (sim.delta.mission.twin_feedback) the same flight passes the
flare and the turn edge-on after it. (That mechanism was read from the plan with the belly
camera, flare top at 97.3 s. With the pan gimbal the hover work before the transit has no
aim turns, the flare's top is at 86.0 s and the design's gains are aborted at 90.4 s, in
other air of the same seed: the same outcome, not analysed again.)
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from missions.scenarios.schema import load_scenario
from missions.schema import load_mission
from sim import airframes
from sim.annular.simulate import FlightOptions
from sim.delta.mission import twin_feedback
from sim.flight import prepare
from sim.sensors.scenario import suite_from_scenario
from sim.wind.flight_wind import flight_wind

AFTER_FLARE_S = 33.0
"""How long past the first flare's top (the end of the transit to T1) both fly: past the
turn edge-on to the wind after it (~6 s) and the start of the descent."""


@pytest.mark.slow
def test_the_first_flare_in_turbine_kaimal_survives_with_the_twins_feedback() -> None:
    # GIVEN the inspection planned in turbine-kaimal's forecast with the design's feedback
    # (the turbine plan is the same for both controllers up to twin_feedback) and seed 0
    wind = load_scenario("turbine-kaimal")
    thesis = prepare(load_mission("missions/turbine_inspection.json"), "delta", wind, "thesis")
    plan = thesis.plan
    assert plan is not None
    assert plan.inspection is not None
    top_s = next(a.t1_s for a in plan.inspection.activities if a.kind == "transit")
    until_s = top_s + AFTER_FLARE_S
    twin = replace(plan, native=twin_feedback(plan.native))
    af = airframes.get_airframe("delta")
    wind_input, _ = flight_wind(wind, plan.reference, plan.altitude_m, af.params,
                                af.physics_rate_hz, 0)  # fmt: skip
    opts = af.flight_options(FlightOptions(wind=wind_input, sensors=suite_from_scenario(wind)))

    def fly(fp: object) -> tuple[bool, float, float]:
        s = af.session(fp, opts, np.random.default_rng(0))  # type: ignore[arg-type]
        while not s.done and s.t_s < until_s:
            s.step(5000)
        res = s.result()
        c = res.columns
        p = np.stack([c[f"p_W_m_{k}"] for k in "xyz"], 1)
        pr = np.stack([c[f"p_ref_W_m_{k}"] for k in "xyz"], 1)
        return res.crashed, float(c["t_s"][-1]), float(np.linalg.norm(p - pr, axis=1).max())

    # WHEN both fly the same air to 33 s past the flare's top
    d_crashed, d_end, _ = fly(plan)
    t_crashed, t_end, t_err = fly(twin)
    # THEN the design's gains lose the wing at the flare's top (the 50 m abort comes a few
    # seconds after it: 2.0 s in the plan with the belly camera, 4.4 s with the pan gimbal),
    # the twin's hold it within a few metres of the reference (the 50 m abort is far)
    assert d_crashed and top_s - 2.0 < d_end < top_s + 8.0
    assert not t_crashed and t_end >= until_s - 0.1
    assert t_err < 10.0
