"""End-to-end: Start in the browser console flies the 3-vehicle farm live (real headless
Chromium on the console of a real :class:`~server.service.TwinService` in this process, so
the scene's own nodes can be checked beside what the page shows).

The user picks the farm example (``missions/farm_inspection.json``: 3 vehicles, T1..T6 in a
row 630 m apart) in the Mission dropdown and clicks Start. By hand: the farm is planned
(tens of seconds), then every vehicle's first sortie takes off at fleet time 0 (the zones
are 630 m apart: no start delay), so the scene draws three beacons at three vehicles whose
pads are hundreds of metres apart, one per live flight, and the Fleet tab lists the three
flights; the farm's six turbines are drawn. A screenshot is kept. Waits are bounded and
pumped (tests/waiting.py).
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from server.service import TwinService
from server.settings import TwinSettings
from tests.waiting import wait_pumped
from tests.web.conftest import REPO, VIEWPORT
from web.console import Console
from web.fleet_view import BEACON_UP_M

pytestmark = pytest.mark.slow
SHOT_TIMEOUT_MS = 180_000
PLAN_AND_TAKE_OFF_S = 900.0  # bound only: the farm planner on a loaded 2-core machine


@pytest.fixture(scope="module")
def console(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Console]:
    s = TwinSettings(data_dir=tmp_path_factory.mktemp("farm-console") / "data",
                     default_mission_file=REPO / "missions" / "line.json")  # fmt: skip
    svc = TwinService(s)
    svc.start()
    assert svc.wait_ready(600)
    c = Console(svc, port=0)
    try:
        yield c
    finally:
        svc.farms.abort_all()
        c.stop()
        svc.close()


def _choose(page: Any, label: str, text: str) -> None:
    """Pick the option containing ``text`` in viser's dropdown ``label`` (retried)."""
    box = page.get_by_label(label, exact=True)

    def pick() -> bool:
        box.click()
        page.wait_for_timeout(300)
        opt = page.get_by_role("option").filter(has_text=text)
        if opt.count() == 0:
            page.keyboard.press("Escape")
            return False
        opt.first.click()
        return True

    wait_pumped(pick, page.wait_for_timeout, 30.0)
    page.wait_for_timeout(500)


def test_start_in_the_console_flies_the_three_vehicle_farm(
    browser: Any, console: Console, artifacts: Path
) -> None:
    svc: TwinService = console.svc
    page = browser.new_page(viewport=VIEWPORT)
    page.set_default_timeout(SHOT_TIMEOUT_MS)
    try:
        page.goto(f"http://127.0.0.1:{console.port}", timeout=30_000)
        page.get_by_role("button", name="Start").wait_for(timeout=45_000)
        _choose(page, "Mission", "example farm_inspection.json")
        page.get_by_role("button", name="Start").click()
        farm = wait_pumped(lambda: svc.farms.list(), page.wait_for_timeout, 30.0)[-1]
        assert farm["mission_name"] == "farm-inspection" and farm["n_vehicles"] == 3

        def three_flying() -> bool:
            st = svc.farms.status(farm["id"])
            return st["state"] == "flying" and all(
                v["state"] == "flying" for v in st["vehicles"]
            ) and console.fleet.beacons == 3  # fmt: skip

        wait_pumped(three_flying, page.wait_for_timeout, PLAN_AND_TAKE_OFF_S)
        ids = [v["flight_id"] for v in svc.farms.status(farm["id"])["vehicles"]]
        assert len(set(ids)) == 3
        # the scene: one beacon per vehicle, 3 m above it, the vehicles far apart (their
        # pads are 60 m upwind of turbines 630 m apart); the farm's turbines drawn
        wait_pumped(lambda: {m["flight_id"] for m in console.members} == set(ids),
                    page.wait_for_timeout, 30.0)  # fmt: skip
        pts = np.asarray(console.fleet.beacon_points, dtype=float)
        assert pts.shape == (3, 3)
        by_id = {m["flight_id"]: np.asarray(m["p_W_m"], dtype=float) for m in console.members}
        for f in ids:
            up = by_id[f] + np.array([0.0, 0.0, BEACON_UP_M])
            assert np.min(np.linalg.norm(pts - up, axis=1)) < 25.0  # it moves a little meanwhile
        gaps = [np.linalg.norm(pts[i, :2] - pts[j, :2]) for i in range(3) for j in range(i)]
        assert min(gaps) > 300.0
        wait_pumped(lambda: console.world.n_turbines == 6, page.wait_for_timeout, 60.0)
        # the browser: the Fleet tab lists the farm's three flights
        page.get_by_role("tab", name="Fleet").click()
        wait_pumped(
            lambda: all(page.locator("tr").filter(has_text=f).count() == 1 for f in ids),
            page.wait_for_timeout, 30.0,
        )  # fmt: skip
        assert page.get_by_text("3 live flights").count() == 1
        page.evaluate(
            "() => document.querySelectorAll('.mantine-Notification-closeButton')"
            ".forEach(b => b.click())"
        )
        page.wait_for_timeout(1500)
        page.screenshot(path=str(artifacts / "farm-three-vehicles.png"), timeout=SHOT_TIMEOUT_MS)
        assert (artifacts / "farm-three-vehicles.png").stat().st_size > 10_000
        # Abort in the console acts on the whole farm (the followed flight is one sortie)
        page.get_by_role("tab", name="Fly").click()
        page.get_by_role("button", name="Abort").click()
        wait_pumped(lambda: svc.farms.status(farm["id"])["state"] == "aborted",
                    page.wait_for_timeout, 30.0)  # fmt: skip
        assert all(svc.flight_status(f)["state"] == "aborted" for f in ids)
    finally:
        page.close()
