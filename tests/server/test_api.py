"""REST API through FastAPI's TestClient: missions, flights, telemetry (REST + WebSocket),
recordings, replay, campaigns, sim control, token and limits, OpenAPI."""

from __future__ import annotations

import json
from collections.abc import Iterator
from pathlib import Path

import pytest
from fastapi.testclient import TestClient

from server.app import create_app
from server.settings import SettingsError, TwinSettings, check_security, is_loopback, load_settings
from sim.recording import read_recording
from tests.waiting import wait_until

LINE = json.loads(Path("missions/line.json").read_text())
TOKEN = "s3cret-token-0123456789"


def _settings(tmp_path: Path, **kw: object) -> TwinSettings:
    return TwinSettings(
        data_dir=tmp_path / "data", default_mission_file=Path("missions/line.json"), **kw
    )


@pytest.fixture()
def client(tmp_path: Path) -> Iterator[TestClient]:
    with TestClient(create_app(_settings(tmp_path, max_upload_bytes=4096))) as c:
        assert c.app.state.service.wait_ready(240)  # type: ignore[attr-defined]
        yield c


def _wait(c: TestClient, fid: str, states: set[str], timeout_s: float = 60.0) -> dict:
    return dict(
        wait_until(
            lambda: (st := c.get(f"/api/v1/flights/{fid}").json())["state"] in states and st,
            timeout_s,
            f"flight {fid} in {states}",
        )
    )


def test_health_names_the_default_mission_and_airframe(client: TestClient) -> None:
    h = client.get("/api/v1/health").json()
    assert h["status"] == "ok" and h["ready"] and h["default_airframe"] == "white"
    m = client.get(f"/api/v1/missions/{h['default_mission_id']}").json()
    assert m["name"] == LINE["name"] and m["content"]["length_m"] == 60


def test_the_printed_api_address_lists_where_to_go(client: TestClient) -> None:
    """GIVEN the server ``twin serve`` prints as http://127.0.0.1:8000/api/v1 WHEN a user
    opens that address (with or without the slash) or the bare host THEN the API answers
    with its docs, console and collections (each of which answers 200), and the bare host
    redirects to the console (to the API docs when the console is off)."""
    idx = client.get("/api/v1").json()
    assert idx["docs"] == "/api/v1/docs" and idx["viewer"] == "/viewer"
    assert {"/api/v1/health", "/api/v1/flights", "/api/v1/missions", "/api/v1/sim"} <= set(
        idx["collections"]
    )
    for path in idx["collections"]:
        assert client.get(path).status_code == 200, path
    assert client.get("/api/v1/").json() == idx
    r = client.get("/", follow_redirects=False)
    assert r.status_code == 307 and r.headers["location"] == "/viewer"


def test_without_the_console_the_bare_host_goes_to_the_api_docs(tmp_path: Path) -> None:
    """GIVEN a server started with the console off WHEN the bare host or the API address is
    opened THEN the host redirects to the API docs and the index names no console (the
    index needs no running service: the app's lifespan is not started here)."""
    c = TestClient(create_app(_settings(tmp_path, viewer=False)))
    r = c.get("/", follow_redirects=False)
    assert r.status_code == 307 and r.headers["location"] == "/api/v1/docs"
    assert c.get("/api/v1").json()["viewer"] is None


def test_mission_upload_json_and_yaml_list_get_delete(client: TestClient) -> None:
    r = client.post("/api/v1/missions", json={**LINE, "name": "short", "length_m": 20})
    assert r.status_code == 201, r.text
    mid = r.json()["id"]
    y = "version: 1\nkind: circle\nname: yaml-circle\nlaps: 1\n"
    r2 = client.post("/api/v1/missions", content=y, headers={"content-type": "application/yaml"})
    assert r2.status_code == 201 and r2.json()["kind"] == "circle", r2.text
    names = [m["name"] for m in client.get("/api/v1/missions").json()]
    assert "short" in names and "yaml-circle" in names
    assert client.delete(f"/api/v1/missions/{mid}").status_code == 204
    assert client.get(f"/api/v1/missions/{mid}").status_code == 404
    assert client.delete(f"/api/v1/missions/{mid}").status_code == 404


