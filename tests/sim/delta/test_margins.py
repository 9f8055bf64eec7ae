"""Loop margins of the delta wing (sim.delta.margins, twin margins --airframe delta).

The discrete-time loop reader is checked on loops whose margins follow by hand from the
seed's Bode design (seed 001 (5.11)-(5.16)): a PID tuned by (5.13)-(5.16) on a double
integrator crosses over at w_gc = 3 / (delta t_s) with the phase margin phi_m of (5.12);
its real derivative (5.9) and the control period's hold then take phase that a continuous
formula gives. The Nyquist margins are then checked against the closed loop's own poles
(two independent computations), and the delta's hover and cruise loops against the design
they came from.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
from collections.abc import Callable

import numpy as np
import pytest

from sim.delta.design import Design, bode_pid
from sim.delta.margins import (
    CHANNELS,
    closed_loop_matrix,
    delta_margins,
    loop_at_a_time,
    operating_point_margins,
)
from sim.delta.params import DeltaParams

# seed 001 Sec. 5.1.1: t_s,5% = 0.15 s, M_p = 10 % (listing A.4 l.35-37)
TS5_S, MP = 0.15, 0.10
DELTA = math.log(1 / MP) / math.sqrt(math.pi**2 + math.log(1 / MP) ** 2)  # (5.11): 0.5912
W_GC = 3.0 / (DELTA * TS5_S)  # (5.12): 33.83 rad/s
PHI_M = math.atan(2 * DELTA / math.sqrt(math.sqrt(1 + 4 * DELTA**4) - 2 * DELTA**2))  # 58.6 deg


def double_integrators(b: tuple[float, ...], T_L: float) -> Design:
    """Four decoupled plants y_i'' = b_i u_i (state (y, y') per channel), each PID tuned by
    (5.13)-(5.16) at W_GC on G_i(j w) = -b_i / w^2, K_raw = I."""
    n = 2 * len(b)
    A = np.zeros((n, n))
    B = np.zeros((n, 4))
    C = np.zeros((4, n))
    kp, ki, kd = np.zeros(4), np.zeros(4), np.zeros(4)
    for i, bi in enumerate(b):
        A[2 * i, 2 * i + 1] = 1.0
        B[2 * i + 1, i] = bi
        C[i, 2 * i] = 1.0
        kp[i], ki[i], kd[i] = bode_pid(complex(-bi / W_GC**2), W_GC, PHI_M)
    return Design(np.eye(4), np.eye(4), kp, ki, kd, T_L, W_GC, A, B, C)


def _margin_by_bisection(L: Callable[[float], complex]) -> tuple[float, float]:
    """(phase margin deg, crossover rad/s) of the loop ``L(w)``; |L| falls through 1 once
    between 1 and 1000 rad/s (a PID on a double integrator)."""
    lo, hi = 1.0, 1000.0
    for _ in range(200):
        mid = math.sqrt(lo * hi)
        lo, hi = (mid, hi) if abs(L(mid)) > 1 else (lo, mid)
    w = math.sqrt(lo * hi)
    return 180.0 + math.degrees(np.angle(L(w))), w


def continuous_margin(d: Design, i: int, delay_s: float) -> tuple[float, float]:
    """Channel i by hand in continuous time: L(j w) = (k_p + k_i / (j w) + k_d j w /
    (1 + j w T_L)) b / (j w)^2 exp(-j w delay)."""
    b = d.B[2 * i + 1, i]

    def L(w: float) -> complex:
        s = 1j * w
        pid = d.kp[i] + d.ki[i] / s + d.kd[i] * s / (1 + s * d.T_L)
        return complex(pid * b / s**2 * np.exp(-s * delay_s))

    return _margin_by_bisection(L)


def sampled_margin(d: Design, i: int, T_s: float) -> tuple[float, float]:
    """Channel i by hand in discrete time: the controller's backward-Euler PID (s ->
    (1 - 1/z) / T in the integrator and the real derivative) on the zero-order-hold
    double integrator b T^2 (z + 1) / (2 (z - 1)^2), at z = exp(j w T)."""
    b = d.B[2 * i + 1, i]

    def L(w: float) -> complex:
        z = np.exp(1j * w * T_s)
        s_be = (1 - 1 / z) / T_s
        pid = d.kp[i] + d.ki[i] / s_be + d.kd[i] * s_be / (1 + s_be * d.T_L)
        return complex(pid * b * T_s**2 * (z + 1) / (2 * (z - 1) ** 2))

    return _margin_by_bisection(L)


def test_bode_design_margin_is_the_seeds_spec() -> None:
    # GIVEN four double integrators with PIDs tuned by (5.13)-(5.16), no derivative filter
    # and a control period far below 1 / w_gc
    d = double_integrators((1.0, 20.0, 0.3, 5.0), T_L=1e-9)
    # WHEN the discrete loops are read
    op = operating_point_margins(d, "test", T_s=1e-5)
    # THEN each crosses over at w_gc with phi_m (58.6 deg), as (5.12) designs
    assert math.degrees(PHI_M) == pytest.approx(58.6, abs=0.1)
    for ch in CHANNELS:
        m = op.loops[ch]
        assert m.crossover_radps == pytest.approx(W_GC, rel=2e-3), ch
        assert m.phase_margin_deg == pytest.approx(math.degrees(PHI_M), abs=0.1), ch


@pytest.mark.parametrize("T_s", [1e-4, 1.0 / 500.0])
def test_real_derivative_and_hold_take_the_phase_a_hand_formula_gives(T_s: float) -> None:
    # GIVEN the same loops with the controller's real derivative T_L = 1 / (5 w_gc) (Sec.
    # 5.1.1) sampled at T_s
    d = double_integrators((1.0, 20.0, 0.3, 5.0), T_L=1.0 / (5.0 * W_GC))
    op = operating_point_margins(d, "test", T_s=T_s)
    pm_z, w_z = sampled_margin(d, 0, T_s)
    pm_c, w_c = continuous_margin(d, 0, T_s / 2)
    # THEN the discrete margin is the sampled loop's by hand; to first order in w T it is
    # the continuous one with the hold's half-period delay (the backward-Euler PID's own
    # phase error is second order here: ~1.7 deg at 500 Hz)
    for ch in CHANNELS:
        m = op.loops[ch]
        assert m.phase_margin_deg == pytest.approx(pm_z, abs=0.05), ch
        assert m.crossover_radps == pytest.approx(w_z, rel=2e-3), ch
        assert m.phase_margin_deg == pytest.approx(pm_c, abs=max(0.05, 1000 * T_s)), ch
        assert m.crossover_radps == pytest.approx(w_c, rel=0.02), ch
    # the filter alone costs ~11 deg of the designed 58.6
    pm_nofilter, _ = continuous_margin(double_integrators((1.0,) * 4, 1e-12), 0, 0.0)
    assert pm_nofilter - continuous_margin(d, 0, 0.0)[0] > 8.0


def test_loop_at_a_time_by_hand() -> None:
    # GIVEN a diagonal loop matrix: each broken loop is its own diagonal element
    rng = np.random.default_rng(3)
    D = np.zeros((5, 4, 4), dtype=complex)
    for k in range(4):
        D[:, k, k] = rng.normal(size=5) + 1j * rng.normal(size=5)
    for i in range(4):
        np.testing.assert_allclose(loop_at_a_time(D, i), D[:, i, i])
    # GIVEN coupling between channels 0 and 1 only: l_0 = L00 - L01 L10 / (1 + L11)
    L = D.copy()
    L[:, 0, 1] = 0.7 + 0.2j
    L[:, 1, 0] = -0.4 + 1.1j
    expect = L[:, 0, 0] - L[:, 0, 1] * L[:, 1, 0] / (1 + L[:, 1, 1])
    np.testing.assert_allclose(loop_at_a_time(L, 0), expect, rtol=1e-12)


@pytest.fixture(scope="module")
def hover_design() -> Design:
    from sim.delta.design import design
    from sim.delta.model import pack
    from sim.delta.trim import solve_hover

    p = DeltaParams()
    t = solve_hover(p)
    return design(pack(p), t.x, t.u, 1.0, 0.0)


def _radius(d: Design, gains: tuple[np.ndarray, np.ndarray, np.ndarray]) -> float:
    eig = np.abs(np.linalg.eigvals(closed_loop_matrix(d, *gains, 1.0 / 500.0)))
    return float(eig[np.abs(eig - 1.0) > 1e-6].max())


@pytest.mark.parametrize("ch", [0, 2])
def test_gain_margins_agree_with_the_closed_loop_poles(hover_design: Design, ch: int) -> None:
    # Scaling channel ch's PID by k scales its broken loop l_ch by k (row ch of L), so the
    # closed loop (eigenvalues of the 24-state matrix, not the Nyquist reading) must turn
    # unstable just past 10^(GM / 20) and just below 10^(-GRM / 20).
    d = hover_design
    m = operating_point_margins(d, "hover").loops[CHANNELS[ch]]
    assert _radius(d, (d.kp, d.ki, d.kd)) < 1.0

    def scaled(k: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        out = (d.kp.copy(), d.ki.copy(), d.kd.copy())
        for g in out:
            g[ch] *= k
        return out

    for margin_dB, sign in ((m.gain_margin_dB, 1.0), (m.gain_reduction_margin_dB, -1.0)):
        assert math.isfinite(margin_dB)
        assert _radius(d, scaled(10 ** (sign * (margin_dB - 0.3) / 20))) < 1.0
        assert _radius(d, scaled(10 ** (sign * (margin_dB + 0.3) / 20))) > 1.0


def test_delta_loops_in_hover_and_cruise() -> None:
    # GIVEN the delta's designs (Sec. 5.1) at the hover trim and the 20 m/s cruise trim
    hov_missions, hov_design, cruise_missions, cruise = delta_margins(DeltaParams())
    # THEN with the design's own gains every loop is close to the bode-tuned double
    # integrator with the real derivative and the 500 Hz hold (the hover plant seen by the
    # decoupled PIDs at w_gc is an inertia; the cruise adds aerodynamic stiffness and
    # damping that change it by little at 36 rad/s), and meets >= 6 dB, >= 45 deg
    ref_pm, ref_w = sampled_margin(double_integrators((1.0,) * 4, 1 / (5 * W_GC)), 0, 2e-3)
    for op in (hov_design, cruise):
        assert op.spectral_radius is not None and op.spectral_radius < 1.0
        for ch, m in op.loops.items():
            assert m.phase_margin_deg == pytest.approx(ref_pm, abs=2.0), (op.operating_point, ch)
            assert m.crossover_radps == pytest.approx(ref_w, rel=0.03), (op.operating_point, ch)
            assert min(m.gain_margin_dB, m.gain_reduction_margin_dB) >= 6.0
            assert m.phase_margin_deg >= 45.0
    # the missions re-tune the hover pitch PID for half the crossover (sim.delta.mission.
    # HOVER_PITCH_CROSSOVER_SCALE): by hand, (5.13)-(5.16) at w_gc / 2 on the inertia, with
    # the same real derivative and hold, crosses over near w_gc / 2 with phi_m minus less
    # filter lag than at w_gc, so above 45 deg
    pitch = hov_missions.loops["pitch"]
    d2 = double_integrators((1.0,) * 4, 1 / (5 * W_GC))
    for i in range(4):
        d2.kp[i], d2.ki[i], d2.kd[i] = bode_pid(complex(-1.0 / (W_GC / 2) ** 2), W_GC / 2, PHI_M)
    half_pm, half_w = sampled_margin(d2, 0, 2e-3)
    assert pitch.crossover_radps == pytest.approx(half_w, rel=0.03)
    assert pitch.phase_margin_deg == pytest.approx(half_pm, abs=2.0)
    assert pitch.phase_margin_deg >= 45.0
    assert min(pitch.gain_margin_dB, pitch.gain_reduction_margin_dB) >= 6.0
    assert hov_missions.loops["roll"] == hov_design.loops["roll"]
    # and the twin's missions re-tune the thrust PID (the position along the nose axis, a
    # mass 1 / m in both trims) for a fifth (sim.delta.mission.THRUST_CROSSOVER_SCALE): by
    # hand the same rule at w_gc / 5, where the 2 ms hold and the filter take still less
    for op in (hov_missions, cruise_missions):
        thrust = op.loops["thrust"]
        d5 = double_integrators((1.0,) * 4, 1 / (5 * W_GC))
        for i in range(4):
            g5 = complex(-1.0 / (W_GC / 5) ** 2)
            d5.kp[i], d5.ki[i], d5.kd[i] = bode_pid(g5, W_GC / 5, PHI_M)
        fifth_pm, fifth_w = sampled_margin(d5, 0, 2e-3)
        assert thrust.crossover_radps == pytest.approx(fifth_w, rel=0.05), op.operating_point
        assert thrust.phase_margin_deg >= 45.0 and fifth_pm >= 45.0
        assert min(thrust.gain_margin_dB, thrust.gain_reduction_margin_dB) >= 6.0
        assert op.spectral_radius is not None and op.spectral_radius < 1.0
    # the other loops barely see it (cruise couples the thrust and pitch channels a little)
    for ch in ("roll", "pitch", "yaw"):
        a, b = cruise_missions.loops[ch], cruise.loops[ch]
        assert a.phase_margin_deg == pytest.approx(b.phase_margin_deg, abs=0.01), ch
        assert a.gain_margin_dB == pytest.approx(b.gain_margin_dB, abs=0.01), ch


def test_twin_margins_command_for_the_delta() -> None:
    out = subprocess.run(
        [sys.executable, "-m", "server.cli", "margins", "--airframe", "delta", "--json"],
        capture_output=True, text=True, check=True,
    )  # fmt: skip
    doc = json.loads(out.stdout.strip().splitlines()[-1])
    names = [p["operating_point"] for p in doc["operating_points"]]
    assert len(names) == 4 and names[-1] == "cruise 20 m/s, design gains"
    for pt in doc["operating_points"]:
        assert set(pt["loops"]) == set(CHANNELS)
        assert pt["closed_loop_stable"] is True
    assert doc["all_meet_6dB_45deg"] is True
