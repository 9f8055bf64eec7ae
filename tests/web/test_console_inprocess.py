"""The console on a real TwinService in this process (no browser): the publisher draws a
windy flight (trail, plots, wind arrows, status), the scrubber poses a recording, and the
export writes a ``.viser`` file and an HTML player with the scene embedded."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest

from server.service import TwinService
from server.settings import TwinSettings
from tests.waiting import wait_until
from web.console import Console

pytestmark = pytest.mark.slow


@pytest.fixture()
def console(tmp_path: Path) -> Iterator[Console]:
    s = TwinSettings(data_dir=tmp_path / "data", default_mission_file=Path("missions/line.json"))
    svc = TwinService(s)
    svc.start()
    c = Console(svc, port=0)
    try:
        yield c
    finally:
        c.stop()
        svc.close()


def _wait(cond: object, timeout_s: float) -> None:
    wait_until(cond, timeout_s, "the console", poll_s=0.05)  # type: ignore[arg-type]


def test_publisher_draws_a_windy_flight_then_scrubs_and_exports(console: Console) -> None:
    svc = console.svc
    assert console.port > 0
    f = svc.start_flight(wind_scenario="paper-outdoor", seed=3, speed_factor=5.0)
    _wait(lambda: console.run_id == f["id"] and console.history is not None
          and len(console.history) > 50, 15.0)  # fmt: skip
    _wait(lambda: console.world.wind is not None and console.world.trail is not None, 5.0)
    assert console.world.reference is not None
    assert f["id"] in console.panel.status.content
    assert console._mean_wind is not None and abs(console._mean_wind[1] - 2.0) < 1e-9
    svc.abort_flight(f["id"])
    console._on_scrub(f["recording_id"], 0.5)
    _wait(lambda: "Scrubbing" in console.panel.status.content, 5.0)
    html = console.panel.export_recording(f["recording_id"])
    text = html.read_text()
    assert "window.__VISER_EMBED_DATA__" in text
    assert html.with_suffix(".viser").stat().st_size > 1000
