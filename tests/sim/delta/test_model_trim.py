"""Delta-wing model (seed 001 Ch. 2 / listing A.2) and trim (Sec. 4.1)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sim.delta.model import body_loads, f, lift_coefficient, pack
from sim.delta.params import DeltaParams
from sim.delta.trim import (
    hover_prop_cmd,
    level_state,
    prose_hover_prop_cmd,
    solve_hover,
    solve_level,
    stall_speed,
    thesis_residual,
    xdot_trim,
)

P = DeltaParams()
M = pack(P)


def test_hover_prop_command_matches_thesis_and_prose() -> None:
    # (4.5): w = sqrt(m g / (rho S_prop C_prop)) / k_motor
    w = math.sqrt(1.56 * 9.80665 / (1.225 * 0.0314 * 1.0)) / 40.0
    assert hover_prop_cmd(P) == pytest.approx(w, rel=1e-12)
    assert round(hover_prop_cmd(P), 4) == 0.4986  # eq. (4.6)
    assert round(prose_hover_prop_cmd(P), 4) == 0.4901  # rho = 1.2682, g = 9.81


def test_hover_trim_residual_is_zero() -> None:
    t = solve_hover(P)
    # nose up: sigma_2 = tan(90 deg / 4) = 0.4142 (thesis Sec. 4.1)
    assert t.x[7] == pytest.approx(0.4142, abs=1e-4)
    assert t.residual < 1e-12


@pytest.mark.parametrize("speed", [9.5, 12.0, 15.0, 20.0, 25.0, 30.0])
def test_level_trim_residual_below_1e_9(speed: float) -> None:
    t = solve_level(P, speed)
    r = f(M, t.x, t.u) - xdot_trim(speed)
    assert np.linalg.norm(r) < 1e-9
    assert t.residual < 1e-9
    # level: the inertial velocity is horizontal at the requested speed
    assert f(M, t.x, t.u)[0] == pytest.approx(speed, abs=1e-9)


def test_level_trim_20_and_25_against_thesis() -> None:
    t20, t25 = solve_level(P, 20.0), solve_level(P, 25.0)
    # alpha agrees with Sec. 4.2.1 to the printed digits
    assert round(t20.alpha_rad, 4) == 0.0254
    assert round(t25.alpha_rad, 4) == 0.0163
    # the printed inputs (-0.014, 0.6404) are our 25 m/s trim, not 20 m/s
    assert round(t25.elevon_rad, 3) == -0.014
    assert round(t25.prop_cmd, 4) == 0.6404
    assert thesis_residual(P, 20.0) > 1.0


def test_thrust_balances_drag_in_level_trim() -> None:
    # at trim the body x force (thrust - drag - m g sin theta contributions) is zero
    t = solve_level(P, 20.0)
    F, tau, aux = body_loads(M, t.x, t.u)
    assert np.allclose(F, [0.0, 0.0, 0.0], atol=1e-9)  # F includes gravity; omega = 0
    assert np.allclose(tau, 0.0, atol=1e-10)
    assert aux[0] == pytest.approx(20.0)


def test_no_trim_below_stall() -> None:
    vs = stall_speed(P, tol_mps=0.01)
    assert 9.0 < vs < 9.6
    with pytest.raises(ValueError, match="speed"):
        solve_level(P, vs - 0.2)


def test_lift_is_odd_and_blends_to_post_stall() -> None:
    V = 7.1595  # Re = Re_ref (Sec. 2.3.1)
    for a in (0.05, 0.1, 0.5, 1.0):
        assert lift_coefficient(M, -a, V) == pytest.approx(-lift_coefficient(M, a, V))
    # small alpha: c1 sin(2 alpha) (sigma ~ 1); large alpha: c2 sin(2 alpha)
    assert lift_coefficient(M, 0.02, V) == pytest.approx(4.9781 * math.sin(0.04), rel=1e-3)
    assert lift_coefficient(M, math.radians(45), V) == pytest.approx(1.015, rel=1e-3)


def test_free_fall_and_symmetry() -> None:
    # props off, at rest, level attitude: pure gravity along +z_B (NED down)
    x = level_state(1e-9, 0.0)
    xd = f(M, x, np.zeros(4))
    assert xd[5] == pytest.approx(P.g_mps2, rel=1e-9)
    # differential propeller command yaws (2.51) and rolls via prop torque (l.136)
    _F, tau, _ = body_loads(M, solve_hover(P).x, np.array([0.0, 0.0, 0.52, 0.48]))
    k = 0.5 * P.rho_kgpm3 * P.S_prop_m2 * (P.k_motor_mps**2)
    assert tau[2] == pytest.approx(P.span_m / 4 * k * (0.52**2 - 0.48**2), rel=1e-9)
    assert tau[0] == pytest.approx(1e-6 * 1e6 * (0.52**2 - 0.48**2), rel=1e-9)


def test_trim_sentences_show_computed_differences_and_follow_the_parameters() -> None:
    """The printed verdict is computed: with the listing's parameters w and alpha round to
    the thesis's digits ("agrees", difference shown); a heavier wing (dataclasses.replace on
    the frozen params) needs w * sqrt(1.60 / 1.56) by (4.5), and the sentence says so."""
    from dataclasses import replace

    from sim.delta.trim import trim_summary

    hover = str(trim_summary(P, 0.0)["explanation"])
    w = math.sqrt(1.56 * 9.80665 / (1.225 * 0.0314 * 1.0)) / 40.0  # (4.5) by hand
    assert f"w {w:.4f} agrees with the thesis's 0.4986" in hover
    assert f"difference {w - 0.4986:+.2e}" in hover
    heavy = str(trim_summary(replace(P, mass_kg=1.60), 0.0)["explanation"])
    w_heavy = w * math.sqrt(1.60 / 1.56)  # 0.5049: 6.3e-3 above the printed 0.4986
    assert f"w {w_heavy:.4f} differs from the thesis's 0.4986" in heavy
    assert f"difference {w_heavy - 0.4986:+.2e}" in heavy
    level = str(trim_summary(P, 20.0)["explanation"])
    assert "alpha 0.0254 rad agrees with the thesis's 0.0254 rad" in level
    # a heavier wing flies at a higher angle of attack: no longer the thesis's alpha
    heavy20 = trim_summary(replace(P, mass_kg=1.60), 20.0)
    a = float(heavy20["alpha_rad"])  # type: ignore[arg-type]
    assert a > 0.0254 + 5e-5
    assert f"alpha {a:.4f} rad differs from the thesis's 0.0254 rad" in str(heavy20["explanation"])
    assert f"difference {a - 0.0254:+.2e} rad" in str(heavy20["explanation"])
