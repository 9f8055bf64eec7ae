"""Separation proof on the fleet clock and the deconfliction by start delays.

Expectations from geometry: two vehicles crossing at right angles at speed v, one tau later
than the other, are closest when each is v tau / 2 from the crossing: distance v tau / sqrt 2.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sim.turbine.farm_planner import VehicleSchedule, deconflict, fleet_timelines
from sim.turbine.planner import PlanError
from sim.turbine.separation import prove_separation

DT = 0.1
V = 10.0


def crossing(axis: int, t_cross_s: float = 10.0, n_s: float = 20.0) -> np.ndarray:
    """A straight pass at V along ``axis`` through the origin at ``t_cross_s``."""
    t = np.arange(0.0, n_s + 1e-9, DT)
    p = np.zeros((len(t), 3))
    p[:, axis] = V * (t - t_cross_s)
    p[:, 2] = 40.0
    return p


@given(d=st.floats(5.0, 200.0), dec=st.integers(1, 20))
@settings(max_examples=30, deadline=None)
def test_parallel_lines_give_d_less_the_bound(d: float, dec: int) -> None:
    a = crossing(0)
    b = a + np.array([0.0, d, 0.0])
    proof = prove_separation([a, b], [V, V], DT, dec)
    bound = 2 * V * dec * DT / 2
    assert proof.bound_m == pytest.approx(bound)
    assert d - bound - 1e-9 <= proof.min_m <= d + 1e-9


@given(tau=st.sampled_from([1.0, 2.0, 3.0, 4.0]))
@settings(max_examples=4, deadline=None)
def test_right_angle_crossing_with_offset_gives_v_tau_over_root2(tau: float) -> None:
    a = crossing(0, 10.0)
    b = crossing(1, 10.0 + tau)
    proof = prove_separation([a, b], [V, V], DT, 1)
    exact = V * tau / math.sqrt(2.0)  # at t = 10 + tau / 2, on the 0.1 s grid
    assert proof.min_m == pytest.approx(exact - V * DT, abs=1e-6)
    assert proof.t_s == pytest.approx(10.0 + tau / 2)
    assert proof.pair == (0, 1)


def test_a_finer_check_never_proves_less() -> None:
    a, b = crossing(0, 10.0), crossing(1, 12.5)
    coarse = prove_separation([a, b], [V, V], DT, 10).min_m
    fine = prove_separation([a, b], [V, V], DT, 1).min_m
    assert fine >= coarse


def test_crafted_conflict_fails_the_proof_and_the_planner_fix_passes() -> None:
    # GIVEN two vehicles crossing the origin at right angles at the same instant
    s = [VehicleSchedule((crossing(0),), V), VehicleSchedule((crossing(1),), V)]
    proof = prove_separation(fleet_timelines(s, [0.0, 0.0], 0.0), [V, V], DT)
    assert proof.min_m < 20.0
    assert proof.pair == (0, 1) and proof.t_s == pytest.approx(10.0)
    # WHEN deconflicted for 20 m in 1 s delay steps
    delays, fixed = deconflict(s, 20.0, 0.0, 1.0, 60.0)
    # THEN by hand: the delay tau needs V tau / sqrt 2 - V DT >= 20, tau >= 2.97 s -> 3 s,
    # on the later vehicle (the second on a tie)
    assert delays == (0.0, 3.0)
    assert fixed.min_m >= 20.0
    assert fixed.min_m == pytest.approx(V * 3.0 / math.sqrt(2.0) - V * DT, abs=1e-6)


def test_no_delay_within_the_limit_names_the_pair_time_and_place() -> None:
    s = [VehicleSchedule((crossing(0),), V), VehicleSchedule((crossing(1),), V)]
    with pytest.raises(PlanError) as e:
        deconflict(s, 20.0, 0.0, 1.0, 2.0)
    assert e.value.field == "vehicles"
    assert "V1-V2" in e.value.reason and "at t = " in e.value.reason and "near (" in e.value.reason
