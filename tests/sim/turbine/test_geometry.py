"""Turbine geometry: hand-derived positions of hub, blades and sections (NREL 5 MW)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sim.turbine.geometry import PlacedTurbine, blade_section_table, blade_sections
from sim.turbine.params import NREL_5MW
from sim.turbine.surface import (
    SURF_LE,
    SURF_PS,
    SURF_SS,
    SURF_TE,
    blade_patches,
    tower_patches,
)


def test_hub_height_and_overhang_match_the_reference_turbine() -> None:
    # GIVEN the NREL 5 MW facing +x WHEN placed at the origin
    t = PlacedTurbine((0.0, 0.0, 0.0), yaw_rad=0.0)
    # THEN the hub is 90 m up and ~5 m upwind (overhang along the 5 deg tilted shaft)
    assert t.hub_W_m[2] == pytest.approx(90.0, abs=0.01)
    assert t.hub_W_m[0] == pytest.approx(5.0191 * math.cos(math.radians(5.0)), abs=1e-6)
    assert t.hub_W_m[1] == pytest.approx(0.0, abs=1e-12)


def test_y_lock_puts_blade_zero_up_with_precone_and_tilt_upwind() -> None:
    t = PlacedTurbine((0.0, 0.0, 0.0), yaw_rad=0.0, rotor_azimuth_rad=0.0)
    b0 = t.blade_frames()[0].b_W
    # the 5 deg shaft tilt leans the top of the rotor plane downwind (-x); the 2.5 deg
    # precone leans the blade back upwind: net lean 2.5 - 5 = -2.5 deg
    assert b0[2] == pytest.approx(math.cos(math.radians(2.5)), abs=1e-9)
    assert math.degrees(math.atan2(b0[0], b0[2])) == pytest.approx(-2.5, abs=1e-9)


def test_inverted_y_points_blade_zero_down() -> None:
    t = PlacedTurbine((0.0, 0.0, 0.0), rotor_azimuth_rad=math.pi)
    assert t.blade_frames()[0].b_W[2] < -0.99


def test_blades_are_120_deg_apart() -> None:
    fr = PlacedTurbine((0.0, 0.0, 0.0)).blade_frames()
    # with precone the axes are on a cone of half-angle 87.5 deg: cos = sin^2 cos120 + cos^2
    pc = math.radians(2.5)
    expect = math.cos(pc) ** 2 * math.cos(2 * math.pi / 3) + math.sin(pc) ** 2
    for i in range(3):
        assert float(fr[i].b_W @ fr[(i + 1) % 3].b_W) == pytest.approx(expect, abs=1e-9)


def test_chord_table_reproduces_the_reference_blade() -> None:
    chord, twist, thick = blade_section_table(NREL_5MW, np.array([1.5, 15.85, 61.6333]))
    assert chord.tolist() == pytest.approx([3.542, 4.652, 1.419])
    assert math.degrees(twist[1]) == pytest.approx(11.48)
    assert thick[0] == pytest.approx(3.542)  # cylindrical root


def test_feathered_blade_has_its_leading_edge_into_the_wind() -> None:
    t = PlacedTurbine((0.0, 0.0, 0.0), yaw_rad=0.0)
    s = blade_sections(t, 0, np.array([62.0]))  # twist ~0 at the tip
    assert s.chord_W[0] @ t.u_W > 0.99


def test_patch_areas_add_up_to_the_surface() -> None:
    t = PlacedTurbine((0.0, 0.0, 0.0))
    tw = tower_patches(t)
    # frustum side area pi (r0 + r1) slant
    slant = math.hypot(87.6, 3.0 - 1.935)
    assert tw.area_m2.sum() == pytest.approx(math.pi * (3.0 + 1.935) * slant, rel=0.01)
    bp = blade_patches(t, 0)
    assert 350.0 < bp.area_m2.sum() < 600.0  # ~2 x mean chord 3.3 m x 61.5 m, elliptic
    le = bp.area_m2[bp.surface == SURF_LE].sum()
    te = bp.area_m2[bp.surface == SURF_TE].sum()
    assert le == pytest.approx(te, rel=0.02)  # symmetric ellipse (up to the sampling)


def _normal_angle_deg(t: PlacedTurbine, blade: int) -> tuple[np.ndarray, np.ndarray]:
    """Each blade sample's normal angle from its section's chord (deg), and its surface label.

    The angle is measured in the test from the returned normals and the section frame,
    independently of how the product assigns the label.
    """
    par = t.params
    bp = blade_patches(t, blade)
    n_st = bp.area_m2.size // 36
    r = np.linspace(par.hub_radius_m, par.rotor_radius_m, n_st)
    sec = blade_sections(t, blade, r)
    nrm = bp.n_W.reshape(n_st, 36, 3)
    ang = np.degrees(
        np.arctan2(
            np.einsum("sak,sk->sa", nrm, sec.normal_W), np.einsum("sak,sk->sa", nrm, sec.chord_W)
        )
    )
    return ang.reshape(-1), bp.surface


def test_every_blade_sample_lies_strictly_inside_its_surface_quadrant() -> None:
    # GIVEN the NREL 5 MW blade, whose circular root sections put the 45 deg quadrant
    # boundary exactly on a uniform theta grid WHEN sampled THEN no sample is within
    # 0.5 deg of a boundary and each label is the quadrant its normal points into
    ang, surf = _normal_angle_deg(PlacedTurbine((0.0, 0.0, 0.0)), 0)
    margin = np.min(np.abs(np.abs(ang)[:, None] - np.array([45.0, 135.0])[None, :]))
    assert margin > 0.5
    assert np.all((np.abs(ang) < 45.0) == (surf == SURF_LE))
    assert np.all((np.abs(ang) > 135.0) == (surf == SURF_TE))
    assert np.all(((ang > 45.0) & (ang < 135.0)) == (surf == SURF_PS))
    assert np.all(((ang < -45.0) & (ang > -135.0)) == (surf == SURF_SS))


def test_surface_split_survives_a_few_ulps_of_input() -> None:
    # GIVEN two placements a few ulps apart in yaw WHEN sampled THEN the same labels and
    # the same LE / TE areas (to rounding): the split does not hinge on the last bit
    yaw = 0.3
    yaw_ulps = float(np.nextafter(np.nextafter(np.nextafter(yaw, 1.0), 1.0), 1.0))
    a = blade_patches(PlacedTurbine((0.0, 0.0, 0.0), yaw_rad=yaw), 1)
    b = blade_patches(PlacedTurbine((0.0, 0.0, 0.0), yaw_rad=yaw_ulps), 1)
    assert np.array_equal(a.surface, b.surface)
    for s in (SURF_LE, SURF_TE):
        assert a.area_m2[a.surface == s].sum() == pytest.approx(
            b.area_m2[b.surface == s].sum(), rel=1e-12
        )
