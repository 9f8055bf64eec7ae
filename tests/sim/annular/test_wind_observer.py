"""The wind observer and the restarted outer allocation (sim/annular/wind_observer.py,
sim/annular/allocation_outer.py): what they must do for the paper's cascade to fly in the
paper's own outdoor conditions (seed 000 Sec. 5: ~2 m/s mean, gusts to 5 m/s)."""

import math

import numpy as np
import pytest

from missions.scenarios import load_scenario
from missions.scenarios.schema import parse_scenario
from missions.schema import load_mission
from sim.annular.allocation_outer import air_frame, outer_allocation, solve_planar
from sim.annular.model import pack
from sim.annular.params import white
from sim.annular.wind_observer import aero_force_W
from sim.flight import fly
from sim.rotations import dot_t

M = pack(white())
LINE = load_mission("missions/line.json")
CIRCLE = load_mission("missions/circle.json")


def _yaw(psi: float):
    c, s = math.cos(psi), math.sin(psi)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _quat_mul(a, b):
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return (
        aw * bw - ax * bx - ay * by - az * bz,
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
    )


@pytest.mark.parametrize("psi_deg", [30.0, 90.0, 217.0])
def test_aero_force_is_frame_and_galilean_invariant(psi_deg):
    """Properties of any aerodynamic force, independent of how (11) and (26) are coded:
    it depends on the air velocity w - v only (Galilean), it turns with the whole scene
    (vehicle, velocity and wind yawed together by psi: F turns by psi), and it vanishes
    with the air at rest and the rotors stopped."""
    # GIVEN the vehicle pitched 80 deg toward +x, flying at 10 m/s into a 3 m/s cross wind
    th = math.radians(80.0)
    q = (math.cos(th / 2), 0.0, math.sin(th / 2), 0.0)  # rotation about +y by th
    v_W = np.array([10.0, 0.0, 0.0])
    wind_W = np.array([0.0, 3.0, 0.0])
    omega = np.full(4, 300.0)
    F = np.array(aero_force_W(M, q, tuple(v_W), (0.0, 0.0, 0.0), omega, tuple(wind_W)))
    assert np.linalg.norm(F) > 1.0  # a real force to compare
    # Galilean: the same air velocity from another ground speed and wind
    c = np.array([-4.0, 2.5, 1.0])
    F_c = aero_force_W(M, q, tuple(v_W + c), (0.0, 0.0, 0.0), omega, tuple(wind_W + c))
    assert np.array(F_c) == pytest.approx(F, abs=1e-9)
    # yawed scene: q_psi q, R v, R w  ->  R F
    psi = math.radians(psi_deg)
    R = _yaw(psi)
    q_psi = _quat_mul((math.cos(psi / 2), 0.0, 0.0, math.sin(psi / 2)), q)
    F_psi = aero_force_W(M, q_psi, tuple(R @ v_W), (0.0, 0.0, 0.0), omega, tuple(R @ wind_W))
    assert np.array(F_psi) == pytest.approx(R @ F, abs=1e-9)
    # still air, rotors stopped: no force
    F0 = aero_force_W(M, q, (1.0, 2.0, 0.0), (0.0, 0.0, 0.0), np.zeros(4), (1.0, 2.0, 0.0))
    assert np.array(F0) == pytest.approx(np.zeros(3), abs=1e-12)


def test_restart_finds_the_braking_solution_newton_misses():
    # GIVEN an air speed of 4 m/s and a command to brake at 8 m/s^2: more than drag and
    # thrust can give with k_B upright or forward, so the solution is pitched back
    # (alpha < -pi/2, the rotors pushing backwards); Newton is warm-started at alpha = -86 deg
    # with a small thrust, as after a gust has unloaded the rotors
    a_W = (-8.0, 0.0, 0.0)
    v_air = (4.0, 0.0, 0.0)
    T0, a0 = 0.5, -1.5
    f = (M.m * a_W[0], 0.0, M.m * M.g)
    i_A, _j, k_A, V = air_frame(v_air, f)
    qS = 0.5 * M.rho * V * V * M.S
    # WHEN Newton runs alone from that warm start it stalls (thrust clamped at 0)
    _T, _a, res_newton, _it = solve_planar(M, dot_t(f, i_A), dot_t(f, k_A), qS, T0, a0, 20, 1e-9)
    assert res_newton > 1e-3
    # THEN the allocation restarts from the alpha scan and realises the force exactly
    T, k_B, alpha, res = outer_allocation(M, a_W, v_air, T0, a0, 20, 1e-9)
    assert res < 1e-6
    assert alpha < -math.pi / 2
    assert T > 0.0
    assert math.isclose(math.hypot(*k_B), 1.0, rel_tol=1e-12)


def _steady(speed_mps: float, toward_deg: float):
    return parse_scenario(
        {
            "version": 1,
            "name": "steady-test",
            "description": "uniform steady wind, no turbulence",
            "mean": {"speed_mps": speed_mps, "toward_deg": toward_deg, "profile": "uniform"},
        },
        "<test>",
    )


def test_observer_converges_to_a_steady_cross_wind_in_cruise():
    # GIVEN a steady uniform 3 m/s wind blowing toward +y, across the east-west line
    f = fly(LINE, "white", seed=3, wind=_steady(3.0, 90.0))
    c = f.result.columns
    # WHEN the vehicle is in cruise (reference speed above 8 m/s) after the first second
    v_ref = np.hypot(c["v_ref_W_mps_x"], c["v_ref_W_mps_y"])
    t = c["t_s"]
    sel = (v_ref > 8.0) & (t > t[np.argmax(v_ref > 8.0)] + 1.0)
    assert sel.sum() > 100
    w_hat = np.stack([c[f"wind_hat_W_mps_{a}"][sel] for a in "xyz"], 1)
    # THEN its estimate is the true wind within 0.3 m/s (aeroelastic noise (17) and the
    # rotors' transient are what it cannot explain)
    err = np.linalg.norm(w_hat - np.array([0.0, 3.0, 0.0]), axis=1)
    assert np.median(err) < 0.3
    assert not f.metrics["crashed"]


@pytest.mark.parametrize("seed", [1, 11, 17])
def test_circle_in_paper_outdoor_wind_flies_with_the_observer(seed):
    # GIVEN the three worst seeds of the paper's still-air cascade on the circle in the
    # paper's outdoor conditions (with the plain Newton solve of (42) and no observer,
    # seed 1 crashed and 11 and 17 flew 4-8 m RMS off the circle with tilts past 150 deg;
    # the restarted solve alone brings them to 0.9-3 m)
    wind = load_scenario("paper-outdoor")
    on = fly(CIRCLE, "white", seed=seed, wind=wind).metrics
    off = fly(CIRCLE, "white", seed=seed, wind=wind, wind_observer=False).metrics
    # THEN with the observer the circle is flown: these are among the worst seeds of the
    # 100-seed campaign too (p95 0.25 m, worst 0.65 m RMS), so the bound is the worst case
    assert not on["crashed"]
    assert on["rms_position_error_m"] <= 0.8
    # and the paper's still-air allocation is measurably worse on the same seed
    assert off["crashed"] or off["rms_position_error_m"] > 1.2 * on["rms_position_error_m"]
