"""End-to-end: the browser console in a real headless Chromium against a real twin serve.

Each test asserts behaviour seen from outside: what the page requests (only loopback),
what it receives (websocket frames counted), what it shows (screenshots compared with a
blank page and with each other, text in the status panel), and what the server then
reports over REST. Viser renders with SwiftShader at a few frames per second here, so the
tests check data and events, not frame rate; waits use ``page.wait_for_timeout`` (never
``time.sleep``, which would stall playwright's websocket events) and are bounded.
"""

from __future__ import annotations

import io
import json
import time
from pathlib import Path
from typing import Any
from urllib.parse import urlparse

import httpx
import numpy as np
import pytest
from PIL import Image

from tests.waiting import wait_pumped
from tests.web.conftest import REPO, VIEWPORT, Twin

pytestmark = pytest.mark.slow
LOCAL_HOSTS = {"127.0.0.1", "localhost", "[::1]", "::1"}
SHOT_TIMEOUT_MS = 180_000


class Console:
    """One browser tab on ``/viewer`` with its request log and websocket frame counter."""

    def __init__(self, browser: Any, twin: Twin) -> None:
        self.page = browser.new_page(viewport=VIEWPORT)
        # clicks and screenshots wait for SwiftShader's CPU rendering: bounded, generous
        self.page.set_default_timeout(SHOT_TIMEOUT_MS)
        self.requests: list[str] = []
        self.frames = 0
        self.page.on("request", lambda r: self.requests.append(r.url))
        self.page.on("websocket", self._on_ws)
        self.page.goto(f"{twin.base}/viewer", timeout=30_000)
        self.page.get_by_role("button", name="Start").wait_for(timeout=45_000)
        self.wait_text("Tail-sitter twin")
        self.dismiss_notifications()

    def _on_ws(self, ws: Any) -> None:
        def count(_: Any) -> None:
            self.frames += 1

        ws.on("framereceived", count)

    def dismiss_notifications(self) -> None:
        """Close viser's "software WebGL" toast (it would cover part of the scene)."""
        self.page.evaluate(
            "() => document.querySelectorAll('.mantine-Notification-closeButton')"
            ".forEach(b => b.click())"
        )

    def wait_text(self, text: str, timeout_s: float = 20.0) -> None:
        self.page.get_by_text(text, exact=False).first.wait_for(timeout=timeout_s * 1e3)

    def shot(self, path: Path | None = None) -> np.ndarray:
        self.dismiss_notifications()
        # SwiftShader renders the frame on the CPU: on a loaded 2-core machine a screenshot
        # can take far longer than playwright's default 30 s (a bounded wait, not a rate)
        png = self.page.screenshot(path=str(path) if path else None, timeout=SHOT_TIMEOUT_MS)
        return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=float)

    def pump(self, ms: int) -> None:
        self.page.wait_for_timeout(ms)

    def close(self) -> None:
        self.page.close()


def _blank(browser: Any) -> np.ndarray:
    p = browser.new_page(viewport=VIEWPORT)
    p.set_content("<html><body style='margin:0;background:#fff'></body></html>")
    img = np.asarray(Image.open(io.BytesIO(p.screenshot())).convert("RGB"), dtype=float)
    p.close()
    return img


def _diff(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.mean(np.abs(a - b)))


def _choose(console: Console, label: str, text: str, timeout_s: float = 15.0) -> None:
    """Pick the option containing ``text`` in viser's dropdown ``label`` (a Mantine Select;
    the console refreshes its lists every 2 s, so retry until the option is there)."""
    page = console.page
    box = page.get_by_label(label, exact=True)

    def pick() -> bool:
        box.click()
        console.pump(300)
        opt = page.get_by_role("option").filter(has_text=text)
        if opt.count() == 0:
            page.keyboard.press("Escape")
            return False
        opt.first.click()
        return True

    wait_pumped(pick, console.pump, timeout_s)
    console.pump(500)


