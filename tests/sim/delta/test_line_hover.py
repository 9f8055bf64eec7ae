"""The delta wing's line in a gusty forecast (issue 20): the gust forecast, the rule that
picks hover mode when the wing-borne cruise is too close to the stall fold, the hover-mode
plan, and the closed loop in paper-outdoor.

Hand numbers. paper-outdoor at the line's 10 m: MIL-F-8785C low altitude with W20 = 4 kt,
h = 10 m = 32.81 ft: sigma_w = 0.1 W20 = 0.2058 m/s, sigma_u = sigma_w / (0.177 + 0.000823
h)^0.4 = 0.3886 m/s (field notes "Wind turbulence"); gusts up to 3 m/s; forecast gust
increment dV = 3 + 3 sigma_u = 4.166 m/s. The 10 m/s cruise is 0.65 m/s above the 9.35 m/s
stall fold (docs/delta-model.md, trim table): 0.65 < 4.17, hover mode; 20 m/s (line_fast):
10.65 > 4.17, wing-borne.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from missions.scenarios.schema import WindScenario, load_scenario
from missions.schema import LineMission
from sim.delta import closed_loop as cl
from sim.wind.forecast import gust_forecast_mps

ROOT = Path(__file__).resolve().parents[3]
KT_MPS = 1852.0 / 3600.0


def _line(name: str = "line.json") -> LineMission:
    return LineMission(**json.loads((ROOT / "missions" / name).read_text()))


def _steady() -> WindScenario:
    return WindScenario.model_validate({
        "version": 1, "name": "steady", "description": "2 m/s toward north",
        "mean": {"speed_mps": 2.0, "toward_deg": 90.0, "reference_height_m": 10.0,
                 "profile": "uniform"},
    })  # fmt: skip


def test_gust_forecast_of_paper_outdoor_is_the_hand_number() -> None:
    """GIVEN paper-outdoor (W20 = 4 kt Dryden, random gusts 1-3 m/s) at 10 m WHEN its gust
    forecast is read THEN it is 3 m/s plus 3 sigma_u of MIL-F-8785C at 32.8 ft."""
    h_ft = 10.0 / 0.3048
    sigma_w = 0.1 * 4.0 * KT_MPS
    sigma_u = sigma_w / (0.177 + 0.000823 * h_ft) ** 0.4
    assert sigma_u == pytest.approx(0.3886, abs=1e-4)
    got = gust_forecast_mps(load_scenario("paper-outdoor"), 10.0, 10.0)
    assert got == pytest.approx(3.0 + 3.0 * sigma_u, rel=1e-6)


def test_gust_forecast_is_zero_without_gusts_or_turbulence() -> None:
    """GIVEN no scenario, calm air and a steady wind WHEN forecast THEN no gust increment;
    GIVEN one fixed 2.5 m/s gust and random gusts of 1-3 m/s, no turbulence THEN 3 m/s."""
    assert gust_forecast_mps(None, 10.0, 10.0) == 0.0
    assert gust_forecast_mps(load_scenario("calm"), 10.0, 10.0) == 0.0
    assert gust_forecast_mps(_steady(), 10.0, 10.0) == 0.0
    s = WindScenario.model_validate({
        "version": 1, "name": "gusts", "mean": {"speed_mps": 2.0},
        "gusts": [{"amplitude_mps": 2.5, "length_m": 20.0, "start_s": 5.0}],
        "random_gusts": {"count": 2, "amplitude_mps": [1.0, 3.0]},
    })  # fmt: skip
    assert gust_forecast_mps(s, 10.0, 10.0) == pytest.approx(3.0, abs=1e-12)


def test_rule_hover_mode_for_the_10mps_line_in_gusts_only() -> None:
    """GIVEN the delta (stall fold 9.35 m/s) WHEN the rule is asked THEN 10 m/s in a
    4.17 m/s gust forecast is not wing-borne, 20 m/s is, and 10 m/s without gusts is."""
    from sim.delta.line_hover import stall_margin_mps, wingborne_holds_gusts
    from sim.delta.params import DeltaParams

    p = DeltaParams()
    assert stall_margin_mps(p, 10.0) == pytest.approx(0.65, abs=0.01)
    assert not wingborne_holds_gusts(p, 10.0, 4.17)
    assert wingborne_holds_gusts(p, 20.0, 4.17)
    assert wingborne_holds_gusts(p, 10.0, 0.0)


@pytest.fixture(scope="module")
def gusty_plan():
    from sim.airframes.registry import get_airframe

    return get_airframe("delta").plan(_line(), load_scenario("paper-outdoor"), controller="twin")


@pytest.mark.slow
def test_gusty_line_plan_is_hover_mode_edge_on_along_the_line(gusty_plan) -> None:
    """GIVEN line.json in paper-outdoor's forecast WHEN planned for the twin THEN it is the
    hover-mode line: its horizontal speed never exceeds 1 m/s (LINE_HOVER_MPS; the climb is
    the mission's 2 m/s), keeps the nose up
    (pitch from vertical < 20 deg), reaches 60 m east and lands where it took off, and where
    the air it meets (mean wind minus reference velocity) is faster than 0.3 m/s the wing
    meets it edge-on: no component along the belly normal z_B."""
    plan = gusty_plan.native
    assert plan.info["hover_mode_line"] is True
    assert plan.info["gust_forecast_mps"] == pytest.approx(4.166, abs=1e-3)
    R = plan.ref
    V = R[:, cl.R_V : cl.R_V + 3]
    assert float(np.hypot(V[:, 0], V[:, 1]).max()) <= 1.0 + 1e-9
    P = R[:, cl.R_P : cl.R_P + 3]
    assert float(P[:, 1].max()) == pytest.approx(60.0, abs=1e-6)  # NED east
    assert np.abs(P[-1, 0:2]).max() < 1e-9
    Rbo = R[:, cl.R_RBO : cl.R_RBO + 9].reshape(-1, 3, 3)
    nose_up = -Rbo[:, 2, 0]  # x_B's up component (NED: -D)
    assert float(np.degrees(np.arccos(np.clip(nose_up, -1, 1))).max()) < 20.0
    # the mean wind at the reference: 2.0 (h / 10)^0.143 toward north (NED x)
    # (above 2 m, clear of the profile's lower cut-off)
    h = np.maximum(-P[:, 2], 0.01)
    air = np.zeros_like(V)
    air[:, 0] = 2.0 * (h / 10.0) ** 0.143
    air -= V
    fast = (np.hypot(air[:, 0], air[:, 1]) > 0.3) & (h > 2.0)
    z_B = Rbo[:, :, 2]  # belly axis in NED (columns of R_b^o are the body axes)
    normal = np.einsum("ni,ni->n", air, z_B)
    assert float(np.abs(normal[fast]).max()) < 0.05 * 2.0


@pytest.mark.slow
@pytest.mark.parametrize("seed", [4, 1])
def test_gusty_line_flies_in_hover_mode_where_the_wing_borne_crashed(seed: int) -> None:
    """GIVEN line.json in paper-outdoor, seed 4 (the wing-borne air-relative line crashed
    there at 37.3 s: the SINK into the stall at the end of the forward transition) and
    seed 1 (43.7 s: the hover turn and drift stop right after the flare, air on the back of
    the wing; docs/delta-model.md "Wind, part 4") WHEN flown with the twin THEN it does not
    crash, lands within 0.5 m of its start, and its ground speed stays below the 1 m/s move
    plus the 3 m/s gust."""
    from sim.flight import fly

    f = fly(_line(), "delta", seed=seed, wind=load_scenario("paper-outdoor"))
    m = f.metrics
    assert not m["crashed"], m.get("crash_reason")
    c = f.result.columns
    end = np.array([c["p_W_m_x"][-1], c["p_W_m_y"][-1]])
    assert float(np.hypot(*end)) < 0.5
    v = np.hypot(c["v_W_mps_x"], c["v_W_mps_y"])
    assert float(v.max()) < 1.0 + 3.0
    assert math.isfinite(m["rms_position_error_m"])


@pytest.mark.slow
def test_gusty_line_plan_tells_the_user_it_flies_in_hover_mode(gusty_plan) -> None:
    """GIVEN line.json in paper-outdoor's forecast WHEN planned THEN the plan's notes (what
    `twin fly` prints as 'plan: ...', the live flight's notice, the recording's metadata)
    say the line is flown in hover mode at 1 m/s and give the two numbers of the rule: the
    forecast gust 4.17 m/s (module docstring) and the cruise's 0.65 m/s above the stall."""
    (note,) = gusty_plan.notes
    assert "hover mode at 1 m/s" in note
    assert "(4.17 m/s)" in note
    assert "(0.65 m/s;" in note


def test_calm_line_plan_has_no_notes() -> None:
    """GIVEN the calm line WHEN planned THEN it is wing-borne and says nothing extra."""
    from sim.airframes.delta import plan_notes

    assert plan_notes({"wingborne": True}) == ()
    assert plan_notes({"hover_mode_line": False}) == ()


def test_gust_forecast_of_light_is_the_hand_number_and_picks_hover_mode() -> None:
    """GIVEN light (MIL-F-8785C W20 = 15 kt, turbulence only, no mean wind) at 10 m WHEN
    forecast THEN dV = 3 sigma_u = 3 x 0.1 W20 / (0.177 + 0.000823 h)^0.4 = 4.37 m/s, above
    the 10 m/s cruise's 0.65 m/s margin: the line is not wing-borne."""
    from sim.delta.line_hover import wingborne_holds_gusts
    from sim.delta.params import DeltaParams

    h_ft = 10.0 / 0.3048
    sigma_u = 0.1 * 15.0 * KT_MPS / (0.177 + 0.000823 * h_ft) ** 0.4
    got = gust_forecast_mps(load_scenario("light"), 10.0, 10.0)
    assert got == pytest.approx(3.0 * sigma_u, rel=1e-6)
    assert got == pytest.approx(4.372, abs=1e-3)
    assert not wingborne_holds_gusts(DeltaParams(), 10.0, got)


@pytest.mark.slow
def test_line_in_light_turbulence_is_planned_in_hover_mode_along_the_line() -> None:
    """GIVEN line.json in light (no mean wind: the old rule looked only at a mean wind and
    flew the calm wing-borne line, 10/10 crashes at 14-20 s in the first transition, cruise
    and flare) WHEN planned for the twin THEN it is the hover-mode line, the span along the
    line's course (belly north: the line runs east, no forecast air to turn to), the
    weathervane on where the reference is airborne."""
    from sim.airframes.registry import get_airframe

    plan = get_airframe("delta").plan(_line(), load_scenario("light"), controller="twin").native
    assert plan.info["hover_mode_line"] is True
    R = plan.ref
    Rbo = R[:, cl.R_RBO : cl.R_RBO + 9].reshape(-1, 3, 3)
    h = -R[:, cl.R_P + 2]
    high = h > 2.0
    z_B = Rbo[high][:, :, 2]
    assert np.abs(z_B[:, 1]).max() < 0.1  # belly normal has no east (course) component
    assert (R[high, cl.R_WV] > 0.0).all()
    assert (R[h < 0.5, cl.R_WV] == 0.0).all()


@pytest.mark.slow
def test_line_in_light_turbulence_flies_where_the_wing_borne_crashed() -> None:
    """GIVEN line.json in light, seed 1 (wing-borne: crash at 15.2 s; hover mode with a
    weathervane that stepped its rate: elevons saturated, crash at 99.3 s) WHEN flown with
    the twin THEN it does not crash and lands within 0.5 m of its start."""
    from sim.flight import fly

    f = fly(_line(), "delta", seed=1, wind=load_scenario("light"))
    assert not f.metrics["crashed"], f.metrics.get("crash_reason")
    c = f.result.columns
    assert float(np.hypot(c["p_W_m_x"][-1], c["p_W_m_y"][-1])) < 0.5


@pytest.mark.slow
def test_gust_off_the_mean_wind_is_met_edge_on() -> None:
    """GIVEN line.json in paper-outdoor, seed 14 (a gust toward ~45 deg, 49 deg off the
    planned edge-on direction: 3.8 m/s of air on the wing face and a crash at 28.3 s with
    the span held along the mean air) WHEN flown with the twin THEN it does not crash and
    the air normal to the wing stays below the ~3.5 m/s the elevons hold broadside
    (docs/delta-model.md "Wind" item 1)."""
    from sim.flight import fly
    from sim.rotations import quat_to_rotmat

    f = fly(_line(), "delta", seed=14, wind=load_scenario("paper-outdoor"))
    assert not f.metrics["crashed"], f.metrics.get("crash_reason")
    c = f.result.columns
    q = np.stack([c[f"q_WB_{a}"] for a in "wxyz"], 1)
    air = np.stack([c[f"wind_W_mps_{a}"] - c[f"v_W_mps_{a}"] for a in "xyz"], 1)
    normal = np.array([(quat_to_rotmat(q[i]).T @ air[i])[2] for i in range(len(q))])
    assert float(np.abs(normal).max()) < 3.5
