"""Rotor maps (28)-(35) and the inner allocation (52)-(68): the numbers of DESIGN.md §4."""

import math

import numpy as np
import pytest

from sim.annular.allocation_inner import ALLOC_ALGORITHM1, ALLOC_HOVER, inner_allocation
from sim.annular.model import pack
from sim.annular.params import TABLE3, blue, white
from sim.annular.rotor import axial_thrust
from sim.rotations import attitude_from_k_and_twist_t

P = white()
M = pack(P)


def test_hover_rotor_speeds():
    # T_i = c_PT0 rho/2 (pi R)^2 (Omega R)^2 = m g / 4
    # => Omega = sqrt(m g / (4 * 0.0368 * 0.5 * 1.225 * (pi 0.1016)^2 * 0.1016^2))
    for p, expected in ((white(), 271.0), (blue(), 278.6)):
        k = (
            p.rotor.c_PT_0
            * 0.5
            * p.rho_kgpm3
            * (math.pi * p.rotor_radius_m) ** 2
            * p.rotor_radius_m**2
        )
        om = math.sqrt(p.mass_kg * p.g_mps2 / (4 * k))
        assert om == pytest.approx(expected, abs=0.5)
        mm = pack(p)
        assert 4 * axial_thrust(mm, om, 0.0) == pytest.approx(p.mass_kg * p.g_mps2, rel=1e-12)


def test_axial_thrust_vanishes_at_climb_ratio_0_2135():
    # (28) with mu = 0: c_PT0 + c_PTlc l + c_PTlc2 l^2 = 0
    # => l = (-c_lc - sqrt(c_lc^2 - 4 c_lc2 c_0)) / (2 c_lc2) = 0.2135 (positive root)
    c0, c1, c2 = TABLE3.c_PT_0, TABLE3.c_PT_lc, TABLE3.c_PT_lc2
    lam0 = (-c1 - math.sqrt(c1 * c1 - 4 * c2 * c0)) / (2 * c2)
    assert lam0 == pytest.approx(0.2135, abs=5e-4)
    om = 400.0
    v0 = lam0 * om * P.rotor_radius_m
    assert axial_thrust(M, om, v0) == pytest.approx(0.0, abs=1e-9)
    assert axial_thrust(M, om, 0.9 * v0) > 0.0 > axial_thrust(M, om, 1.1 * v0)


def _alg1_map(tau, T, V, alpha_rad):
    """The fixed-point map f of (63), evaluated through one Algorithm 1 iteration."""
    k_cmd = (math.cos(alpha_rad), 0.0, math.sin(alpha_rad))  # velocity along +x_W
    q_cmd = attitude_from_k_and_twist_t(k_cmd, 0.0)
    v_ref = (V, 0.0, 0.0)

    def f(omega):
        o = np.array(omega, dtype=float)
        inner_allocation(M, tau, T, v_ref, q_cmd, ALLOC_ALGORITHM1, 1, 0.0, o, np.empty((3, 4)))
        return o

    return f, q_cmd, v_ref


def test_figure13_case_needs_468_radps_and_converges_from_hover_guess():
    # tau = 0, T = 1.5 N, |v_ref| = 10 m/s, alpha = 15 deg (Figure 13).
    tau, T, V, a = (0.0, 0.0, 0.0), 1.5, 10.0, math.radians(15.0)
    f, q_cmd, v_ref = _alg1_map(tau, T, V, a)
    # hover solution (61): Omega_H^2 = T / (4 k_T0) = 1.5 / (4 * 2.371e-5) -> 125.8 rad/s
    om_h = np.zeros(4)
    inner_allocation(M, tau, T, v_ref, q_cmd, ALLOC_HOVER, 0, 0.0, om_h, np.empty((3, 4)))
    assert om_h.mean() == pytest.approx(125.8, abs=0.5)
    om = om_h.copy()
    iters = inner_allocation(
        M, tau, T, v_ref, q_cmd, ALLOC_ALGORITHM1, 50, 1e-9, om, np.empty((3, 4))
    )
    assert om.mean() == pytest.approx(468.0, abs=2.0)
    lam = V * math.cos(a) / (om.mean() * P.rotor_radius_m)
    assert lam == pytest.approx(0.203, abs=0.002)
    # it is the fixed point, and the wing moment splits the rotors only slightly
    assert np.allclose(f(om), om, atol=1e-6)
    assert om.max() - om.min() < 0.05 * om.mean()
    # converges "in a few iterations": error below 1 rad/s after 6 iterations from Omega_H
    o = om_h.copy()
    for _ in range(6):
        o = f(o)
    assert np.abs(o - om).max() < 1.0
    assert iters < 50


def _jacobian_norm_at_equal_speeds(lam, om_star=300.0):
    a = 0.0  # purely axial inflow: alpha = 0 (k along the velocity)
    V = lam * om_star * P.rotor_radius_m
    # the thrust (possibly negative) that makes om_star the fixed point with equal speeds
    T = 4 * axial_thrust(M, om_star, V)
    f, _, _ = _alg1_map((0.0, 0.0, 0.0), T, V, a)
    base = np.full(4, om_star)
    assert np.allclose(f(base), base, atol=1e-6)
    jac = np.zeros((4, 4))
    h = 1e-3
    for j in range(4):
        e = np.zeros(4)
        e[j] = h
        jac[:, j] = (f(base + e) - f(base - e)) / (2 * h)
    return np.linalg.norm(jac, 2)


@pytest.mark.parametrize("lam", [0.1, 0.3, 0.5, 0.65, 0.68])
def test_algorithm1_contracts_below_0_688(lam):
    # (68): ||df/dOmega|| = 0.5 * max(|c_PTlc/c_PT0|, |c_PQlc/c_PQ0|) * lambda_c for equal
    # rotor speeds (tau = 0); by hand from Table 3 (seed 000) the larger ratio is
    # |c_PTlc/c_PT0| = 0.107/0.0368 = 2.9076, so the bound reaches 1 at 2/2.9076 = 0.6878.
    # The norm itself is a central finite difference of Algorithm 1's map.
    norm = _jacobian_norm_at_equal_speeds(lam)
    assert norm == pytest.approx(0.5 * (0.107 / 0.0368) * lam, rel=1e-3)
    assert norm < 1.0


def test_algorithm1_is_not_a_contraction_above_0_688():
    # the bound (68) is tight for equal rotor speeds: just above 0.688 the map expands
    assert _jacobian_norm_at_equal_speeds(0.70) > 1.0
    assert _jacobian_norm_at_equal_speeds(0.75) == pytest.approx(0.5 * 2.9076 * 0.75, rel=1e-3)


def test_saturation_gives_finite_limited_speeds():
    tau = (5.0, -5.0, 1.0)  # absurd torques
    _f, q_cmd, v_ref = _alg1_map(tau, 80.0, 12.0, 0.2)
    om = np.full(4, 300.0)
    inner_allocation(M, tau, 80.0, v_ref, q_cmd, ALLOC_ALGORITHM1, 30, 1e-9, om, np.empty((3, 4)))
    assert np.all(np.isfinite(om))
    assert np.all(om >= P.rotor_min_radps - 1e-9) and np.all(om <= P.rotor_max_radps + 1e-9)
