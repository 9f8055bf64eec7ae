"""The elevon a delta plan leaves to its feedback (sim.delta.authority): hand-made plans."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np

from sim.delta import closed_loop as cl
from sim.delta.authority import NOTE_FRACTION, elevon_note, elevon_peak
from sim.delta.plan import DeltaPlan

LIMIT = math.radians(30.0)


def _plan(ff_left: list[float], ff_right: list[float], fb: list[float]) -> DeltaPlan:
    n = len(fb)
    ref = np.zeros((n, cl.N_REF))
    ref[:, cl.R_UFF] = ff_left
    ref[:, cl.R_UFF + 1] = ff_right
    ref[:, cl.R_FB] = fb
    t = np.arange(n) * 1.0
    return DeltaPlan(t, ref, np.zeros(12), np.zeros((n, 3)), np.zeros(n, np.int64), "test")


def test_peak_of_the_rows_with_feedback_and_its_activity() -> None:
    # GIVEN four rows: the largest deflection (-0.5 rad, right elevon) on a row without
    # feedback, then -0.4 (left) at t = 2 s inside 'tower_scan: T1 tower left' (1.5-2.5 s)
    plan = _plan([0.1, 0.2, -0.4, 0.0], [0.0, -0.5, 0.3, 0.1], [1.0, 0.0, 1.0, 1.0])
    acts = [
        SimpleNamespace(t0_s=0.0, t1_s=1.4, kind="hover", label="a"),
        SimpleNamespace(t0_s=1.5, t1_s=2.5, kind="tower_scan", label="T1 tower left"),
    ]
    # WHEN the peak is read
    peak = elevon_peak(plan, LIMIT, acts)
    # THEN it is the 0.4 rad at 2 s in the tower scan: 0.4 / 0.5236 = 76 % of the limit
    assert peak is not None
    assert peak.deflection_rad == 0.4 and peak.t_s == 2.0
    assert peak.where == "tower_scan: T1 tower left"
    assert abs(peak.fraction - 0.4 / LIMIT) < 1e-15
    # AND above half the limit the user is told how much is left (30 - 22.9 = 7.1 deg)
    note = elevon_note(peak)
    assert note is not None
    assert "22.9 deg of the 30 deg limit (76 %)" in note
    assert "'tower_scan: T1 tower left' (2.0 s): 7.1 deg left" in note


def test_no_note_at_or_below_half_the_limit_nor_without_feedback() -> None:
    half = NOTE_FRACTION * LIMIT
    peak = elevon_peak(_plan([half, 0.0], [0.0, -0.1], [1.0, 1.0]), LIMIT)
    assert peak is not None and peak.where is None
    assert elevon_note(peak) is None
    assert elevon_peak(_plan([0.5], [0.5], [0.0]), LIMIT) is None
    assert elevon_note(None) is None
