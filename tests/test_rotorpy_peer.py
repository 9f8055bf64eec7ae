"""The RotorPy peer of the benchmarks (issue 22): its reference is the mission's line, and
without RotorPy the benchmarks say so and give no ratio (no RotorPy flight here: timing
stays in benchmarks/)."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from benchmarks import closed_loop, rotorpy_peer
from benchmarks.rotorpy_peer import LineTask

ROOT = Path(__file__).resolve().parents[1]


def test_line_task_matches_missions_line_by_hand() -> None:
    # missions/line.json: 60 m at 10 m/s, 3 m/s^2, 3 s hovers. Ramp 10/3 s covers
    # 0.5 * 3 * (10/3)^2 = 16.67 m; cruise (60 - 33.33) m / 10 m/s = 2.667 s.
    t = LineTask()
    assert t.ramp_s == pytest.approx(10.0 / 3.0)
    assert t.line_s == pytest.approx(2 * 10.0 / 3.0 + (60.0 - 100.0 / 3.0) / 10.0)
    assert t.duration_s == pytest.approx(6.0 + 9.0 + 1.0 / 3.0)
    s, v, a = t.along(np.array([0.0, 3.0, 4.0, 6.0, 8.0, 30.0]))
    np.testing.assert_allclose(s, [0.0, 0.0, 1.5, 13.5, 50.0 / 3.0 + 10 * (5 - 10 / 3), 60])
    np.testing.assert_allclose(v, [0.0, 0.0, 3.0, 9.0, 10.0, 0.0])
    np.testing.assert_allclose(a, [0.0, 0.0, 3.0, 3.0, 0.0, 0.0])


@given(
    length_m=st.floats(1.0, 200.0),
    speed_mps=st.floats(0.5, 20.0),
    accel_mps2=st.floats(0.5, 6.0),
)
def test_line_profile_integrates_to_its_length(
    length_m: float, speed_mps: float, accel_mps2: float
) -> None:
    """The speed integrates to the distance, which ends at the length, speed <= top."""
    t = LineTask(length_m=length_m, speed_mps=speed_mps, accel_mps2=accel_mps2, hover_s=1.0)
    ts = np.linspace(0.0, t.duration_s, 20001)
    s, v, _ = t.along(ts)
    assert s[-1] == pytest.approx(length_m)
    assert v.max() <= speed_mps * (1 + 1e-12)
    trapz = np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * np.diff(ts))])
    np.testing.assert_allclose(trapz, s, atol=1e-3 * length_m)


def test_no_rotorpy_prints_no_ratio(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(closed_loop, "rotorpy_missing", lambda: "RotorPy not measured: no ratio")
    lines: list[str] = []
    peer = closed_loop.rotorpy_figures(1, lines.append)
    assert peer["rotorpy_rtf_same_run"] is None
    assert lines == ["RotorPy not measured: no ratio"]


def test_missing_names_the_packages(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(rotorpy_peer.importlib.util, "find_spec", lambda name: None)
    msg = rotorpy_peer.rotorpy_missing(batched=True)
    assert msg is not None and "rotorpy, torch, roma, torchdiffeq" in msg and "no ratio" in msg


@pytest.mark.slow
def test_closed_loop_json_without_rotorpy(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """``--json`` prints one JSON line; without RotorPy both RotorPy fields are null."""
    monkeypatch.setattr(closed_loop, "rotorpy_missing", lambda: "not installed: no ratio")
    monkeypatch.setattr(sys, "argv", ["closed_loop", "--repeats", "1", "--json"])
    monkeypatch.chdir(ROOT)
    closed_loop.main()
    out = capsys.readouterr().out.strip().splitlines()
    assert len(out) == 1
    d = json.loads(out[0])
    assert d["rotorpy_rtf_same_run"] is None and d["ratio_to_rotorpy_same_run"] is None
    assert d["rotorpy"] == "not installed: no ratio"
    assert d["real_time_factor"] > 0


def test_interleaved_ratio_brackets_each_rotorpy_flight(monkeypatch: pytest.MonkeyPatch) -> None:
    # GIVEN a host that slows down during the run: the twin flies 300x, then 200x around
    # RotorPy's first flight (0.5x), then 200x and 100x around its second (0.25x)
    from types import SimpleNamespace

    monkeypatch.setattr(closed_loop, "rotorpy_missing", lambda: None)
    monkeypatch.setattr(closed_loop.metadata, "version", lambda name: "test")
    walls = iter([30.0, 60.0])  # 15 s simulated each: 0.5x, 0.25x
    monkeypatch.setattr(
        closed_loop,
        "fly_single",
        lambda task, seed: SimpleNamespace(sim_s=15.0, wall_s=next(walls),
                                           max_position_error_m=0.0, exit_status="ok"),
    )  # fmt: skip
    twin = iter([300.0, 200.0, 200.0, 100.0])
    peer = closed_loop.rotorpy_figures(2, lambda line: None, lambda: next(twin))
    # THEN each flight's ratio is the mean of its brackets over its factor: 250 / 0.5 = 500
    # and 150 / 0.25 = 600, the median 550 (best over best would say 300 / 0.5 = 600)
    assert peer["ratio_to_rotorpy_interleaved_runs"] == pytest.approx([500.0, 600.0])
    assert peer["ratio_to_rotorpy_interleaved"] == pytest.approx(550.0)
    assert peer["rotorpy_rtf_same_run"] == pytest.approx(0.5)
