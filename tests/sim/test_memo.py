"""sim/memo.py: a memoized pure function is computed once per argument value, in memory and
across processes (the memo directory), with an exact key.

Each test GIVEN a counting function and a fresh memo directory, WHEN it is called, THEN the
count of real computations is the hand-counted one.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from sim import memo


@dataclasses.dataclass(frozen=True)
class Knob:
    gain: float
    name: str


def counting() -> tuple[list[tuple[object, ...]], object]:
    calls: list[tuple[object, ...]] = []

    @memo.memoized
    def slow_square(x: float, knob: Knob, arr: np.ndarray | None = None) -> float:
        calls.append((x, knob))
        return x * x * knob.gain + (0.0 if arr is None else float(arr.sum()))

    return calls, slow_square


@pytest.fixture
def memo_dir(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    monkeypatch.setenv("TWIN_MEMO_DIR", str(tmp_path))
    monkeypatch.delenv("TWIN_MEMO", raising=False)
    return tmp_path


def test_equal_arguments_compute_once_and_a_one_ulp_change_computes_again(memo_dir) -> None:
    calls, f = counting()
    k = Knob(2.0, "a")
    assert f(3.0, k) == 18.0
    assert f(3.0, Knob(2.0, "a")) == 18.0  # an equal dataclass, another object
    assert len(calls) == 1
    f(math.nextafter(3.0, 4.0), k)  # the key is exact: one ulp is another argument
    f(3.0, Knob(2.0, "b"))  # a field that differs
    f(3.0, k, np.array([1.0, 2.0]))
    f(3.0, k, np.array([1.0, 2.5]))  # array contents are part of the key
    assert len(calls) == 5


def test_a_new_process_reads_the_file_instead_of_computing(memo_dir) -> None:
    calls, f = counting()
    assert f(1.5, Knob(4.0, "x")) == 9.0
    assert len(list(memo_dir.glob("slow_square-*.pkl"))) == 1
    f.memory.clear()  # what a new process starts with
    assert f(1.5, Knob(4.0, "x")) == 9.0
    assert len(calls) == 1


def test_an_edit_of_the_sim_sources_is_a_new_key(memo_dir, monkeypatch) -> None:
    calls, f = counting()
    f(1.0, Knob(1.0, "k"))
    f.memory.clear()
    monkeypatch.setattr(memo, "sim_source_hash", lambda: "0123456789abcdef")
    f(1.0, Knob(1.0, "k"))
    assert len(calls) == 2


def test_memo_off_writes_no_file_and_a_broken_file_is_recomputed(memo_dir, monkeypatch) -> None:
    calls, f = counting()
    monkeypatch.setenv("TWIN_MEMO", "0")
    f(2.0, Knob(1.0, "k"))
    assert not list(memo_dir.iterdir())
    monkeypatch.delenv("TWIN_MEMO")
    f.memory.clear()
    f(2.0, Knob(1.0, "k"))  # now written
    (path,) = memo_dir.glob("slow_square-*.pkl")
    path.write_bytes(b"not a pickle")
    f.memory.clear()
    assert f(2.0, Knob(1.0, "k")) == 4.0
    assert len(calls) == 3


def test_an_argument_the_key_cannot_pin_down_is_refused_by_name(memo_dir) -> None:
    _, f = counting()
    with pytest.raises(TypeError, match="type object"):
        f(1.0, object())  # type: ignore[arg-type]


def test_the_delta_leg_design_is_shared_read_only() -> None:
    # GIVEN the 20 m/s leg (tests/sim/delta/test_wingborne.py designs the same one)
    from sim.delta.params import DeltaParams
    from sim.delta.wingborne import design_leg

    leg = design_leg(DeltaParams(), 20.0, 0.002)
    # THEN a second call is the same object, and a write into it fails loudly
    assert design_leg(DeltaParams(), 20.0, 0.002) is leg
    with pytest.raises(ValueError, match="read-only"):
        leg.forward.theta_rad[0] = 0.0
    # AND read back from the memo directory (what a new process gets) it is read-only too
    from sim.delta import wingborne

    wingborne._memoized_leg.memory.clear()  # type: ignore[attr-defined]
    again = design_leg(DeltaParams(), 20.0, 0.002)
    assert again is not leg
    np.testing.assert_array_equal(again.flare.theta_rad, leg.flare.theta_rad)
    with pytest.raises(ValueError, match="read-only"):
        again.flare.theta_rad[0] = 0.0
