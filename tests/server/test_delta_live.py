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
from server.service import BadInputError, TwinService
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


def test_rest_planning_state_then_land_now_lands(fast_client: TestClient) -> None:
    # GIVEN a delta mission not planned yet in this server; WHEN POSTed; THEN 201 at once
    # in state "planning" (GET says so too), then it flies; WHEN land now in hover (the
    # roll scenario hovers at 4 m throughout); THEN 200 "landing", and it ends "landed" on
    # its tail long before the 60 s scenario's end
    c = fast_client
    svc: TwinService = c.app.state.service  # type: ignore[attr-defined]
    mid = svc.ensure_example_mission("thesis/hover_roll_45deg.json")
    r = c.post("/api/v1/flights", json={"airframe": "delta", "mission_id": mid})
    assert r.status_code == 201, r.text
    fid = r.json()["id"]
    assert r.json()["state"] == "planning"
    st = c.get(f"/api/v1/flights/{fid}").json()
    assert st["state"] in ("planning", "flying"), st
    if st["state"] == "planning":
        assert c.post(f"/api/v1/flights/{fid}/land").status_code == 409  # nothing to land yet
    wait_until(
        lambda: (c.get(f"/api/v1/flights/{fid}").json().get("t_s") or 0.0) > 2.0,
        600, "flying",
    )  # fmt: skip
    r = c.post(f"/api/v1/flights/{fid}/land")
    assert r.status_code == 200, r.text
    assert r.json()["state"] in ("landing", "landed")  # landed: the 10x loop was quicker
    end = _ended(c, fid)
    assert end["state"] == "landed" and not end["crashed"], end
    assert end["t_s"] < 40.0
    rec = read_recording(svc.data.recording_path(fid))
    assert rec.column("p_W_m_z")[-1] == pytest.approx(REST_H, abs=0.05)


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
    st = svc.abort_flight(fid)
    assert st["state"] == "aborted"
    rec = read_recording(svc.data.recording_path(fid))
    assert rec.t_s[-1] == pytest.approx(t1 + 2.0, abs=0.02)
    assert "elevon_rad_1" in rec.columns


def test_land_now_in_hover_lands_below_the_stop_point(ticked) -> None:
    # GIVEN the thesis climb (hover, 4 -> 8 m over [10, 40] s) flown 12 s at 5x; WHEN land
    # now; THEN it is "landing", and it ends "landed" on its tail below where it stopped,
    # long before the 60 s scenario's end
    svc, clock = ticked
    mid = svc.ensure_example_mission("thesis/climb_4_to_8m.json")
    fid = svc.start_flight(airframe="delta", mission_id=mid, speed_factor=5.0)["id"]
    _run(svc, clock, 12.0 / 5.0)
    x0, y0 = svc.telemetry(fid)["p_W_m"][0:2]
    st = svc.land_now(fid)
    assert st["state"] == "landing"
    _run(svc, clock, 40.0 / 5.0)
    st = svc.flight_status(fid)
    assert st["state"] == "landed" and not st["crashed"], st
    assert st["t_s"] < 0.9 * CLIMB["duration_s"]
    rec = read_recording(svc.data.recording_path(fid))
    x, y, z = (rec.column(f"p_W_m_{a}") for a in "xyz")
    assert z[-1] == pytest.approx(REST_H, abs=0.05)
    assert np.hypot(x[-1] - x0, y[-1] - y0) < 0.5


def test_white_mission_kinds_the_delta_cannot_fly_are_refused(ticked) -> None:
    svc, _clock = ticked
    mid = svc.ensure_example_mission("circle.json")
    with pytest.raises(BadInputError) as e:
        svc.start_flight(airframe="delta", mission_id=mid)
    assert e.value.field == "airframe" and "circle" in str(e.value)


def test_land_while_wingborne_lands_after_the_back_transition(ticked) -> None:
    # GIVEN the default line flown at 10x until the telemetry says wing-borne (the first
    # leg, east); WHEN land now; THEN accepted: state "landing" with the notice "landing
    # after the back-transition, at t = X s", X later than now; the flight flies its own
    # flare to the far-end hover and lands there on its tail, not crashed, and well before
    # the line would have ended (it would fly back first)
    svc, clock = ticked
    fid = svc.start_flight(airframe="delta", speed_factor=10.0)["id"]
    for _ in range(3000):
        _run(svc, clock, 0.01)
        if svc.telemetry(fid)["regime"] == "wing-borne":
            break
    assert svc.telemetry(fid)["regime"] == "wing-borne"
    t_now = svc.telemetry(fid)["t_s"]
    full_s = svc.flight_status(fid)["duration_s"]
    st = svc.land_now(fid)
    assert st["state"] == "landing"
    note = st["notice"]
    assert note.startswith("landing after the back-transition, at t = ") and note.endswith(" s")
    t_splice = float(note.rsplit("t = ", 1)[1].split(" s")[0])
    assert t_splice > t_now
    assert svc.flight_status(fid)["notice"] == note  # the REST state carries it
    assert svc.land_now(fid)["state"] == "landing"  # a second request: already landing
    _run(svc, clock, 60.0 / 10.0)
    st = svc.flight_status(fid)
    assert st["state"] == "landed" and not st["crashed"], st
    assert st["t_s"] < full_s - 10.0
    rec = read_recording(svc.data.recording_path(fid))
    x, y, z = (rec.column(f"p_W_m_{a}") for a in "xyz")
    assert z[-1] == pytest.approx(REST_H, abs=0.05)
    far_x = LINE["start_W_m"][0] + LINE["length_m"]  # heading 0 deg: east
    assert np.hypot(x[-1] - far_x, y[-1] - LINE["start_W_m"][1]) < 1.0
    # it flew the flare: at the splice it hovered at rest at the far end
    i = int(np.searchsorted(rec.t_s, t_splice))
    assert np.hypot(x[i] - far_x, y[i]) < 1.0 and z[i] > LINE["altitude_m"] - 1.0
