"""Land now for the delta wing (issue 21): from hover, the session splices a smooth stop and a
vertical landing into the plan a few control periods ahead; from wing-borne flight it
refuses with the time the plan is next in hover.

Expected values are derived independently of the re-plan code: the splice is compared with
the old plan's own row, the stop point is the land-now reference's last sample (a quintic
from the reference state, :mod:`server.service.land_now`), the rest height is the airframe
parameter, the original landing time is the first LANDED row of the original plan.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from missions.schema import LineMission, load_any_mission
from server.service.land_now import land_now_reference
from sim.airframes import get_airframe
from sim.airframes.base import ReplanRefusedError
from sim.annular.simulate import FlightOptions
from sim.delta import closed_loop as cl
from sim.delta.params import DeltaParams
from sim.delta.plan import hover_plan
from sim.delta.session import DeltaSession
from sim.trajectory.reference import PHASE_LANDED, ReferenceTrajectory

REPO = Path(__file__).resolve().parents[3]
P = DeltaParams()
REST_H = P.rest_height_m
LINE = load_any_mission(REPO / "missions" / "line.json")
assert isinstance(LINE, LineMission)
PADDING_S = 40.0


@pytest.fixture(scope="module")
def line_plan():
    """The paper's line planned once for the module (~25 s), with land-now padding."""
    af = get_airframe("delta")
    return af, af.plan(LINE, None, padding_s=PADDING_S)


def _climb_plan():  # 4 -> 8 m over [2, 12] s, 20 s long, plus 20 s of spare hover
    from sim.airframes.delta import padded_plan

    wp = np.array([[0.0, 0.0, -4.0, 0.0], [0.0, 0.0, -8.0, 0.0]])
    return padded_plan(hover_plan(P, wp, np.array([2.0, 12.0]), 20.0, True, "hover"), 20.0)


def _land_now(s: DeltaSession) -> tuple[int, ReferenceTrajectory, np.ndarray]:
    """Land now from the session's current step (what TwinService.land_now does); returns
    (splice step, the ENU reference from the splice, the old row at the splice)."""
    k_s = s.replan_step("land now")
    p0, v0, a0, psi, _ph = s.reference_sample(k_s)
    ref = land_now_reference(
        p0, v0, a0, psi, rest_height_m=REST_H, descent_rate_mps=LINE.descent_rate_mps,
        max_accel_mps2=LINE.max_accel_mps2, jerk_pulse_s=LINE.jerk_pulse_s, rate_hz=500.0,
    )  # fmt: skip
    old = s.reference_row(k_s)
    s.replace_reference_from_now(ref, k_s)
    return k_s, ref, old


def _check_splice(s: DeltaSession, k_s: int, old: np.ndarray) -> None:
    new = s.reference_row(k_s)
    assert np.max(np.abs(new[cl.R_P : cl.R_P + 3] - old[cl.R_P : cl.R_P + 3])) < 1e-6
    assert np.max(np.abs(new[cl.R_V : cl.R_V + 3] - old[cl.R_V : cl.R_V + 3])) < 1e-6
    # the attitude and the feedforward inputs join too (the hover flatness of the same
    # p, v, a; the stop's jerk only changes the rates by a little)
    assert np.max(np.abs(new[cl.R_RBO : cl.R_RBO + 9] - old[cl.R_RBO : cl.R_RBO + 9])) < 1e-3
    assert np.max(np.abs(new[cl.R_UFF : cl.R_UFF + 4] - old[cl.R_UFF : cl.R_UFF + 4])) < 1e-2
    # the body rates join (phi's rate is kept and brought to rest; the line's far-end
    # hover turns at 0.45 rad/s)
    assert np.max(np.abs(new[cl.R_W : cl.R_W + 3] - old[cl.R_W : cl.R_W + 3])) < 0.05
    # the scheduled gains are the old row's: nothing steps
    np.testing.assert_array_equal(new[cl.R_KRAW : cl.R_TL + 1], old[cl.R_KRAW : cl.R_TL + 1])


