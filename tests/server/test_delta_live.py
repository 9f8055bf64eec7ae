"""The delta wing flies live (issue 21): REST on a server with no options, the thesis
scenarios, pause/resume/speed/abort, recordings in the standard format with elevons.

Live flights run on a :class:`~server.realtime.clock.ManualClock`: either the loop thread
free-running on it (it sleeps by advancing it: every step is taken, none skipped, as fast
as the machine goes) or ticked by the test, so no expectation depends on wall time.
Expected values come from the mission files (altitude, top speed, length) and the
airframe's parameters, not from the code under test.
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from fastapi.testclient import TestClient

from server.app import create_app
from server.realtime.clock import ManualClock
from server.service import BadInputError, ConflictError, TwinService
from server.settings import TwinSettings
from sim.delta.params import DeltaParams
from sim.recording import read_recording
from tests.waiting import wait_until

REPO = Path(__file__).resolve().parents[2]
LINE = json.loads((REPO / "missions" / "line.json").read_text())
CLIMB = json.loads((REPO / "missions" / "thesis" / "climb_4_to_8m.json").read_text())
REST_H = DeltaParams().rest_height_m


@pytest.fixture(scope="module")
def fast_client(tmp_path_factory: pytest.TempPathFactory) -> Iterator[TestClient]:
    """A server with no options (no --mission) whose loop runs on a free-running manual
    clock."""
    s = TwinSettings(data_dir=tmp_path_factory.mktemp("delta") / "data", viewer=False)
    assert s.default_mission_file is None
    svc = TwinService(s, clock=ManualClock())
    with TestClient(create_app(s, service=svc)) as c:
        assert svc.wait_ready(600)
        yield c


def _ended(c: TestClient, fid: str, timeout_s: float = 600.0) -> dict:
    return dict(
        wait_until(
            lambda: (
                (st := c.get(f"/api/v1/flights/{fid}").json())["state"]
                in ("landed", "crashed", "aborted")
                and st
            ),
            timeout_s,
            f"flight {fid} ended",
        )
    )


def test_rest_delta_flies_the_default_line_wingborne_and_lands(fast_client: TestClient) -> None:
    c = fast_client
    r = c.post("/api/v1/flights", json={"airframe": "delta"})  # plans (tens of seconds)
    assert r.status_code == 201, r.text
    f = r.json()
    assert f["airframe"] == "delta" and f["mission_name"] == LINE["name"]
    end = _ended(c, f["id"])
    assert end["state"] == "landed" and not end["crashed"], end
    wait_until(
        lambda: any(x["id"] == f["id"] and x["complete"]
                    for x in c.get("/api/v1/recordings").json()),
        30, "recording complete",
    )  # fmt: skip
    meta = c.get(f"/api/v1/recordings/{f['id']}").json()
    assert meta["metadata"]["airframe"] == "delta" and meta["metadata"]["n_rotors"] == 2
    assert {"elevon_rad_0", "elevon_rad_1", "rotor_radps_0", "rotor_radps_1"} <= set(
        meta["columns"]
    )
    rec = read_recording(Path(c.app.state.service.data.recording_path(f["id"])))  # type: ignore[attr-defined]
    z, x = rec.column("p_W_m_z"), rec.column("p_W_m_x")
    # took off to the mission altitude, flew the line's length, landed on its tail
    assert z.max() > LINE["altitude_m"] - 1.0
    assert (
        np.ptp(x) > 0.9 * LINE["length_m"] or np.ptp(rec.column("p_W_m_y")) > 0.9 * LINE["length_m"]
    )
    assert abs(z[-1] - REST_H) < 0.1
    # wing-borne at the line's top speed (the delta flies lines of 10 m/s and more on the
    # cruise branch); the elevons moved
    va = rec.column("airspeed_mps")
    assert va.max() > 0.9 * LINE["top_speed_mps"]
    e = rec.column("elevon_rad_0")
    assert np.ptp(e) > np.radians(1.0)


def test_rest_delta_flies_a_thesis_scenario_and_white_refuses_it(fast_client: TestClient) -> None:
    c = fast_client
    svc: TwinService = c.app.state.service  # type: ignore[attr-defined]
    mid = svc.ensure_example_mission("thesis/climb_4_to_8m.json")
    r = c.post("/api/v1/flights", json={"airframe": "white", "mission_id": mid})
    assert r.status_code == 422 and r.json()["field"] == "airframe", r.text
    r = c.post("/api/v1/flights", json={"airframe": "delta", "mission_id": mid})
    assert r.status_code == 201, r.text
    end = _ended(c, r.json()["id"])
    assert end["state"] == "landed" and not end["crashed"], end  # "landed": flown to its end
    assert end["t_s"] == pytest.approx(CLIMB.get("duration_s", 60.0), abs=0.01)
    rec = read_recording(svc.data.recording_path(r.json()["id"]))
    z = rec.column("p_W_m_z")
    assert z[0] == pytest.approx(CLIMB["altitude_start_m"], abs=0.05)
    assert z[-1] == pytest.approx(CLIMB["altitude_end_m"], abs=0.1)


@pytest.fixture()
def ticked(tmp_path: Path) -> Iterator[tuple[TwinService, ManualClock]]:
    clock = ManualClock()
    svc = TwinService(TwinSettings(data_dir=tmp_path / "data", viewer=False), clock=clock)
    svc.start(loop_thread=False)
    assert svc.wait_ready(600)
    yield svc, clock
    svc.close()


def _run(svc: TwinService, clock: ManualClock, seconds: float, tick_s: float = 0.01) -> None:
    for _ in range(round(seconds / tick_s)):
        clock.advance(tick_s)
        for run in svc.loop.tick():
            assert svc.loop.on_finished is not None
            svc.loop.on_finished(run)


def test_pause_resume_speed_refused_land_and_abort(ticked) -> None:
    svc, clock = ticked
    mid = svc.ensure_example_mission("thesis/climb_4_to_8m.json")
    fid = svc.start_flight(airframe="delta", mission_id=mid)["id"]
    _run(svc, clock, 1.0)
    t1 = svc.telemetry(fid)["t_s"]
    assert 1.0 - 0.011 <= t1 <= 1.0 + 0.001  # 1x: sim time = clock time, to a 10 ms row
    assert svc.telemetry(fid)["regime"] == "hover"
    assert svc.pause_flight(fid)["state"] == "paused"
    _run(svc, clock, 0.5)
    assert svc.telemetry(fid)["t_s"] == t1  # paused: the clock moved, the flight did not
    svc.resume_flight(fid)
    svc.set_flight_speed(fid, 2.0)
    _run(svc, clock, 1.0)
    assert svc.telemetry(fid)["t_s"] == pytest.approx(t1 + 2.0, abs=0.02)  # 2x for 1 s
    with pytest.raises(ConflictError) as e:
        svc.land_now(fid)  # a delta plan carries its own landing: no re-planning
    assert "delta" in str(e.value)
    st = svc.abort_flight(fid)
    assert st["state"] == "aborted"
    rec = read_recording(svc.data.recording_path(fid))
    assert rec.t_s[-1] == pytest.approx(t1 + 2.0, abs=0.02)
    assert "elevon_rad_1" in rec.columns


def test_white_mission_kinds_the_delta_cannot_fly_are_refused(ticked) -> None:
    svc, _clock = ticked
    mid = svc.ensure_example_mission("circle.json")
    with pytest.raises(BadInputError) as e:
        svc.start_flight(airframe="delta", mission_id=mid)
    assert e.value.field == "airframe" and "circle" in str(e.value)
