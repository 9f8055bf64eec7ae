"""Steady hover in wind: one number by hand, zero-wind and limit-cut properties."""

import math
from dataclasses import replace

import numpy as np
import pytest
from scipy.optimize import fsolve

from sim.annular.params import white
from sim.envelope import annular
from sim.envelope.compute import hover_limit, model_of


def hand_broadside_balance(U: float) -> tuple[float, float]:
    """Tilt (rad) and common rotor speed (rad/s) that hold a broadside wind U, written out
    from seed 000's force balance (6) with the wing (13), (14), (16), (19), (20) and the
    rotor maps (28), (29) (moments left out: they split the four speeds by a few rad/s).

    The vehicle tilts by theta about y_W into a wind blowing toward -x_W:
    k_B = (sin th, 0, cos th) in W; the air relative to the body in B is
    v = (-U cos th, 0, -U sin th), so cos(alpha) = -v_z / U = sin th (16), alpha = pi/2 - th;
    i_A = v / U, k_A = (-sin th, 0, cos th); each rotor sees v_h = U cos th along
    i_R = (-1, 0, 0) and the axial inflow lambda_c Omega R = -v_z = U sin th (34).
    """
    p = white()
    w, r = p.wing, p.rotor
    k = 0.5 * p.rho_kgpm3 * (math.pi * p.rotor_radius_m) ** 2
    qS = 0.5 * p.rho_kgpm3 * U * U * p.wing_area_m2

    def cl(a):  # (19), 0 <= a <= pi/2 here
        if a <= w.alpha_l_0:
            return w.c_l_alpha_0 * a
        if a <= w.alpha_l_1:
            return w.c_l_alpha_1 * a + w.c_l_0_1
        return w.c_l_alpha_2 * a + w.c_l_0_2

    def cd(a):  # (20), 0 <= a <= pi/2
        return w.c_d_alpha_0 * a + w.c_d_0 if a <= w.alpha_d_0 else w.c_d_alpha_1 * a + w.c_d_1

    def residual(z):
        th, om = z
        a = 0.5 * math.pi - th
        FD, FL = cd(a) * qS, cl(a) * qS
        W_tip = om * p.rotor_radius_m
        vh, lcW = U * math.cos(th), U * math.sin(th)
        T = k * (r.c_PT_0 * W_tip**2 + r.c_PT_lc * lcW * W_tip + r.c_PT_lc2 * lcW**2
                 + r.c_PT_mu2 * vh**2)  # fmt: skip
        H = k * r.c_PH_mu * vh * W_tip
        Fx = -FD * math.cos(th) - FL * math.sin(th) - 4 * H  # body x
        Fz = -FD * math.sin(th) + FL * math.cos(th) + 4 * T  # body z
        return [
            Fx * math.cos(th) + Fz * math.sin(th),  # world x
            -Fx * math.sin(th) + Fz * math.cos(th) - p.mass_kg * p.g_mps2,  # world z
        ]

    th, om = fsolve(residual, [0.2, 280.0], xtol=1e-12)
    return float(th), float(om)


def test_broadside_wind_at_hover_by_hand():
    # GIVEN the white airframe in a steady 3 m/s broadside wind
    U = 3.0
    th_hand, om_hand = hand_broadside_balance(U)
    # WHEN the envelope's trim solves the full plant (moments, rotor in-plane loads)
    t = annular.hover_trim(white(), annular.hover_wind_W("broadside", U))
    assert t is not None
    om = np.asarray(t.actuators["rotor_radps"])
    # THEN it tilts into the wind by the hand tilt and spins the rotors at the hand speed
    # (the moment balance, left out by hand, splits them by a few rad/s about that mean)
    assert t.tilt_rad == pytest.approx(th_hand, abs=math.radians(0.01))
    assert om.mean() == pytest.approx(om_hand, abs=0.1)
    assert np.ptp(om) < 10.0
    # the force balance the hand solution holds: tilt well inside 0..90 deg
    assert 0.2 < th_hand < 0.6


def test_zero_wind_trims_at_hover_thrust():
    # GIVEN still air  WHEN trimmed  THEN level, each rotor carrying m g / 4 by (28)
    p = white()
    t = annular.hover_trim(p, np.zeros(3))
    assert t is not None
    k = 0.5 * p.rho_kgpm3 * (math.pi * p.rotor_radius_m) ** 2
    om_hover = math.sqrt(p.mass_kg * p.g_mps2 / 4 / (k * p.rotor.c_PT_0)) / p.rotor_radius_m
    assert t.tilt_rad == pytest.approx(0.0, abs=1e-6)
    assert np.asarray(t.actuators["rotor_radps"]) == pytest.approx(om_hover, rel=1e-6)


def test_delta_zero_wind_trims_at_the_thesis_hover_command():
    from sim.delta.params import DeltaParams
    from sim.envelope import delta

    p = DeltaParams()
    t = delta.hover_trim(p, np.zeros(3))
    assert t is not None
    w45 = math.sqrt(p.mass_kg * p.g_mps2 / (p.rho_kgpm3 * p.S_prop_m2 * p.C_prop)) / p.k_motor_mps
    assert t.actuators["prop_cmd"] == pytest.approx([w45, w45], rel=1e-6)  # (4.5)
    assert t.actuators["elevon_rad"] == pytest.approx([0.0, 0.0], abs=1e-8)


def test_tilt_grows_with_broadside_wind_and_the_rotors_speed_up():
    p = white()
    guess = None
    tilts, speeds = [], []
    for U in (1.0, 3.0, 5.0, 7.0):
        t = annular.hover_trim(p, annular.hover_wind_W("broadside", U), guess)
        assert t is not None
        guess = t.z
        tilts.append(t.tilt_rad)
        speeds.append(max(t.actuators["rotor_radps"]))
    assert np.all(np.diff(tilts) > 0) and np.all(np.diff(speeds) > 0)


def test_envelope_shrinks_when_the_rotor_speed_limit_is_cut():
    # GIVEN the stock white and one whose rotor-speed command limit is cut by 15 %
    p = white()
    cut = replace(p, rotor_max_radps=0.85 * p.rotor_max_radps)
    full = hover_limit(model_of("white"), "broadside")
    small = hover_limit(model_of("white", cut), "broadside")
    # THEN the rotor speed binds in both, and the cut one holds less wind
    assert full.binding == small.binding == "rotor_speed"
    assert small.max_wind_mps < full.max_wind_mps - 0.5
    # at the edge the binding rotor runs at its limit (bisection to 0.01 m/s)
    edge = max(small.trims, key=lambda t: t.wind_mps)
    assert max(edge.actuators["rotor_radps"]) == pytest.approx(cut.rotor_max_radps, rel=0.01)


def test_unknown_airframe_names_the_field():
    with pytest.raises(ValueError, match="field 'airframe'"):
        model_of("green")


def test_delta_broadside_limit_shrinks_when_the_elevon_throw_is_cut():
    # GIVEN the delta wing with its 30 deg elevons and with 20 deg
    from sim.delta.params import DeltaParams

    p = DeltaParams()
    cut = replace(p, elevon_max_rad=math.radians(20.0))
    full = hover_limit(model_of("delta"), "broadside")
    small = hover_limit(model_of("delta", cut), "broadside")
    # THEN with less throw it holds less broadside wind, and the elevons are what binds
    assert small.max_wind_mps < full.max_wind_mps - 0.5
    assert small.binding == "elevon"
    edge = max(small.trims, key=lambda t: t.wind_mps)
    assert max(abs(d) for d in edge.actuators["elevon_rad"]) == pytest.approx(
        cut.elevon_max_rad, rel=0.01
    )