def _check_landed(s: DeltaSession, ref: ReferenceTrajectory, k_s: int) -> None:
    assert not s.crashed, s.crash_reason
    rows = s.rows(0)
    col = {n: rows[:, j] for j, n in enumerate(s.column_names)}
    stop_xy = ref.p_W_m[-1, 0:2]
    end_xy = np.array([col["p_W_m_x"][-1], col["p_W_m_y"][-1]])
    assert np.hypot(*(end_xy - stop_xy)) < 0.5
    assert col["p_W_m_z"][-1] == pytest.approx(REST_H, abs=0.05)
    # the recorded reference is continuous from the row before the splice on (no
    # row-to-row jump beyond what a 2 m/s reference moves in a 10 ms row)
    pref = np.stack([col[f"p_ref_W_m_{a}"] for a in "xyz"], 1)[k_s // s.rec_every - 1 :]
    assert np.max(np.linalg.norm(np.diff(pref, axis=0), axis=1)) < 0.05


def test_land_now_mid_climb_stops_smoothly_and_lands_below() -> None:
    # GIVEN a hover climb, 6 s in (climbing at about 0.4 m/s); WHEN land now
    plan = _climb_plan()
    s = DeltaSession(P, plan)
    s.step(round(6.0 / s.dt_s))
    k_s, ref, old = _land_now(s)
    # THEN the splice is a few control periods ahead, on a record row, and continuous
    assert s.k < k_s <= s.k + 20 and k_s % s.rec_every == 0
    _check_splice(s, k_s, old)
    assert np.linalg.norm(ref.v_W_mps[0]) > 0.1  # it was moving: a real stop
    s.step(k_s - s.k + len(ref))
    # THEN it lands vertically below the stop point, on its tail, not crashed
    _check_landed(s, ref, k_s)
    assert int(s.reference_sample(s.k - 1)[4]) == PHASE_LANDED


def test_session_steps_bit_for_bit_across_a_splice() -> None:
    # GIVEN the same land-now at the same step in two sessions; WHEN one is stepped in
    # uneven pieces across the splice and the other in one go; THEN the recordings are equal
    a, b = DeltaSession(P, _climb_plan()), DeltaSession(P, _climb_plan())
    for s in (a, b):
        s.step(1000)
        k_s, ref, _old = _land_now(s)
    end = k_s + len(ref)  # where a server ends the run (FlightRun.end_k)
    a.step(end - a.k)
    for n in (3, 7, 1, 500, end):
        b.step(min(n, end - b.k))
    assert a.k == b.k == end
    np.testing.assert_array_equal(a.rows(0), b.rows(0))


def _hover_spans(blend: np.ndarray) -> list[tuple[int, int]]:
    hov = np.concatenate([[False], blend >= 0.99, [False]])
    edges = np.flatnonzero(np.diff(hov.astype(int)))
    return list(zip(edges[0::2], edges[1::2], strict=True))


@pytest.mark.parametrize("where", ["take-off hover", "far-end hover"])
def test_land_now_from_a_hover_of_the_line(line_plan, where: str) -> None:
    af, fp = line_plan
    plan = fp.native
    n_orig = len(fp.reference)
    landed_orig = int(np.flatnonzero(plan.phase[:n_orig] == PHASE_LANDED)[0])
    spans = _hover_spans(plan.ref[:n_orig, cl.R_BLEND])
    assert len(spans) >= 3  # take-off hover, far-end hover, landing hover
    k0, k1 = spans[0] if where == "take-off hover" else spans[1]
    k_cmd = (k0 + k1) // 2 if where == "far-end hover" else k0 + (k1 - k0) * 3 // 4
    # GIVEN the line flown to a hover instant; WHEN land now
    s = af.session(fp, af.flight_options(FlightOptions()), np.random.default_rng(0))
    s.step(k_cmd)
    k_s, ref, old = _land_now(s)
    _check_splice(s, k_s, old)
    s.step(k_s - s.k + len(ref))
    # THEN it lands below the stop point, not crashed, before the plan would have landed
    _check_landed(s, ref, k_s)
    assert k_s + int(np.flatnonzero(ref.phase == PHASE_LANDED)[0]) < landed_orig


def _after_next_flare(plan, k: int) -> tuple[int, int]:
    """(first hover row, first row at rest) of the plan after step ``k``, read off its rows:
    blend weight >= 0.99 (the flare's nose-high end counts as hover) and then reference
    speed <= 1 mm/s (the hold that follows the flare)."""
    blend = plan.ref[:, cl.R_BLEND]
    speed = np.linalg.norm(plan.ref[:, cl.R_V : cl.R_V + 3], axis=1)
    j = k + int(np.flatnonzero(blend[k:] >= 0.99)[0])
    r = j + int(np.flatnonzero(speed[j:] <= 1e-3)[0])
    return j, r


def test_land_now_refused_while_wingborne_with_the_time_of_the_next_hover(line_plan) -> None:
    # GIVEN the line 0.2 s into its first cruise; WHEN asked for the re-plan step without
    # deferral; THEN refused, naming the time a re-plan would be taken: the first record
    # row 251 steps (0.5 s, the scheduled gains' smoothing window) after the far-end flare
    # has come to rest
    af, fp = line_plan
    blend = fp.native.ref[:, cl.R_BLEND]
    k_wing = int(np.flatnonzero(blend <= 0.01)[0]) + 100  # 0.2 s into the first cruise
    _j, k_rest = _after_next_flare(fp.native, k_wing)
    s = af.session(fp, af.flight_options(FlightOptions()), np.random.default_rng(0))
    k_ok = -(-(k_rest + 251) // s.rec_every) * s.rec_every
    s.step(k_wing)
    with pytest.raises(ReplanRefusedError) as e:
        s.replan_step("land now")
    assert str(e.value) == (
        f"the delta can land now only from hover; it is wing-borne until t = {k_ok * s.dt_s:.1f} s"
    )
    assert s.replan_step("land now", defer=True) == k_ok


def test_land_while_wingborne_flies_the_flare_then_lands_at_the_far_end(line_plan) -> None:
    # GIVEN the line 0.2 s into its first cruise (wing-borne at 10 m/s); WHEN land now with
    # deferral; THEN the splice is after the far-end flare, in its hold (at rest), the
    # plan's own rows are flown up to it unchanged, the spliced reference joins them
    # (p, v to 1e-6; attitude, feedforward, rates as a hover splice), and the closed loop
    # lands on its tail below the far-end hover point, not crashed, before the plan would
    # have landed (it would fly back first)
    af, fp = line_plan
    plan = fp.native
    n_orig = len(fp.reference)
    landed_orig = int(np.flatnonzero(plan.phase[:n_orig] == PHASE_LANDED)[0])
    blend = plan.ref[:, cl.R_BLEND]
    k_wing = int(np.flatnonzero(blend <= 0.01)[0]) + 100
    j_hover, k_rest = _after_next_flare(plan, k_wing)
    s = af.session(fp, af.flight_options(FlightOptions()), np.random.default_rng(0))
    s.step(k_wing)
    k_s = s.replan_step("land now", defer=True)
    assert k_rest + 251 <= k_s < k_rest + 251 + s.rec_every
    p0, v0, a0, psi, _ph = s.reference_sample(k_s)
    assert np.linalg.norm(v0) <= 1e-3  # the hold after the flare: at rest
    ref = land_now_reference(
        p0, v0, a0, psi, rest_height_m=REST_H, descent_rate_mps=LINE.descent_rate_mps,
        max_accel_mps2=LINE.max_accel_mps2, jerk_pulse_s=LINE.jerk_pulse_s, rate_hz=500.0,
    )  # fmt: skip
    old = s.reference_row(k_s)
    before = s.reference_row(k_s - s.rec_every)
    s.replace_reference_from_now(ref, k_s)
    np.testing.assert_array_equal(s.reference_row(k_s - s.rec_every), before)
    _check_splice(s, k_s, old)
    s.step(k_s - s.k + len(ref))
    _check_landed(s, ref, k_s)
    # far end of the line: the mission's length along its heading (0 deg: east) from start
    rows = s.rows(0)
    col = {n: rows[:, j] for j, n in enumerate(s.column_names)}
    far = np.array(LINE.start_W_m) + LINE.length_m * np.array([1.0, 0.0])
    assert np.hypot(col["p_W_m_x"][-1] - far[0], col["p_W_m_y"][-1] - far[1]) < 1.0
    assert k_s + int(np.flatnonzero(ref.phase == PHASE_LANDED)[0]) < landed_orig
    assert j_hover < k_rest < k_s


def test_stepping_far_past_the_end_of_a_land_now_holds_it_on_the_ground() -> None:
    # GIVEN a land now at 6 s of the 40 s climb session (the re-planned part starts at
    # step ~3000 and holds its last row to the session's end); WHEN stepped to the very
    # end of the session (34 s, ~20 s past the end of the land-now reference, the last
    # 3000 steps beyond where a part indexed by the absolute step would end); THEN it is
    # not crashed, it has landed, it stands on its tail below the stop point, and the
    # reference of the last step is the land-now's last sample
    s = DeltaSession(P, _climb_plan())
    s.step(round(6.0 / s.dt_s))
    k_s, ref, _old = _land_now(s)
    assert s.n_ctrl - k_s > len(ref) + 3000
    s.step(10**7)
    assert s.k == s.n_ctrl and s.done and s.landed, s.crash_reason
    _check_landed(s, ref, k_s)
    p_end = s.reference_sample(s.n_ctrl - 1)[0]
    np.testing.assert_allclose(p_end, ref.p_W_m[-1], atol=1e-9)


def test_settled_hover_mask_by_hand() -> None:
    # GIVEN blend weights of a plan: a take-off hover run whose last 20 rows are the start
    # of a forward transition (nose-high, hover by blend, moving), wing-borne rows, a flare
    # whose last 30 rows count as hover and still move, then a hold at rest to the plan's
    # end; THEN the take-off run is settled from its start to 10 rows before its last rest
    # row, the wing-borne rows and both manoeuvre ends are not, and the hold is settled
    # from 10 rows after its first rest row to the end
    from sim.delta.replan import settled_hover_mask

    blend = np.r_[np.ones(70), np.zeros(100), np.ones(30), np.ones(40)]
    speed = np.r_[np.zeros(20), np.full(20, 2.0), np.zeros(10), np.linspace(0.01, 3, 20),
                  np.full(100, 10.0), np.linspace(3, 0.01, 30), np.zeros(40)]  # fmt: skip
    ok = settled_hover_mask(blend, speed, settle_steps=10)
    np.testing.assert_array_equal(ok[:40], True)  # last rest row 49, minus 10 (inclusive)
    np.testing.assert_array_equal(ok[40:210], False)
    np.testing.assert_array_equal(ok[210:], True)
    # a hover run that never comes to rest never settles; a plan all in hover is settled
    assert not settled_hover_mask(np.r_[np.zeros(5), np.ones(5)], np.full(10, 1.0), 0).any()
    assert settled_hover_mask(np.ones(8), np.full(8, 2.0), 10).all()


def test_hover_replan_speed_cap() -> None:
    # GIVEN references that move at 2 m/s and at 3 m/s after their first second; THEN the
    # first is accepted, the second refused with the cap (2 m/s, the delta's hover
    # reposition speed) and the speed it needed
    from sim.delta.replan import check_hover_speed

    v = np.zeros((2000, 3))
    v[:, 0] = 2.0
    check_hover_speed(v)
    v[:500, 0] = 5.0  # the stop from the old plan's speed (first second) is not capped
    check_hover_speed(v)
    v[1500, 1] = np.sqrt(3.0**2 - 2.0**2)
    with pytest.raises(ReplanRefusedError, match=r"at most 2 m/s in hover; .* needs 3\.0"):
        check_hover_speed(v)