@pytest.mark.parametrize(
    ("body", "ctype", "field"),
    [
        ({**LINE, "length_m": -5}, None, "length_m"),
        ({**LINE, "lenght_m": 5}, None, "lenght_m"),
        ({**LINE, "start_W_m": [1]}, None, "start_W_m"),
        ({**LINE, "kind": "spiral"}, None, "kind"),
        ({k: v for k, v in LINE.items() if k != "version"}, None, "version"),
        ({"version": 1, "kind": "circle", "laps": 1000}, None, "laps"),  # too long a mission
        ("version: 1\nkind: circle\nradius_m: [1,\n", "application/yaml", "body"),
        ("{not json", "application/json", "body"),
    ],
)
def test_malformed_missions_return_422_naming_the_field(
    client: TestClient, body: object, ctype: str | None, field: str
) -> None:
    before = client.get("/api/v1/missions").json()
    if isinstance(body, str):
        r = client.post("/api/v1/missions", content=body, headers={"content-type": ctype or ""})
    else:
        r = client.post("/api/v1/missions", json=body)
    assert r.status_code == 422, r.text
    assert r.json()["field"] == field
    assert field in r.json()["detail"] or field == "body"
    assert client.get("/api/v1/missions").json() == before  # nothing stored, nothing lost


def test_upload_size_limit_is_413(client: TestClient) -> None:
    big = {**LINE, "name": "x" * 5000}
    r = client.post("/api/v1/missions", json=big)
    assert r.status_code == 413 and r.json()["field"] == "body"


def test_flight_lifecycle_telemetry_and_recording(client: TestClient) -> None:
    r = client.post("/api/v1/flights", json={"seed": 3, "speed_factor": 10.0})
    assert r.status_code == 201, r.text
    fid = r.json()["id"]
    assert r.json()["state"] == "flying" and r.json()["airframe"] == "white"
    snap = wait_until(
        lambda: (t := client.get(f"/api/v1/flights/{fid}/telemetry").json())["t_s"] and t,
        60,
        "the first telemetry row",
    )
    assert (
        snap["flight_id"] == fid and len(snap["rotor_radps"]) == 4 and len(snap["q_WB_wxyz"]) == 4
    )
    assert client.post(f"/api/v1/flights/{fid}/pause").json()["state"] == "paused"
    t_paused = client.get(f"/api/v1/flights/{fid}").json()["t_s"]
    ticks = client.get("/api/v1/sim").json()["ticks"]  # 50 loop ticks later: not one step
    wait_until(lambda: client.get("/api/v1/sim").json()["ticks"] >= ticks + 50, 60, "50 ticks")
    assert client.get(f"/api/v1/flights/{fid}").json()["t_s"] == t_paused
    assert client.post(f"/api/v1/flights/{fid}/resume").json()["state"] == "flying"
    with client.websocket_connect(f"/api/v1/flights/{fid}/telemetry/ws?rate_hz=50") as ws:
        msgs = [ws.receive_json() for _ in range(5)]
    ts = [m["t_s"] for m in msgs]
    assert ts == sorted(ts) and ts[-1] > ts[0]
    listed = {f["id"]: f["state"] for f in client.get("/api/v1/flights").json()}
    assert listed[fid] == "flying"
    assert client.post(f"/api/v1/flights/{fid}/abort").json()["state"] == "aborted"
    assert client.post(f"/api/v1/flights/{fid}/abort").status_code == 409
    meta = client.get(f"/api/v1/recordings/{fid}").json()
    assert meta["complete"] and meta["metadata"]["seed"] == 3 and meta["columns"][0] == "t_s"
    native = client.get(f"/api/v1/recordings/{fid}/native")
    assert native.status_code == 200 and native.text.startswith("# twin-recording ")
    plain = client.get(f"/api/v1/recordings/{fid}/csv")
    assert plain.text.splitlines()[0].startswith("t_s,p_W_m_x")
    assert len(plain.text.splitlines()) == len(native.text.splitlines()) - 1


