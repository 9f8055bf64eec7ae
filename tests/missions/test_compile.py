"""Envelope check and mission compilation (missions.compile)."""

from __future__ import annotations

import itertools
import json
import math
from pathlib import Path

import numpy as np
import pytest

from missions.compile import (
    CENTRIPETAL_ACCEL_LIMIT_MPS2,
    GROUND_IDLE_S,
    LANDED_S,
    check_envelope,
    compile_mission,
)
from missions.errors import MissionError
from missions.schema import CircleMission, LineMission, load_mission
from sim.airframe import FlightEnvelope
from sim.trajectory.reference import (
    PHASE_CRUISE,
    PHASE_GROUND,
    PHASE_HOVER,
    PHASE_LANDED,
    PHASE_LANDING,
    PHASE_MOVE,
    PHASE_TAKEOFF,
    ReferenceTrajectory,
)

ENV = FlightEnvelope(
    airframe_id="white",
    max_speed_mps=15.0,
    max_accel_mps2=5.0,
    max_climb_rate_mps=3.0,
    max_altitude_m=100.0,
    rest_height_m=0.3,
)
MISSIONS_DIR = Path(__file__).resolve().parents[2] / "missions"
CHANNELS = ("p_W_m", "v_W_mps", "a_W_mps2", "j_W_mps3", "snap_W_mps4")


@pytest.fixture(scope="module")
def line_ref() -> ReferenceTrajectory:
    return compile_mission(load_mission(MISSIONS_DIR / "line.json"), ENV)


@pytest.fixture(scope="module")
def circle_ref() -> ReferenceTrajectory:
    return compile_mission(load_mission(MISSIONS_DIR / "circle.json"), ENV)


def runs(phase: np.ndarray) -> list[int]:
    """Phase codes with consecutive repeats collapsed."""
    keep = np.concatenate([[True], phase[1:] != phase[:-1]])
    return [int(c) for c in phase[keep]]


def assert_smooth(ref: ReferenceTrajectory) -> None:
    """No channel moves more per sample than its derivative's peak allows."""
    for x, dx in itertools.pairwise(CHANNELS):
        step = np.linalg.norm(np.diff(getattr(ref, x), axis=0), axis=1).max()
        peak = np.linalg.norm(getattr(ref, dx), axis=1).max()
        assert step <= peak * ref.dt_s * (1 + 1e-6) + 1e-12, x


def test_line_phase_sequence(line_ref: ReferenceTrajectory) -> None:
    # GIVEN the paper line THEN ground, take-off, hover, out (speed up, cruise, brake),
    # hover, back, hover, landing, landed
    out = [PHASE_MOVE, PHASE_CRUISE, PHASE_MOVE]
    assert runs(line_ref.phase) == [
        PHASE_GROUND,
        PHASE_TAKEOFF,
        PHASE_HOVER,
        *out,
        PHASE_HOVER,
        *out,
        PHASE_HOVER,
        PHASE_LANDING,
        PHASE_LANDED,
    ]
    assert line_ref.rate_hz == 500.0
    assert line_ref.dt_s == pytest.approx(0.002)


def test_line_reaches_60m_at_10mps(line_ref: ReferenceTrajectory) -> None:
    # GIVEN the paper line (60 m east at 10 m/s, 10 m up, rest height 0.3 m)
    p, v = line_ref.p_W_m, line_ref.v_W_mps
    # THEN it starts and ends on the ground at the start point
    np.testing.assert_array_equal(p[0], [0.0, 0.0, 0.3])
    np.testing.assert_allclose(p[-1], [0.0, 0.0, 0.3], atol=1e-12)
    # AND reaches exactly x = 60 m, and top speed 10 m/s, all at 10 m altitude, no drift in y
    assert p[:, 0].max() == 60.0
    assert line_ref.speed_mps.max() == pytest.approx(10.0, abs=1e-12)
    moving = np.isin(line_ref.phase, [PHASE_MOVE, PHASE_CRUISE])
    np.testing.assert_array_equal(p[moving, 2], 10.0)
    np.testing.assert_array_equal(p[:, 1], 0.0)
    # AND during cruise the speed is exactly the top speed, along +/-x
    cruise = line_ref.phase == PHASE_CRUISE
    np.testing.assert_allclose(np.abs(v[cruise, 0]), 10.0)
    # AND along x the acceleration never exceeds max_accel_mps2 = 3
    assert np.abs(line_ref.a_W_mps2[:, 0]).max() <= 3.0 * (1 + 1e-12)


