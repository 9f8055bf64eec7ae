"""Table 1 power check, inertia estimate, and robustness to random upsets."""

import math
from dataclasses import replace

import numpy as np
import pytest

from sim.annular.params import blue, white
from sim.annular.power import solve_trim
from sim.annular.table1 import table1_check
from sim.annular.upsets import run_upset_campaign

LEVEL_BAND = {"white": (1.10, 1.25), "blue": (1.10, 1.25)}
"""Measured band of predicted / Table 1 level-flight power at 10 m/s (commit of issue 18:
white 161.2 / 139 = 1.159, blue 117.2 / 100 = 1.172). The model draws more than the paper
measured for the reasons of ``sim.annular.table1.MORE_POWER_REASONS`` (axial inflow
lambda_c ~ 0.19 nearly cancelling thrust (28), the Table 3 torque map (33) beyond its fit,
one efficiency calibrated in hover). If a model change moves the ratio out of the band,
re-measure and update the band and docs/annular-model.md: closer to 1 is progress."""


@pytest.mark.parametrize("p", [white(), blue()], ids=lambda p: p.airframe_id)
def test_hover_calibration_residual_and_level_flight_in_its_measured_band(p):
    t = table1_check(p)
    # calibration: the residual of the one calibrated efficiency, not a prediction
    assert abs(t["hover_calibration_residual_W_per_kg"]) < 1e-9
    assert 0.0 < t["esc_efficiency"] < 1.0  # a physical efficiency came out of it
    assert t["trim_residual"] < 1e-9
    # the level-flight figure is a prediction: a measured band around Table 1, with reason
    lo, hi = LEVEL_BAND[p.airframe_id]
    assert lo <= t["level_specific_power_W_per_kg"] / t["table1_level_W_per_kg"] <= hi


def test_hover_rotor_speed_is_the_closed_form_of_28():
    # hover, no inflow: n k c_PT0 (Omega R)^2 = m g  (28) with lambda_c = mu = 0
    # with the common factor k = rho (pi R)^2 / 2 of (28)-(33)
    p = white()
    k = 0.5 * p.rho_kgpm3 * (math.pi * p.rotor_radius_m) ** 2
    omega = math.sqrt(p.mass_kg * p.g_mps2 / (p.n_rotors * p.rotor.c_PT_0 * k))
    omega /= p.rotor_radius_m
    assert table1_check(p)["hover_rotor_radps"] == pytest.approx(omega, rel=1e-6)


def test_table1_sentence_is_computed_from_the_numbers():
    """Change the efficiency (dataclasses.replace on the frozen params): level power scales
    as 1 / eta (power = sum(u i) / eta), so the verdict and the difference change with it."""
    p = white()
    base = table1_check(p)
    pred, meas = base["level_specific_power_W_per_kg"], base["table1_level_W_per_kg"]
    assert "is more than Table 1 measured" in base["explanation"]
    assert f"difference {pred - meas:+.1f} W/kg" in base["explanation"]
    assert "lambda_c" in base["explanation"] and "(28)" in base["explanation"]
    # 40 % more efficient: 161.2 / 1.4 = 115.1 W/kg, now less than 139
    better = table1_check(replace(p, esc_efficiency=p.esc_efficiency * 1.4))
    assert better["level_specific_power_W_per_kg"] == pytest.approx(pred / 1.4, rel=1e-9)
    assert "is less than Table 1 measured" in better["explanation"]
    assert f"difference {pred / 1.4 - meas:+.1f} W/kg" in better["explanation"]
    assert "(28)" not in better["explanation"]  # the reasons for "more" are not given
    # an efficiency that lands on Table 1 exactly: "agrees"
    exact = table1_check(replace(p, esc_efficiency=p.esc_efficiency * pred / meas))
    assert "agrees with Table 1 within 5%" in exact["explanation"]
    assert "difference +0.0 W/kg" in exact["explanation"] or "-0.0 W/kg" in exact["explanation"]


def test_blue_wing_is_more_efficient_than_white_as_in_table1():
    w = table1_check(white())["level_specific_power_W_per_kg"]
    b = table1_check(blue())["level_specific_power_W_per_kg"]
    assert b < w
    # Table 1: 139 / 100 = 1.39; the model's ratio is within 10 % of it
    assert w / b == pytest.approx(139.0 / 100.0, rel=0.10)


def test_level_trim_balances_forces_and_moments():
    p = white()
    t = solve_trim(p, 8.0)
    assert t.residual < 1e-9
    assert 0.0 < t.alpha_rad < np.radians(45.0)
    assert np.all(t.omega_radps < p.rotor_max_radps)


@pytest.mark.parametrize("p", [white(), blue()], ids=lambda p: p.airframe_id)
def test_inertia_estimate_is_physical(p):
    jx, jy, jz = p.J_B_kgm2
    # a ring dominates: J_zz close to J_xx + J_yy (perpendicular-axis theorem for a
    # planar body), never above it
    assert jz <= jx + jy
    assert jz > 0.8 * (jx + jy)


def test_random_upsets_never_produce_nan_or_exceptions():
    rng = np.random.default_rng(2024)
    c = run_upset_campaign(white(), 60, rng)
    s = c.summary()
    assert s["exceptions"] == 0
    assert s["nonfinite"] == 0
    assert s["recovery_rate"] >= 0.9
