"""Allocation of whole turbines over a fleet and the sortie schedule, checked by hand."""

from __future__ import annotations

import pytest

from sim.turbine.farm_planner import allocate, sortie_starts_s


def test_two_vehicles_three_turbines_split_and_makespan_by_hand() -> None:
    # GIVEN 2 vehicles and 3 turbines taking 300, 200 and 100 s (a vehicle's time is the
    # sum of its turbines'), the four splits up to symmetry have makespans
    # {all} 600, {T1}|{T2,T3} 300, {T2}|{T1,T3} 400, {T3}|{T1,T2} 500
    times = {0: 300.0, 1: 200.0, 2: 100.0}

    def cost(ts: tuple[int, ...]) -> tuple[float, float]:
        return sum(times[t] for t in ts), 0.0

    shares, makespan = allocate(3, 2, cost)
    # THEN T1 alone and T2 with T3, makespan 300 s
    assert makespan == pytest.approx(300.0)
    assert sorted(shares) == [(0,), (1, 2)]


def test_ties_go_to_the_lower_largest_sortie_energy() -> None:
    # GIVEN 2 vehicles, 2 turbines of 100 s each: {T1}|{T2} 100 s; a vehicle's largest
    # sortie energy is 5 Wh alone, 9 Wh with both (one sortie)
    def cost(ts: tuple[int, ...]) -> tuple[float, float]:
        return 100.0 * len(ts), 5.0 if len(ts) == 1 else 9.0

    shares, makespan = allocate(2, 2, cost)
    assert makespan == pytest.approx(100.0)
    assert sorted(shares) == [(0,), (1,)]


def test_greedy_fallback_beyond_the_exhaustive_limit() -> None:
    # 2 vehicles, 17 turbines (2^17 > 1e5): longest first onto the least loaded vehicle.
    # Times 17, 16, ..., 1 s, ties to the first vehicle -> by hand: the first vehicle
    # gets 17, 14, 13, 10, 9, 6, 5, 2, 1 = 77 and the second 16, 15, 12, 11, 8, 7, 4, 3 = 76
    times = {t: float(17 - t) for t in range(17)}

    def cost(ts: tuple[int, ...]) -> tuple[float, float]:
        return sum(times[t] for t in ts), 0.0

    shares, makespan = allocate(17, 2, cost)
    assert sorted(len(s) for s in shares) == [8, 9]
    assert sum(times[t] for s in shares for t in s) == pytest.approx(153.0)
    assert makespan == pytest.approx(77.0)


def test_sortie_starts_one_after_another_with_a_swap() -> None:
    # delay 10 s, sorties of 100 s and 50 s, swap 20 s: 10, 10 + 100 + 20 = 130, 130 + 50 + 20
    assert sortie_starts_s([100.0, 50.0, 5.0], 10.0, 20.0) == pytest.approx([10.0, 130.0, 200.0])
