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


def _line(x_m: float) -> bytes:
    return b'{"version": 1, "kind": "line", "length_m": 40, "start_W_m": [%d, 0]}' % x_m


def test_fleet_every_live_flight_drawn_listed_and_followable(console: Console) -> None:
    """Three flights from pads 30 m apart: three beacons, the two not followed drawn as
    bodies, three rows in the Fleet list; Follow picks one. Early in the flight each
    vehicle is still over its own pad (ground idle, vertical take-off): where it is drawn
    is where its mission says it took off."""
    svc = console.svc
    pads = {0.0: "", 30.0: "", 60.0: ""}
    for x in pads:
        mid = svc.add_mission(_line(int(x)), None)["id"]
        pads[x] = svc.start_flight(mission_id=mid)["id"]
    ids = list(pads.values())
    _wait(lambda: console.fleet.beacons == 3 and console.run_id == ids[-1], 15.0)
    _wait(lambda: sum(console.fleet.drawn.values()) == 2, 5.0)  # the followed one: its model
    _wait(lambda: all(f in console.panel.fleet_list.content for f in ids), 5.0)
    text = console.panel.fleet_list.content
    assert (
        "3 live flights" in text and sum(line.startswith("| V") for line in text.split("\n")) == 3
    )
    assert set(console.panel.follow.options) >= {f"V{i + 1} {f}" for i, f in enumerate(ids)}
    by_id = {m["flight_id"]: m for m in console.members}
    for x, fid in pads.items():
        p = by_id[fid]["p_W_m"]
        assert abs(p[0] - x) < 1.0 and abs(p[1]) < 1.0  # over its pad
    beacons = console.fleet.beacon_points
    assert sorted(round(float(b[0]) / 30.0) for b in beacons) == [0, 1, 2]
    console.set_follow(ids[1])
    _wait(lambda: console.run_id == ids[1], 5.0)
    _wait(lambda: "(followed)" in console.panel.fleet_list.content
          and f"{ids[1]} (followed)" in console.panel.fleet_list.content, 5.0)  # fmt: skip
    svc.reset()
    _wait(lambda: console.fleet.beacons == 0, 5.0)
