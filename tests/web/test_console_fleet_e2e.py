"""End-to-end: a fleet in the browser console (real headless Chromium, real twin serve).

Three flights from pads 12 m apart, started over REST. The browser must show three rows in
the Fleet tab's list (one per flight id), let the user follow the middle one (the status
line then names it), and draw three vehicles: each live flight has a beacon of its own
fleet colour (web.fleet_view.FLEET_COLOURS, unlit), so a top-down screenshot over the
followed vehicle holds pixels of all three colours that the same view had not before the
flights. Waits are bounded and pumped (tests/waiting.py).
"""

from __future__ import annotations

import io
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from PIL import Image

from tests.waiting import wait_pumped
from tests.web.conftest import VIEWPORT, Twin
from web.fleet_view import colour_of

pytestmark = pytest.mark.slow
SHOT_TIMEOUT_MS = 180_000
PADS_X_M = (0, 12, 24)
SCENE_W_PX = 680  # left of the docked GUI panel


def _shot(page: Any, path: Path | None = None) -> np.ndarray:
    page.evaluate(
        "() => document.querySelectorAll('.mantine-Notification-closeButton')"
        ".forEach(b => b.click())"
    )
    png = page.screenshot(path=str(path) if path else None, timeout=SHOT_TIMEOUT_MS)
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=float)


def _pixels_of(img: np.ndarray, rgb: tuple[int, int, int], tol: float = 28.0) -> int:
    a = img[:, :SCENE_W_PX]
    return int(np.sum(np.all(np.abs(a - np.array(rgb, dtype=float)) <= tol, axis=-1)))


def _choose(page: Any, label: str, text: str) -> None:
    """Pick the option containing ``text`` in viser's dropdown ``label`` (retried: the
    console refreshes its options a few times a second)."""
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


def test_three_flights_three_rows_three_vehicles(browser: Any, twin: Twin, artifacts: Path) -> None:
    twin.post("/sim/reset")
    page = browser.new_page(viewport=VIEWPORT)
    page.set_default_timeout(SHOT_TIMEOUT_MS)
    try:
        page.goto(f"{twin.base}/viewer", timeout=30_000)
        page.get_by_role("button", name="Start").wait_for(timeout=45_000)
        page.get_by_role("tab", name="View").click()
        _choose(page, "Camera", "top")
        page.wait_for_timeout(1500)
        before = _shot(page, artifacts / "fleet-before.png")
        ids = []
        for x in PADS_X_M:
            m = {"version": 1, "kind": "line", "length_m": 40, "start_W_m": [x, 0],
                 "name": f"fleet-pad-{x}"}  # fmt: skip
            mid = twin.post("/missions", m)["id"]
            ids.append(twin.post("/flights", {"mission_id": mid, "speed_factor": 0.2})["id"])
        page.get_by_role("tab", name="Fleet").click()

        def rows() -> bool:
            return all(page.locator("tr").filter(has_text=f).count() == 1 for f in ids)

        wait_pumped(rows, page.wait_for_timeout, 30.0)  # one row per flight
        assert page.get_by_text("3 live flights").count() == 1
        _choose(page, "Follow", f"V2 {ids[1]}")
        wait_pumped(lambda: page.get_by_text(f"{ids[1]} (followed)").count() == 1,
                    page.wait_for_timeout, 20.0)  # fmt: skip
        page.get_by_text(f"flight {ids[1]}", exact=False).first.wait_for(timeout=20_000)
        page.wait_for_timeout(2000)
        after = _shot(page, artifacts / "fleet-three.png")
        for i in range(1, 4):
            rgb = colour_of(i)
            new = _pixels_of(after, rgb) - _pixels_of(before, rgb)
            assert new > 20, (i, rgb, new)  # a beacon of vehicle i is drawn
        states = {f: twin.get(f"/flights/{f}")["state"] for f in ids}
        assert set(states.values()) <= {"flying", "landing"}
    finally:
        page.close()
        twin.post("/sim/reset")
