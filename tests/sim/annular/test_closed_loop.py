"""Closed-loop regression bounds of issue 2 (the paper's Section 5 flights, calm air,
aeroelastic noise on), and the Figure 14 claim."""

import math

import numpy as np
import pytest

from missions.schema import load_mission
from sim.annular.params import AIRFRAMES
from sim.annular.power import solve_trim
from sim.flight import fly

LINE = load_mission("missions/line.json")
CIRCLE = load_mission("missions/circle.json")


@pytest.fixture(scope="module")
def flights():
    out = {}
    for af in ("white", "blue"):
        out[(af, "line")] = fly(LINE, af, seed=1)
        out[(af, "circle")] = fly(CIRCLE, af, seed=1)
    out[("white", "line-hover")] = fly(LINE, "white", allocation="hover", seed=1)
    # the seed's own cascade (--controller paper) keeps the same calm-air bounds
    out[("white-paper", "line")] = fly(LINE, "white", seed=1, controller="paper")
    out[("white-paper", "circle")] = fly(CIRCLE, "white", seed=1, controller="paper")
    return out


@pytest.mark.parametrize("af", ["white", "blue", "white-paper"])
def test_line_reaches_10mps_tilts_like_the_paper_and_tracks(flights, af):
    m = flights[(af, "line")].metrics
    assert not m["crashed"]
    assert m["max_speed_mps"] >= 9.5
    # Figure 19: tilt from 0 to about 80 deg
    assert 70.0 <= m["max_tilt_deg"] <= 88.0
    assert m["rms_position_error_m"] <= 0.10
    assert m["max_position_error_m"] <= 0.40
    # it landed softly; the hover power of the closed-loop flight (time domain, controller,
    # noise) agrees with the static hover trim of the same plant (a second method, an
    # algebraic solve): 3 % for the manoeuvring and noise around the hovers. (That the
    # trim gives Table 1's 116 W/kg is the calibration, tested as its residual.)
    assert m["max_impact_speed_mps"] < 0.5
    p = AIRFRAMES[af.split("-")[0]]()
    trim = solve_trim(p, 0.0).specific_power_W_per_kg(p.mass_kg)
    assert m["specific_power_hover_W_per_kg"] == pytest.approx(trim, rel=0.03)


@pytest.mark.parametrize("af", ["white", "blue", "white-paper"])
def test_circle_10m_at_10mps(flights, af):
    m = flights[(af, "circle")].metrics
    assert not m["crashed"]
    assert m["circle_speed_min_mps"] >= 9.7 and m["circle_speed_max_mps"] <= 10.3
    assert m["rms_position_error_m"] <= 0.10
    assert m["circle_radius_mean_m"] == pytest.approx(10.0, abs=0.2)
    # Figure 22: k is not tangent to the circle; the wing's lift supplies part of the
    # centripetal force v^2/r = 10 m/s^2, so k points inward of the tangent
    assert m["k_axis_to_tangent_top_view_deg"] > 5.0


def test_hover_allocation_fails_to_track_the_fast_line(flights):
    # Figure 14: with Omega = Omega_H (61) the same gains either miss 10 m/s or track much worse
    a1 = flights[("white", "line")].metrics
    hv = flights[("white", "line-hover")].metrics
    assert (
        hv["max_speed_mps"] < 9.0 or hv["rms_position_error_m"] >= 3.0 * a1["rms_position_error_m"]
    )


def test_k_axis_points_inward_on_the_circle(flights):
    f = flights[("white", "circle")]
    c = f.result.columns
    cruise = c["phase"] == 4
    q = np.stack([c[f"q_WB_{a}"] for a in "wxyz"], 1)[cruise]
    from sim.rotations import body_k_axis_W

    k = body_k_axis_W(q)
    p = np.stack([c["p_W_m_x"], c["p_W_m_y"]], 1)[cruise] - np.array(CIRCLE.center_W_m)
    inward = -p / np.linalg.norm(p, axis=1)[:, None]
    # the horizontal part of k has a positive component toward the centre
    assert np.mean(np.sum(k[:, :2] * inward, axis=1)) > 0.1


def test_same_seed_same_flight_other_seed_other_noise():
    a = fly(LINE, "white", seed=7)
    b = fly(LINE, "white", seed=7)
    c = fly(LINE, "white", seed=8)
    for k in a.result.columns:
        assert np.array_equal(a.result.columns[k], b.result.columns[k]), k
    assert not np.array_equal(a.result.columns["eta_wing_L"], c.result.columns["eta_wing_L"])


def test_aeroelastic_noise_has_the_stationary_std_of_the_ar1(flights):
    # eta[k+1] = (1 - Ts/tau) eta[k] + Ts eta_u, Var[eta_u] = 100, Ts = 1 ms, tau = 0.02 s
    # => Var = Ts^2 100 / (1 - a^2) with a = 0.95: std = 0.0320
    a = 1 - 0.001 / 0.02
    expected = math.sqrt(1e-6 * 100 / (1 - a * a))
    c = flights[("white", "line")].result.columns
    for comp in "LDP":
        eta = c[f"eta_wing_{comp}"][100:]
        assert np.std(eta) == pytest.approx(expected, rel=0.06)


def test_noise_off_is_deterministic_and_still_tracks():
    f = fly(LINE, "white", seed=3, aeroelastic_noise=False)
    assert np.all(f.result.columns["eta_wing_L"] == 0.0)
    assert f.metrics["rms_position_error_m"] <= 0.10
