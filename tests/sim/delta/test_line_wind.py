"""The delta wing's 10 m/s line planned in the forecast mean wind (issue 20, plan B of
docs/design/delta-replan-and-line-wind-plan.md): each leg crabs into the wind so that the
cruise lies on the ground line, sideslip-free in the mean wind.

Hand numbers (2 m/s toward north, course east, V = 10 m/s): crab asin(2/10) = 11.537 deg,
ground speed sqrt(100 - 4) = sqrt(96) m/s; with the stub leg below (forward 3 s / 14.9 m,
flare 3 s / 21.1 m, no speed change) T_fix = 6 - 36/10 = 2.4 s and the air length
L = 60 / cos(11.537 deg) = 60 / sqrt(0.96) = 61.237 m.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from missions.errors import MissionError
from missions.scenarios.schema import WindScenario, load_scenario
from missions.schema import LineMission
from sim.delta import closed_loop as cl
from sim.delta.line_wind import line_air_course
from sim.trajectory.reference import PHASE_CRUISE

ROOT = Path(__file__).resolve().parents[3]
DT = 1.0 / 500.0


def _stub_leg() -> SimpleNamespace:
    """A LegDesign stand-in: 10 m/s, forward 3 s over 14.9 m, flare 3 s over 21.1 m."""
    fwd = SimpleNamespace(duration_s=3.0, distance_m=14.9, t_s=np.arange(1501) * DT)
    fl = SimpleNamespace(duration_s=3.0, distance_m=21.1)
    return SimpleNamespace(cruise_mps=10.0, forward=fwd, flare=fl, decel_s=0.0,
                           min_length_m=14.9 + 21.1)  # fmt: skip


def _line() -> LineMission:
    return LineMission(**json.loads((ROOT / "missions" / "line.json").read_text()))


def test_crosswind_crab_ground_speed_length_and_upwind_start() -> None:
    """GIVEN 2 m/s toward north, a line east (NED course pi/2), V = 10 m/s, no pre-drift
    WHEN the leg's air course is solved THEN the nose points asin(0.2) south of east (into
    the wind), the ground speed is sqrt(96), L = 60 / sqrt(0.96), and the start lies south
    (upwind) by the forward transition's drift w (t_f - s_f / V) = 2 (3.002 - 1.49) m."""
    c = line_air_course(_stub_leg(), math.pi / 2, 60.0, np.array([2.0, 0.0, 0.0]),  # type: ignore[arg-type]
                        np.zeros(3), DT)  # fmt: skip
    assert math.degrees(c.crab_rad) == pytest.approx(11.536959, abs=1e-5)
    assert c.chi_air_rad == pytest.approx(math.pi / 2 + math.asin(0.2), abs=1e-12)
    assert c.ground_speed_mps == pytest.approx(math.sqrt(96.0), abs=1e-12)
    assert c.length_air_m == pytest.approx(60.0 / math.sqrt(0.96), abs=1e-9)
    assert c.offset_NED[0] == pytest.approx(-2.0 * (3.002 - 1.49), abs=1e-9)
    assert c.offset_NED[1] == pytest.approx(0.0, abs=1e-12)


def test_head_and_tailwind_need_no_crab() -> None:
    """GIVEN 2 m/s along the line WHEN solved THEN no crab; ground speed 8 m/s against,
    12 m/s with it; the tailwind's air length is (60 - 2 * 2.4) / (1 + 0.2) = 46 m (the
    wind carries the vehicle the rest), no cross-track offset."""
    leg = _stub_leg()
    head = line_air_course(leg, math.pi / 2, 60.0, np.array([0.0, -2.0, 0.0]), np.zeros(3), DT)  # type: ignore[arg-type]
    tail = line_air_course(leg, math.pi / 2, 60.0, np.array([0.0, 2.0, 0.0]), np.zeros(3), DT)  # type: ignore[arg-type]
    assert abs(head.crab_rad) < 1e-15 and abs(tail.crab_rad) < 1e-15
    assert head.ground_speed_mps == pytest.approx(8.0, abs=1e-12)
    assert tail.ground_speed_mps == pytest.approx(12.0, abs=1e-12)
    assert tail.length_air_m == pytest.approx(46.0, abs=1e-9)
    assert head.length_air_m == pytest.approx((60.0 + 2 * 2.4) / (1.0 - 0.2), abs=1e-9)
    assert np.abs(tail.offset_NED).max() < 1e-12 and np.abs(head.offset_NED).max() < 1e-12


def test_pre_drift_shortens_the_leg_and_moves_the_start() -> None:
    """GIVEN a pre-drift q of 3 m along the line and 8 m across (downwind) WHEN solved THEN
    L loses 3 m / cos(crab) and the start moves 8 m further upwind."""
    leg = _stub_leg()
    w = np.array([2.0, 0.0, 0.0])
    c0 = line_air_course(leg, math.pi / 2, 60.0, w, np.zeros(3), DT)  # type: ignore[arg-type]
    c1 = line_air_course(leg, math.pi / 2, 60.0, w, np.array([8.0, 3.0, 0.0]), DT)  # type: ignore[arg-type]
    assert c1.length_air_m == pytest.approx(c0.length_air_m - 3.0 / math.sqrt(0.96), abs=1e-9)
    assert c1.offset_NED[0] == pytest.approx(c0.offset_NED[0] - 8.0, abs=1e-9)


