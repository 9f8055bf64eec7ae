"""The twin's default controller (sim.annular.gust): the hover limits by hand, the steady-hover
tilt table against an independent force balance, and closed-loop bounds in turbulence
derived from the issue's targets (issue 20: `light` 0 crashes and p95 RMS <= 1.0 m), paired
with the seed's cascade (--controller paper) on the same seed."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import brentq

from missions.scenarios import load_scenario
from missions.schema import load_mission
from sim.annular.gust import bounded_tilt_error, hover_accel_limits, hover_trim_tilt_rad
from sim.annular.model import pack, pack_gains
from sim.annular.params import DEFAULT_GAINS, white
from sim.annular.wing import wing_loads_B
from sim.flight import check_controller, fly

M = pack(white())
G = pack_gains(DEFAULT_GAINS)
G_PAPER = pack_gains(DEFAULT_GAINS, controller="paper")
g = M.g


def test_hover_limits_by_hand() -> None:
    # still air: the bound is hover_tilt_max_deg = 35 deg; a_z = -0.9 g is raised to -0.5 g
    ax, ay, az = hover_accel_limits(M, G, 3.0, 4.0, -0.9 * g, 0.0, 0.0)
    assert az == pytest.approx(-0.5 * g)
    assert math.degrees(math.atan2(math.hypot(ax, ay), az + g)) == pytest.approx(35.0)
    assert ay / ax == pytest.approx(4.0 / 3.0)  # direction kept
    # small commands pass unchanged; at the hover speed bound and above nothing is limited
    assert hover_accel_limits(M, G, 0.5, -0.2, 0.3, 0.0, 0.0) == (0.5, -0.2, 0.3)
    assert hover_accel_limits(M, G, 30.0, 0.0, -9.0, 2.0, 0.0) == (30.0, 0.0, -9.0)
    # in an estimated 8 m/s wind the bound is the steady tilt there plus 20 deg
    ax, _ay, az = hover_accel_limits(M, G, 100.0, 0.0, 0.0, 0.0, 8.0)
    bound = hover_trim_tilt_rad(M, 8.0) + math.radians(20.0)
    assert math.atan2(ax, az + g) == pytest.approx(bound)


def _tilt_by_force_balance(wind_mps: float) -> float:
    """Tilt (rad) at which thrust along k and the mean wing force (11) hold the weight in a
    horizontal wind along +x: the force left after the wing, m g e_z - F_W, lies along k."""

    def residual(theta: float) -> float:
        k = np.array([math.sin(theta), 0.0, math.cos(theta)])
        i = np.array([math.cos(theta), 0.0, -math.sin(theta)])
        # body frame: tilt theta about y; the air moves at +wind along x relative to the body
        v_B = (wind_mps * math.cos(theta), 0.0, wind_mps * math.sin(theta))
        F_B, _m, _a, _v = wing_loads_B(M, v_B, 0.0, 0.0, 0.0)
        F_W = F_B[0] * i + F_B[2] * k + np.array([0.0, F_B[1], 0.0])
        need = np.array([0.0, 0.0, M.m * g]) - F_W
        return float(need @ i)

    thetas = np.radians(np.linspace(0.0, -89.0, 891))
    r = [residual(t) for t in thetas]
    for j in range(len(r) - 1):
        if r[j] == 0.0 or r[j] * r[j + 1] < 0.0:
            return abs(brentq(residual, thetas[j], thetas[j + 1]))
    raise AssertionError("no balance")


@pytest.mark.parametrize("wind", [0.0, 4.0, 6.0, 8.0])
def test_steady_hover_tilt_table_is_the_force_balance(wind: float) -> None:
    assert math.degrees(hover_trim_tilt_rad(M, wind)) == pytest.approx(
        math.degrees(_tilt_by_force_balance(wind)), abs=0.5
    )


@settings(max_examples=50, deadline=None)
@given(
    st.floats(-1, 1), st.floats(-1, 1), st.floats(-1, 1), st.floats(0.01, 0.5)
)  # fmt: skip
def test_bounded_tilt_error(x: float, y: float, z: float, p_max: float) -> None:
    p = (1.0, x, y, z)
    b = bounded_tilt_error(p, p_max)
    n, nb_ = math.sqrt(x * x + y * y + z * z), math.sqrt(b[1] ** 2 + b[2] ** 2 + b[3] ** 2)
    assert nb_ <= p_max + 1e-12 or nb_ == pytest.approx(n)
    assert nb_ == pytest.approx(min(n, p_max), abs=1e-12)
    if n > 0:  # direction kept
        assert np.allclose(np.array(b[1:]) * n, np.array(p[1:]) * nb_, atol=1e-12)


def test_controller_names_per_airframe() -> None:
    assert check_controller("paper", "white") == "paper"
    assert check_controller("thesis", "delta") == "thesis"
    with pytest.raises(ValueError, match="field 'controller'"):
        check_controller("thesis", "white")
    with pytest.raises(ValueError, match="field 'controller'"):
        pack_gains(DEFAULT_GAINS, controller="pid")


LINE = load_mission("missions/line.json")


@pytest.fixture(scope="module")
def light_seed2() -> dict[str, dict]:
    # `light` seed 2: a crosswind at take-off (issue 20's failure mode; docs/controller.md)
    wind = load_scenario("light")
    return {c: fly(LINE, "white", seed=2, wind=wind, controller=c).metrics
            for c in ("twin", "paper")}  # fmt: skip


def test_default_controller_flies_light_turbulence_within_the_target(light_seed2) -> None:
    m = light_seed2["twin"]
    assert not m["crashed"]
    assert m["rms_position_error_m"] <= 1.0  # issue 20: p95 RMS <= 1.0 m in `light`


def test_default_beats_the_papers_cascade_on_the_same_gusty_seed(light_seed2) -> None:
    twin, paper = light_seed2["twin"], light_seed2["paper"]
    assert paper["crashed"] or paper["rms_position_error_m"] > twin["rms_position_error_m"]
    assert twin["max_tilt_deg"] < paper["max_tilt_deg"]


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_in_mild_wind_the_default_costs_nothing_against_the_papers_cascade(seed: int) -> None:
    # GIVEN the line in the paper's own outdoor conditions, seeds 0-2: with the take-off
    # height hold kept all the way up, the ground-clearance climb left the twin 0.45 m
    # above its reference for the whole climb (take-off RMS height error 0.37-0.42 m, the
    # paper's cascade 0.013-0.025 m) and 7-8 cm worse than the paper over the flight
    from sim.trajectory.reference import PHASE_TAKEOFF

    wind = load_scenario("paper-outdoor")
    f = {c: fly(LINE, "white", seed=seed, wind=wind, controller=c) for c in ("twin", "paper")}
    col = f["twin"].result.columns
    up = col["phase"] == PHASE_TAKEOFF
    ez = (col["p_W_m_z"] - col["p_ref_W_m_z"])[up]
    # THEN the take-off follows its climb (the hold ends at the top of the 0.41 m ground
    # layer: what is left is the climb out of it and the way back, well below 0.37 m)
    assert float(np.sqrt(np.mean(ez**2))) < 0.2
    # and over the whole flight the twin is within 1 cm of the paper's cascade
    twin, paper = (f[c].metrics["rms_position_error_m"] for c in ("twin", "paper"))
    assert not f["twin"].metrics["crashed"]
    assert twin <= paper + 0.01


def test_gust_aware_landing_by_hand() -> None:
    from sim.annular.gust import landing_descent_floor, landing_vertical_reference

    # 8 m/s of estimated wind needs 64 deg of steady tilt (> 15 deg): wait at 1.5 m
    assert landing_vertical_reference(M, G, 1.6, 0.5, -1.0, 8.0) == (1.5, 0.0)
    # 1 m/s needs 0.7 deg: the reference goes on, but the height error is at most 0.3 m
    # below, so the vehicle catches up at about 1 + (k_p / k_d) 0.3 = 1.6 m/s
    rz, rvz = landing_vertical_reference(M, G, 1.6, 0.5, -1.0, 1.0)
    assert (rz, rvz) == (pytest.approx(1.3), -1.0)
    # high above the hold height the wind does not stop the descent
    assert landing_vertical_reference(M, G, 5.0, 4.9, -1.0, 8.0) == (4.9, -1.0)
    # descending at 2 m/s with 1.2 m/s allowed: a_z is raised to k_d (2 - 1.2) = 6.4 m/s^2
    assert landing_descent_floor(G, -3.0, -2.0) == pytest.approx(DEFAULT_GAINS.k_pd * 0.8)
    assert landing_descent_floor(G, -3.0, -1.0) == -3.0


def test_moderate_seed_lands_without_crash() -> None:
    # `moderate` seed 16 hit the ground at 2.5 m/s with the first gust-aware landing (a
    # catch-up descent); issue 20: <= 5 % crashes in `moderate`. It must land, not hover on.
    f = fly(LINE, "white", seed=16, wind=load_scenario("moderate"))
    assert not f.metrics["crashed"]
    c = f.result.columns
    assert c["p_W_m_z"][-1] < 0.2  # on the ground at the end (rest height 0.10 m)
    assert f.result.max_impact_speed_mps < 2.5


def test_fly_refuses_a_controller_of_another_airframe() -> None:
    import subprocess
    import sys

    r = subprocess.run(
        [sys.executable, "-m", "server.cli", "fly", "missions/line.json", "--airframe", "white",
         "--controller", "thesis"],
        capture_output=True, text=True,
    )  # fmt: skip
    assert r.returncode == 2
    assert "field 'controller'" in r.stderr and "Traceback" not in r.stderr


def _lowest_point_m(z_m: float, tilt_rad: float, axis_deg: float) -> float:
    """Height (m) of the lowest wing contact point of white with the c.o.m. at ``z_m``,
    tilted by ``tilt_rad`` about the horizontal axis at ``axis_deg`` (a rotation matrix,
    independent of the controller's closed form)."""
    from scipy.spatial.transform import Rotation

    a = math.radians(axis_deg)
    R = Rotation.from_rotvec(tilt_rad * np.array([math.cos(a), math.sin(a), 0.0])).as_matrix()
    pts = white().contact_points_B_m @ R.T
    return z_m + float(pts[:, 2].min())


def test_ground_clearance_tilt_by_hand() -> None:
    from sim.annular.gust import TAKEOFF_GROUND_MARGIN_M, ground_clearance_tilt_rad

    p = white()
    r, c = 0.5 * p.wing_diameter_m, p.wing_chord_m
    # the trailing edge (0.75 c behind the c.o.m.) of a ring of radius r tilted 30 deg in its
    # own plane is 0.75 c cos 30 + r sin 30 below the c.o.m.: that height plus the margin
    # allows 30 deg (to the 1 deg grid of the search), 1 cm less does not
    z30 = TAKEOFF_GROUND_MARGIN_M + 0.75 * c * math.cos(math.radians(30)) + r * 0.5
    assert math.degrees(ground_clearance_tilt_rad(M, z30 + 1e-9)) == pytest.approx(30.0)
    assert math.degrees(ground_clearance_tilt_rad(M, z30 - 0.01)) < 30.0
    # standing on the ground: only the 3 deg floor; high up: the 85 deg end of the grid
    assert math.degrees(ground_clearance_tilt_rad(M, p.rest_height_m)) == pytest.approx(3.0)
    assert math.degrees(ground_clearance_tilt_rad(M, 2.0)) == pytest.approx(85.0)


@settings(max_examples=60, deadline=None)
@given(st.floats(0.2, 0.8), st.floats(0.0, 360.0))
def test_ground_clearance_tilt_keeps_the_ring_off_the_ground(z: float, axis: float) -> None:
    from sim.annular.gust import TAKEOFF_GROUND_MARGIN_M, ground_clearance_tilt_rad

    th = ground_clearance_tilt_rad(M, z)
    if th > math.radians(3.0):  # above the floor the bound is a real clearance
        assert _lowest_point_m(z, th, axis) >= TAKEOFF_GROUND_MARGIN_M - 1e-9


def test_takeoff_height_hold_ends_at_the_top_of_the_ground_layer_by_hand() -> None:
    from sim.annular.gust import (
        TAKEOFF_GROUND_MARGIN_M,
        ground_layer_height_m,
        takeoff_vertical_reference,
    )

    p = white()
    r, c = 0.5 * p.wing_diameter_m, p.wing_chord_m
    # GIVEN the ring's trailing edge, 0.75 c cos(theta) + r sin(theta) below the c.o.m. when
    # tilted theta in its own plane: at most hypot(0.75 c, r), at theta = atan(r / 0.75 c)
    # (inside the 0-85 deg search; the 1 deg grid costs < 1e-4 relative)
    theta = math.degrees(math.atan2(r, 0.75 * c))
    assert 0.0 < theta < 85.0
    h = TAKEOFF_GROUND_MARGIN_M + math.hypot(0.75 * c, r)
    # THEN the ground layer (no tilt reaches the ground margin above it) ends at h
    assert ground_layer_height_m(M) == pytest.approx(h, rel=1e-3)
    # WHEN lifted 0.45 m above a reference climbing at 2 m/s, above the layer; THEN the floor
    # stays at the layer's top (the PID brings the vehicle back down to its reference)
    assert takeoff_vertical_reference(M, h + 0.45, 0.2, 2.0) == (pytest.approx(h), 2.0)
    # ... and a reference already above the layer is tracked as it is
    assert takeoff_vertical_reference(M, h + 0.45, h + 0.1, 2.0) == (h + 0.1, 2.0)
    # ... and the floor is continuous at the layer's top: just below it, the vehicle's height
    z = h - 1e-6
    assert takeoff_vertical_reference(M, z, 0.2, 2.0) == (z, 2.0)


def test_takeoff_limits_by_hand() -> None:
    from sim.annular.gust import (
        TAKEOFF_CLIMB_ACCEL_G,
        ground_clearance_tilt_rad,
        takeoff_tilt_limit,
        takeoff_vertical_reference,
    )

    # lifted 0.2 m above a reference at 0.1 m that climbs at 0.3 m/s: hold the height
    assert takeoff_vertical_reference(M, 0.3, 0.1, 0.3) == (0.3, 0.3)
    assert takeoff_vertical_reference(M, 0.3, 0.1, -0.5) == (0.3, 0.0)
    assert takeoff_vertical_reference(M, 0.3, 0.5, 1.0) == (0.5, 1.0)  # below it: unchanged
    # 0.3 m up, climbing at 1 m/s (the climb-rate floor k_d (1 - v_z) is 0), 6 m/s^2
    # sideways asked: a_z is raised to 0.3 g and the thrust direction tilts exactly the
    # clearance bound, the direction of the command kept
    th = ground_clearance_tilt_rad(M, 0.3)
    ax, ay, az = takeoff_tilt_limit(M, G, 0.3, 1.0, 6.0, -6.0, 0.0)
    assert az == pytest.approx(TAKEOFF_CLIMB_ACCEL_G * g)
    assert math.atan2(math.hypot(ax, ay), az + g) == pytest.approx(th)
    assert ay / ax == pytest.approx(-1.0)
    # a command inside the bound is not touched (a calm take-off)
    assert takeoff_tilt_limit(M, G, 0.3, 0.0, 0.01, 0.0, 0.2) == (0.01, 0.0, 0.2)


def test_moderate_takeoff_in_a_crosswind_clears_the_ground() -> None:
    # `moderate` seed 34 (200-seed campaign before the gust-aware take-off): 7-8 m/s of
    # wind at take-off; the vehicle tilted 35 deg at 0.3 m height and hit the ground at
    # 1.56 s. With the ground-clearance tilt bound and the climb it must leave the ground
    # layer (above 1 m within 3 s) and fly the line to its landing
    f = fly(LINE, "white", seed=34, wind=load_scenario("moderate"))
    c = f.result.columns
    t, z = np.asarray(c["t_s"]), np.asarray(c["p_W_m_z"])
    assert np.nanmax(z[t <= 3.0]) > 1.0
    assert not f.metrics["crashed"]


# --------------------------------------------------------------- issue 20: moderate 95/120/91/109


def test_vertical_first_clamp_by_hand() -> None:
    from sim.annular.gust import vertical_first_clamp

    a = DEFAULT_GAINS.max_feedback_accel_mps2  # 2 g
    # 4 m of horizontal error (100 m/s^2 asked) beside a 6.4 m/s^2 climb: the climb is kept,
    # the horizontal part gets what is left of the 2 g, sqrt(a^2 - 6.4^2)
    ax, ay, az = vertical_first_clamp(100.0, 0.0, 6.4, a)
    assert az == 6.4 and ay == 0.0
    assert ax == pytest.approx(math.sqrt(a * a - 6.4 * 6.4))
    # the vertical alone beyond the bound is clamped, and nothing is left sideways
    assert vertical_first_clamp(3.0, 4.0, -30.0, a) == (0.0, 0.0, -a)
    # inside the bound: unchanged
    assert vertical_first_clamp(1.0, 2.0, 3.0, a) == (1.0, 2.0, 3.0)


def test_takeoff_climb_rate_floor_by_hand() -> None:
    from sim.annular.gust import TAKEOFF_MIN_CLIMB_MPS, takeoff_tilt_limit

    # 0.12 m up, sinking at 0.13 m/s, 6 m/s^2 sideways asked (the bound cuts it): a_z is
    # at least k_d (v_min - v_z) = 8 (1 + 0.13), more than the 0.3 g floor
    _, _, az = takeoff_tilt_limit(M, G, 0.12, -0.13, 6.0, 0.0, 0.0)
    assert az == pytest.approx(DEFAULT_GAINS.k_pd * (TAKEOFF_MIN_CLIMB_MPS + 0.13))
    # climbing faster than v_min: the 0.3 g floor is what is left
    _, _, az = takeoff_tilt_limit(M, G, 0.12, 2.0, 6.0, 0.0, 0.0)
    assert az == pytest.approx(0.3 * g)


def test_landing_horizontal_and_tilt_bounds_by_hand() -> None:
    from sim.annular.gust import (
        LANDING_MAX_HORIZONTAL_ERROR_M,
        landing_horizontal_reference,
        landing_tilt_bound,
    )

    # 2.8 m off the pad (3-4-5 triangle scaled) at 1.0 m: the reference is 0.3 m away along
    # the error; high up the reference is left alone
    rx, ry = landing_horizontal_reference(G, 0.0, 0.0, 1.0, 1.68, 2.24)
    assert math.hypot(rx, ry) == pytest.approx(LANDING_MAX_HORIZONTAL_ERROR_M)
    assert ry / rx == pytest.approx(2.24 / 1.68)
    assert landing_horizontal_reference(G, 0.0, 0.0, 5.0, 1.68, 2.24) == (1.68, 2.24)
    # 60 deg asked at 1 m in 1 m/s of estimated wind (trim 0.7 deg): cut to the 35 deg
    # hover bound, the azimuth kept; at 5 m nothing is cut
    th = math.radians(60.0)
    k = (math.sin(th) * 0.6, math.sin(th) * 0.8, math.cos(th))
    kb = landing_tilt_bound(M, G, 1.0, 1.0, k)
    assert math.degrees(math.acos(kb[2])) == pytest.approx(35.0)
    assert math.hypot(kb[0], kb[1]) ** 2 + kb[2] ** 2 == pytest.approx(1.0)
    assert kb[1] / kb[0] == pytest.approx(0.8 / 0.6)
    assert landing_tilt_bound(M, G, 5.0, 1.0, k) == k


def _ground_layer_top_m() -> float:
    """Height (m) above which white can tilt 85 deg with its ring 5 cm clear of the ground
    (rotation matrices, independent of the controller's search)."""
    return brentq(lambda z: _lowest_point_m(z, math.radians(85.0), 0.0) - 0.05, 0.1, 2.0)


@pytest.mark.parametrize("seed", [95, 120])
def test_moderate_takeoff_in_a_downdraft_climbs_out(seed: int) -> None:
    # `moderate` seeds 95 and 120 (issue 20, 200 seeds): 8-9 m/s of wind and a 2-4 m/s
    # downdraft at take-off. 95: a 0.3 g climb command held the vehicle at 0.12 m while it
    # drifted at 5.6 m/s, trailing edge into the ground at 1.5 s; 120: the 2 g feedback clamp
    # scaled the climb down with the 4 m of horizontal error, it sank from 0.27 m into the
    # ground at 1.9 s. Both must leave the ground layer (where the ring could touch at the
    # tilts a hover in that wind needs) within 2 s of the motors starting and fly the line
    f = fly(LINE, "white", seed=seed, wind=load_scenario("moderate"))
    c = f.result.columns
    t, z = np.asarray(c["t_s"]), np.asarray(c["p_W_m_z"])
    assert np.nanmax(z[t <= 3.0]) > _ground_layer_top_m()
    assert not f.metrics["crashed"]
    assert f.result.max_impact_speed_mps < 2.5  # the crash limit: a foam ring breaks


@pytest.mark.parametrize("seed", [91, 109])
def test_moderate_landing_after_a_gust_touches_down_slowly_and_level(seed: int) -> None:
    # `moderate` 91: 2.8 m off the pad when the gust ended, pulled across at 3 m/s while
    # descending at 1.2 m/s, touch-down at 3.2 m/s; 109: 3.5 m/s of wind and an updraft, the
    # wing allocation asked 50-69 deg below 1 m, ring on the ground at 51 deg. With the
    # bounded horizontal error (0.6 m/s of approach) and the hover tilt bound (35 deg) the
    # touch-down is below the 2.5 m/s crash speed and below 45 deg of tilt
    f = fly(LINE, "white", seed=seed, wind=load_scenario("moderate"))
    assert not f.metrics["crashed"]
    assert f.result.max_impact_speed_mps < 2.5
    assert f.result.columns["p_W_m_z"][-1] < 0.2  # on the ground (rest height 0.10 m)


def test_parameter_tables_are_made_once_per_parameter_object_and_match_the_geometry() -> None:
    # GIVEN the white airframe's parameters, packed twice (two flights) and with effects on
    from dataclasses import replace

    from sim.annular.model import parameter_tables
    from sim.effects.layout import NFX

    p = white()
    a, b = pack(p), pack(p, np.full(NFX, 0.01))
    # THEN both flights carry the same tables, computed once for the parameter object (the
    # second pack gets the kept arrays back), which depend on the geometry only
    kept = parameter_tables(p, a)
    assert parameter_tables(p, b)[0] is kept[0] and parameter_tables(p, b)[1] is kept[1]
    np.testing.assert_array_equal(a.hov_tilt_tab, kept[0])
    np.testing.assert_array_equal(b.hov_tilt_tab, kept[0])
    np.testing.assert_array_equal(a.clear_low_tab, kept[1])
    np.testing.assert_array_equal(b.clear_low_tab, kept[1])

    # AND the clearance table is min_j (r_z cos th - rho sin th) at 0, 1, ... 85 deg,
    # computed here for every point and tilt at once
    def lowest(r: np.ndarray) -> np.ndarray:
        th = np.radians(np.arange(86.0))[:, None]
        return np.min(r[:, 2] * np.cos(th) - np.hypot(r[:, 0], r[:, 1]) * np.sin(th), axis=1)

    np.testing.assert_allclose(a.clear_low_tab, lowest(p.contact_points_B_m), rtol=0, atol=1e-15)
    # AND a different parameter object (a wider ring) gets its own tables
    q = replace(p, wing_diameter_m=1.0)
    c = pack(q)
    assert parameter_tables(q, c)[1] is not kept[1]
    np.testing.assert_allclose(c.clear_low_tab, lowest(q.contact_points_B_m), rtol=0, atol=1e-15)
    assert c.clear_low_tab[45] < a.clear_low_tab[45]  # the wider ring reaches lower when tilted