def test_replay_streams_a_recording_through_the_flight_telemetry(client: TestClient) -> None:
    fid = client.post("/api/v1/flights", json={"speed_factor": 10.0}).json()["id"]
    wait_until(
        lambda: (client.get(f"/api/v1/flights/{fid}").json()["t_s"] or 0.0) >= 2.0, 60, "2 s"
    )
    client.post(f"/api/v1/flights/{fid}/abort")
    r = client.post("/api/v1/replays", json={"recording_id": fid, "speed_factor": None})
    assert r.status_code == 201, r.text
    rid = r.json()["id"]
    assert r.json()["kind"] == "replay" and r.json()["replay_of"] == fid
    end = _wait(client, rid, {"replayed"}, 10)
    rec = read_recording(Path(client.app.state.service.data.recording_path(fid)))  # type: ignore[attr-defined]
    assert end["t_s"] == pytest.approx(rec.t_s[-1])
    snap = client.get(f"/api/v1/flights/{rid}/telemetry").json()
    assert snap["p_W_m"][2] == pytest.approx(rec.column("p_W_m_z")[-1])


def test_recording_downloads_cannot_escape_and_delete_works(client: TestClient) -> None:
    for bad in ("..%2F..%2Fetc%2Fpasswd", "%2e%2e", "..", "a.b"):
        r = client.get(f"/api/v1/recordings/{bad}/native")
        assert r.status_code in (404, 422), (bad, r.status_code)
    fid = client.post("/api/v1/flights", json={"speed_factor": 10.0}).json()["id"]
    assert client.delete(f"/api/v1/recordings/{fid}").status_code == 409  # still flying
    client.post(f"/api/v1/flights/{fid}/abort")
    assert client.delete(f"/api/v1/recordings/{fid}").status_code == 204
    assert client.get(f"/api/v1/recordings/{fid}").status_code == 404


@pytest.mark.parametrize(
    ("body", "field"),
    [
        ({"airframe": "green"}, "airframe"),
        ({"estimator": "magic"}, "estimator"),
        ({"wind_scenario": "tornado"}, "wind_scenario"),
        ({"allocation": "best"}, "allocation"),
        ({"speed_factor": 50}, "speed_factor"),
        ({"seed": -1}, "seed"),
        ({"mission_id": "m-nope"}, "mission_id"),
        ({"unknown": 1}, "unknown"),
    ],
)
def test_bad_flight_requests_name_the_field(client: TestClient, body: dict, field: str) -> None:
    r = client.post("/api/v1/flights", json=body)
    assert r.status_code in (404, 422), r.text
    assert r.json()["field"] == field


def test_concurrent_flight_limit(tmp_path: Path) -> None:
    with TestClient(create_app(_settings(tmp_path, max_concurrent_flights=1))) as c:
        assert c.post("/api/v1/flights", json={}).status_code == 201
        r = c.post("/api/v1/flights", json={})
        assert r.status_code == 429 and "max_concurrent_flights" in r.json()["detail"]
        assert c.post("/api/v1/sim/reset").json()["active_runs"] == []


def test_sim_control_pause_resume_speed(client: TestClient) -> None:
    fid = client.post("/api/v1/flights", json={}).json()["id"]
    assert client.post("/api/v1/sim/pause").json()["paused_runs"] == [fid]
    assert client.post("/api/v1/sim/resume").json()["paused_runs"] == []
    assert client.post("/api/v1/sim/speed", json={"speed_factor": 2.0}).status_code == 200
    assert client.get(f"/api/v1/flights/{fid}").json()["speed_factor"] == 2.0
    assert client.post("/api/v1/sim/speed", json={"speed_factor": 0.01}).status_code == 422
    s = client.get("/api/v1/sim").json()
    # the loop runs on the wall clock here, so skipped steps are not asserted: "skips
    # nothing" is an exact check on a manual clock (tests/server/test_realtime.py)
    assert s["loop_running"] and isinstance(s["skipped_steps"], int)
    # the server froze what start-up built (server/realtime/heap.py): the permanent
    # generation holds at least the imported modules' objects, and pauses are reported
    assert s["gc_frozen_objects"] > 10_000
    assert len(s["gc_collections"]) == 3 and len(s["gc_max_pause_ms"]) == 3


