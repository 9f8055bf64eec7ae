"""Delta wing, `--controller twin` vs `thesis` on the thesis's hover_roll_45deg in
`paper-outdoor` (issue 20 must-show: 0 crashes). Seed 0 is one the thesis's hover design
(about 1 dB of pitch gain margin, docs/delta-model.md "Wind, part 2") loses."""

from __future__ import annotations

import pytest

from missions.scenarios import load_scenario
from missions.schema import load_any_mission
from sim.flight import fly

MISSION = load_any_mission("missions/thesis/hover_roll_45deg.json")


@pytest.fixture(scope="module")
def seed0() -> dict[str, dict]:
    wind = load_scenario("paper-outdoor")
    return {c: fly(MISSION, "delta", seed=0, wind=wind, controller=c).metrics
            for c in ("twin", "thesis")}  # fmt: skip


def test_twin_hover_roll_holds_paper_outdoor(seed0) -> None:
    m = seed0["twin"]
    assert not m["crashed"]
    # a hover that holds station: RMS position error below half the 1.42 m span (the
    # thesis's Sec. 2.3.2 geometry), far below the 50 m at which a flight counts as lost
    assert m["rms_position_error_m"] <= 0.5 * 1.4224


def test_twin_beats_thesis_on_the_same_seed(seed0) -> None:
    twin, thesis = seed0["twin"], seed0["thesis"]
    assert thesis["crashed"] or thesis["rms_position_error_m"] > twin["rms_position_error_m"]
