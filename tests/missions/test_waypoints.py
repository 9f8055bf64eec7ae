"""The ``waypoints`` mission kind: schema, envelope check and compiled reference."""

from __future__ import annotations

import itertools
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from missions.compile import CENTRIPETAL_ACCEL_LIMIT_MPS2, check_envelope, compile_mission
from missions.errors import MissionError
from missions.schema import WaypointLeg, WaypointsMission, load_mission, parse_mission
from missions.waypoints_plan import waypoints_plan
from sim.airframe import FlightEnvelope
from sim.trajectory.circle import CircleMove
from sim.trajectory.reference import (
    PHASE_GROUND,
    PHASE_HOVER,
    PHASE_LANDED,
    PHASE_LANDING,
    PHASE_TAKEOFF,
    ReferenceTrajectory,
)

ENV = FlightEnvelope(
    airframe_id="white",
    max_speed_mps=12.0,
    max_accel_mps2=6.0,
    max_climb_rate_mps=3.0,
    max_altitude_m=120.0,
    rest_height_m=0.1,
)
MISSIONS_DIR = Path(__file__).resolve().parents[2] / "missions"
CHANNELS = ("p_W_m", "v_W_mps", "a_W_mps2", "j_W_mps3", "snap_W_mps4")


def doc(legs: list[dict[str, Any]], **over: Any) -> dict[str, Any]:
    return {"version": 1, "kind": "waypoints", "altitude_m": 5.0, "legs": legs, **over}


def wp(x: float, y: float, z: float = 5.0, **over: Any) -> dict[str, Any]:
    return {"type": "waypoint", "position_W_m": [x, y, z], **over}


LAND = {"type": "land"}


def error(data: dict[str, Any]) -> str:
    with pytest.raises(MissionError) as info:
        parse_mission(data, "m.json")
    msg = str(info.value)
    assert "\n" not in msg and msg.startswith("m.json: ")
    return msg


def assert_smooth(ref: ReferenceTrajectory, rel_tol: float = 1e-6) -> None:
    """No channel moves more per sample than its derivative's peak allows: p, v, a, jerk
    continuous (the same check as for the line and circle kinds). ``rel_tol`` allows for
    the sampled peak of the derivative missing the true one between samples (O(dt^2))."""
    for x, dx in itertools.pairwise(CHANNELS):
        step = np.linalg.norm(np.diff(getattr(ref, x), axis=0), axis=1).max()
        peak = np.linalg.norm(getattr(ref, dx), axis=1).max()
        assert step <= peak * ref.dt_s * (1 + rel_tol) + 1e-12, x


# ------------------------------------------------------------------------------ schema
def test_example_file_loads_and_compiles_within_the_envelope() -> None:
    m = load_mission(MISSIONS_DIR / "waypoints_example.json")
    assert isinstance(m, WaypointsMission)
    assert [leg.type for leg in m.legs] == [
        "waypoint", "waypoint", "speed", "loiter", "waypoint", "land",
    ]  # fmt: skip
    check_envelope(m, ENV)
    ref = compile_mission(m, ENV)
    assert ref.speed_mps.max() <= 6.0 + 1e-9  # the speed leg's 6 m/s is the fastest
    assert_smooth(ref)


@pytest.mark.parametrize(
    ("data", "expected"),
    [
        (doc([wp(10, 0)]), "field 'legs': must end with a 'land' leg (the last one is a 'wayp"),
        (doc([LAND, wp(10, 0), LAND]), "field 'legs[0].type': value 'land' is only allowed as"),
        (doc([{"type": "hover"}, LAND]), "field 'legs[0].type': value 'hover' is not a known leg"),
        (doc([{"position_W_m": [1, 2, 3]}, LAND]), "field 'legs[0].type': missing (required"),
        (doc([wp(10, 0) | {"position_W_m": [10, 0]}, LAND]), "must be a list of 3 numbers"),
        (doc([wp(10, 0, sped_mps=3), LAND]), "unknown field for a 'waypoint' leg; did you mean"),
        (doc([wp(10, 0, speed_mps=0), LAND]), "field 'legs[0].speed_mps': value 0 must be > 0"),
        (doc([wp(10, 0, hold_s=-1), LAND]), "field 'legs[0].hold_s': value -1 must be >= 0"),
        (
            doc([{"type": "loiter", "center_W_m": [0, 0, 5], "radius_m": 5, "turns": 1.5}, LAND]),
            "field 'legs[0].turns': value 1.5 must be an integer",
        ),
        (
            doc([wp(0.4, 0.3), LAND]),
            "field 'legs[0].position_W_m': value [0.4, 0.3, 5.0] is 0.5 m "
            "from the previous point, within its acceptance_m 1 m",
        ),
        (doc([]), "field 'legs': value [] must be a list of at least one leg"),
        (doc([{"type": "land", "position_W_m": [1, 2, 3]}]), "must be a list of 2 numbers [x, y]"),
    ],
)
def test_schema_errors_name_the_field_and_the_reason(data: dict[str, Any], expected: str) -> None:
    assert expected in error(data)


