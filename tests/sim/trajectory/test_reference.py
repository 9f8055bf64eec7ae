"""Reference building blocks and their composition (sim.trajectory.reference)."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from sim.trajectory.harmonic_jerk import design_harmonic_jerk
from sim.trajectory.reference import (
    PHASE_CRUISE,
    PHASE_GROUND,
    PHASE_HOVER,
    PHASE_LANDED,
    PHASE_LANDING,
    PHASE_MOVE,
    PHASE_NAMES,
    PHASE_TAKEOFF,
    ReferenceTrajectory,
    Segment,
    circle,
    hold,
    landing,
    phase_name,
    sample_segments,
    straight_move,
    takeoff,
)

CHANNELS = ("p_W_m", "v_W_mps", "a_W_mps2", "j_W_mps3", "snap_W_mps4")


def flight(direction: str = "ccw") -> list[Segment]:
    """Ground, take-off, hover, line, hover, circle, hover, landing, landed."""
    g = (10.0, 0.0, 0.3)
    segs: list[Segment] = [
        hold(g, 1.0, PHASE_GROUND),
        takeoff(g, 10.0, 2.0, 3.0, 1.0),
        hold((10.0, 0.0, 10.0), 2.0),
        straight_move((10.0, 0.0, 10.0), (13.0, 4.0, 10.0), 10.0, 3.0, 1.0),
        straight_move((13.0, 4.0, 10.0), (10.0, 0.0, 10.0), 10.0, 3.0, 1.0),
        circle((0.0, 0.0, 10.0), 10.0, 10.0, 3.0, 1.0, 1, direction),  # type: ignore[arg-type]
    ]
    end = segs[-1].end_W_m
    segs += [
        hold(end, 1.0),
        landing(end, 0.3, 1.0, 3.0, 1.0),
        hold((end[0], end[1], 0.3), 2.0, PHASE_LANDED),
    ]
    return segs


@pytest.fixture(scope="module")
def ref() -> ReferenceTrajectory:
    return sample_segments(flight(), 1000.0)


def test_phase_codes_and_names() -> None:
    # GIVEN the documented phase codes THEN they are 0..6 with matching names
    codes = [PHASE_GROUND, PHASE_TAKEOFF, PHASE_HOVER, PHASE_MOVE, PHASE_CRUISE]
    codes += [PHASE_LANDING, PHASE_LANDED]
    assert codes == list(range(7))
    assert [PHASE_NAMES[c] for c in codes] == [
        "ground",
        "takeoff",
        "hover",
        "move",
        "cruise",
        "landing",
        "landed",
    ]
    assert ReferenceTrajectory.phase_names[PHASE_CRUISE] == "cruise"
    assert phase_name(PHASE_LANDED) == "landed"
    with pytest.raises(ValueError, match="unknown phase"):
        phase_name(7)


def test_sampling_grid_shapes_and_readonly(ref: ReferenceTrajectory) -> None:
    # GIVEN a reference sampled at 1 kHz THEN t_k = k / 1000 and all channels line up
    n = len(ref)
    np.testing.assert_allclose(ref.t_s, np.arange(n) / 1000.0)
    assert ref.dt_s == pytest.approx(1e-3)
    for name in CHANNELS:
        assert getattr(ref, name).shape == (n, 3)
    assert ref.psi_rad.shape == (n,)
    assert ref.phase.dtype == np.int8
    # AND the last sample is at or after the end of the last block
    total = sum(s.duration_s for s in flight())
    assert total <= ref.duration_s < total + ref.dt_s
    # AND the arrays cannot be modified
    with pytest.raises(ValueError):
        ref.p_W_m[0, 0] = 1.0


def test_finite_differences_of_each_channel_give_the_next(ref: ReferenceTrajectory) -> None:
    # GIVEN the whole composed flight at h = 1 ms
    h = ref.dt_s
    # WHEN each channel is differentiated numerically THEN it matches the next one.
    # Budget: central differences err by h^2/6 * max|3rd derivative| (a few 1e-6 here) on
    # smooth channels; jerk -> snap sees the crackle jumps at pulse ends (~ jump * h / 4,
    # jump = j_max (2 pi / T_j)^2 / 2 = 118 m/s^5 plus the circle's chain-rule terms).
    tols = (1e-5, 1e-5, 1e-4, 0.1)
    for (x, dx), tol in zip(itertools.pairwise(CHANNELS), tols, strict=True):
        fd = np.gradient(getattr(ref, x), h, axis=0)[1:-1]
        assert np.abs(fd - getattr(ref, dx)[1:-1]).max() < tol, (x, dx)


def test_no_jumps_anywhere_including_joins(ref: ReferenceTrajectory) -> None:
    # GIVEN the composed flight THEN between two samples no channel moves more than its
    # derivative's peak times h (so p, v, a, jerk are continuous, joins included)
    h = ref.dt_s
    for x, dx in itertools.pairwise(CHANNELS):
        step = np.linalg.norm(np.diff(getattr(ref, x), axis=0), axis=1).max()
        peak = np.linalg.norm(getattr(ref, dx), axis=1).max()
        assert step <= peak * h * (1 + 1e-6) + 1e-12, x


def test_segments_start_and_end_at_rest_and_meet() -> None:
    # GIVEN every building block of the flight
    segs = flight()
    for a, b in itertools.pairwise(segs):
        end = a.evaluate(np.array([a.duration_s]))
        start = b.evaluate(np.array([0.0]))
        # THEN consecutive blocks meet at the same point ...
        np.testing.assert_allclose(end.p_W_m[0], start.p_W_m[0], atol=1e-9)
        # ... where velocity, acceleration, jerk and snap are all zero on both sides
        for name in CHANNELS[1:]:
            np.testing.assert_allclose(getattr(end, name)[0], 0.0, atol=1e-9)
            np.testing.assert_allclose(getattr(start, name)[0], 0.0, atol=1e-9)


def test_straight_move_between_3d_points() -> None:
    # GIVEN a move from (0,0,1) to (3,4,13): length sqrt(9 + 16 + 144) = 13 m
    m = straight_move((0.0, 0.0, 1.0), (3.0, 4.0, 13.0), 2.0, 1.0, 0.5, psi_rad=0.25)
    u = np.array([3.0, 4.0, 12.0]) / 13.0
    prof = design_harmonic_jerk(13.0, 2.0, 1.0, 0.5)
    tau = np.linspace(0.0, m.duration_s, 3001)
    s = m.evaluate(tau)
    # THEN it is the 1-D profile along u, ends exactly at the target, twist held
    assert m.duration_s == prof.duration_s
    np.testing.assert_allclose(s.p_W_m, [0.0, 0.0, 1.0] + prof.evaluate(tau).s[:, None] * u)
    np.testing.assert_array_equal(s.p_W_m[-1], [3.0, 4.0, 13.0])
    np.testing.assert_allclose(np.cross(s.v_W_mps, u), 0.0, atol=1e-12)
    assert np.linalg.norm(s.v_W_mps, axis=1).max() == pytest.approx(2.0)
    np.testing.assert_array_equal(s.psi_rad, 0.25)
    # AND the phase is CRUISE exactly while the speed is constant at v_max
    cruise = s.phase == PHASE_CRUISE
    assert set(np.unique(s.phase)) == {PHASE_MOVE, PHASE_CRUISE}
    np.testing.assert_allclose(np.linalg.norm(s.v_W_mps[cruise], axis=1), 2.0)
    assert np.all(np.linalg.norm(s.v_W_mps[~cruise], axis=1) <= 2.0 + 1e-12)


def test_hold_is_at_rest() -> None:
    # GIVEN a 2 s hover THEN it stays put with zero derivatives and the given phase
    h = hold((1.0, 2.0, 3.0), 2.0, PHASE_HOVER, psi_rad=-1.0)
    s = h.evaluate(np.linspace(0.0, 2.0, 5))
    np.testing.assert_array_equal(s.p_W_m, np.tile([1.0, 2.0, 3.0], (5, 1)))
    for name in CHANNELS[1:]:
        np.testing.assert_array_equal(getattr(s, name), 0.0)
    np.testing.assert_array_equal(s.phase, PHASE_HOVER)
    np.testing.assert_array_equal(s.psi_rad, -1.0)


def test_vertical_takeoff_and_landing() -> None:
    # GIVEN a climb from 0.3 m to 10 m at 2 m/s (a 3 m/s^2, T_j 1 s)
    up = takeoff((5.0, 6.0, 0.3), 10.0, 2.0, 3.0, 1.0)
    s = up.evaluate(np.linspace(0.0, up.duration_s, 2001))
    # THEN by hand: a_p = min(3, 2/1) = 2, T_a = 0, the ramps cover 2 * 2 = 4 m, the
    # remaining 5.7 m cruise at 2 m/s for 2.85 s: duration 4 + 2.85 = 6.85 s
    assert up.duration_s == pytest.approx(6.85)
    np.testing.assert_array_equal(s.p_W_m[:, :2], np.tile([5.0, 6.0], (2001, 1)))
    assert s.v_W_mps[:, 2].max() == pytest.approx(2.0)
    np.testing.assert_array_equal(s.phase, PHASE_TAKEOFF)
    assert up.end_W_m == (5.0, 6.0, 10.0)
    # AND a landing goes straight down, phase LANDING throughout
    down = landing((5.0, 6.0, 10.0), 0.3, 1.0, 3.0, 1.0)
    d = down.evaluate(np.linspace(0.0, down.duration_s, 2001))
    assert d.v_W_mps[:, 2].min() == pytest.approx(-1.0)
    np.testing.assert_array_equal(d.phase, PHASE_LANDING)
    assert d.p_W_m[-1, 2] == 0.3
    with pytest.raises(ValueError, match="above"):
        takeoff((0.0, 0.0, 5.0), 4.0, 1.0, 1.0, 1.0)
    with pytest.raises(ValueError, match="below"):
        landing((0.0, 0.0, 5.0), 6.0, 1.0, 1.0, 1.0)


@pytest.mark.parametrize("direction", ["ccw", "cw"])
def test_circle_cruise_kinematics(direction: str) -> None:
    # GIVEN the paper's circle: r = 10 m at 10 m/s, 3 laps, centre (1, 2, 10)
    c = np.array([1.0, 2.0, 10.0])
    arc = circle(c, 10.0, 10.0, 3.0, 1.0, 3, direction)  # type: ignore[arg-type]
    tau = np.linspace(0.0, arc.duration_s, 60001)
    s = arc.evaluate(tau)
    rel = s.p_W_m - c
    cruise = s.phase == PHASE_CRUISE
    # THEN it starts at rest at c + (r, 0, 0) and stays on the circle
    np.testing.assert_allclose(s.p_W_m[0], c + np.array([10.0, 0.0, 0.0]))
    np.testing.assert_allclose(np.linalg.norm(rel, axis=1), 10.0)
    np.testing.assert_allclose(rel[:, 2], 0.0, atol=1e-12)
    # AND in cruise, by hand (v = 10, r = 10, s'' = s''' = s'''' = 0):
    # |v| = 10, a = -(v^2/r) e_r so |a| = 10 towards the centre,
    # j = -sigma (v^3/r^2) e_t so |j| = 10, snap = (v^4/r^3) e_r so |snap| = 10
    v, a = s.v_W_mps[cruise], s.a_W_mps2[cruise]
    e_r = rel[cruise] / 10.0
    np.testing.assert_allclose(np.linalg.norm(v, axis=1), 10.0)
    np.testing.assert_allclose(a, -10.0 * e_r, atol=1e-9)
    np.testing.assert_allclose(np.linalg.norm(s.j_W_mps3[cruise], axis=1), 10.0)
    np.testing.assert_allclose(s.snap_W_mps4[cruise], 10.0 * e_r, atol=1e-9)
    # AND cruise covers exactly 3 laps: 3 * 2 pi r / v = 6 pi s
    t3, t4 = arc.profile.cruise_interval_s
    assert t4 - t3 == pytest.approx(6.0 * math.pi)
    assert cruise.sum() * (tau[1] - tau[0]) == pytest.approx(6.0 * math.pi, abs=2e-3)
    # AND the sense of rotation is as asked (z of r x v)
    spin = np.cross(rel, s.v_W_mps)[:, 2]
    assert np.all(spin * (1 if direction == "ccw" else -1) >= -1e-9)
    # AND it ends at rest where the profile says: angle sigma * D / r from the start
    sigma = 1.0 if direction == "ccw" else -1.0
    theta = sigma * arc.profile.distance_m / 10.0
    np.testing.assert_allclose(
        s.p_W_m[-1], c + np.array([10 * math.cos(theta), 10 * math.sin(theta), 0.0]), atol=1e-9
    )
    np.testing.assert_allclose(s.v_W_mps[-1], 0.0, atol=1e-9)


def test_circle_chain_rule_during_speed_up() -> None:
    # GIVEN the speed-up arc of a circle, where s'' and s''' are non-zero and the extra
    # chain-rule terms of jerk (3 v a / r, v^3 / r^2) and snap (3 a^2 / r, 4 v j / r,
    # 6 v^2 a / r^2) all matter
    arc = circle((0.0, 0.0, 5.0), 4.0, 6.0, 3.0, 0.5, 1)
    t3, _ = arc.profile.cruise_interval_s
    tau = np.linspace(0.0, t3, 40001)
    h = tau[1] - tau[0]
    s = arc.evaluate(tau)
    # THEN finite differences of each channel give the next
    for (x, dx), tol in zip(itertools.pairwise(CHANNELS), (1e-6, 1e-6, 1e-5, 0.05), strict=True):
        fd = np.gradient(getattr(s, x), h, axis=0)[1:-1]
        assert np.abs(fd - getattr(s, dx)[1:-1]).max() < tol, (x, dx)
    # AND the acceleration splits into centripetal v^2/r and tangential s''
    speed = np.linalg.norm(s.v_W_mps, axis=1)
    prof = arc.profile.evaluate(tau)
    np.testing.assert_allclose(
        np.linalg.norm(s.a_W_mps2, axis=1), np.hypot(speed**2 / 4.0, prof.a), atol=1e-9
    )


def test_circle_rejects_bad_arguments() -> None:
    # GIVEN nonsensical circle parameters THEN the factory refuses them
    with pytest.raises(ValueError, match="laps"):
        circle((0.0, 0.0, 1.0), 1.0, 1.0, 1.0, 1.0, 0)
    with pytest.raises(ValueError, match="radius"):
        circle((0.0, 0.0, 1.0), 0.0, 1.0, 1.0, 1.0, 1)
    with pytest.raises(ValueError, match="direction"):
        circle((0.0, 0.0, 1.0), 1.0, 1.0, 1.0, 1.0, 1, "up")  # type: ignore[arg-type]


def test_sample_segments_rejects_gaps_and_empty() -> None:
    # GIVEN blocks that do not meet THEN composition fails, naming the gap
    a = hold((0.0, 0.0, 1.0), 1.0)
    b = hold((0.0, 0.0, 2.0), 1.0)
    with pytest.raises(ValueError, match="starts 1 m away"):
        sample_segments([a, b], 100.0)
    # AND zero-duration blocks are dropped; nothing left is an error
    with pytest.raises(ValueError, match="positive duration"):
        sample_segments([hold((0.0, 0.0, 1.0), 0.0)], 100.0)
    with pytest.raises(ValueError, match="rate_hz"):
        sample_segments([a], 0.0)
    r = sample_segments([a, hold((0.0, 0.0, 1.0), 0.0), a], 10.0)
    assert len(r) == 21
    np.testing.assert_allclose(r.t_joins_s, [1.0])


@pytest.mark.parametrize("n_ulps", [-3, -1, 0, 1, 3])
@pytest.mark.parametrize(
    ("d1_s", "d2_s", "rate_hz"), [(0.1 + 0.2, 0.7 - 0.4, 10.0), (1.1, 2.2, 500.0)]
)
def test_sample_on_a_join_opens_the_next_block_whatever_the_last_bit(
    n_ulps: int, d1_s: float, d2_s: float, rate_hz: float
) -> None:
    # GIVEN a ground hold then a hover hold whose durations are whole periods up to rounding,
    # nudged a few ulps; THEN (counted by hand) the samples are 0 .. (d1 + d2) rate, the
    # one at t = d1 is the hover's first, the one before it the ground's last, and the
    # reference ends on t = d1 + d2 exactly on its last sample
    step = math.inf if n_ulps > 0 else -math.inf
    d1, d2 = d1_s, d2_s
    for _ in range(abs(n_ulps)):
        d1, d2 = float(np.nextafter(d1, step)), float(np.nextafter(d2, -step))
    g = (0.0, 0.0, 0.1)
    ref = sample_segments([hold(g, d1, PHASE_GROUND), hold(g, d2, PHASE_HOVER)], rate_hz)
    k1 = round(d1_s * rate_hz)
    n = round((d1_s + d2_s) * rate_hz) + 1
    assert len(ref) == n
    assert ref.phase[k1 - 1] == PHASE_GROUND
    assert ref.phase[k1] == PHASE_HOVER
    assert ref.index_at(ref.t_s[k1]) == k1
    assert ref.index_at(float(np.nextafter(k1 / rate_hz, -math.inf))) == k1
