"""A server started without ``--mission`` flies the paper's line (issue 21 (a)).

Before, ``twin serve`` without ``--mission`` had no default mission: ``POST /flights``
with ``{}`` got 422 "field 'mission_id': missing" and the console's Start did nothing.
The expected mission is read here from missions/line.json itself.
"""

from __future__ import annotations

import json
from pathlib import Path

from fastapi.testclient import TestClient

from server.app import create_app
from server.settings import TwinSettings
from tests.waiting import wait_until

REPO = Path(__file__).resolve().parents[2]
LINE = json.loads((REPO / "missions" / "line.json").read_text())


def test_empty_flight_request_flies_the_papers_line_without_a_mission_flag(
    tmp_path: Path,
) -> None:
    s = TwinSettings(data_dir=tmp_path / "data", viewer=False)
    assert s.default_mission_file is None  # what `twin serve` without --mission passes
    with TestClient(create_app(s)) as c:
        assert c.app.state.service.wait_ready(240)  # type: ignore[attr-defined]
        h = c.get("/api/v1/health").json()
        assert h["default_mission_id"] is not None
        m = c.get(f"/api/v1/missions/{h['default_mission_id']}").json()
        assert m["name"] == LINE["name"] and m["kind"] == "line"
        assert m["content"]["length_m"] == LINE["length_m"]
        r = c.post("/api/v1/flights", json={})
        assert r.status_code == 201, r.text
        f = r.json()
        assert f["mission_id"] == h["default_mission_id"] and f["mission_name"] == LINE["name"]
        wait_until(  # it flies
            lambda: (c.get(f"/api/v1/flights/{f['id']}/telemetry").json()["t_s"] or 0.0) > 0.0,
            20.0,
            "the default flight's first telemetry",
        )
        c.post(f"/api/v1/flights/{f['id']}/abort")
    # a restart reuses the stored line instead of storing it again
    with TestClient(create_app(s)) as c:
        names = [x["name"] for x in c.get("/api/v1/missions").json()]
        assert names.count(LINE["name"]) == 1


def test_an_example_mission_is_stored_once_and_other_names_are_refused(tmp_path: Path) -> None:
    from server.service import BadInputError, NotFoundError, TwinService

    svc = TwinService(TwinSettings(data_dir=tmp_path / "data", viewer=False))
    try:
        ex = {e["file"]: e for e in svc.example_missions()}
        circle = json.loads((REPO / "missions" / "circle.json").read_text())
        assert ex["circle.json"]["name"] == circle["name"]
        mid = svc.ensure_example_mission("circle.json")
        assert svc.ensure_example_mission("circle.json") == mid
        assert svc.get_mission(mid)["content"]["radius_m"] == circle["radius_m"]
        thesis = json.loads((REPO / "missions/thesis/climb_4_to_8m.json").read_text())
        assert ex["thesis/climb_4_to_8m.json"]["name"] == thesis["name"]
        # the thesis scenarios are stored too (the delta wing flies them live, issue 21);
        # an airframe that cannot fly them is refused in one line naming the airframe
        tid = svc.ensure_example_mission("thesis/climb_4_to_8m.json")
        assert svc.ensure_example_mission("thesis/climb_4_to_8m.json") == tid
        assert svc.get_mission(tid)["kind"] == "hover_climb"
        try:
            svc.start_flight(mission_id=tid, airframe="white")
        except BadInputError as e:
            assert e.field == "airframe" and "hover_climb" in e.message
            assert "\n" not in e.message
        else:
            raise AssertionError("the annular wing accepted a delta-wing scenario")
        for bad in ("../../pyproject.toml", "/etc/passwd", "line_fast.json"):
            try:
                svc.ensure_example_mission(bad)
            except NotFoundError as e:
                assert e.field == "file"
            else:
                raise AssertionError(f"{bad!r} accepted")
    finally:
        svc.close()