def test_a_waypoint_repeating_the_previous_point_is_a_hover() -> None:
    # GIVEN a waypoint exactly at the take-off point's flight height, held 4 s
    m = parse_mission(doc([wp(0, 0, hold_s=4.0), wp(10, 0), LAND]))
    # WHEN compiled THEN no move is flown before it; it is reached at the end of the
    # take-off hover and the vehicle holds there for 4 s
    segs, reached = waypoints_plan(m, ENV)  # type: ignore[arg-type]
    assert reached[0] == 2 and segs[3].duration_s == 4.0
    assert segs[3].start_W_m == (0.0, 0.0, 5.0)


@pytest.mark.parametrize(
    ("data", "expected"),
    [
        (doc([wp(10, 0, speed_mps=13.0), LAND]),
         "field 'legs[0].speed_mps': value 13 exceeds the limit 12 m/s of airframe 'white'"),
        (doc([{"type": "speed", "speed_mps": 20.0}, wp(10, 0), LAND]),
         "field 'legs[0].speed_mps': value 20 exceeds the limit 12 m/s"),
        (doc([wp(10, 0), LAND], cruise_speed_mps=15.0),
         "field 'cruise_speed_mps': value 15 exceeds the limit 12 m/s"),
        (doc([wp(10, 0, z=130.0), LAND]),
         "field 'legs[0].position_W_m': value 130 height z must be above the rest height 0.1 m "
         "and at most 120 m"),
        (doc([wp(10, 0, z=0.05), LAND]), "height z must be above the rest height 0.1 m"),
        (doc([wp(10, 0), LAND], max_accel_mps2=7.0), "field 'max_accel_mps2': value 7 exceeds"),
    ],
)  # fmt: skip
def test_envelope_errors_name_the_field_value_and_limit(
    data: dict[str, Any], expected: str
) -> None:
    m = parse_mission(data, "m.json")
    with pytest.raises(MissionError) as info:
        check_envelope(m, ENV, "m.json")
    assert expected in str(info.value)


def test_loiter_too_tight_for_its_speed_gives_the_smallest_radius() -> None:
    # GIVEN a 4 m circle at 10 m/s: v^2/r = 25 m/s^2 > 2 g = 19.6 m/s^2
    # THEN refused on the radius, quoting the least radius 100 / 19.6133 = 5.1 m
    loiter = {"type": "loiter", "center_W_m": [0, 0, 5], "radius_m": 4.0, "speed_mps": 10.0}
    m = parse_mission(doc([loiter, LAND]))
    with pytest.raises(MissionError) as info:
        check_envelope(m, ENV)
    msg = str(info.value)
    assert "field 'legs[0].radius_m': value 4 is too small for 10 m/s" in msg
    assert f"at least {100.0 / CENTRIPETAL_ACCEL_LIMIT_MPS2:.3g} m" in msg
    assert "at least 5.1 m" in msg
    check_envelope(parse_mission(doc([loiter | {"radius_m": 5.2}, LAND])), ENV)  # just fits


@pytest.mark.parametrize("n_ulps", [-4, -1, 0, 1, 4])
def test_loiter_on_exactly_the_least_radius_fits_whatever_the_last_bit(n_ulps: int) -> None:
    # GIVEN 10 m/s on r = 100 / (2 x 9.80665) m (the least radius, by hand) a few ulps off
    # THEN it fits on every machine; 1e-6 less radius does not
    r = 100.0 / (2.0 * 9.80665)
    for _ in range(abs(n_ulps)):
        r = float(np.nextafter(r, np.inf if n_ulps > 0 else -np.inf))
    loiter = {"type": "loiter", "center_W_m": [0, 0, 5], "radius_m": r, "speed_mps": 10.0}
    check_envelope(parse_mission(doc([loiter, LAND])), ENV)
    with pytest.raises(MissionError, match="too small"):
        check_envelope(parse_mission(doc([loiter | {"radius_m": r * (1 - 1e-6)}, LAND])), ENV)