def test_line_duration_by_hand(line_ref: ReferenceTrajectory) -> None:
    # GIVEN the paper line, climb 2 m/s, descent 1 m/s, a 3 m/s^2, T_j 1 s, hover 3 s
    # THEN by hand (ramp distance v (2 T_j + T_a), a_p = min(a, v / T_j)):
    # take-off 9.7 m: a_p = 2, T_a = 0, ramps 4 m, cruise 5.7/2 = 2.85 s -> 6.85 s;
    # each leg: a_p = 3, T_a = 7/3, ramps 130/3 m, cruise 5/3 s -> 31/3 s;
    # landing 9.7 m: a_p = 1, T_a = 0, ramps 2 m, cruise 7.7 s -> 11.7 s.
    expected = GROUND_IDLE_S + 6.85 + 3 + 31 / 3 + 3 + 31 / 3 + 3 + 11.7 + LANDED_S
    joins = np.cumsum([GROUND_IDLE_S, 6.85, 3, 31 / 3, 3, 31 / 3, 3, 11.7])
    np.testing.assert_allclose(line_ref.t_joins_s, joins, atol=1e-9)
    assert expected <= line_ref.duration_s < expected + line_ref.dt_s
    # AND the ground and landed phases last 1 s and 2 s
    assert np.sum(line_ref.phase == PHASE_GROUND) == pytest.approx(GROUND_IDLE_S * 500, abs=1)
    assert np.sum(line_ref.phase == PHASE_LANDED) == pytest.approx(LANDED_S * 500, abs=1)


def test_line_heading_and_start_point() -> None:
    # GIVEN a 20 m line heading 90 deg (north, +y) from (5, -2), twist 90 deg
    m = LineMission(start_W_m=(5.0, -2.0), heading_deg=90.0, length_m=20.0, psi_deg=90.0)
    ref = compile_mission(m, ENV, rate_hz=100.0)
    # THEN it goes to (5, 18) and back, x unchanged, and psi is pi/2 everywhere
    assert ref.p_W_m[:, 1].max() == pytest.approx(18.0, abs=1e-12)
    np.testing.assert_allclose(ref.p_W_m[:, 0], 5.0, atol=1e-12)
    np.testing.assert_allclose(ref.psi_rad, math.pi / 2)
    assert ref.dt_s == pytest.approx(0.01)


def test_line_is_smooth_everywhere(line_ref: ReferenceTrajectory) -> None:
    # GIVEN the compiled line THEN p, v, a and jerk have no jumps (joins included) and
    # finite differences of p give v
    assert_smooth(line_ref)
    fd = np.gradient(line_ref.p_W_m, line_ref.dt_s, axis=0)[1:-1]
    assert np.abs(fd - line_ref.v_W_mps[1:-1]).max() < 1e-4


def test_circle_cruise_speed_radius_and_acceleration(circle_ref: ReferenceTrajectory) -> None:
    # GIVEN the paper circle (r = 10 m, 10 m/s, centre (0, 0), 3 laps ccw)
    c = np.array([0.0, 0.0, 10.0])
    cruise = circle_ref.phase == PHASE_CRUISE
    rel = circle_ref.p_W_m[cruise] - c
    # THEN during cruise: radius 10, speed 10, |a| = v^2 / r = 10 m/s^2 towards the centre
    np.testing.assert_allclose(np.linalg.norm(rel, axis=1), 10.0)
    np.testing.assert_allclose(circle_ref.speed_mps[cruise], 10.0)
    np.testing.assert_allclose(
        circle_ref.a_W_mps2[cruise], -rel * (10.0**2 / 10.0) / 10.0, atol=1e-9
    )
    # AND cruise lasts 3 laps: 3 * 2 pi * 10 / 10 = 6 pi s (to one sample)
    assert cruise.sum() * circle_ref.dt_s == pytest.approx(6 * math.pi, abs=2 * circle_ref.dt_s)


def test_circle_start_end_and_phases(circle_ref: ReferenceTrajectory) -> None:
    # GIVEN the paper circle THEN it takes off at centre + (r, 0) = (10, 0)
    np.testing.assert_array_equal(circle_ref.p_W_m[0], [10.0, 0.0, 0.3])
    # AND, since the cruise is whole laps, it stops at the polar angle covered by speeding
    # up and braking: v (2 T_j + T_a) / r = 10 * (13/3) / 10 = 13/3 rad, and lands there
    theta = 13.0 / 3.0
    np.testing.assert_allclose(
        circle_ref.p_W_m[-1], [10 * math.cos(theta), 10 * math.sin(theta), 0.3], atol=1e-9
    )
    assert runs(circle_ref.phase) == [
        PHASE_GROUND,
        PHASE_TAKEOFF,
        PHASE_HOVER,
        PHASE_MOVE,
        PHASE_CRUISE,
        PHASE_MOVE,
        PHASE_HOVER,
        PHASE_LANDING,
        PHASE_LANDED,
    ]
    assert_smooth(circle_ref)


