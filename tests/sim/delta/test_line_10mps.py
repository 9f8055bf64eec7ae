"""The paper's 60 m line at 10 m/s with the delta wing (issue 6): wing-borne at 10 m/s with
the optimised low-speed flare of sim.delta.maneuver.optimise_flare."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from missions.schema import LineMission
from sim.delta.fly import fly_delta
from sim.delta.maneuver import PROP_MARGIN, solve_maneuver, within_limits
from sim.delta.mission import wing_weight_fraction
from sim.delta.model import f, pack
from sim.delta.params import DeltaParams
from sim.delta.trim import hover_prop_cmd, solve_level, stall_speed
from sim.delta.wingborne import (
    FLARE_GUESSES,
    FLARE_T_S,
    OPT_FLARE_CLIMB_M,
    OPT_FLARE_ELEVON_MARGIN_RAD,
    OPT_FLARE_OVERSPEED,
    design_leg,
)
from sim.trajectory.reference import PHASE_CRUISE

ROOT = Path(__file__).resolve().parents[3]
DT = 1.0 / 500.0
P = DeltaParams()


@pytest.fixture(scope="module")
def leg10():
    return design_leg(P, 10.0, DT)


def _line() -> LineMission:
    return LineMission(**json.loads((ROOT / "missions" / "line.json").read_text()))


def test_three_waypoint_flare_from_10mps_leaves_the_elevon_limit() -> None:
    """GIVEN the level trim at 10 m/s WHEN the 3-waypoint shooting flare of line_fast is
    tried at every candidate duration THEN none stays within the elevon margin: the wing's
    nose-down C_m_alpha alpha at high alpha beats the free-stream elevon (why the optimised
    flare exists)."""
    M = pack(P)
    tr = solve_level(P, 10.0)
    for T in FLARE_T_S:
        m = solve_maneuver(M, tr.alpha_rad, math.pi / 2, tr.prop_cmd, hover_prop_cmd(P), 10.0,
                           0.0, T, DT, FLARE_GUESSES)  # fmt: skip
        assert m is None or not within_limits(M, m)


def test_optimised_flare_ends_in_hover_at_rest_within_limits(leg10) -> None:
    """GIVEN the 10 m/s leg WHEN designed THEN the flare starts at the 10 m/s trim, ends
    nose-up at rest, keeps the elevon 5 deg and the propellers 0.08 inside their limits,
    respects the elevon rate, the height band and the overspeed bound."""
    m = leg10.flare
    tr = solve_level(P, 10.0)
    assert leg10.flare_mps == 10.0 and leg10.decel_s == 0.0
    assert m.theta_rad[0] == pytest.approx(tr.alpha_rad, abs=1e-12)
    assert m.delta_rad[0] == pytest.approx(tr.elevon_rad, abs=1e-6)
    assert np.abs(m.v_mps[-1]).max() < 1e-6
    assert m.theta_rad[-1] == pytest.approx(math.pi / 2)
    assert np.abs(m.delta_rad).max() <= P.elevon_max_rad - OPT_FLARE_ELEVON_MARGIN_RAD
    assert m.w.min() >= P.prop_cmd_min + PROP_MARGIN and m.w.max() <= P.prop_cmd_max - PROP_MARGIN
    assert np.abs(np.diff(m.delta_rad)).max() / DT < P.elevon_rate_radps
    h = -m.p_m[:, 1]
    assert h.min() > -0.35 and h.max() < OPT_FLARE_CLIMB_M + 0.05
    assert np.linalg.norm(m.v_mps, axis=1).max() <= OPT_FLARE_OVERSPEED * 10.0 + 0.05
    # forward transition: short, within the normal margins
    assert within_limits(pack(P), leg10.forward)
    assert leg10.min_length_m < 60.0


def test_optimised_flare_is_dynamically_exact(leg10) -> None:
    """At samples of the flare (incl. past vertical), f(x, u) of the full model reproduces
    the manoeuvre's path acceleration (thesis frames, heading north)."""
    m = leg10.flare
    Mdl = pack(P)
    for k in np.linspace(0, len(m.t_s) - 1, 7).astype(int):
        th = m.theta_rad[k]
        x = np.zeros(12)
        x[7] = math.tan(th / 4.0)
        c, s = math.cos(th), math.sin(th)
        vN, vD = m.v_mps[k]
        x[3], x[5] = c * vN - s * vD, s * vN + c * vD
        x[10] = m.q_radps[k]
        u = np.array([m.delta_rad[k], m.delta_rad[k], m.w[k], m.w[k]])
        xd = f(Mdl, x, u)
        q = x[10]
        ab = np.array([xd[3] + q * x[5], xd[5] - q * x[3]])
        aN, aD = c * ab[0] + s * ab[1], -s * ab[0] + c * ab[1]
        assert aN == pytest.approx(m.a_mps2[k, 0], abs=1e-9)
        assert aD == pytest.approx(m.a_mps2[k, 1], abs=1e-9)


def test_wing_carries_the_weight_at_the_10mps_trim() -> None:
    """GIVEN level flight at 10 m/s (above the 9.35 m/s stall) THEN the trim is on the cruise
    branch, alpha below the Reynolds-scaled alpha_0 (~9.5 deg), the wing carries > 95 % of
    the weight (thrust tilt sin(alpha) ~ 0.1 of a thrust ~ drag)."""
    tr = solve_level(P, 10.0)
    assert stall_speed(P) < 10.0
    assert 0.0 < math.degrees(tr.alpha_rad) < 9.5
    assert wing_weight_fraction(P, 10.0) > 0.95


def test_line_10mps_closed_loop_regression() -> None:
    """GIVEN missions/line.json (60 m, 10 m/s) WHEN flown in closed loop (calm) THEN not
    crashed, wing-borne at the mission's 10 m/s, RMS position error far inside the issue's
    1 m, out 60 m and back, soft touchdown."""
    plan, _ref, res, _m = fly_delta(P, _line(), feedback=True, record_rate_hz=20.0)
    assert not res.crashed
    c = res.columns
    err = np.linalg.norm(
        np.stack([c[f"p_W_m_{a}"] - c[f"p_ref_W_m_{a}"] for a in "xyz"], axis=1), axis=1
    )
    assert float(np.sqrt(np.mean(err**2))) < 0.05
    assert float(err.max()) < 0.2
    assert plan.info["wingborne"] is True
    assert plan.info["cruise_speed_mps"] == 10.0
    cruise = (c["phase"] == PHASE_CRUISE) & (c["airspeed_mps"] > 5.0)  # not the descents
    assert cruise.sum() > 20
    assert np.abs(c["airspeed_mps"][cruise] - 10.0).max() < 0.05
    assert c["airspeed_mps"].max() >= 9.5
    assert res.max_impact_speed_mps < 0.5
    assert c["p_W_m_x"].max() == pytest.approx(60.0, abs=0.1)
    assert abs(c["p_W_m_x"][-1]) < 0.1
