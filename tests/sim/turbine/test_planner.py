"""Inspection planner: clearance proof, passes, smooth reference, refusals."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sim.annular.params import AIRFRAMES
from sim.trajectory.phases import PHASE_CRUISE
from sim.turbine.geometry import Farm, PlacedTurbine
from sim.turbine.planner import InspectionSettings, PlanError, plan_inspection

ENV = AIRFRAMES["white"]().envelope
FARM = Farm(
    (
        PlacedTurbine((0.0, 0.0, 0.0), -math.pi / 2, 0.0, name="T1"),
        PlacedTurbine((630.0, 0.0, 0.0), -math.pi / 2, 0.0, name="T2"),
    )
)
SETTINGS = InspectionSettings(home_W_m=(-60.0, -120.0), transit_speed_mps=10.8)


@pytest.fixture(scope="module")
def plan():  # type: ignore[no-untyped-def]
    return plan_inspection(FARM, SETTINGS, ENV)


def test_reference_keeps_standoff_minus_margin_from_every_sample(plan) -> None:  # type: ignore[no-untyped-def]
    # GIVEN the two-turbine farm WHEN planned THEN the proof holds and a direct check of
    # every 5th reference sample agrees
    assert plan.proved_clearance_m >= SETTINGS.standoff_m - SETTINGS.clearance_margin_m
    p = np.asarray(plan.reference.p_W_m)[::5]
    assert plan.clearance.distance_m(p).min() >= plan.proved_clearance_m - 1e-9


def test_four_passes_per_blade_and_four_tower_passes(plan) -> None:  # type: ignore[no-untyped-def]
    assert len(plan.passes) == 2 * (4 + 3 * 4)
    labels = [p.label for p in plan.passes]
    assert "T2 blade 1 trailing_edge" in labels
    assert "T1 tower downwind" in labels


def test_blade_pass_runs_at_the_standoff_from_the_face(plan) -> None:  # type: ignore[no-untyped-def]
    # the leading-edge pass of the upward blade: its ends are exactly 8 m from the
    # leading edge (feathered: leading edge upwind); in between the straight pass cuts
    # the chord taper and comes up to ~0.7 m closer (the field is a lower bound by rho)
    ln = next(p for p in plan.passes if p.label == "T1 blade 0 leading_edge")
    rho = plan.clearance.blade_resolution_m
    for f in (0.0, 0.25, 0.5, 0.75):
        d = plan.clearance.by_part(ln.point(f)[None])[0, 3]
        assert 8.0 - 1.0 - rho <= d <= 8.0 + 0.05
    assert ln.look_W @ np.array([0.0, 1.0, 0.0]) > 0.95  # looks north at the rotor


def test_reference_is_smooth_and_transits_fast(plan) -> None:  # type: ignore[no-untyped-def]
    ref = plan.reference
    dt = 1.0 / ref.rate_hz
    jerk_jump = np.abs(np.diff(ref.j_W_mps3, axis=0)).max()
    assert jerk_jump < 20.0 * dt * 50  # snap-bounded: no jerk steps
    kinds = plan.kinds(ref.t_s)
    cruise = (kinds == "transit") & (ref.phase == PHASE_CRUISE)
    assert ref.speed_mps[cruise].min() == pytest.approx(10.8, abs=1e-6)
    assert ref.speed_mps.max() <= ENV.max_speed_mps + 1e-9
    assert np.abs(np.diff(ref.v_W_mps[:, 2])).max() < 0.1  # vertical speed continuous


def test_plan_that_cannot_keep_clearance_is_refused() -> None:
    # GIVEN a margin so small that a 3 m standoff must be proved to 2.9 m near the nacelle
    st = InspectionSettings(standoff_m=3.0, clearance_margin_m=0.0, home_W_m=(-60.0, -120.0))
    with pytest.raises(PlanError):
        plan_inspection(Farm((FARM.turbines[0],)), st, ENV)


@pytest.mark.parametrize("n_ulps", [-3, 0, 3])
def test_a_time_on_an_activity_start_is_in_that_activity(plan, n_ulps: int) -> None:  # type: ignore[no-untyped-def]
    # GIVEN each activity's start (a sum of block durations) nudged a few ulps; THEN the
    # activity active there is the one that starts there (the one before it ends there)
    acts = plan.activities
    step = math.inf if n_ulps > 0 else -math.inf
    for i, a in enumerate(acts):
        if a.t1_s <= a.t0_s:
            continue  # zero-duration blocks are never active
        t = a.t0_s
        for _ in range(abs(n_ulps)):
            t = float(np.nextafter(t, step))
        assert int(plan.activity_index(np.array([t]))[0]) == i, (i, a.label)
        assert str(plan.kinds(np.array([t]))[0]) == a.kind


def test_imaging_blocks_command_the_azimuth_of_their_look(plan) -> None:  # type: ignore[no-untyped-def]
    # GIVEN the plan WHEN reading each pass's block THEN its commanded camera azimuth is
    # the heading of the pass's look direction (the twist the planner holds there), unless
    # the look is (nearly) vertical and the gimbal alone aims; blocks that do not image
    # command none (NaN)
    by_label = {p.label: p for p in plan.passes}
    n = 0
    for a in plan.activities:
        if a.kind in ("tower_scan", "blade_pass"):
            ln = by_label[a.label]
            if math.hypot(float(ln.look_W[0]), float(ln.look_W[1])) >= 0.25:
                gap = (a.azimuth_rad - ln.psi_rad + math.pi) % (2 * math.pi) - math.pi
                assert abs(gap) < 1e-9, a.label
                n += 1
        elif a.kind in ("transit", "reposition", "aim", "hover", "takeoff", "landing"):
            assert math.isnan(a.azimuth_rad), a.label
    assert n >= 2 * 4  # the tower passes of both turbines at least
    # sampled on the clock: mid-scan the first tower scan's azimuth, mid-transit none
    scan = next(a for a in plan.activities if a.kind == "tower_scan")
    hop = next(a for a in plan.activities if a.kind == "transit")
    got = plan.azimuth_rad(np.array([0.5 * (scan.t0_s + scan.t1_s), 0.5 * (hop.t0_s + hop.t1_s)]))
    assert got[0] == scan.azimuth_rad and math.isnan(got[1])
