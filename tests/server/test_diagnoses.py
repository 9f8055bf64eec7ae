"""Diagnosis reports stored by the server (server/service/diagnoses.py, REST
``/api/v1/diagnoses``): a stored recording is diagnosed in a child process, listed, and
its HTML report served; ids cannot escape the data directory; a recording still being
written is refused."""

from __future__ import annotations

import json
from collections.abc import Iterator
from pathlib import Path

import pytest
from fastapi.testclient import TestClient

from server.app import create_app
from server.settings import TwinSettings
from server.storage.layout import DataDir, PathEscapeError
from tests.waiting import wait_until

pytestmark = pytest.mark.slow
SHORT = {**json.loads(Path("missions/line.json").read_text()), "name": "short-diag",
         "length_m": 8.0, "hover_s": 0.5}  # fmt: skip


def test_diagnosis_ids_stay_inside_the_data_directory(tmp_path: Path) -> None:
    d = DataDir(tmp_path).ensure()
    assert d.diagnosis_dir("f-abc_1") == d.diagnoses / "f-abc_1"
    for bad in ("..", "../x", "a/b", "", "x" * 65, ".hidden"):
        with pytest.raises(PathEscapeError):
            d.diagnosis_dir(bad)


@pytest.fixture()
def client(tmp_path: Path) -> Iterator[TestClient]:
    s = TwinSettings(data_dir=tmp_path / "data", default_mission_file=Path("missions/line.json"))
    with TestClient(create_app(s)) as c:
        assert c.app.state.service.wait_ready(240)  # type: ignore[attr-defined]
        yield c


def _until(cond, timeout_s: float):  # type: ignore[no-untyped-def]
    return wait_until(cond, timeout_s, "the diagnosis", poll_s=0.2)


def test_diagnose_a_recording_then_list_and_open_its_report(client: TestClient) -> None:
    api = "/api/v1"
    assert client.get(f"{api}/diagnoses").json() == []
    mid = client.post(f"{api}/missions", json=SHORT).json()["id"]
    f = client.post(f"{api}/flights", json={"mission_id": mid, "speed_factor": 10.0}).json()
    rid = f["recording_id"]
    r = client.post(f"{api}/recordings/{rid}/diagnose")  # still flying: refused
    assert r.status_code == 409 and r.json()["field"] == "recording_id", r.text
    _until(lambda: client.get(f"{api}/flights/{f['id']}").json()["state"] == "landed", 30.0)
    r = client.post(f"{api}/recordings/{rid}/diagnose")
    assert r.status_code == 202 and r.json()["state"] == "running", r.text
    again = client.post(f"{api}/recordings/{rid}/diagnose")  # one at a time
    assert again.status_code == 409
    done = _until(
        lambda: (d := client.get(f"{api}/diagnoses/{rid}").json())["state"] != "running" and d,
        120.0,
    )
    assert done["state"] == "done" and done["report_available"], done
    assert done["recording_id"] == rid and done["summary"]
    assert [d["id"] for d in client.get(f"{api}/diagnoses").json()] == [rid]
    page = client.get(f"{api}/diagnoses/{rid}/report")
    assert page.status_code == 200 and page.headers["content-type"].startswith("text/html")
    assert "<html" in page.text.lower() and "data:image/png;base64," in page.text
    assert client.get(f"{api}/diagnoses/nope").status_code == 404
    assert client.post(f"{api}/recordings/nope/diagnose").status_code == 404
