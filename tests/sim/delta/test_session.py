"""The delta wing's stepping session flies a plan exactly as the one-shot run, in any split
of segments, and reports its regime from the reference's blend."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sim.delta.params import DeltaParams
from sim.delta.plan import hover_plan
from sim.delta.session import DeltaSession, regime_of_blend
from sim.delta.simulate import simulate_plan
from sim.wind.input import WindInput
from sim.wind.kernel import constant_wind

P = DeltaParams()


def _plan():  # 1.5 s hover climb (750 control steps) with a 2 m/s side wind
    wp = np.array([[0.0, 0.0, -4.0, 0.0], [0.0, 0.0, -4.5, 0.0]])
    return hover_plan(P, wp, np.array([0.2, 1.2]), 1.5, True, "hover")


def test_segments_fly_bit_for_bit_as_one_run() -> None:
    # GIVEN the same plan and wind; WHEN one is run to the end at once (simulate_plan) and
    # the other stepped in uneven segments (1, 7, 333, ... steps); THEN every recorded
    # column is identical and so are the verdicts
    m, s = constant_wind((0.0, 2.0, 0.0))
    one = simulate_plan(P, _plan(), m, s)
    plan = _plan()
    from sim.delta.weathervane import weathervane_hover

    weathervane_hover(plan, m)  # what simulate_plan does before flying
    sess = DeltaSession(P, plan, WindInput(m, s))
    for n in (1, 7, 333, 2, 10_000):
        sess.step(n)
    assert sess.done and not sess.crashed
    seg = sess.result()
    assert seg.columns.keys() == one.columns.keys()
    for k, v in one.columns.items():
        np.testing.assert_array_equal(seg.columns[k], v, err_msg=k)
    assert seg.sim_time_s == one.sim_time_s


def test_rows_read_in_pieces_equal_the_whole_recording() -> None:
    # GIVEN a flown session; WHEN its rows are read in two pieces; THEN they equal the
    # whole-flight columns (the offset row0 of record_columns) and latest() is the last row
    sess = DeltaSession(P, _plan())
    sess.run_to_end()
    whole = sess.result().columns
    n = sess.rows_recorded
    assert n == (sess.n_ctrl + sess.rec_every - 1) // sess.rec_every
    rows = np.vstack([sess.rows(0, 40), sess.rows(40)])
    for j, name in enumerate(sess.column_names):
        np.testing.assert_array_equal(rows[:, j], whole[name], err_msg=name)
    last = sess.latest()
    assert last["t_s"] == whole["t_s"][-1]
    assert {"elevon_rad_0", "elevon_rad_1", "rotor_radps_0", "rotor_radps_1"} <= last.keys()


def test_step_stops_at_the_end_and_counts_steps() -> None:
    sess = DeltaSession(P, _plan())
    assert sess.step(100) == 100 and sess.t_s == pytest.approx(100 / 500.0)
    assert sess.step(10**6) == sess.n_ctrl - 100
    assert sess.step(5) == 0 and sess.done


@given(st.floats(0.0, 1.0), st.floats(-1.0, 1.0))
@settings(max_examples=200, deadline=None)
def test_regime_of_blend(blend: float, trend: float) -> None:
    # blend 1 is the hover branch, 0 the cruise branch (sim.delta.mission); a rising blend
    # goes back towards hover
    r = regime_of_blend(blend, trend)
    if blend >= 0.99:
        assert r == "hover"
    elif blend <= 0.01:
        assert r == "wing-borne"
    else:
        assert r == ("transition to hover" if trend > 0 else "transition to wing-borne")


def test_kernel_holds_the_last_row_of_a_part_and_never_reads_past_it() -> None:
    # GIVEN a re-planned part of 200 rows of a steady hover at 4 m that starts at step 1000
    # (ref_k0), handed to the kernel as the head of a larger array whose next rows say
    # "be 1e6 m away" (what lies in memory after a part, as far as the kernel can tell);
    # WHEN the kernel is stepped from 1000 to 1600, 400 steps past the part's end
    # THEN it flies the part's last row: still hovering where that row says (a read past
    # the part, in the control law or in the divergence check, would see 1e6 m and
    # declare the flight diverged at once)
    from sim.delta import closed_loop as cl
    from sim.delta.model import pack

    wp = np.array([[0.0, 0.0, -4.0, 0.0], [0.0, 0.0, -4.0, 0.0]])
    plan = hover_plan(P, wp, np.array([0.0, 0.4]), 0.4, True, "hover")
    n = 200
    big = np.repeat(plan.ref[-1:], 2000, axis=0)
    big[:n] = plan.ref[:n]
    big[n:, cl.R_P : cl.R_P + 3] = 1e6
    part = big[:n]
    assert part.flags.c_contiguous and np.shares_memory(part, big)
    x = plan.x0.astype(np.float64).copy()
    cs = np.zeros(cl.N_MEM)
    u = plan.ref[0, cl.R_UFF : cl.R_UFF + 4].copy()
    rec = np.full((4, cl.N_REC), np.nan)
    flags = np.zeros(cl.N_FLAGS)
    feet = np.ascontiguousarray(np.array(P.feet_B_m, dtype=np.float64))
    m, s = constant_wind((0.0, 0.0, 0.0))
    k = cl.run_segment(pack(P), x, cs, part, feet, 1000, 1600, 2, 1.0 / 500.0, m, s, u, rec,
                       5, flags, 1000)  # fmt: skip
    assert k == 1600 and flags[cl.FL_CRASHED] == 0.0, flags
    # NED position of the hover point (4 m up), to a centimetre after 1.2 s of hover
    np.testing.assert_allclose(x[0:3], [0.0, 0.0, -4.0], atol=0.01)
