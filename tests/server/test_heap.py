"""The collector's pauses are measured, and what start-up built is never scanned again
(server/realtime/heap.py)."""

from __future__ import annotations

import gc
import time
from collections.abc import Iterator

import pytest

from server.realtime.heap import GcPauses, freeze_long_lived


@pytest.fixture
def unfrozen() -> Iterator[None]:
    yield
    gc.unfreeze()  # leave the test process's collector as it found it


def test_a_full_collection_is_counted_with_its_pause() -> None:
    # GIVEN the pauses measured
    pauses = GcPauses()
    pauses.install()
    try:
        before = pauses.collections[2]
        # WHEN a full collection runs
        gc.collect(2)
    finally:
        pauses.uninstall()
    # THEN it is counted in generation 2, with a pause longer than zero
    assert pauses.collections[2] == before + 1
    assert pauses.max_pause_ms[2] > 0.0
    s = pauses.summary()
    assert s["gc_collections"][2] == before + 1
    # AND it is placed on the time line (unix time at its end), with its pause
    (last,) = s["gc_recent_full"][-1:]
    assert last["pause_ms"] == pytest.approx(pauses.max_pause_ms[2], abs=1e-3)
    assert abs(last["unix_s"] - time.time()) < 60.0
    # AND once uninstalled, collections are no longer counted
    gc.collect(2)
    assert pauses.collections[2] == before + 1


def test_frozen_objects_leave_the_scanned_generations(unfrozen: None) -> None:
    # GIVEN a long-lived structure tracked by the collector
    kept = [[i] for i in range(1000)]
    assert gc.is_tracked(kept[0])
    scanned_before = sum(len(gc.get_objects(g)) for g in range(3))
    # WHEN it is frozen
    n = freeze_long_lived()
    # THEN at least its 1001 lists are in the permanent generation, and the generations a
    # collection scans hold fewer objects than before by at least as many
    assert n >= 1001
    scanned_after = sum(len(gc.get_objects(g)) for g in range(3))
    assert scanned_before - scanned_after >= 1001
    assert all(o is not kept for o in gc.get_objects(2))
    # AND a new object is scanned again (freezing is not disabling the collector)
    fresh: list[object] = [[]]
    assert any(o is fresh for o in gc.get_objects(0))
