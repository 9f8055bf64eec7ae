"""The wind reaches the vehicle through its air velocity, and replays exactly."""

import numpy as np
import pytest

from missions.scenarios import load_scenario, parse_scenario
from missions.schema import load_mission
from sim.flight import fly

LINE = "missions/line.json"


@pytest.mark.slow
def test_recorded_wind_is_the_generated_wind():
    # GIVEN a flight in light turbulence with seed 3
    f = fly(load_mission(LINE), "white", seed=3, wind=load_scenario("light"))
    w = f.options.wind
    c = f.result.columns
    # WHEN we look up the generated sequence at each recorded time (one row per physics
    # step h; the row of t is step t / h, or the one before, depending on whether the
    # recorder samples the wind at the start or the end of a control period)
    h = 1.0 / f.options.physics_rate_hz
    j = np.clip(np.round(c["t_s"] / h).astype(int), 1, w.seq.shape[0] - 1)
    # THEN (no mean wind in this scenario) the recorded wind is that sequence, exactly
    for col, i in (("wind_W_mps_x", 0), ("wind_W_mps_y", 1), ("wind_W_mps_z", 2)):
        rec = c[col]
        assert np.all((rec == w.seq[j, i]) | (rec == w.seq[j - 1, i])), col
    assert np.std(c["wind_W_mps_x"]) > 0.5
    assert c["p_W_m_z"].max() > 9.0


@pytest.mark.slow
def test_steady_crosswind_is_felt_as_airspeed_in_hover():
    # GIVEN a 3 m/s uniform wind toward +y and a hovering vehicle (ground idle -> takeoff)
    s = parse_scenario(
        {"version": 1, "name": "y3", "mean": {"speed_mps": 3.0, "toward_deg": 90.0,
                                              "profile": "uniform"}}
    )  # fmt: skip
    f = fly(load_mission(LINE), "white", seed=0, wind=s, aeroelastic_noise=False)
    c = f.result.columns
    hover = (c["phase"] == 2) & (c["t_s"] > 9.0) & (c["t_s"] < 10.9)
    # THEN while holding position the airspeed is the wind speed (v_W ~ 0)
    assert np.all(np.abs(c["airspeed_mps"][hover] - 3.0) < 0.3)
    assert np.allclose(c["wind_W_mps_y"][hover], 3.0)


@pytest.mark.slow
def test_same_seed_same_flight_different_seed_differs():
    m = load_mission(LINE)
    s = load_scenario("paper-outdoor")
    a = fly(m, "white", seed=5, wind=s).result.columns
    b = fly(m, "white", seed=5, wind=s).result.columns
    c = fly(m, "white", seed=6, wind=s).result.columns
    assert all(np.array_equal(a[k], b[k], equal_nan=True) for k in a)
    assert not np.array_equal(a["p_W_m_x"], c["p_W_m_x"])