# --------------------------------------------------------------------------- reference
def test_one_leg_duration_and_arrival_by_hand() -> None:
    # GIVEN 20 m east at 5 m/s, a = 3 m/s^2, T_j = 1 s (eq. (70) case 1):
    # a_p = 3, T_a = 5/3 - 1, ramps cover 5 (2 + T_a) = 13.33 m, cruise (20 - 13.33)/5 s
    m = parse_mission(doc([wp(20, 0), LAND], hover_s=0.0))
    segs, reached = waypoints_plan(m, ENV)  # type: ignore[arg-type]
    t_a = 5.0 / 3.0 - 1.0
    expected = 2.0 * (2.0 + t_a) + (20.0 - 5.0 * (2.0 + t_a)) / 5.0
    move = segs[reached[0]]
    assert math.isclose(move.duration_s, expected, rel_tol=1e-12)
    assert move.start_W_m == (0.0, 0.0, 5.0) and move.end_W_m == (20.0, 0.0, 5.0)


def test_climbing_leg_keeps_the_vertical_rate_limit() -> None:
    # GIVEN a 45 deg climb of 10 m at 5 m/s with climb_rate 2 m/s: 5 sin 45 = 3.5 > 2
    # THEN the leg flies at 2 / sin 45 = 2.83 m/s, so v_z never exceeds 2 m/s
    m = parse_mission(doc([wp(10, 0, z=15.0), LAND], climb_rate_mps=2.0))
    segs, reached = waypoints_plan(m, ENV)  # type: ignore[arg-type]
    move = segs[reached[0]]
    s = move.evaluate(np.linspace(0.0, move.duration_s, 2001))
    assert s.v_W_mps[:, 2].max() <= 2.0 + 1e-9
    assert math.isclose(np.linalg.norm(s.v_W_mps, axis=1).max(), 2.0 * math.sqrt(2.0), rel_tol=1e-6)


MIXED = doc(
    [
        wp(20, 0, hold_s=1.0),
        wp(20, 20, z=8.0),
        {"type": "speed", "speed_mps": 7.0},
        {"type": "loiter", "center_W_m": [0, 20, 8], "radius_m": 8, "turns": 2, "direction": "cw"},
        wp(-5, 5, z=6.0, speed_mps=3.0),
        {"type": "land", "position_W_m": [0, 0]},
    ],
    cruise_speed_mps=5.0,
)


@pytest.fixture(scope="module")
def mixed() -> tuple[WaypointsMission, ReferenceTrajectory]:
    m = parse_mission(MIXED)
    assert isinstance(m, WaypointsMission)
    return m, compile_mission(m, ENV)


def test_reference_is_continuous_and_within_the_envelope(
    mixed: tuple[WaypointsMission, ReferenceTrajectory],
) -> None:
    m, ref = mixed
    assert_smooth(ref)
    assert ref.speed_mps.max() <= 7.0 + 1e-9  # the fastest leg (and <= 12 m/s envelope)
    # tangential acceleration never exceeds max_accel; on the circle the total is
    # bounded by sqrt((v^2/r)^2 + a^2)
    assert np.linalg.norm(ref.a_W_mps2, axis=1).max() <= math.hypot(49.0 / 8.0, 3.0) + 1e-6
    assert np.abs(ref.v_W_mps[:, 2]).max() <= max(m.climb_rate_mps, m.descent_rate_mps) + 1e-9
    assert ref.p_W_m[0, 2] == ref.p_W_m[-1, 2] == ENV.rest_height_m
    assert np.all(ref.speed_mps[[0, -1]] == 0.0)


def test_reference_passes_through_every_waypoint_in_order_at_rest(
    mixed: tuple[WaypointsMission, ReferenceTrajectory],
) -> None:
    m, ref = mixed
    times = []
    for leg in m.legs:
        if isinstance(leg, WaypointLeg):
            d = np.linalg.norm(ref.p_W_m - np.array(leg.position_W_m), axis=1)
            k = int(np.argmin(d))
            assert d[k] < 1e-3, (leg.position_W_m, d[k])
            assert ref.speed_mps[k] < 0.05  # stop-and-go: at rest on the point
            times.append(ref.t_s[k])
    assert times == sorted(times)


