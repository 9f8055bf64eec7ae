"""Wing-borne transitions of the delta wing (beyond the thesis): the (theta, w) min-snap
manoeuvres of sim.delta.maneuver and the closed-loop line at 20 m/s cruise."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from missions.errors import MissionError
from missions.schema import LineMission
from sim.delta.fly import fly_delta
from sim.delta.maneuver import ELEVON_MARGIN_RAD, PROP_MARGIN
from sim.delta.model import f, pack
from sim.delta.params import DeltaParams
from sim.delta.trim import hover_prop_cmd, solve_level
from sim.delta.wingborne import design_leg, wingborne_reference

ROOT = Path(__file__).resolve().parents[3]
DT = 1.0 / 500.0
P = DeltaParams()


@pytest.fixture(scope="module")
def leg20():
    return design_leg(P, 20.0, DT)


def _line_fast() -> LineMission:
    return LineMission(**json.loads((ROOT / "missions" / "line_fast.json").read_text()))


def test_forward_transition_ends_exactly_at_the_20mps_trim(leg20) -> None:
    """GIVEN hover at rest WHEN the forward manoeuvre is solved THEN it ends level at 20 m/s
    with the trim's pitch and propeller command, i.e. f(x, u) = xdot_trim there."""
    m = leg20.forward
    tr = solve_level(P, 20.0)
    assert m.v_mps[-1, 0] == pytest.approx(20.0, abs=1e-7)
    assert m.v_mps[-1, 1] == pytest.approx(0.0, abs=1e-7)
    assert m.theta_rad[0] == pytest.approx(math.pi / 2) and m.w[0] == pytest.approx(
        hover_prop_cmd(P)
    )
    assert m.theta_rad[-1] == pytest.approx(tr.alpha_rad, abs=1e-12)
    assert m.w[-1] == pytest.approx(tr.prop_cmd, abs=1e-12)
    # the elevon the moment equation gives at the end is the trim elevon
    assert m.delta_rad[-1] == pytest.approx(tr.elevon_rad, abs=1e-6)


def test_flare_ends_in_hover_at_rest_and_climbs(leg20) -> None:
    """GIVEN level trim at the flare speed WHEN the flare is solved THEN it ends nose-up at rest;
    kinetic energy went into height: it climbs, but not higher than v^2 / (2 g) plus what
    the propellers can add (bounded here by the thrust work over the manoeuvre)."""
    m = leg20.flare
    assert np.abs(m.v_mps[-1]).max() < 1e-7
    assert m.theta_rad[-1] == pytest.approx(math.pi / 2)
    assert m.climb_m > 0.0
    Mdl = pack(P)
    kp = 0.5 * P.rho_kgpm3 * P.S_prop_m2 * P.C_prop * 2.0
    thrust_max = kp * (P.k_motor_mps * m.w.max()) ** 2
    work_bound = thrust_max * float(np.sum(np.hypot(*m.v_mps.T)) * DT) / (P.mass_kg * Mdl.g)
    assert m.climb_m <= leg20.flare_mps**2 / (2 * Mdl.g) + work_bound


@pytest.mark.parametrize("which", ["forward", "flare"])
def test_transition_commands_within_limits_and_continuous(leg20, which) -> None:
    """Feedforward inside the limits with the feedback margins; elevon within its rate limit
    between 500 Hz samples; pitch schedule monotone (forward: nose down, flare: nose up,
    past the vertical and back, as designed: it ends exactly at 90 deg)."""
    m = getattr(leg20, which)
    assert np.abs(m.delta_rad).max() <= P.elevon_max_rad - ELEVON_MARGIN_RAD
    assert m.w.min() >= P.prop_cmd_min + PROP_MARGIN and m.w.max() <= P.prop_cmd_max - PROP_MARGIN
    assert np.abs(np.diff(m.delta_rad)).max() / DT < P.elevon_rate_radps
    assert np.abs(np.diff(m.w)).max() < 0.01
    th = m.theta_rad
    tol = math.radians(0.1)  # the 3-waypoint min-snap may wiggle by less than this
    if which == "forward":
        assert (th - np.minimum.accumulate(th)).max() < tol
    else:
        # the flare pitches up; a tail-sitter brakes by tilting past vertical, then comes back
        i = int(np.argmax(th))
        assert (np.maximum.accumulate(th[:i]) - th[:i]).max() < tol
        assert (th[i:] - np.minimum.accumulate(th[i:])).max() < tol


def test_manoeuvre_is_dynamically_exact(leg20) -> None:
    """The integrated path satisfies the full model: at samples of the forward manoeuvre,
    f(x, u) reproduces the recorded acceleration (thesis frames, heading north)."""
    m = leg20.forward
    Mdl = pack(P)
    for k in (0, len(m.t_s) // 3, len(m.t_s) // 2, 2 * len(m.t_s) // 3):
        th = m.theta_rad[k]
        x = np.zeros(12)
        x[7] = math.tan(th / 4.0)  # MRP of a pitch rotation
        c, s = math.cos(th), math.sin(th)
        vN, vD = m.v_mps[k]
        x[3], x[5] = c * vN - s * vD, s * vN + c * vD
        x[10] = m.q_radps[k]
        u = np.array([m.delta_rad[k], m.delta_rad[k], m.w[k], m.w[k]])
        xd = f(Mdl, x, u)
        # body acceleration minus w x v, rotated to I, is the path acceleration
        q = x[10]
        ab = np.array([xd[3] + q * x[5], xd[5] - q * x[3]])
        aN, aD = c * ab[0] + s * ab[1], -s * ab[0] + c * ab[1]
        assert aN == pytest.approx(m.a_mps2[k, 0], abs=1e-9)
        assert aD == pytest.approx(m.a_mps2[k, 1], abs=1e-9)


def test_short_line_is_refused_naming_the_field() -> None:
    m = _line_fast().model_copy(update={"length_m": 60.0})
    with pytest.raises(MissionError) as e:
        wingborne_reference(P, m)
    assert "length_m" in str(e.value)


def test_line_fast_closed_loop_regression() -> None:
    """GIVEN missions/line_fast.json (400 m at 20 m/s) WHEN flown in closed loop (calm) THEN
    not crashed, wing-borne at 20 m/s (pitch of the cruise = trim alpha, a few degrees),
    tracking well inside the issue's 1 m RMS bound, soft touchdown."""
    plan, _ref, res, metrics = fly_delta(P, _line_fast(), feedback=True, record_rate_hz=20.0)
    assert not res.crashed
    c = res.columns
    err = np.linalg.norm(
        np.stack([c[f"p_W_m_{a}"] - c[f"p_ref_W_m_{a}"] for a in "xyz"], axis=1), axis=1
    )
    assert float(np.sqrt(np.mean(err**2))) < 0.05
    assert float(err.max()) < 0.2
    assert c["airspeed_mps"].max() > 19.9
    assert float(plan.info["min_cruise_pitch_deg"]) < 5.0  # type: ignore[arg-type]
    assert float(plan.info["ff_residual_max"]) < 1e-9  # type: ignore[arg-type]
    assert float(plan.info["maneuver_residual_max"]) < 1e-4  # type: ignore[arg-type]
    assert res.max_impact_speed_mps < 0.5
    # went out 400 m and came back
    assert c["p_W_m_x"].max() == pytest.approx(400.0, abs=0.1)
    assert abs(c["p_W_m_x"][-1]) < 0.1
    assert metrics is not None
