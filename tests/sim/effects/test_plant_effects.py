"""Plant effects in the compiled dynamics (sim.effects.kernel) and the airframe file.

Derivations in each test: with the nominal plant the effect vector must change nothing
(bit-identical); each effect changes the state derivative by exactly its defining formula
(sim.effects.layout) for a state chosen so the other terms are known.
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

from sim.annular.closed_loop import initial_state
from sim.annular.dynamics import derivative
from sim.annular.model import pack
from sim.annular.params import white
from sim.effects.layout import FX_COM, FX_MASS, FX_ROTOR_DRAG, FX_THRUST, NFX
from sim.effects.override import AirframeFileError, load_airframe, parse_airframe
from sim.effects.recording import apply_recording_effects


def _state(v=(0.0, 0.0, 0.0), omega=300.0):
    x = initial_state(4, np.array([0.0, 0.0, 20.0]))
    x[3:6] = v
    x[13:] = omega
    return x


def _dx(M, x):
    dx = np.empty_like(x)
    u = np.full(4, 6.0)
    derivative(M, x, u, np.zeros(3), np.zeros(3), np.zeros(3), dx)
    return dx


def test_zero_effect_vector_is_the_nominal_plant_bit_for_bit() -> None:
    p = white()
    M0 = pack(p)
    Mz = pack(p, np.zeros(NFX))
    assert not M0.fx_on and not Mz.fx_on
    x = _state(v=(4.0, -1.0, 0.5))
    assert np.array_equal(_dx(M0, x), _dx(Mz, x))


def test_mass_error_scales_the_acceleration_by_one_over_one_plus_delta() -> None:
    # m (1 + d) a' = F  and  m a = F  ->  a'_z + g = (a_z + g) / (1 + d)
    p = white()
    fx = np.zeros(NFX)
    fx[FX_MASS] = 0.1
    x = _state()
    a0 = _dx(pack(p), x)[5] + p.g_mps2
    a1 = _dx(pack(p, fx), x)[5] + p.g_mps2
    assert a1 == pytest.approx(a0 / 1.1, rel=1e-12)


def test_thrust_error_and_rotor_drag_add_their_formulas() -> None:
    p = dataclasses.replace(white(), rho_kgpm3=white().rho_kgpm3)
    x = _state(v=(3.0, 0.0, 0.0), omega=300.0)  # level attitude: body = world axes
    base = _dx(pack(p), x)
    fx = np.zeros(NFX)
    fx[FX_ROTOR_DRAG] = 1e-4
    d = _dx(pack(p, fx), x) - base
    # F = k sum|Omega| v_A/P,xy with v_A/P = -v (no rotation, no wind): -1e-4 * 1200 * 3 N
    assert d[3] * p.mass_kg == pytest.approx(-1e-4 * 4 * 300.0 * 3.0, rel=1e-9)
    fx = np.zeros(NFX)
    fx[FX_THRUST] = 0.05
    x2 = _state(omega=300.0)
    d2 = _dx(pack(p, fx), x2) - _dx(pack(p), x2)
    M = pack(p)
    T_one = M.k_rot * M.cT0 * (300.0 * M.R) ** 2  # (28) in hover
    assert d2[5] * p.mass_kg == pytest.approx(0.05 * 4 * T_one, rel=1e-9)


def test_com_offset_adds_force_cross_r() -> None:
    # M = F x r; in hover F = (0, 0, T): r = (0.01, 0, 0) gives M_y = -T r_x... F x r =
    # (F_y r_z - F_z r_y, F_z r_x - F_x r_z, F_x r_y - F_y r_x) = (0, T r_x, 0)
    p = white()
    fx = np.zeros(NFX)
    fx[FX_COM] = 0.01
    x = _state(omega=300.0)
    d = _dx(pack(p, fx), x) - _dx(pack(p), x)
    M = pack(p)
    T = 4 * M.k_rot * M.cT0 * (300.0 * M.R) ** 2
    assert d[11] * p.J_B_kgm2[1] == pytest.approx(T * 0.01, rel=1e-9)
    assert abs(d[10]) < 1e-12


def test_airframe_file_roundtrip_and_errors(tmp_path: Path) -> None:
    f = tmp_path / "a.yaml"
    f.write_text(
        "format: twin-airframe\nversion: 1\nbase: blue\nname: b2\n"
        "effects: {mass_error: {delta: 0.05}}\nrecording: {imu_bias: {b_x_mps2: 0.1}}\n"
    )
    spec = load_airframe(f)
    assert spec.name == "b2" and spec.params.mass_kg == white().mass_kg + 0.04
    fxv = spec.fx()
    assert fxv is not None and fxv[FX_MASS] == 0.05
    j = tmp_path / "b.json"
    j.write_text(json.dumps(spec.to_dict()))
    assert load_airframe(j).effects == spec.effects
    bad = {"format": "twin-airframe", "version": 1, "base": "white"}
    with pytest.raises(AirframeFileError, match=r"field 'effects\.warp_drive'"):
        parse_airframe({**bad, "effects": {"warp_drive": {"k": 1}}})
    with pytest.raises(AirframeFileError, match=r"field 'effects\.mass_error\.delta': value 'x'"):
        parse_airframe({**bad, "effects": {"mass_error": {"delta": "x"}}})
    with pytest.raises(AirframeFileError, match="field 'base'"):
        parse_airframe({**bad, "base": "green"})
    with pytest.raises(AirframeFileError, match=r"field 'params\.mass_kg'"):
        parse_airframe({**bad, "params": {"mass_kg": -1}})


def test_recording_effects() -> None:
    t = np.arange(0.0, 1.0, 0.01)
    cols = {"t_s": t, **{f"acc_B_mps2_{c}": np.zeros_like(t) for c in "xyz"},
            **{f"w_B_radps_{c}": t.copy() for c in "xyz"},
            **{f"q_WB_{c}": np.ones_like(t) * (1.0 if c == "w" else 0.0) for c in "wxyz"},
            "wind_W_mps_x": t}  # fmt: skip
    out = apply_recording_effects(cols, {"imu_bias": {"b_y_mps2": 0.2},
                                         "sensor_latency": {"tau_s": 0.05},
                                         "steady_wind": {"v_x_mps": 1.0}})  # fmt: skip
    assert np.allclose(out["acc_B_mps2_y"], 0.2)
    # a ramp delayed by 50 ms reads 0.05 less (after the first 50 ms)
    assert np.allclose(out["w_B_radps_x"][10:], t[10:] - 0.05)
    assert "wind_W_mps_x" not in out


# ----------------------------------------------------------------- dynamic plant effects


def _dx_eta(M, x, eta, u=None, wind=(0.0, 0.0, 0.0)):
    dx = np.empty_like(x)
    u = np.full(4, 6.0) if u is None else u
    derivative(M, x, u, np.asarray(wind, dtype=float), np.zeros(3), eta, dx)
    return dx


def test_effect_states_are_ignored_by_the_nominal_plant() -> None:
    # GIVEN the nominal plant and an eta array whose effect states hold nonsense
    # THEN the derivative is bit-identical to the one with the 3-entry noise array
    from sim.effects.kernel import initial_eta

    M0 = pack(white())
    x = _state(v=(4.0, -1.0, 0.5))
    eta = initial_eta(x, 4)
    eta[3:] = 123.0
    assert np.array_equal(_dx(M0, x), _dx_eta(M0, x, eta))


def test_motor_lag_makes_thrust_follow_the_lagged_speed() -> None:
    # GIVEN motor_lag on and the lagged speeds Omega_a = Omega / 2 in the states
    # THEN the vertical force is the thrust (28) at Omega / 2: a quarter of the nominal
    from sim.effects.kernel import advance_states, initial_eta
    from sim.effects.layout import FX_MOTOR_LAG

    p = white()
    fx = np.zeros(NFX)
    fx[FX_MOTOR_LAG] = 0.05
    M = pack(p, fx)
    x = _state(omega=300.0)
    eta = initial_eta(x, 4)
    eta[3:7] = 150.0
    a_z = (_dx_eta(M, x, eta)[5] + p.g_mps2) * p.mass_kg
    T_half = M.k_rot * M.cT0 * (150.0 * M.R) ** 2
    assert a_z == pytest.approx(4 * T_half, rel=1e-9)
    # WHEN the state is advanced for one time constant from 150 towards 300 rad/s
    h = 1e-3
    for _ in range(50):
        advance_states(M, x, np.zeros(3), eta, h)
    # THEN it has covered 1 - 1/e of the step (exact discretisation)
    assert eta[3] == pytest.approx(300.0 - 150.0 * np.exp(-1.0), rel=1e-9)


def test_battery_sag_terminal_voltage_satisfies_ohms_law() -> None:
    # V = V0 - R_int I with I = sum_i d_i i_i / eta, i_i = (d_i V - K_m Omega_i) / R_m
    from sim.effects.kernel import terminal_voltage
    from sim.effects.layout import FX_BATTERY

    p = white()
    fx = np.zeros(NFX)
    fx[FX_BATTERY] = 0.2
    M = pack(p, fx)
    u = np.array([6.0, 6.5, 5.5, 7.0])
    om = np.array([300.0, 320.0, 280.0, 340.0])
    V = terminal_voltage(M, u, om)
    d = u / M.V_batt
    # by hand: I is linear in V, so V = V0 - R_int I(V) has the closed form
    # V = (V0 + R_int K_m sum(d om) / (R_m eta)) / (1 + R_int sum(d^2) / (R_m eta))
    k = 0.2 / (M.R_m * M.eta_esc)
    V_hand = (M.V_batt + k * M.K_m * np.sum(d * om)) / (1.0 + k * np.sum(d * d))
    assert V == pytest.approx(V_hand, rel=1e-12)
    current = np.sum(d * (d * V_hand - M.K_m * om) / M.R_m) / M.eta_esc
    assert V_hand == pytest.approx(M.V_batt - 0.2 * current, rel=1e-12)  # Ohm's law
    assert V < M.V_batt
    # the motors get d_i V: the rotor accelerations fall by K_m (u_i - d_i V) / (R_m J_P)
    x = _state(omega=300.0)
    x[13:] = om
    dd = _dx_eta(pack(p), x, np.zeros(3), u) - _dx_eta(M, x, np.zeros(3), u)
    assert dd[13:] == pytest.approx(M.K_m * (u - d * V_hand) / (M.R_m * M.J_P), rel=1e-9)


def test_slipstream_adds_disc_loading_times_wing_coefficients() -> None:
    # GIVEN level attitude (k_B up) flying at 8 m/s along +x: v_A/B = (-8, 0, 0), alpha =
    # 90 deg; THEN dF = k T / (n pi R^2) V^2 / (V^2 + 4) S (C_D i_A + C_L k_A)
    from sim.annular.wing import drag_coeff, lift_coeff
    from sim.effects.kernel import SLIP_BLEND_MPS
    from sim.effects.layout import FX_SLIP

    p = white()
    fx = np.zeros(NFX)
    fx[FX_SLIP] = 0.4
    M = pack(p, fx)
    x = _state(v=(8.0, 0.0, 0.0), omega=300.0)
    d = (_dx_eta(M, x, np.zeros(3)) - _dx_eta(pack(p), x, np.zeros(3)))[3:6] * p.mass_kg
    T = 4 * M.k_rot * (M.cT0 * (300.0 * M.R) ** 2 + M.cTmu2 * 64.0)
    dq = 0.4 * T / (4 * np.pi * M.R**2) * 64.0 / (64.0 + SLIP_BLEND_MPS**2)
    a = np.pi / 2
    # i_A = (-1, 0, 0); k_A = i_A x j_A with j_A = (0, -1, 0): k_A = (0, 0, 1)
    expect = dq * M.S * np.array([-drag_coeff(M, a), 0.0, lift_coeff(M, a)])
    assert d == pytest.approx(expect, rel=1e-9, abs=1e-12)


def test_hysteresis_lift_uses_the_lagged_angle() -> None:
    # GIVEN aero_hysteresis with alpha_e = alpha - 0.1 rad in the state
    # THEN the lift changes by (C_L(alpha_e) - C_L(alpha)) qS along k_A
    from sim.annular.wing import lift_coeff
    from sim.effects.kernel import initial_eta
    from sim.effects.layout import FX_HYST

    p = white()
    fx = np.zeros(NFX)
    fx[FX_HYST] = 0.05
    M = pack(p, fx)
    x = _state(v=(8.0, 0.0, 0.0), omega=300.0)
    eta = initial_eta(x, 4)
    a = np.pi / 2
    eta[7] = a - 0.1
    d = (_dx_eta(M, x, eta) - _dx_eta(pack(p), x, np.zeros(3)))[3:6] * p.mass_kg
    qS = 0.5 * M.rho * 64.0 * M.S
    assert d[2] == pytest.approx((lift_coeff(M, a - 0.1) - lift_coeff(M, a)) * qS, rel=1e-9)
    assert d[0] == pytest.approx(0.0, abs=1e-12)


def test_new_effects_parse_from_an_airframe_file() -> None:
    spec = parse_airframe({"format": "twin-airframe", "version": 1, "base": "white",
                           "effects": {"motor_lag": {"tau_s": 0.03},
                                       "battery_sag": {"R_int_ohm": 0.1},
                                       "aero_hysteresis": {"tau_s": 0.05},
                                       "slipstream_on_wing": {"k": 0.3}}})  # fmt: skip
    from sim.effects.layout import FX_BATTERY, FX_HYST, FX_MOTOR_LAG, FX_SLIP

    fxv = spec.fx()
    assert fxv is not None
    assert (fxv[FX_MOTOR_LAG], fxv[FX_BATTERY], fxv[FX_HYST], fxv[FX_SLIP]) == (
        0.03,
        0.1,
        0.05,
        0.3,
    )


def test_excitation_yaw_reference_is_smooth_and_reaches_the_amplitude() -> None:
    # the minimum-jerk quintic: |psi'| <= 15/8 A / T, and psi reaches +-A
    from sim.effects.excitation import doublets, low_hover
    from sim.trajectory.reference import PHASE_HOVER

    e = doublets()
    ref = e.reference(white().envelope)
    A = np.radians(e.yaw_deg)
    assert ref.psi_rad.max() == pytest.approx(A, rel=1e-6)
    assert ref.psi_rad.min() == pytest.approx(-A, rel=1e-6)
    rate = np.diff(ref.psi_rad) * ref.rate_hz
    assert np.max(np.abs(rate)) <= 15.0 / 8.0 * (2 * A) / e.yaw_time_s * 1.001
    g = low_hover().reference(white().envelope)
    assert g.p_W_m[:, 2].max() == pytest.approx(3.0, abs=1e-9)
    hov = g.phase == PHASE_HOVER
    assert np.min(g.p_W_m[hov, 2]) == pytest.approx(0.25, abs=1e-9)
