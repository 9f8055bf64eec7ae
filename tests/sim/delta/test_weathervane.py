"""Hover in wind: heading into the mean wind (sim/delta/weathervane.py) and the
longitudinal loads on the symmetry-plane flow (sim/delta/model.py)."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from sim.delta.model import loads, mrp_dcm, pack
from sim.delta.params import DeltaParams
from sim.delta.plan import hover_plan
from sim.delta.simulate import simulate_plan
from sim.delta.trim import solve_hover
from sim.delta.turbine import edge_on_phi
from sim.delta.weathervane import heading_offset_rad
from sim.wind.kernel import calm_mean, constant_wind

P = DeltaParams()


def test_calm_air_gives_no_rotation() -> None:
    assert heading_offset_rad(calm_mean(), 0.3) == 0.0


@pytest.mark.parametrize("az_deg", [0.0, 30.0, 90.0, 200.0, -45.0])
@pytest.mark.parametrize("phi_mid", [0.0, math.pi / 8])
def test_wing_normal_is_perpendicular_to_the_wind(az_deg: float, phi_mid: float) -> None:
    # GIVEN a wind toward azimuth az (from north toward east); WHEN the plan turns by d,
    # THEN the wing normal z_B = (cos phi, -sin phi) (NED) at phi = phi_mid - d is
    # perpendicular to the wind and abs(d) <= pi/2
    a = math.radians(az_deg)
    m, _s = constant_wind((3.0 * math.sin(a), 3.0 * math.cos(a), 0.0))  # ENU
    d = heading_offset_rad(m, phi_mid)
    phi = phi_mid - d
    normal = np.array([math.cos(phi), -math.sin(phi)])
    wind_NE = np.array([math.cos(a), math.sin(a)])
    assert abs(normal @ wind_NE) < 1e-12
    assert abs(d) <= math.pi / 2 + 1e-12


def test_hover_in_4mps_wind_normal_to_the_unturned_wing_holds() -> None:
    # GIVEN a 4 m/s constant wind on the belly of the phi = 0 hover (beyond the ~3.5 m/s
    # the elevons can balance); WHEN the plan is turned edge-on; THEN it holds position
    wp = np.array([[0.0, 0.0, -4.0, 0.0], [0.0, 0.0, -4.0, 0.0]])
    plan = hover_plan(P, wp, np.array([10.0, 40.0]), 6.0, True, "hover")
    m, s = constant_wind((0.0, 4.0, 0.0))
    r = simulate_plan(P, plan, m, s)
    assert abs(abs(float(plan.info["weathervane_deg"])) - 90.0) < 1e-9  # type: ignore[arg-type]
    assert not r.crashed
    c = r.columns
    err = np.hypot(c["p_W_m_x"] - c["p_ref_W_m_x"], c["p_W_m_y"] - c["p_ref_W_m_y"])
    assert float(err.max()) < 0.2


def _pitch_moment(v_air_B: tuple[float, float, float]) -> float:
    M = pack(P)
    trim = solve_hover(P, 4.0)
    R = mrp_dcm(*trim.x[6:9])
    _F, tau, _aux = loads(M, R, v_air_B, (0.0, 0.0, 0.0), tuple(trim.u))
    return float(tau[1])


def test_spanwise_flow_has_no_pitching_moment_jump() -> None:
    # GIVEN a 4 m/s air flow along the span with a tiny axial component of either sign;
    # WHEN v_x changes sign (alpha = atan2(v_z, v_x) jumps from ~0 to ~pi);
    # THEN the pitching moment is continuous (longitudinal terms on v_x^2 + v_z^2)
    lo = _pitch_moment((-1e-4, 4.0, 1e-5))
    hi = _pitch_moment((1e-4, 4.0, 1e-5))
    assert abs(hi - lo) < 1e-6


def test_symmetric_plane_flow_is_the_listing_moment() -> None:
    # GIVEN air in the symmetry plane (v_y = 0), zero elevon, no rates;
    # THEN M = 0.5 rho S c C_m_alpha alpha v_a^2 (listing l.104, l.129-134), hand-derived
    vx, vz = 1.5, 2.0
    alpha, va2 = math.atan2(vz, vx), vx * vx + vz * vz
    expected = 0.5 * P.rho_kgpm3 * P.S_m2 * P.chord_m * P.C_m_alpha * alpha * va2
    assert _pitch_moment((vx, 0.0, vz)) == pytest.approx(expected, rel=1e-12, abs=1e-15)


def test_climb_scenario_in_paper_outdoor_wind_holds() -> None:
    # closed-loop regression (docs/delta-model.md "Wind"): seed 1, max error 0.146 m
    r = subprocess.run(
        [sys.executable, "-m", "server.cli", "fly", "missions/thesis/climb_4_to_8m.json",
         "--airframe", "delta", "--wind", "paper-outdoor", "--seed", "1", "--json",
         "--out", "out/test-delta-climb-wind"],
        capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout.strip().splitlines()[-1])
    assert not d["crashed"]
    assert d["max_position_error_m"] < 0.5
    assert d["rms_altitude_error_m"] < 0.05


def _nudge(x: float, n: int) -> float:
    for _ in range(abs(n)):
        x = float(np.nextafter(x, math.inf if n > 0 else -math.inf))
    return x


@pytest.mark.parametrize("n_ulps", [-3, -1, 0, 1, 3])
@pytest.mark.parametrize(("az_rad", "phi_mid"), [
    (0.0, 0.0),                     # wind toward north, unrolled plan
    (math.pi, 0.0),                 # toward south: sin(pi) = 1.2e-16, not 0
    (math.pi / 2, -math.pi / 2),    # toward east, plan rolled to -90 deg
])  # fmt: skip
def test_wind_on_the_fold_turns_the_same_way_whatever_the_last_bit(
    n_ulps: int, az_rad: float, phi_mid: float
) -> None:
    # GIVEN a wind for which both turns d = +-pi/2 put the wing edge-on (a_w + phi_mid = 0
    # mod pi), its azimuth and phi_mid nudged a few ulps; THEN d is -pi/2 every time (the
    # lower end of [-pi/2, pi/2)), not +pi/2 on some machines
    a = _nudge(az_rad, n_ulps) if az_rad else 1e-15 * n_ulps  # ~ulps of pi
    m, _s = constant_wind((3.0 * math.sin(a), 3.0 * math.cos(a), 0.0))
    d = heading_offset_rad(m, _nudge(phi_mid, -n_ulps))
    assert d == pytest.approx(-math.pi / 2, abs=1e-9)


@pytest.mark.parametrize("n_ulps", [-3, -1, 0, 1, 3])
@pytest.mark.parametrize("b_rad", [0.0, 0.7, math.pi / 2, -2.0])
def test_course_into_the_wind_picks_the_same_belly_whatever_the_last_bit(
    n_ulps: int, b_rad: float
) -> None:
    # GIVEN the air toward NED azimuth b and a course chi along it (both edge-on bellies,
    # b +- pi/2, equally near), chi nudged a few ulps; THEN the belly heading is b + pi/2
    # every time, i.e. phi = -(b + pi/2), and the belly is perpendicular to the air
    w = np.array([4.0 * math.cos(b_rad), 4.0 * math.sin(b_rad), 0.0])
    chi = _nudge(b_rad, n_ulps) if b_rad else 1e-15 * n_ulps
    phi = edge_on_phi(w, chi)
    assert phi == pytest.approx(-(b_rad + math.pi / 2), abs=1e-9)
    assert abs(math.cos(-phi) * w[0] + math.sin(-phi) * w[1]) < 1e-9
    # and against the air (chi = b + pi) the same belly: both are still equally near
    assert edge_on_phi(w, _nudge(b_rad + math.pi, n_ulps)) == pytest.approx(phi, abs=1e-9)
