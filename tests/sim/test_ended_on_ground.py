"""Whether a flight that should end on the ground did (:func:`sim.flight.ended_on_ground`).

The white's gust-aware landing waits while the wind is too strong (docs/controller.md);
a wait that outlasts the recording (`moderate` seed 16 ended 0.76 m up) is not a crash,
but the mission is not finished either, and a campaign must say so.
"""

from __future__ import annotations

import dataclasses

import pytest

from missions.schema import load_mission
from sim.annular.params import white
from sim.flight import LANDED_HEIGHT_TOLERANCE_M, ended_on_ground, fly
from sim.trajectory.reference import PHASE_HOVER, PHASE_LANDED


@pytest.fixture(scope="module")
def calm_line():
    return fly(load_mission("missions/line.json"), "white", seed=1)


def _with_last_row(result, **values):
    cols = {k: v.copy() for k, v in result.columns.items()}
    for k, v in values.items():
        cols[k][-1] = v
    return dataclasses.replace(result, columns=cols)


def test_a_calm_line_ends_on_its_tail(calm_line):
    # GIVEN the paper's line in still air; THEN it lands: the last row is at the rest
    # height of the airframe (the reference's, on the ground) and at rest
    r = calm_line.result
    assert int(r.columns["phase"][-1]) == PHASE_LANDED
    assert r.columns["p_ref_W_m_z"][-1] == pytest.approx(white().rest_height_m, abs=1e-6)
    assert ended_on_ground(r) is True
    assert calm_line.metrics["ended_on_ground"] is True


def test_still_in_the_air_at_the_end_is_not_landed(calm_line):
    r = calm_line.result
    z_ref = float(r.columns["p_ref_W_m_z"][-1])
    # WHEN the last row is 0.76 m above the ground (moderate seed 16's end); THEN not landed
    assert ended_on_ground(_with_last_row(r, p_W_m_z=z_ref + 0.76)) is False
    # ... and just inside / outside the height tolerance
    assert ended_on_ground(_with_last_row(r, p_W_m_z=z_ref + 0.9 * LANDED_HEIGHT_TOLERANCE_M))
    assert not ended_on_ground(_with_last_row(r, p_W_m_z=z_ref + 1.1 * LANDED_HEIGHT_TOLERANCE_M))
    # WHEN it is pushed along the ground by the wind (0.3-1 m/s in `moderate`); THEN it
    # is on the ground all the same
    assert ended_on_ground(_with_last_row(r, v_W_mps_x=0.7, v_W_mps_y=0.7)) is True
    # WHEN it crashed; THEN not landed whatever its height
    assert ended_on_ground(dataclasses.replace(r, crashed=True)) is False


def test_a_reference_that_ends_in_the_air_has_no_landing_to_check(calm_line):
    # GIVEN a reference whose last phase is hover (the thesis's scenarios end in the air)
    r = _with_last_row(calm_line.result, phase=float(PHASE_HOVER))
    assert ended_on_ground(r) is None
