"""Shipped scenarios load and mean what their names say; bad files name the field."""

import json

import numpy as np
import pytest

from missions.compile import compile_mission
from missions.errors import MissionError
from missions.scenarios import load_scenario, parse_scenario, scenario_names
from missions.schema import load_mission
from sim.annular.params import white
from sim.wind.flight_wind import conditions_from_reference, wind_for_flight
from sim.wind.mil import KT_MPS

REQUIRED = {"calm", "paper-outdoor", "light", "moderate", "severe", "transition-crossgust"}


def test_required_scenarios_ship_and_validate():
    assert REQUIRED <= set(scenario_names())
    for n in scenario_names():
        assert load_scenario(n).name == n


@pytest.mark.parametrize("name,kt", [("light", 15), ("moderate", 30), ("severe", 45)])
def test_intensity_scenarios_are_w20_15_30_45_kt(name, kt):
    t = load_scenario(name).turbulence
    assert t is not None and t.model == "dryden-mil-f-8785c" and t.intensity == name
    from sim.wind.mil import w20_from_intensity

    assert w20_from_intensity(name) == pytest.approx(kt * KT_MPS)


def _line_wind(name, seed):
    p = white()
    ref = compile_mission(load_mission("missions/line.json"), p.envelope)
    w, info = wind_for_flight(
        load_scenario(name), ref, altitude_m=10.0, span_m=0.7, dt_s=1e-3, seed=seed
    )
    return ref, w, info


def test_paper_outdoor_is_2mps_mean_with_gusts_up_to_5mps():
    # GIVEN the paper's line at 10 m: mean U(10 m) = 2 m/s (reference height 10 m)
    peaks = []
    for seed in range(20):
        _, w, info = _line_wind("paper-outdoor", seed)
        v = w.seq[:, :2] + 2.0 * w.mean[1:3]  # horizontal wind at 10 m
        peaks.append(np.linalg.norm(v, axis=1).max())
        assert w.mean[0] == pytest.approx(2.0)
        assert len(info["gusts"]) == 3
        assert all(1.0 <= g["amplitude_mps"] <= 3.0 for g in info["gusts"])
    # THEN the wind peaks near 5 m/s (mean 2 + gust <= 3 + weak turbulence)
    assert 4.0 < np.median(peaks) < 6.5


def test_transition_crossgust_hits_during_the_transition():
    ref, w, info = _line_wind("transition-crossgust", 0)
    cond = conditions_from_reference(ref, 10.0, 0.7, 1e-3)
    (g,) = info["gusts"]
    # the first 'move' phase (hover -> forward) starts at 10.95 s and lasts 4.33 s
    t_move = cond.phase_start_s["move"]
    assert g["start_s"] == pytest.approx(t_move + 1.0)
    t = np.arange(w.seq.shape[0]) * 1e-3
    j = int(np.argmax(w.seq[:, 1]))
    assert w.seq[j, 1] == pytest.approx(5.0, abs=1e-3)  # +y: across the east-heading line
    assert t_move < t[j] < t_move + 4.3


V1 = {"version": 1, "name": "x"}
DRYDEN = "dryden-mil-f-8785c"
BAD = [
    ({"name": "x"}, "version", "missing"),
    ({"version": 2, "name": "x"}, "version", "version"),
    ({**V1, "mean": {"speed_mps": -1}}, "mean.speed_mps", ">= 0"),
    ({**V1, "turbulence": {"model": "dryden"}}, "turbulence.model", "must be"),
    ({**V1, "turbulence": {"model": DRYDEN}}, "turbulence", "intensity"),
    (
        {**V1, "gusts": [{"amplitude_mps": 3, "length_m": 0, "start_s": 1}]},
        "gusts[0].length_m",
        "> 0",
    ),
    ({**V1, "wind": 3}, "wind", "unknown field"),
    ({**V1, "random_gusts": {"count": 2, "amplitude_mps": [3, 1]}}, "random_gusts", "above"),
]


@pytest.mark.parametrize("doc,field,needle", BAD)
def test_bad_scenarios_name_the_field_and_reason(doc, field, needle):
    with pytest.raises(MissionError) as e:
        parse_scenario(doc, "bad.yaml")
    msg = str(e.value)
    assert "\n" not in msg
    assert f"field '{field}'" in msg and needle in msg and msg.startswith("bad.yaml")


def test_unknown_scenario_name_lists_the_known_ones():
    with pytest.raises(MissionError) as e:
        load_scenario("hurricane")
    assert "hurricane" in str(e.value) and "paper-outdoor" in str(e.value)


def test_scenario_from_a_json_file(tmp_path):
    f = tmp_path / "s.json"
    f.write_text(json.dumps({"version": 1, "name": "mine", "mean": {"speed_mps": 3}}))
    assert load_scenario(f).mean.speed_mps == 3


def test_phase_start_times_are_the_first_sample_of_each_phase() -> None:
    # GIVEN the line mission's reference
    ref = compile_mission(load_mission("missions/line.json"), white().envelope)
    cond = conditions_from_reference(ref, 10.0, 0.7, 1e-3)
    # THEN each phase present starts at its first sample (a plain scan), none other listed
    expected = {}
    for k, code in enumerate(np.asarray(ref.phase).tolist()):
        name = ref.phase_names[code]
        expected.setdefault(name, k / ref.rate_hz)
    assert cond.phase_start_s == expected
    assert list(cond.phase_start_s) == [n for n in ref.phase_names.values() if n in expected]
