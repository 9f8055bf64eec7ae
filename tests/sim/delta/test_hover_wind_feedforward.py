"""Hover in a forecast wind (issue 9): the wind-force tilt of the hover flatness
(sim/delta/flatness.py), the side force in spanwise flow (sim/delta/model.py), the outer
loop's n_theta for any attitude (sim/delta/transition.py), the edge-on heading of the
inspection's free hover work and the pitch-gain margin of the hover design.

Each test flies a 20 s hover of the compiled loop (0.3 s of wall time) or evaluates the
loads directly; the expectations are derived in the tests.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import sim.delta.closed_loop as cl
from sim.delta.mission import HOVER_PITCH_CROSSOVER_SCALE
from sim.delta.model import loads, mrp_dcm, pack
from sim.delta.params import DeltaParams
from sim.delta.plan import DeltaPlan, retune_pitch
from sim.delta.simulate import simulate_plan
from sim.delta.transition import R_ob_course_pitch, normal_sensitivity, normal_sensitivity_R
from sim.delta.trim import solve_hover
from sim.delta.turbine import at_rest, edge_on_profile, hover_block, wind_NED
from sim.wind.kernel import constant_wind

P = DeltaParams()
M = pack(P)
N = 20 * 500 + 1


def _hover(wind_toward_ENU: tuple[float, float, float], forecast: bool, scale: float = 1.0,
           kick_radps: float = 0.0, crossover: float = 1.0) -> tuple[bool, float]:  # fmt: skip
    """Hold (N, E, D) = (0, 0, -60) with the belly facing north (phi = 0) for 20 s in a
    constant wind, the missions' pitch PID (the thesis's re-tuned for HOVER_PITCH_CROSSOVER_SCALE
    of its crossover) re-tuned again by ``crossover`` (retune_pitch: 1 / the scale gives the
    thesis's), then all three gains times ``scale``; returns (crashed, max position error
    after 1 s)."""
    pos = np.tile([0.0, 0.0, -60.0], (N, 1))
    z = np.zeros((N, 3))
    m, seq = constant_wind(wind_toward_ENU)
    phase = np.full(N, 2, dtype=np.int64)
    r, a, ph, x0 = hover_block(P, pos, z, z, np.zeros((3, N)), phase, True,
                                wind_NED(m, pos) if forecast else None)  # fmt: skip
    retune_pitch(r, crossover)
    r[:, cl.R_KP + 2] *= scale
    r[:, cl.R_KI + 2] *= scale
    r[:, cl.R_KD + 2] *= scale
    x = at_rest(x0)
    x[10] += kick_radps
    res = simulate_plan(P, DeltaPlan(np.arange(N) / 500.0, r, x, a, ph, "test"), m, seq)
    c = res.columns
    e = np.linalg.norm(np.stack([c[f"p_W_m_{k}"] - c[f"p_ref_W_m_{k}"] for k in "xyz"], 1), axis=1)
    return res.crashed, float(e[500:].max()) if e.size > 500 else math.inf


@pytest.mark.parametrize("toward_north", [True, False])
def test_face_on_wind_is_held_with_the_wind_force_tilt(toward_north: bool) -> None:
    # GIVEN 3.5 m/s of steady wind normal to the wing (on the back when blowing north, on
    # the belly when blowing south), at the ~3.5 m/s the elevons balance without tilting;
    # WHEN the hover is planned with the forecast (air-relative inputs and the thrust axis
    # tilted against the wing's normal force) THEN it holds within a centimetre; planned
    # for still air the feedback alone leaves it 20x further off (measured 0.22 m with the
    # re-tuned pitch PID; the earlier halved gains diverged within 20 s)
    v = (0.0, 3.5 if toward_north else -3.5, 0.0)
    crashed, err = _hover(v, forecast=True)
    assert not crashed and err < 0.01
    crashed_calm_plan, err_calm_plan = _hover(v, forecast=False)
    assert crashed_calm_plan or err_calm_plan > 0.1


def test_spanwise_flow_has_no_side_force_jump() -> None:
    # GIVEN pure spanwise flow (3 m/s along y_B), where alpha = atan2(v_z, v_x) is the
    # direction of two vanishing components; WHEN v_x, v_z flip sign by 1e-6 m/s THEN the
    # body force changes by O(1e-6) N, not by the side force's sin(beta) share (listing:
    # 2 |F_y sin(beta)| ~ 0.3 N); and with v_y = 0 the loads are the listing's (the fade
    # multiplies sin(beta) = 0)
    tr = solve_hover(P, 60.0)
    R = mrp_dcm(tr.x[6], tr.x[7], tr.x[8])
    u = tuple(tr.u)
    w0 = (0.0, 0.0, 0.0)
    Fa, _ta, _aa = loads(M, R, (1e-6, 3.0, 1e-6), w0, u)
    Fb, _tb, _ab = loads(M, R, (-1e-6, 3.0, -1e-6), w0, u)
    assert max(abs(a - b) for a, b in zip(Fa, Fb, strict=True)) < 1e-4
    # listing at v_y = 0: drag and lift rotated by R_a^b only
    vb = (5.0, 0.0, 1.0)
    F, _t, aux = loads(M, R, vb, w0, u)
    F0, _t0, _a0 = loads(M, R, (5.0, 0.0, 1.0 + 1e-12), w0, u)
    assert aux[2] == 0.0 and max(abs(a - b) for a, b in zip(F, F0, strict=True)) < 1e-9


@pytest.mark.parametrize(("chi", "theta", "v"), [
    (0.0, math.pi / 2, (0.0, 0.0, 0.0)),
    (0.3, 1.3, (2.0, 0.0, 0.0)),
    (1.0, 0.9, (6.0, 0.0, 0.0)),
    (math.pi / 2, 1.5, (0.0, 2.0, -1.0)),
])  # fmt: skip
def test_normal_sensitivity_for_any_attitude_equals_the_longitudinal_one(
    chi: float, theta: float, v: tuple[float, float, float]
) -> None:
    # GIVEN R_b^o = R_z(chi) R_y(theta) (the unified map's attitudes) THEN the body-y
    # perturbation of normal_sensitivity_R (and normal_sensitivity, which uses it) equals
    # the derivative in theta written out here: -d/dtheta (z_B,ref . R^T F(theta)) / m by a
    # central difference of the loads; at hover it is about g (thrust tilt only)
    V = np.array([v])
    u = np.array([[0.0, 0.0, 0.5, 0.5]])
    a = np.zeros(1)
    b = np.zeros(1)
    normal_sensitivity(M, V, np.array([chi]), np.array([theta]), u, a)
    normal_sensitivity_R(M, np.array([R_ob_course_pitch(chi, theta)]), V, u, b)
    z_ref = np.array(R_ob_course_pitch(chi, theta)).reshape(3, 3)[2]
    h = 1e-5
    proj = []
    for th in (theta + h, theta - h):
        R = np.array(R_ob_course_pitch(chi, th)).reshape(3, 3)
        F, _t, _a = loads(M, tuple(R.ravel()), tuple(R @ V[0]), (0.0, 0.0, 0.0), tuple(u[0]))
        proj.append(z_ref @ (R.T @ np.array(F)))
    expected = -(proj[0] - proj[1]) / (2.0 * h * M.m)
    assert b[0] == pytest.approx(expected, rel=1e-6)
    assert a[0] == pytest.approx(expected, rel=1e-6)
    if v == (0.0, 0.0, 0.0):
        assert b[0] == pytest.approx(P.g_mps2, rel=0.05)


def test_edge_on_profile_keeps_the_span_along_the_air_met() -> None:
    # GIVEN a 2.5 m/s wind toward north and a reference turning from rest into a 2 m/s
    # move toward the south-east; WHEN the heading follows edge_on_profile THEN the belly
    # z_B = (cos phi, -sin phi) is perpendicular to w - V at every sample, and phi is
    # continuous (no pi flips)
    n = 2001
    t = np.linspace(0.0, 4.0, n)
    s = np.clip(t / 3.0, 0.0, 1.0)
    V = np.zeros((n, 3))
    V[:, 0] = -2.0 * s * math.cos(math.pi / 4)
    V[:, 1] = 2.0 * s * math.sin(math.pi / 4)
    w = np.tile([2.5, 0.0, 0.0], (n, 1))
    phi = edge_on_profile(w, V, 0.0, float(t[1] - t[0]))
    belly = np.stack([np.cos(phi[0]), -np.sin(phi[0])], axis=1)
    air = (w - V)[:, :2]
    assert np.abs(np.einsum("ni,ni->n", belly, air)).max() < 1e-9
    assert np.abs(np.diff(phi[0])).max() < 0.01


def test_mission_pitch_gains_leave_a_gain_margin() -> None:
    # GIVEN a calm hover kicked by 0.05 rad/s of pitch rate (500 Hz control, 600 deg/s
    # elevons); WHEN the pitch PID of the thesis's hover design is raised by 20 % it
    # diverges (about 1 dB of rate-limited gain margin); the missions' re-tuned gains hold
    # at twice their value (6 dB)
    thesis = 1.0 / HOVER_PITCH_CROSSOVER_SCALE
    crashed_thesis, _e = _hover((0.0, 0.0, 0.0), False, crossover=thesis, kick_radps=0.05)
    assert not crashed_thesis
    crashed_thesis_up, _e = _hover((0.0, 0.0, 0.0), False, scale=1.2, crossover=thesis,
                                   kick_radps=0.05)  # fmt: skip
    assert crashed_thesis_up
    crashed_mission, err = _hover((0.0, 0.0, 0.0), False, scale=2.0, kick_radps=0.05)
    assert not crashed_mission and err < 0.05