def test_clockwise_circle_turns_the_other_way() -> None:
    # GIVEN a clockwise circle THEN z of r x v is never positive and it stops at -13/3 rad
    ref = compile_mission(CircleMission(direction="cw", laps=1), ENV, rate_hz=200.0)
    rel = ref.p_W_m - [0.0, 0.0, 0.0]
    assert np.cross(rel, ref.v_W_mps)[:, 2].max() <= 1e-9
    theta = -13.0 / 3.0
    np.testing.assert_allclose(
        ref.p_W_m[-1, :2], [10 * math.cos(theta), 10 * math.sin(theta)], atol=1e-9
    )


def test_envelope_message_names_field_value_and_limit(tmp_path: Path) -> None:
    # GIVEN a line at 40 m/s for an airframe limited to 15 m/s
    path = tmp_path / "bad.json"
    path.write_text(json.dumps({"version": 1, "kind": "line", "top_speed_mps": 40}))
    mission = load_mission(path)
    # THEN the check names file, field, value, limit and airframe on one line
    with pytest.raises(MissionError) as info:
        check_envelope(mission, ENV, source=path)
    assert str(info.value) == (
        f"{path}: field 'top_speed_mps': value 40 exceeds the limit 15 m/s of airframe 'white'"
    )
    # AND compile_mission refuses it too
    with pytest.raises(MissionError, match="top_speed_mps"):
        compile_mission(mission, ENV)


@pytest.mark.parametrize(
    ("mission", "expected"),
    [
        (CircleMission(speed_mps=16.0), "field 'speed_mps': value 16 exceeds the limit 15 m/s"),
        (LineMission(max_accel_mps2=6.0), "field 'max_accel_mps2': value 6 exceeds the limit 5"),
        (LineMission(climb_rate_mps=4.0), "field 'climb_rate_mps': value 4 exceeds the limit 3"),
        (CircleMission(descent_rate_mps=3.5), "field 'descent_rate_mps': value 3.5 exceeds"),
        (LineMission(altitude_m=150.0), "field 'altitude_m': value 150 exceeds the limit 100 m"),
        (LineMission(altitude_m=0.2), "field 'altitude_m': value 0.2 must be above the rest"),
        # 15^2 / 10 = 22.5 m/s^2 > 2 g = 19.6 m/s^2
        (CircleMission(speed_mps=15.0), "field 'speed_mps': value 15 on radius_m 10 gives a"),
    ],
)
def test_envelope_violations(mission: LineMission | CircleMission, expected: str) -> None:
    # GIVEN a mission beyond one limit of the airframe THEN the message names it
    with pytest.raises(MissionError) as info:
        check_envelope(mission, ENV)
    assert expected in str(info.value)
    assert "\n" not in str(info.value)


def test_paper_circle_passes_the_centripetal_bound() -> None:
    # GIVEN the paper circle: v^2 / r = 10 m/s^2, above the 5 m/s^2 tangential limit
    # THEN it passes, because the centripetal bound is 2 g = 19.6 m/s^2
    assert CENTRIPETAL_ACCEL_LIMIT_MPS2 == pytest.approx(19.6133)
    check_envelope(CircleMission(), ENV)
    # AND 14 m/s on 10 m (19.6 m/s^2) still passes while 14.1 m/s (19.9) does not
    check_envelope(CircleMission(speed_mps=14.0), ENV)
    with pytest.raises(MissionError, match="2 g"):
        check_envelope(CircleMission(speed_mps=14.1), ENV)


@pytest.mark.parametrize("n_ulps", [-4, -1, 0, 1, 4])
@pytest.mark.parametrize("speed_mps", [10.0, 12.5, 14.0])
def test_circle_at_exactly_two_g_passes_whatever_the_last_bit(
    n_ulps: int, speed_mps: float
) -> None:
    # GIVEN the smallest radius the error message quotes for a speed, r = v^2 / (2 g) computed
    # by hand here, a few ulps either way; THEN v^2 / r is 2 g up to rounding: accepted, while
    # 1e-6 less radius (v^2/r 1e-6 over 2 g, far above rounding) is refused
    r = speed_mps**2 / (2.0 * 9.80665)
    step = math.inf if n_ulps > 0 else -math.inf
    for _ in range(abs(n_ulps)):
        r = float(np.nextafter(r, step))
    check_envelope(CircleMission(speed_mps=speed_mps, radius_m=r), ENV)
    with pytest.raises(MissionError, match="2 g"):
        check_envelope(CircleMission(speed_mps=speed_mps, radius_m=r * (1.0 - 1e-6)), ENV)


def test_zero_hover_still_smooth() -> None:
    # GIVEN a line with no hover at the ends (moves are joined directly)
    ref = compile_mission(LineMission(hover_s=0.0, length_m=5.0), ENV, rate_hz=1000.0)
    # THEN it is still continuous in p, v, a, jerk and has no HOVER samples
    assert_smooth(ref)
    assert not np.any(ref.phase == PHASE_HOVER)