def _abort_all(twin: Twin) -> None:
    twin.post("/sim/reset")


@pytest.fixture(scope="module")
def console(browser: Any, twin: Twin) -> Any:
    c = Console(browser, twin)
    yield c
    c.close()


def test_page_loads_with_webgl_and_only_local_requests(console: Console, browser: Any) -> None:
    gl = console.page.evaluate(
        "() => { const c = document.createElement('canvas');"
        " return !!(c.getContext('webgl2') || c.getContext('webgl')); }"
    )
    assert gl is True
    assert console.page.locator("canvas").count() >= 1
    assert console.frames > 0  # the scene arrived over viser's websocket
    urls = [urlparse(u) for u in console.requests]
    assert {u.scheme for u in urls} <= {"http", "ws", "data", "blob"}, console.requests
    hosts = {u.hostname for u in urls if u.scheme in ("http", "ws")}
    assert hosts and hosts <= LOCAL_HOSTS, hosts
    scene = console.shot()
    assert _diff(scene, _blank(browser)) > 10.0  # the scene renders, not a blank page


def test_start_in_the_gui_starts_a_flight_that_rest_reports(console: Console, twin: Twin) -> None:
    _abort_all(twin)
    before = {f["id"] for f in twin.get("/flights")}
    console.page.get_by_role("button", name="Start").click()

    def new_flying() -> list[dict[str, Any]]:
        return [f for f in twin.get("/flights")
                if f["id"] not in before and f["state"] in ("flying", "landing")]  # fmt: skip

    flights = wait_pumped(new_flying, console.pump, 20.0)
    assert flights[0]["kind"] == "flight" and flights[0]["mission_name"]
    console.wait_text(flights[0]["id"])  # and the browser shows it as the displayed flight
    _abort_all(twin)


def test_rest_flight_appears_in_every_browser_and_the_vehicle_moves(
    console: Console, browser: Any, twin: Twin, artifacts: Path
) -> None:
    _abort_all(twin)
    second = Console(browser, twin)
    try:
        f = twin.post("/flights", {"speed_factor": 1.0})
        console.wait_text(f["id"])
        second.wait_text(f["id"])  # several browsers share one state
    finally:
        second.close()

    def cruising() -> bool:
        v = twin.get(f"/flights/{f['id']}/telemetry")["v_W_mps"]
        return v is not None and float(np.hypot(v[0], v[1])) > 3.0

    wait_pumped(cruising, console.pump, 40.0)
    p0 = twin.get(f"/flights/{f['id']}/telemetry")["p_W_m"]
    a = console.shot()
    console.pump(1000)
    p1 = twin.get(f"/flights/{f['id']}/telemetry")["p_W_m"]
    b = console.shot(artifacts / "console-line.png")
    assert np.linalg.norm(np.subtract(p1, p0)) > 1.0
    scene = (slice(0, VIEWPORT["height"]), slice(0, 680))  # left of the GUI panel
    assert _diff(a[scene], b[scene]) > 0.05  # the drawn vehicle (and trail) moved
    # pose stream: websocket messages keep reaching the browser mid-flight. Their rate is
    # measured and kept as an artefact (printed with -s), never asserted: it depends on
    # the machine's load; rates are exact checks on a manual clock elsewhere.
    n0, t0 = console.frames, time.monotonic()
    console.pump(3000)
    rate = (console.frames - n0) / (time.monotonic() - t0)
    (artifacts / "pose-rate.json").write_text(json.dumps({"messages_per_s": rate}))
    print(f"pose messages reaching the browser: {rate:.1f} per s (measured, not asserted)")
    assert twin.get(f"/flights/{f['id']}")["state"] in ("flying", "landing")
    assert console.frames > n0
    _abort_all(twin)