def test_loiter_is_entered_at_rest_on_the_nearest_point_and_flown_on_the_radius(
    mixed: tuple[WaypointsMission, ReferenceTrajectory],
) -> None:
    m, _ref = mixed
    segs, reached = waypoints_plan(m, ENV)
    k = reached[3]
    arc = segs[k]
    assert isinstance(arc, CircleMove)
    # nearest point of the circle (centre (0, 20), r 8) from (20, 20, 8): (8, 20, 8)
    assert np.allclose(arc.start_W_m, (8.0, 20.0, 8.0), atol=1e-12)
    assert segs[k - 1].end_W_m == arc.start_W_m
    s = arc.evaluate(np.linspace(0.0, arc.duration_s, 4001))
    r = np.linalg.norm(s.p_W_m[:, :2] - np.array([0.0, 20.0]), axis=1)
    assert np.allclose(r, 8.0, atol=1e-9) and np.allclose(s.p_W_m[:, 2], 8.0)
    # from rest the acceleration is along the tangent: no radial part before any speed
    e_r = (s.p_W_m[1, :2] - np.array([0.0, 20.0])) / 8.0
    assert abs(np.dot(s.a_W_mps2[1, :2], e_r)) < 1e-3 * np.linalg.norm(s.a_W_mps2[1])
    # cw seen from above: the angular rate about +z is negative
    (rx, ry), (vx, vy) = s.p_W_m[2000, :2] - [0.0, 20.0], s.v_W_mps[2000, :2]
    assert rx * vy - ry * vx < 0.0
    assert math.isclose(np.linalg.norm(s.v_W_mps, axis=1).max(), 7.0, rel_tol=1e-9)


def test_phases_take_off_hover_legs_land(
    mixed: tuple[WaypointsMission, ReferenceTrajectory],
) -> None:
    _m, ref = mixed
    keep = np.concatenate([[True], ref.phase[1:] != ref.phase[:-1]])
    runs = [int(c) for c in ref.phase[keep]]
    assert runs[:3] == [PHASE_GROUND, PHASE_TAKEOFF, PHASE_HOVER]
    assert runs[-3:] == [PHASE_HOVER, PHASE_LANDING, PHASE_LANDED]
    end = ref.p_W_m[-1]
    assert math.hypot(end[0], end[1]) < 1e-12  # landed on the land leg's point


@settings(max_examples=25, deadline=None)
@given(
    pts=st.lists(
        st.tuples(
            st.floats(-40, 40), st.floats(-40, 40), st.floats(2.0, 20.0), st.floats(1.0, 12.0)
        ),
        min_size=1,
        max_size=4,
    )
)
def test_property_any_chain_is_smooth_passes_each_point_and_keeps_its_speed(
    pts: list[tuple[float, float, float, float]],
) -> None:
    legs: list[dict[str, Any]] = []
    prev = (0.0, 0.0, 5.0)
    for x, y, z, v in pts:
        if math.dist(prev, (x, y, z)) < 1.0:
            continue  # the schema refuses points within the acceptance radius
        legs.append(wp(x, y, z, speed_mps=v))
        prev = (x, y, z)
    m = parse_mission(doc([*legs, LAND]))
    assert isinstance(m, WaypointsMission)
    check_envelope(m, ENV)
    ref = compile_mission(m, ENV, rate_hz=500.0)
    assert_smooth(ref, rel_tol=1e-3)
    v_max = max([v for *_, v in pts] + [m.climb_rate_mps])
    assert ref.speed_mps.max() <= v_max + 1e-9
    vz = ref.v_W_mps[:, 2]
    assert vz.max() <= m.climb_rate_mps + 1e-9 and -vz.min() <= m.descent_rate_mps + 1e-9
    for leg in m.legs[:-1]:
        assert isinstance(leg, WaypointLeg)
        assert np.linalg.norm(ref.p_W_m - np.array(leg.position_W_m), axis=1).min() < 1e-3


def test_rest_upload_accepts_the_kind_and_names_the_bad_field(tmp_path: Path) -> None:
    import json

    from server.service import TwinService
    from server.service.errors import BadInputError
    from server.settings import TwinSettings

    body = (MISSIONS_DIR / "waypoints_example.json").read_bytes()
    svc = TwinService(TwinSettings(data_dir=tmp_path / "data"))
    try:
        rec = svc.add_mission(body, "application/json")
        assert rec["kind"] == "waypoints" and rec["content"]["legs"][3]["type"] == "loiter"
        bad = json.loads(body)
        bad["legs"][3]["radius_m"] = 1.0  # 6 m/s on 1 m: 36 m/s^2 > 2 g
        with pytest.raises(BadInputError) as info:
            svc.add_mission(json.dumps(bad).encode(), None)
        assert info.value.field == "legs[3].radius_m"
    finally:
        svc.close()
