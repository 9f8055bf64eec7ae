"""Crash verdicts against the envelope on hand-made recordings (no flight needed)."""

import numpy as np
import pytest

from sim.envelope.verdict import CRASH_WINDOW_S, classify

# a small hand envelope: every number below is compared with these
ENV = {
    "hover_max_steady_wind_mps_by_direction": {
        "broadside": 10.0, "edge_on": 12.0, "head": 8.0, "tail": 15.0, "vertical": 8.0,
    },
    "cruise_max_airspeed_mps": 14.0,
    "gust_rejection": [{"length_m": 10.0, "amplitude_mps": 5.0}],
    "saturation_limits": {"rotor_radps": 700.0},
}  # fmt: skip


def recording(wind_x, t_end=20.0, dt=0.01, rotor=300.0):
    t = np.arange(0.0, t_end, dt)
    c = {"t_s": t, "wind_W_mps_x": wind_x(t), "wind_W_mps_y": 0 * t, "wind_W_mps_z": 0 * t}
    for k in "xyz":
        c[f"v_W_mps_{k}"] = 0 * t  # hovering
    for i in range(4):
        c[f"rotor_radps_{i}"] = rotor(t) if callable(rotor) else np.full_like(t, rotor)
    return c


def test_a_slow_ramp_past_the_steady_limit_is_outside_at_the_moment_it_crosses():
    # GIVEN a hover in a wind rising 1 m/s per second from 0 (crash at 19.99 s); the 2 s
    # causal average of a ramp lags it by 1 s, so it crosses 10 m/s (the smaller of the
    # broadside and edge-on limits) when the wind itself is at 11 m/s: t = 11 s
    c = recording(lambda t: 1.0 * t, rotor=lambda t: np.where(t > 18.0, 700.0, 300.0))
    v = classify(c, ENV, crashed=True)
    assert v["envelope_verdict"] == "outside_envelope"
    assert v["envelope_first_exceeded_at_s"] == pytest.approx(11.0, abs=0.02)
    # reported in the window before the crash, while the air is still outside
    assert v["envelope_exceeded_at_s"] == pytest.approx(19.99 - CRASH_WINDOW_S, abs=0.02)
    assert "steady horizontal wind" in v["envelope_exceeded_by"]
    # the rotors sat at their limit for the last 2 s of 2 s: 1.99 s / 2 s of samples
    assert v["saturated_limit"] == "rotor_radps"
    assert v["saturated_fraction"] == pytest.approx(1.99 / 2.0, abs=0.01)
    assert v["peak_wind_mps"] == pytest.approx(19.99)


def test_a_crash_in_air_inside_the_envelope_is_the_controllers():
    # GIVEN a steady 6 m/s (< 10) with a 1-cosine gust of 3 m/s (< 5) over 10 m: no limit met
    def wind(t):
        T = 10.0 / 3.0
        g = np.where((t > 5) & (t < 5 + T), 1.5 * (1 - np.cos(2 * np.pi * (t - 5) / T)), 0.0)
        return 6.0 + g

    v = classify(recording(wind), ENV, crashed=True)
    assert v["envelope_verdict"] == "inside_envelope"
    assert v["envelope_exceeded_at_s"] is None
    assert v["saturated_limit"] == "none"
    assert v["peak_wind_mps"] == pytest.approx(9.0, abs=1e-3)


def test_a_sharp_gust_above_the_gust_table_is_outside():
    # a 6 m/s step (> 5 m/s allowed for L = 10 m, rise L / (2 A) = 1 s) 2 s before the crash
    v = classify(recording(lambda t: np.where(t > 18.0, 6.0, 0.0)), ENV, crashed=True)
    assert v["envelope_verdict"] == "outside_envelope"
    assert v["envelope_exceeded_by"].startswith("gust")
    assert v["envelope_exceeded_at_s"] == pytest.approx(18.0, abs=0.02)


def test_air_outside_long_before_the_crash_does_not_explain_it():
    # a 6 m/s step at 2 s, steady afterwards; the crash at 20 s is 18 s later
    v = classify(recording(lambda t: np.where(t > 2.0, 6.0, 0.0)), ENV, crashed=True)
    assert v["envelope_first_exceeded_at_s"] == pytest.approx(2.0, abs=0.02)
    assert v["envelope_verdict"] == "inside_envelope"


def test_no_verdict_without_a_crash():
    v = classify(recording(lambda t: 0 * t + 20.0), ENV, crashed=False)
    assert v["envelope_verdict"] is None
