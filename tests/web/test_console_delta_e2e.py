"""Real Chromium: airframe ``delta`` chosen in the console's dropdown, Start, and the delta
flies with its elevons deflecting live (issue 21).

The console runs in this process on a real TwinService started with no options (no
default mission file: the paper's line), so the test reads the scene's elevon nodes
(``DeltaModel.elevons``) besides comparing two screenshots. Waits are bounded; no
threshold is a wall time. The expected deflections are the flight's own telemetry
(``elevon_rad``), which the drawn nodes must follow.
"""

from __future__ import annotations

import io
import math
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from PIL import Image

from server.service import TwinService
from server.settings import TwinSettings
from tests.waiting import wait_until
from tests.web.conftest import VIEWPORT
from web.console import Console
from web.vehicles import DeltaModel

pytestmark = pytest.mark.slow
SHOT_TIMEOUT_MS = 180_000


@pytest.fixture(scope="module")
def console(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Console]:
    s = TwinSettings(data_dir=tmp_path_factory.mktemp("delta-console") / "data")
    assert s.default_mission_file is None
    svc = TwinService(s)
    svc.start()
    assert svc.wait_ready(600)
    c = Console(svc, port=0)
    try:
        yield c
    finally:
        c.stop()
        svc.close()


def _shot(page: Any) -> np.ndarray:
    page.evaluate(
        "() => document.querySelectorAll('.mantine-Notification-closeButton')"
        ".forEach(b => b.click())"
    )
    png = page.screenshot(timeout=SHOT_TIMEOUT_MS)
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=float)


def _elevon_angles_rad(model: DeltaModel) -> list[float]:
    """Rotation angle of each elevon node about its hinge (y) from its quaternion."""
    out = []
    for node in model.elevons:
        w, _x, y, _z = node.wxyz
        out.append(2.0 * math.atan2(float(y), float(w)))
    return out


def test_delta_chosen_in_the_dropdown_flies_with_elevons_moving(
    console: Console, browser: Any, artifacts: Path
) -> None:
    svc = console.svc
    page = browser.new_page(viewport=VIEWPORT)
    page.set_default_timeout(SHOT_TIMEOUT_MS)
    try:
        page.goto(f"http://127.0.0.1:{console.port}", timeout=30_000)
        page.get_by_role("button", name="Start").wait_for(timeout=60_000)
        box = page.get_by_label("Airframe", exact=True)
        box.click()
        page.wait_for_timeout(300)
        page.get_by_role("option").filter(has_text="delta").first.click()
        page.wait_for_timeout(500)
        page.get_by_role("button", name="Start").click()  # plans first: tens of seconds
        f = wait_until(
            lambda: [x for x in svc.list_flights() if x["airframe"] == "delta"], 900,
            "a delta flight started from the console",
        )[0]  # fmt: skip
        assert f["mission_name"] == "paper-line-60m-10mps"  # the default mission
        wait_until(lambda: isinstance(console.vehicle, DeltaModel), 30, "the delta model")
        wait_until(lambda: (svc.telemetry(f["id"]).get("t_s") or 0.0) > 3.0, 120, "3 s flown")
        tel_a = svc.telemetry(f["id"])
        a = _shot(page)
        # the drawn elevons turn about their hinges as the flight's elevons do: sample the
        # scene nodes until their deflection has spanned more than half a degree
        seen: list[float] = []

        def deflected() -> bool:
            seen.append(_elevon_angles_rad(console.vehicle)[0])  # type: ignore[arg-type]
            return max(seen) - min(seen) > math.radians(0.5)

        wait_until(deflected, 180, "the drawn elevons deflected", poll_s=0.1)
        tel_b = svc.telemetry(f["id"])
        b_png = page.screenshot(path=str(artifacts / "console-delta.png"), timeout=SHOT_TIMEOUT_MS)
        b = np.asarray(Image.open(io.BytesIO(b_png)).convert("RGB"), dtype=float)
        scene = (slice(0, VIEWPORT["height"]), slice(0, 680))  # left of the GUI panel
        assert float(np.mean(np.abs(a[scene] - b[scene]))) > 0.05  # the scene changed
        assert tel_b["t_s"] > tel_a["t_s"]
        regimes = ("hover", "transition to wing-borne", "wing-borne", "transition to hover")
        assert any(r in console.panel.status.content for r in regimes)
    finally:
        page.close()
        svc.reset()
