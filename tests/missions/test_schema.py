"""Mission-file models and loader (missions.schema)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pydantic import ValidationError

from missions.errors import MissionError
from missions.schema import CircleMission, LineMission, load_mission, parse_mission

MISSIONS_DIR = Path(__file__).resolve().parents[2] / "missions"


def write(tmp_path: Path, name: str, text: str) -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def load_error(path: Path) -> str:
    with pytest.raises(MissionError) as info:
        load_mission(path)
    msg = str(info.value)
    # Every message is a single line, starts with the file name, and carries no traceback.
    assert "\n" not in msg
    assert msg.startswith(f"{path}: ")
    assert "Traceback" not in msg
    assert "pydantic" not in msg
    return msg


def line_doc(**over: Any) -> dict[str, Any]:
    return {"version": 1, "kind": "line", "name": "t", **over}


def circle_doc(**over: Any) -> dict[str, Any]:
    return {"version": 1, "kind": "circle", "name": "t", **over}


def test_defaults_reproduce_the_paper() -> None:
    # GIVEN the models with no arguments THEN they are seed 000 §5's experiments:
    # a 60 m line at 10 m/s, and a circle of radius 10 m at 10 m/s
    line, circ = LineMission(), CircleMission()
    assert (line.length_m, line.top_speed_mps, line.version) == (60.0, 10.0, 1)
    assert (line.start_W_m, line.altitude_m, line.heading_deg) == ((0.0, 0.0), 10.0, 0.0)
    assert (line.max_accel_mps2, line.jerk_pulse_s, line.hover_s) == (3.0, 1.0, 3.0)
    assert (line.climb_rate_mps, line.descent_rate_mps, line.psi_deg) == (2.0, 1.0, 0.0)
    assert (circ.radius_m, circ.speed_mps, circ.laps, circ.direction) == (10.0, 10.0, 3, "ccw")
    assert circ.center_W_m == (0.0, 0.0)


@pytest.mark.parametrize(
    ("fname", "model"), [("line.json", LineMission), ("circle.json", CircleMission)]
)
def test_example_files_load_to_the_defaults(fname: str, model: type) -> None:
    # GIVEN the shipped example WHEN loaded THEN it is version 1, named, and equal to the
    # paper defaults apart from the name
    m = load_mission(MISSIONS_DIR / fname)
    assert isinstance(m, model)
    assert m.version == 1 and m.name
    assert m.model_dump(exclude={"name"}) == model().model_dump(exclude={"name"})


def test_yaml_and_yml_load_like_json(tmp_path: Path) -> None:
    # GIVEN the same circle written as JSON, .yaml and .yml (with YAML 1.2 style 1e1)
    doc = circle_doc(radius_m=12.5, laps=2, direction="cw")
    j = write(tmp_path, "c.json", json.dumps(doc))
    yaml_text = "version: 1\nkind: circle\nname: t\nradius_m: 1.25e1\nlaps: 2\ndirection: cw\n"
    y1 = write(tmp_path, "c.yaml", yaml_text)
    y2 = write(tmp_path, "c.YML", yaml_text)
    # THEN all three give the same mission
    assert load_mission(j) == load_mission(y1) == load_mission(y2)
    circ = load_mission(y1)
    assert isinstance(circ, CircleMission)
    assert circ.radius_m == 12.5


def test_field_error_names_file_field_value_and_reason(tmp_path: Path) -> None:
    # GIVEN a circle with a negative radius THEN the one-line message says exactly that
    p = write(tmp_path, "bad.json", json.dumps(circle_doc(radius_m=-1)))
    assert load_error(p) == f"{p}: field 'radius_m': value -1 must be > 0"


@pytest.mark.parametrize(
    ("doc", "expected"),
    [
        (line_doc(length_m=-5), "field 'length_m': value -5 must be > 0"),
        (line_doc(top_speed_mps=0), "field 'top_speed_mps': value 0 must be > 0"),
        (line_doc(hover_s=-0.5), "field 'hover_s': value -0.5 must be >= 0"),
        (line_doc(heading_deg=400), "field 'heading_deg': value 400 must be <= 360"),
        (circle_doc(radius_m=0), "field 'radius_m': value 0 must be > 0"),
        (circle_doc(laps=0), "field 'laps': value 0 must be >= 1"),
        (circle_doc(laps=2.5), "field 'laps': value 2.5 must be an integer"),
        (circle_doc(direction="left"), "field 'direction': value 'left' must be 'ccw' or 'cw'"),
        (line_doc(length_m=True), "field 'length_m': value true must be a finite number"),
        (line_doc(length_m="60"), "field 'length_m': value '60' must be a finite number"),
        (line_doc(start_W_m=[1]), "field 'start_W_m': value [1] must be a list of 2 numbers"),
        (line_doc(start_W_m=[1, 2, 3]), "field 'start_W_m': value [1, 2, 3] must be a list"),
        (line_doc(start_W_m=[1, "a"]), "field 'start_W_m[1]': value 'a' must be a finite"),
        (line_doc(name=""), "field 'name': value '' must not be empty"),
        (
            line_doc(top_speed=12),
            "field 'top_speed': unknown field for kind 'line'; did you mean 'top_speed_mps'?",
        ),
        (circle_doc(length_m=60), "field 'length_m': unknown field for kind 'circle'"),
        (
            {"version": 1, "name": "t"},
            "field 'kind': missing (required; one of 'line', 'circle', 'turbine_inspection', "
            "'waypoints')",
        ),
        (line_doc(kind="triangle"), "field 'kind': value 'triangle' is not a known mission kind"),
        ({"kind": "line"}, "field 'version': missing (required; this twin reads version 1)"),
        (line_doc(version=2), "field 'version': value 2 is not a supported mission file version"),
        (line_doc(length_m=-1, hover_s=-1), "(and 1 more problem)"),
    ],
)
def test_validation_errors_are_one_line_and_name_the_field(
    tmp_path: Path, doc: dict[str, Any], expected: str
) -> None:
    # GIVEN a mission file with one bad field WHEN loaded THEN the message names it
    p = write(tmp_path, "bad.json", json.dumps(doc))
    msg = load_error(p)
    assert expected in msg, msg


def test_non_finite_numbers_are_rejected(tmp_path: Path) -> None:
    # GIVEN JSON's NaN / Infinity extensions THEN they are not accepted as numbers
    p = write(tmp_path, "nan.json", '{"version": 1, "kind": "line", "length_m": NaN}')
    assert "field 'length_m': value nan must be a finite number" in load_error(p)
    p = write(tmp_path, "inf.yaml", "version: 1\nkind: circle\ncenter_W_m: [0, .inf]\n")
    assert "field 'center_W_m[1]': value inf must be a finite number" in load_error(p)


def test_malformed_json_gives_line_and_column(tmp_path: Path) -> None:
    # GIVEN JSON with a missing comma on line 3 (column 3 starts the next key)
    p = write(tmp_path, "m.json", '{\n  "version": 1\n  "kind": "line"\n}\n')
    # THEN one line with the position
    assert load_error(p) == f"{p}: invalid JSON at line 3, column 3: Expecting ',' delimiter"


def test_malformed_yaml_gives_one_line_with_position(tmp_path: Path) -> None:
    # GIVEN YAML whose line 2 opens a flow sequence that never closes
    p = write(tmp_path, "m.yaml", "version: 1\nkind: [line\nname: x\n")
    msg = load_error(p)
    # THEN the message is one line naming the file and a line/column
    assert msg.startswith(f"{p}: invalid YAML at line ")
    assert ", column " in msg


def test_duplicate_keys_are_rejected(tmp_path: Path) -> None:
    # GIVEN a key given twice (the last would silently win) THEN both formats refuse it
    pj = write(tmp_path, "d.json", '{"version": 1, "kind": "line", "kind": "circle"}')
    assert "duplicate key 'kind'" in load_error(pj)
    py = write(tmp_path, "d.yaml", "version: 1\nkind: line\nlength_m: 1\nlength_m: 2\n")
    assert "duplicate key 'length_m'" in load_error(py)
    assert "line 4" in load_error(py)


@pytest.mark.parametrize(
    ("name", "text", "expected"),
    [
        ("m.txt", "{}", "unsupported mission file type '.txt'"),
        ("empty.yaml", "", "mission must be a mapping of field names to values, got an empty"),
        ("list.json", "[1, 2]", "mission must be a mapping of field names to values, got a list"),
    ],
)
def test_document_level_errors(tmp_path: Path, name: str, text: str, expected: str) -> None:
    # GIVEN a file that is not a mission mapping THEN the message says why, on one line
    assert expected in load_error(write(tmp_path, name, text))


def test_missing_file(tmp_path: Path) -> None:
    # GIVEN a path that does not exist THEN a one-line "cannot read" error
    msg = load_error(tmp_path / "nope.json")
    assert "cannot read file: No such file or directory" in msg


def test_models_are_frozen_and_forbid_extra() -> None:
    # GIVEN a mission THEN it cannot be mutated, and unknown keyword fields are refused
    m = LineMission()
    with pytest.raises(ValidationError):
        m.length_m = 5.0
    with pytest.raises(ValidationError):
        LineMission(speed=3.0)  # type: ignore[call-arg]


def test_mission_error_attributes() -> None:
    # GIVEN an error with all parts THEN it is a ValueError exposing them
    err = MissionError("must be > 0", source="a.json", field="radius_m", value=-1.0)
    assert isinstance(err, ValueError)
    assert (err.source, err.field, err.value, err.reason) == (
        "a.json",
        "radius_m",
        -1.0,
        "must be > 0",
    )
    assert str(err) == "a.json: field 'radius_m': value -1 must be > 0"
    assert str(err.with_source("b.yaml")) == "b.yaml: field 'radius_m': value -1 must be > 0"
    assert str(MissionError("bad\nthing")) == "bad thing"


@settings(max_examples=60, deadline=None)
@given(
    field=st.sampled_from(["length_m", "top_speed_mps", "altitude_m", "max_accel_mps2"]),
    value=st.floats(max_value=0.0, allow_nan=False, allow_infinity=False),
)
def test_property_non_positive_values_are_named(field: str, value: float) -> None:
    # GIVEN any non-positive value of a strictly positive line field THEN the error names it
    with pytest.raises(MissionError) as info:
        parse_mission(line_doc(**{field: value}), "x.json")
    assert str(info.value).startswith(f"x.json: field '{field}': value ")
    assert str(info.value).endswith("must be > 0")


@settings(max_examples=60, deadline=None)
@given(
    length=st.floats(0.1, 1e4),
    speed=st.floats(0.1, 100.0),
    heading=st.floats(-360.0, 360.0),
    start=st.tuples(st.floats(-1e4, 1e4), st.floats(-1e4, 1e4)),
)
def test_property_valid_lines_round_trip(
    length: float, speed: float, heading: float, start: tuple[float, float]
) -> None:
    # GIVEN any sensible line WHEN dumped to JSON and parsed again THEN nothing changes
    m = LineMission(length_m=length, top_speed_mps=speed, heading_deg=heading, start_W_m=start)
    again = parse_mission(json.loads(json.dumps(m.model_dump(mode="json"))))
    assert again == m