def _assert_apart(named: list[tuple[str, dict[str, float] | None]], in_view: bool) -> None:
    """Every box inside the viewport's width (and height if ``in_view``), no two overlap."""
    for n, bx in named:
        assert bx is not None, n
        assert bx["x"] >= 0 and bx["x"] + bx["width"] <= VIEWPORT["width"] + 0.5, n
        if in_view:
            assert bx["y"] >= 0 and bx["y"] + bx["height"] <= VIEWPORT["height"] + 0.5, n
    for i in range(len(named)):
        for j in range(i + 1, len(named)):
            a, b = named[i][1], named[j][1]
            assert a is not None and b is not None
            overlap_x = min(a["x"] + a["width"], b["x"] + b["width"]) - max(a["x"], b["x"])
            overlap_y = min(a["y"] + a["height"], b["y"] + b["height"]) - max(a["y"], b["y"])
            assert overlap_x <= 0 or overlap_y <= 0, (named[i][0], named[j][0])


def test_layout_at_1024x640_nothing_overlaps(console: Console) -> None:
    page = console.page
    canvas = page.locator("canvas").first.bounding_box()
    fly = ["Start", "Pause", "Resume", "Land now", "Abort", "Upload mission"]
    boxes = [(n, page.get_by_role("button", name=n, exact=True).bounding_box()) for n in fly]
    _assert_apart(boxes, in_view=True)  # the flight controls fit without scrolling
    assert canvas is not None
    panel_left = min(b["x"] for _, b in boxes if b is not None)
    assert canvas["x"] + canvas["width"] <= panel_left + 0.5  # the panel is docked beside
    tabs = {
        "View": (["Camera", "Trail colour"], []),
        "Records": (["Recording", "Campaign"],
                    ["Play recording", "Export HTML", "Diagnose recording"]),
    }  # fmt: skip
    for tab, (inputs, buttons) in tabs.items():
        page.get_by_role("tab", name=tab).click()
        console.pump(300)
        named = [(n, page.get_by_label(n, exact=True).bounding_box()) for n in inputs]
        named += [(n, page.get_by_role("button", name=n, exact=True).bounding_box())
                  for n in buttons]  # fmt: skip
        _assert_apart(named, in_view=False)
    page.get_by_role("tab", name="Plots").click()
    console.pump(300)
    page.get_by_role("tab", name="Fly").click()
    console.pump(300)


def test_circle_mission_screenshot(console: Console, twin: Twin, artifacts: Path) -> None:
    _abort_all(twin)
    m = json.loads((REPO / "missions/circle.json").read_text())
    mid = twin.post("/missions", m)["id"]
    f = twin.post("/flights", {"mission_id": mid, "speed_factor": 5.0})
    console.wait_text(f["id"])
    console.pump(4000)
    img = console.shot(artifacts / "console-circle.png")
    assert img.std() > 5.0
    _abort_all(twin)


def _magenta(img: np.ndarray) -> int:
    """Pixels of the footprint's colour (web.turbines.FOOTPRINT_COLOR, magenta: nothing
    else in the scene has it) in the scene part of a screenshot."""
    a = img[:, :680]
    return int(np.sum((a[..., 0] > 170) & (a[..., 2] > 170) & (a[..., 1] < 110)))


def test_turbine_inspection_screenshot_with_the_camera_footprint(
    console: Console, twin: Twin, artifacts: Path
) -> None:
    from missions.schema import parse_mission
    from missions.turbine_plan import plan_mission
    from sim.flight import get_airframe
    from web.turbines import IMAGING_KINDS

    _abort_all(twin)
    m = json.loads((REPO / "missions/turbine_inspection.json").read_text())
    plan = plan_mission(parse_mission(m), get_airframe("white").envelope)  # type: ignore[arg-type]
    mid = httpx.post(f"{twin.api}/missions", json=m, timeout=60.0).json()["id"]
    f = twin.post("/flights", {"mission_id": mid, "speed_factor": 10.0})
    console.wait_text(f["id"])

    def imaging() -> bool:
        t = twin.get(f"/flights/{f['id']}/telemetry")["t_s"] or 0.0
        return str(plan.kinds(np.array([t]))[0]) in IMAGING_KINDS and t > 80.0

    wait_pumped(imaging, console.pump, 60.0)  # the tower scan starts at ~71 s (7 s at 10x)
    console.pump(1500)  # chase camera, zoomed out 8x while a farm is drawn
    during = console.shot(artifacts / "console-turbine.png")
    assert during.std() > 5.0
    n_during = _magenta(during)
    twin.post(f"/flights/{f['id']}/land")  # landing: not inspecting, the footprint goes
    console.pump(1500)
    n_after = _magenta(console.shot())
    (artifacts / "footprint-pixels.json").write_text(
        json.dumps({"inspecting": n_during, "landing": n_after})
    )
    assert n_during >= 30 and n_after <= n_during // 10, (n_during, n_after)
    _abort_all(twin)