def test_refusals_name_the_field() -> None:
    """GIVEN a crosswind above V sin 30 deg, or a line too short for the transitions WHEN
    solved THEN a MissionError names top_speed_mps, resp. length_m."""
    leg = _stub_leg()
    with pytest.raises(MissionError) as e:
        line_air_course(leg, math.pi / 2, 60.0, np.array([5.0, 0.0, 0.0]), np.zeros(3), DT)  # type: ignore[arg-type]
    assert e.value.field == "top_speed_mps"
    with pytest.raises(MissionError) as e:
        line_air_course(leg, math.pi / 2, 30.0, np.array([2.0, 0.0, 0.0]), np.zeros(3), DT)  # type: ignore[arg-type]
    assert e.value.field == "length_m"


@pytest.fixture(scope="module")
def windy_plan():
    from sim.delta.fly import build_plan
    from sim.delta.params import DeltaParams
    from sim.wind.build import mean_parameters

    mean = mean_parameters(load_scenario("paper-outdoor"))
    return build_plan(DeltaParams(), _line(), True, mean, "twin"), mean


@pytest.mark.slow
def test_cruise_rows_are_air_relative_on_the_ground_line(windy_plan) -> None:
    """GIVEN line.json planned in paper-outdoor's mean wind (2.0 m/s toward north at the
    10 m cruise height) WHEN the cruise rows are read THEN the airspeed |V_ref - w| is the
    10 m/s trim, the air velocity has no side component in the body (sideslip 0), the
    ground track lies on the line (north 0) with no cross-track velocity, and the plan
    reports the hand crab asin(0.2) and ground speed sqrt(96)."""
    plan, _mean = windy_plan
    R = plan.ref
    V = R[:, cl.R_V : cl.R_V + 3]
    fast = np.linalg.norm(V, axis=1) > 5.0  # the hover moves are at <= 2 m/s
    cru = (plan.phase == PHASE_CRUISE) & fast
    assert cru.sum() > 2 * 500  # two legs of > 1 s
    w = np.array([2.0, 0.0, 0.0])  # 2.0 (10/10)^0.143 toward north (NED x)
    Va = V[cru] - w
    assert np.abs(np.linalg.norm(Va, axis=1) - 10.0).max() < 1e-9
    Rbo = R[cru, cl.R_RBO : cl.R_RBO + 9].reshape(-1, 3, 3)
    v_B = np.einsum("nji,nj->ni", Rbo, Va)
    beta = np.arcsin(v_B[:, 1] / np.linalg.norm(v_B, axis=1))
    assert np.abs(beta).max() < 1e-6
    assert np.abs(R[cru, cl.R_P]).max() < 1e-6  # north of the east-west line
    assert np.abs(V[cru, 0]).max() < 1e-6
    assert np.abs(np.abs(V[cru, 1]) - math.sqrt(96.0)).max() < 1e-6
    assert plan.info["crab_deg"] == pytest.approx(math.degrees(math.asin(0.2)), abs=1e-9)
    assert plan.info["cruise_ground_mps"] == pytest.approx(math.sqrt(96.0), abs=1e-12)
    # it lands where it took off (the line's start, NED (0, 0))
    assert np.abs(R[-1, cl.R_P : cl.R_P + 2]).max() < 1e-9


@pytest.mark.slow
def test_calm_and_thesis_keep_the_ground_line() -> None:
    """GIVEN calm air (mean speed 0) with the twin's controller, and paper-outdoor with the
    thesis's WHEN planned THEN both are today's ground-referenced line, bit for bit (the
    twin's with its feedback changes, sim.delta.mission.twin_feedback)."""
    from sim.delta.fly import build_plan
    from sim.delta.mission import twin_feedback, wingborne_plan
    from sim.delta.params import DeltaParams
    from sim.delta.wingborne import wingborne_reference
    from sim.wind.build import mean_parameters
    from sim.wind.kernel import calm_mean

    p = DeltaParams()
    m = _line()
    today = wingborne_plan(p, wingborne_reference(p, m), True)
    calm = build_plan(p, m, True, calm_mean(), "twin")
    thesis = build_plan(p, m, True, mean_parameters(load_scenario("paper-outdoor")), "thesis")
    for plan, expected in ((calm, twin_feedback(today)), (thesis, today)):
        assert np.array_equal(plan.ref, expected.ref)
        assert np.array_equal(plan.phase, today.phase)
        assert np.array_equal(plan.x0, today.x0)


@pytest.mark.slow
def test_steady_crosswind_line_flies_and_lands_at_the_start() -> None:
    """GIVEN a steady 2 m/s wind toward north (no turbulence, no gusts), across the line
    WHEN line.json is flown with the delta THEN it does not crash, keeps the airspeed above
    the 9.35 m/s stall fold in cruise and lands within 0.5 m of its start."""
    from sim.flight import fly

    wind = WindScenario.model_validate({
        "version": 1, "name": "steady-crosswind", "description": "2 m/s toward north",
        "mean": {"speed_mps": 2.0, "toward_deg": 90.0, "reference_height_m": 10.0,
                 "profile": "uniform"},
    })  # fmt: skip
    r = fly(_line(), "delta", seed=0, wind=wind)
    m = r.metrics
    assert not m["crashed"], m.get("crash_reason")
    c = r.result.columns
    cru = (c["phase"].astype(int) == PHASE_CRUISE) & (c["airspeed_mps"] > 5.0)
    assert cru.any()
    assert float(c["airspeed_mps"][cru].min()) > 9.35
    end = np.array([c["p_W_m_x"][-1], c["p_W_m_y"][-1]])
    assert float(np.hypot(*end)) < 0.5