def test_token_required_for_mutations_when_configured(tmp_path: Path) -> None:
    with TestClient(create_app(_settings(tmp_path, api_token=TOKEN))) as c:
        assert c.get("/api/v1/missions").status_code == 200  # reads stay open
        r = c.post("/api/v1/missions", json=LINE)
        assert r.status_code == 401 and r.json()["field"] == "Authorization"
        bad = {"authorization": "Bearer wrong-token-0123456789"}
        assert c.post("/api/v1/missions", json=LINE, headers=bad).status_code == 401
        ok = c.post("/api/v1/missions", json=LINE, headers={"authorization": f"Bearer {TOKEN}"})
        assert ok.status_code == 201
        mid = ok.json()["id"]
        assert c.delete(f"/api/v1/missions/{mid}").status_code == 401
        assert (
            c.delete(f"/api/v1/missions/{mid}", headers={"x-api-token": TOKEN}).status_code == 204
        )


@pytest.mark.parametrize(
    ("host", "loopback"),
    [("127.0.0.1", True), ("127.0.0.2", True), ("localhost", True), ("::1", True),
     ("0.0.0.0", False), ("::", False), ("10.1.2.3", False), ("example.org", False)],
)  # fmt: skip
def test_non_loopback_bind_requires_a_token(host: str, loopback: bool) -> None:
    assert is_loopback(host) is loopback
    if loopback:
        check_security(TwinSettings(host=host))
    else:
        with pytest.raises(SettingsError, match="api_token"):
            check_security(TwinSettings(host=host))
        check_security(TwinSettings(host=host, api_token=TOKEN))


def test_settings_from_environment_and_file(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    f = tmp_path / "twin.toml"
    f.write_text('port = 9123\nmax_concurrent_flights = 2\ndata_dir = "/tmp/from-file"\n')
    monkeypatch.setenv("TWIN_SETTINGS_FILE", str(f))
    monkeypatch.setenv("TWIN_DATA_DIR", str(tmp_path / "env-data"))
    s = load_settings(port=None)
    assert s.port == 9123 and s.max_concurrent_flights == 2  # from the file
    assert s.data_dir == tmp_path / "env-data"  # environment beats the file
    assert load_settings(port=9000).port == 9000  # flags beat both
    monkeypatch.setenv("TWIN_HOST", "0.0.0.0")
    with pytest.raises(SettingsError):
        load_settings()


def test_cors_is_closed_by_default(client: TestClient) -> None:
    r = client.get("/api/v1/health", headers={"origin": "http://evil.example"})
    assert "access-control-allow-origin" not in r.headers


def test_campaign_submit_progress_results(client: TestClient) -> None:
    short = client.post(
        "/api/v1/missions", json={**LINE, "name": "c", "length_m": 10, "hover_s": 0.5}
    ).json()
    r = client.post("/api/v1/campaigns", json={"mission_id": short["id"], "n_runs": 2, "seed0": 5})
    assert r.status_code == 201, r.text
    cid = r.json()["id"]
    wait_until(
        lambda: client.get(f"/api/v1/campaigns/{cid}").json()["state"] == "done", 240, "done"
    )
    res = client.get(f"/api/v1/campaigns/{cid}/results").json()
    assert [run["seed"] for run in res["runs"]] == [5, 6]
    assert res["summary"]["n_runs"] == 2 and res["summary"]["n_crashed"] == 0
    assert 0 < res["summary"]["rms_position_error_mean_m"] < 0.5
    assert client.post("/api/v1/campaigns", json={"n_runs": 0}).status_code == 422


def test_openapi_documents_every_route(client: TestClient) -> None:
    doc = client.get("/api/v1/openapi.json").json()
    paths = set(doc["paths"])
    for p in (
        "/api/v1/health",
        "/api/v1/missions",
        "/api/v1/flights/{flight_id}/land",
        "/api/v1/flights/{flight_id}/telemetry",
        "/api/v1/recordings/{recording_id}/csv",
        "/api/v1/replays",
        "/api/v1/campaigns/{campaign_id}/results",
        "/api/v1/sim/speed",
    ):
        assert p in paths, p
    body = doc["paths"]["/api/v1/missions"]["post"]["requestBody"]["content"]
    assert "application/yaml" in body and "LineMission" in doc["components"]["schemas"]