def test_recorded_flight_plays_back_and_exports_html_that_plays(
    console: Console, browser: Any, twin: Twin, artifacts: Path
) -> None:
    _abort_all(twin)
    short = json.loads((REPO / "missions/line.json").read_text())
    short.update(name="short-export", length_m=8.0, hover_s=0.5)
    mid = twin.post("/missions", short)["id"]
    f = twin.post("/flights", {"mission_id": mid, "speed_factor": 10.0})
    wait_pumped(lambda: twin.get(f"/flights/{f['id']}")["state"] == "landed", console.pump, 40.0)
    rid = f["recording_id"]
    page = console.page
    page.get_by_role("tab", name="Records").click()
    _choose(console, "Recording", rid)
    page.get_by_role("button", name="Play recording").click()
    replay = wait_pumped(
        lambda: [x for x in twin.get("/flights") if x["replay_of"] == rid], console.pump, 15.0
    )[0]
    console.wait_text(replay["id"])
    page.get_by_role("button", name="Export HTML").click()
    html = twin.data_dir / "exports" / f"{rid}.html"
    wait_pumped(html.is_file, console.pump, 60.0)
    console.wait_text("Exported", 30.0)
    # the exported file opens from disk, with no server and no network, and plays
    player = browser.new_page(viewport=VIEWPORT)
    urls: list[str] = []
    player.on("request", lambda r: urls.append(r.url))
    player.goto(html.as_uri())
    blank = _blank(browser)
    # SwiftShader renders a few frames per second, slower on a loaded machine: wait (bounded)
    # until the player has drawn the scene, then check that the playback advances (45 s was
    # not always enough with both cores busy: 2026-12-25, a fresh-clone run beside a plan;
    # nor was 90 s in a fresh-clone run of the whole suite that afternoon, where the scene
    # was still under the player's veil with the playback at 14 s; alone it passes in 51 s)
    deadline = time.monotonic() + 180.0
    while True:
        player.wait_for_timeout(1000)
        a = np.asarray(Image.open(io.BytesIO(player.screenshot())).convert("RGB"), dtype=float)
        if _diff(a, blank) > 10.0 or time.monotonic() > deadline:
            break
    player.wait_for_timeout(2500)
    b_png = player.screenshot(path=str(artifacts / "export-player.png"))
    b = np.asarray(Image.open(io.BytesIO(b_png)).convert("RGB"), dtype=float)
    player.close()
    assert all(u.startswith(("file:", "data:", "blob:")) for u in urls), urls
    assert _diff(b, blank) > 10.0
    assert _diff(a, b) > 0.05  # the playback advanced between the two screenshots
    page.get_by_role("tab", name="Fly").click()
    _abort_all(twin)


def test_each_browser_has_its_own_camera(
    console: Console, browser: Any, twin: Twin, artifacts: Path
) -> None:
    _abort_all(twin)
    f = twin.post("/flights", {"speed_factor": 1.0})
    second = Console(browser, twin)
    try:
        console.wait_text(f["id"])
        second.wait_text(f["id"])
        console.page.get_by_role("tab", name="View").click()
        second.page.get_by_role("tab", name="View").click()
        _choose(console, "Camera", "top")
        console.pump(2000)
        second.pump(500)
        assert console.page.get_by_label("Camera", exact=True).input_value() == "top"
        assert second.page.get_by_label("Camera", exact=True).input_value() == "chase"
        # top view: ground fills the picture; chase (the other browser): sky at the top
        top = console.shot(artifacts / "camera-top.png")[:80, :680]
        chase = second.shot(artifacts / "camera-chase.png")[:80, :680]

        def sky(a: np.ndarray) -> float:  # sky blue (~110, 160, 225); ground ~(115, 160, 185)
            return float(np.mean(a[..., 2] > a[..., 1] + 45))

        assert sky(chase) > 0.5 and sky(top) < 0.1, (sky(chase), sky(top))
        _choose(console, "Camera", "chase")
    finally:
        second.close()
        console.page.get_by_role("tab", name="Fly").click()
        _abort_all(twin)


def test_ekf_flight_from_the_gui_shows_estimator_health(console: Console, twin: Twin) -> None:
    _abort_all(twin)
    page = console.page
    ekf_box = page.get_by_label("Estimator (EKF)", exact=True)
    ekf_box.check()
    console.pump(500)
    before = {f["id"] for f in twin.get("/flights")}
    try:
        page.get_by_role("button", name="Start").click()
        f = wait_pumped(lambda: [x for x in twin.get("/flights") if x["id"] not in before],
                   console.pump, 20.0)[0]  # fmt: skip
        assert f["estimator"] == "ekf"
        console.wait_text(f["id"])
        console.wait_text("EKF ok", 30.0)
        console.wait_text("est. error")
        h = twin.get(f"/flights/{f['id']}/telemetry")["estimator"]
        assert h["status"] == "ok" and h["gps"] == "ok" and h["est_error_m"] < 0.2, h
    finally:
        ekf_box.uncheck()
        console.pump(300)
        _abort_all(twin)


def test_diagnosis_and_campaign_results_are_viewable(
    console: Console, browser: Any, twin: Twin, artifacts: Path
) -> None:
    _abort_all(twin)
    short = json.loads((REPO / "missions/line.json").read_text())
    short.update(name="short-diagnose", length_m=8.0, hover_s=0.5)
    mid = twin.post("/missions", short)["id"]
    camp = twin.post("/campaigns", {"mission_id": mid, "n_runs": 3})
    f = twin.post("/flights", {"mission_id": mid, "speed_factor": 10.0})
    wait_pumped(lambda: twin.get(f"/flights/{f['id']}")["state"] == "landed", console.pump, 40.0)
    rid = f["recording_id"]
    page = console.page
    page.get_by_role("tab", name="Records").click()
    _choose(console, "Recording", rid)
    page.get_by_role("button", name="Diagnose recording").click()
    done = wait_pumped(
        lambda: [d for d in twin.get("/diagnoses") if d["id"] == rid and d["state"] != "running"],
        console.pump,
        120.0,
    )
    assert done[0]["state"] == "done", done  # fmt: skip
    link = page.get_by_role("link", name="open report")
    link.first.wait_for(timeout=20_000)
    with page.context.expect_page(timeout=20_000) as new:
        link.first.click()
    report = new.value
    report.wait_for_load_state(timeout=20_000)
    assert "Model-mismatch diagnosis" in report.title()
    assert report.locator("img").count() >= 1
    report.close()
    # campaign results: its summary and the histogram of the runs' RMS error
    wait_pumped(
        lambda: twin.get(f"/campaigns/{camp['id']}")["state"] == "done", console.pump, 150.0
    )
    _choose(console, "Campaign", camp["id"])
    console.wait_text(f"Campaign {camp['id']}", 20.0)
    console.wait_text("RMS error median")
    console.shot(artifacts / "console-records.png")
    page.get_by_role("tab", name="Fly").click()
    _abort_all(twin)
