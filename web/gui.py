"""The console's GUI panel: flight controls, view options, live plots, recordings.

Every action calls the same :class:`server.service.TwinService` method a REST route
calls (``start_flight``, ``pause_flight``, ``resume_flight``, ``abort_flight``,
``land_now``, ``set_flight_speed``, ``add_mission``, ``start_replay``, ...), from viser's
callback thread pool (plain ``def`` callbacks), so a flight started here is the same
flight REST lists, and vice versa. The GUI is server-wide: every open browser shares it,
except the View tab's Camera, which each browser chooses for itself.
Refusals (:class:`~server.service.errors.ServiceError`) are shown to the clicking browser
as a notification and in the status line, where they stay (above the live status, which
the publisher refreshes a few times a second) until the user acts again. The Mission
dropdown lists the server's default mission, the examples shipped with the twin
(:meth:`TwinService.example_missions`: stored on first use) and the uploaded missions.
Start on a ``farm_inspection`` mission starts the farm (``svc.farms.start``, what
``POST /api/v1/farms`` calls: one live flight per vehicle and sortie); while the followed
flight is one of a farm's sorties, Pause, Resume, Abort and the speed factor act on the
whole farm (its fleet clock and every vehicle), Land now on that vehicle alone.
"""

from __future__ import annotations

import json
import logging
import threading
from collections.abc import Callable
from pathlib import Path
from typing import Any

import viser

from server.service.errors import ServiceError
from web import cameras
from web.plots import Plots
from web.results import ResultsPanel

log = logging.getLogger("twin.web")
TRAIL_COLOURS = ("tracking error", "speed")
DEFAULT_CHOICE = "(default)"
FOLLOW_AUTO = "auto (newest)"
"""Follow choice: the newest live flight (the console's behaviour before the fleet)."""
Choice = tuple[str, str | None]  # ("default", None), ("example", file), ("stored", id)


def _key(name: str, content: Any) -> tuple[str, str]:
    return name, json.dumps(content, sort_keys=True)


def stored_label(m: dict[str, Any]) -> str:
    """Dropdown label of a stored (uploaded) mission."""
    return f"{m['name']} ({m['kind']}, {m['id']})"


def mission_choices(
    default: dict[str, Any] | None, examples: list[dict[str, Any]], stored: list[dict[str, Any]]
) -> dict[str, Choice]:
    """The Mission dropdown: label -> what Start flies.

    The server's default mission first, then every example (``file`` relative to
    ``missions/``), then the stored missions that are neither the default nor a stored
    copy of an example (same name and content), newest last.
    """
    out: dict[str, Choice] = {}
    out[DEFAULT_CHOICE + (f" {default['name']}" if default else "")] = ("default", None)
    known = {_key(e["name"], e["content"]) for e in examples}
    for e in examples:
        out[f"{e['name']} (example {e['file']})"] = ("example", e["file"])
    for m in stored:
        if (default is not None and m["id"] == default["id"]) or _key(
            m["name"], m["content"]
        ) in known:
            continue
        out[stored_label(m)] = ("stored", m["id"])
    return out


def status_markdown(notice: str | None, body: str) -> str:
    """The status line: the standing notice (a refusal, until the user acts again) above
    the live status ``body``."""
    return body if not notice else f"{notice}  \n{body}"


class StatusLine:
    """The status markdown: a live body (refreshed by the publisher a few times a second)
    under a standing notice, which only :meth:`say` changes (the user's next action)."""

    def __init__(self, handle: Any, body: str) -> None:
        self.handle = handle
        self.notice: str | None = None
        self.body = body
        self.show(body)

    def show(self, body: str) -> None:
        self.body = body
        self.handle.content = status_markdown(self.notice, body)

    def say(self, notice: str | None) -> None:
        self.notice = notice
        self.show(self.body)


class ConsolePanel:
    """Build the GUI of ``server`` over ``svc``.

    Parameters
    ----------
    server : viser.ViserServer
        The console's viser server.
    svc : TwinService
        The service layer.
    export_dir : Path
        Where exported HTML playback files are written.
    current_run : callable
        Returns the id of the run the scene shows (or ``None``).
    on_scrub : callable
        Called with ``(recording_id, fraction)`` when the time scrubber moves.
    on_follow : callable, optional
        Called with the flight id picked in the Fleet tab's Follow dropdown (``None``:
        auto, the newest).
    """

    def __init__(
        self,
        server: viser.ViserServer,
        svc: Any,
        export_dir: Path,
        current_run: Callable[[], str | None],
        on_scrub: Callable[[str, float], None],
        on_follow: Callable[[str | None], None] | None = None,
    ) -> None:
        self.server = server
        self.svc = svc
        self.export_dir = export_dir
        self.current_run = current_run
        self.on_scrub = on_scrub
        self.on_follow = on_follow
        self._follow_ids: dict[str, str | None] = {FOLLOW_AUTO: None}
        self._missions: dict[str, Choice] = {}
        self._examples = svc.example_missions()  # shipped files: read once
        self._recording_ids: dict[str, str] = {}
        self._lock = threading.Lock()
        gui = server.gui
        gui.configure_theme(control_width="medium", show_logo=False, show_share_button=False)
        gui.main_panel.dock_right()  # docked: never floats over the scene at 1024x640
        self.status = gui.add_markdown("")
        self.status_line = StatusLine(self.status, "**Twin** - no flight yet")
        tabs = gui.add_tab_group()
        with tabs.add_tab("Fly"):
            health = svc.health()
            from sim.airframes import airframe_names

            self.airframe = gui.add_dropdown("Airframe", tuple(airframe_names()),
                                             initial_value=health["default_airframe"])  # fmt: skip
            self.mission = gui.add_dropdown("Mission", (DEFAULT_CHOICE,))
            self.upload = gui.add_upload_button("Upload mission", mime_type="*/*")
            winds = tuple(health["wind_scenarios"]) or ("calm",)
            first_wind = "calm" if "calm" in winds else winds[0]
            self.wind = gui.add_dropdown("Wind", winds, initial_value=first_wind)
            self.seed = gui.add_number("Seed", 0, min=0, step=1)
            self.estimator = gui.add_checkbox("Estimator (EKF)", False)
            self.speed = gui.add_slider("Speed factor", 0.1, 10.0, 0.1, 1.0)
            self.start = gui.add_button("Start", color="green")
            self.pause = gui.add_button("Pause")
            self.resume = gui.add_button("Resume")
            self.land = gui.add_button("Land now", color="yellow")
            self.abort = gui.add_button("Abort", color="red")
        with tabs.add_tab("Fleet"):
            self.follow = gui.add_dropdown("Follow", (FOLLOW_AUTO,))
            self.fleet_list = gui.add_markdown("**Fleet**: no live flight")
        with tabs.add_tab("View") as self.view_tab:
            self.trail_colour = gui.add_dropdown("Trail colour", TRAIL_COLOURS)
        self._cameras: dict[int, viser.GuiDropdownHandle[str]] = {}
        server.on_client_connect(self._add_camera_choice)
        server.on_client_disconnect(self._drop_camera_choice)
        with tabs.add_tab("Plots"):
            self.plots = Plots(server)
        with tabs.add_tab("Records"):
            self.recording = gui.add_dropdown("Recording", ("(none)",))
            self.play = gui.add_button("Play recording")
            self.scrub = gui.add_slider("Time scrubber", 0.0, 1.0, 0.001, 0.0)
            self.export = gui.add_button("Export HTML")
            self.export_info = gui.add_markdown("")
            self.results = ResultsPanel(server, svc, "")  # links relative to /viewer's origin
        self._wire()
        self.refresh_lists()

    # ------------------------------------------------------------------ cameras
    def _add_camera_choice(self, client: viser.ClientHandle) -> None:
        """Each browser gets its own Camera dropdown (a client-scope element inside the
        shared View tab), so each browser's camera is independent."""
        with self._lock, self.view_tab:
            self._cameras[client.client_id] = client.gui.add_dropdown(
                "Camera", cameras.MODES, initial_value=cameras.DEFAULT_MODE, order=-1.0
            )

    def _drop_camera_choice(self, client: viser.ClientHandle) -> None:
        with self._lock:
            self._cameras.pop(client.client_id, None)

    def camera_mode(self, client_id: int) -> str:
        """The camera mode browser ``client_id`` chose (chase until it has a dropdown)."""
        h = self._cameras.get(client_id)
        return cameras.DEFAULT_MODE if h is None else str(h.value)

    # ------------------------------------------------------------------ helpers
    def _do(self, event: viser.GuiEvent, what: str, fn: Callable[[], Any]) -> Any:
        self.status_line.say(None)  # the user acts again: the previous refusal has been read
        try:
            return fn()
        except ServiceError as e:
            self.status_line.say(f"⛔ **{what} refused**: {e.message}")
            if event.client is not None:
                event.client.add_notification(f"{what} refused", e.message, color="red",
                                              auto_close_seconds=8.0)  # fmt: skip
        except Exception as e:  # never let a GUI click kill the callback pool
            log.exception("%s failed", what)
            self.status_line.say(f"⛔ **{what} failed**: {e}")
        return None

    def chosen_mission_id(self) -> str | None:
        """Stored id of the mission picked in the dropdown (an example is stored on first
        use; ``None``: the server's default)."""
        kind, value = self._missions.get(str(self.mission.value), ("default", None))
        if kind == "example" and value is not None:
            return str(self.svc.ensure_example_mission(value))
        return value

    def _run_id(self) -> str | None:
        return self.current_run()

    def set_fleet(self, members: list[dict[str, Any]], followed: str | None, text: str) -> None:
        """The Fleet tab: the list (markdown ``text``) and the Follow choices (``V<n> <id>``
        per live flight, after auto)."""
        ids: dict[str, str | None] = {FOLLOW_AUTO: None}
        for m in members:
            ids[f"V{m['index']} {m['flight_id']}"] = m["flight_id"]
        with self._lock:
            if tuple(ids) != tuple(self._follow_ids):
                self._follow_ids = ids
                self.follow.options = tuple(ids)
            if self.fleet_list.content != text:
                self.fleet_list.content = text

    def _wire(self) -> None:
        svc = self.svc

        @self.follow.on_update
        def _(event: viser.GuiEvent) -> None:
            if self.on_follow is not None and event.client is not None:
                self.on_follow(self._follow_ids.get(str(self.follow.value)))

        def start() -> Any:
            mid, af, wind = self.chosen_mission_id(), self.airframe.value, self.wind.value
            if mid is not None and svc.get_mission(mid)["kind"] == "farm_inspection":
                farm = svc.farms.start(mission_id=mid, airframe=af, wind_scenario=wind,
                                       seed=int(self.seed.value),
                                       speed_factor=float(self.speed.value))  # fmt: skip
                self.status_line.say(f"**Farm** {farm['id']} started ({farm['n_vehicles']} "
                                     "vehicles): planned, then its sorties take off")  # fmt: skip
                return farm
            if not svc.prepare_flight(mission_id=mid, airframe=af, wind_scenario=wind):
                # a slow planner (the delta wing): say so; start_flight waits for the plan
                self.status_line.say(f"⏳ **Planning** the {af} flight (tens of seconds)...")
            return svc.start_flight(
                mission_id=mid, airframe=af, wind_scenario=wind,
                seed=int(self.seed.value), estimator="ekf" if self.estimator.value else "truth",
                speed_factor=float(self.speed.value),
            )  # fmt: skip

        @self.start.on_click
        def _(event: viser.GuiEvent) -> None:
            r = self._do(event, "Start", start)
            if r is not None and "n_vehicles" not in r:
                self.status_line.say(None)

        def farm_or(flight_method: Callable[[str], Any],
                    farm_method: Callable[[str], Any]) -> Callable[[str], Any]:  # fmt: skip
            def act(rid: str) -> Any:
                farm = svc.farms.farm_of_flight(rid)
                return farm_method(farm) if farm is not None else flight_method(rid)

            return act

        def on_run(label: str, method: Callable[[str], Any]) -> Callable[[viser.GuiEvent], None]:
            def cb(event: viser.GuiEvent) -> None:
                rid = self._run_id()
                if rid is None:
                    self.status_line.say(f"⛔ **{label} refused**: no flight to act on")
                    return
                st = self._do(event, label, lambda: method(rid))
                if isinstance(st, dict) and st.get("notice"):  # accepted, acts later
                    self.status_line.say(f"**{label}**: {st['notice']}")

            return cb

        self.pause.on_click(on_run("Pause", farm_or(svc.pause_flight, svc.farms.pause)))
        self.resume.on_click(on_run("Resume", farm_or(svc.resume_flight, svc.farms.resume)))
        self.abort.on_click(on_run("Abort", farm_or(svc.abort_flight, svc.farms.abort)))
        self.land.on_click(on_run("Land now", svc.land_now))

        @self.speed.on_update
        def _(event: viser.GuiEvent) -> None:
            rid = self._run_id()
            if rid is not None and event.client is not None:
                try:  # the displayed run may have ended: the factor then applies to Start only
                    sf = float(self.speed.value)
                    farm = svc.farms.farm_of_flight(rid)
                    if farm is not None:
                        svc.farms.set_speed(farm, sf)
                    else:
                        svc.set_flight_speed(rid, sf)
                except ServiceError:
                    pass

        @self.upload.on_upload
        def _(event: viser.GuiEvent) -> None:
            f = self.upload.value
            ctype = "application/yaml" if f.name.endswith((".yaml", ".yml")) else "application/json"
            rec = self._do(event, "Upload", lambda: svc.add_mission(f.content, ctype))
            if rec is not None:
                self.refresh_lists()
                self.mission.value = self._label_of(rec)  # type: ignore[misc]
                self.status_line.say(f"Mission **{rec['name']}** stored ({rec['id']})")

        @self.play.on_click
        def _(event: viser.GuiEvent) -> None:
            rid = self._recording_ids.get(self.recording.value)
            if rid is not None:
                self._do(event, "Play", lambda: svc.start_replay(rid, float(self.speed.value)))

        @self.scrub.on_update
        def _(event: viser.GuiEvent) -> None:
            rid = self._recording_ids.get(self.recording.value)
            if rid is not None and event.client is not None:
                self.on_scrub(rid, float(self.scrub.value))

        @self.results.diagnose.on_click
        def _(event: viser.GuiEvent) -> None:
            rid = self._recording_ids.get(self.recording.value)
            if rid is None:
                self.export_info.content = "Pick a recording first."
                return
            d = self._do(event, "Diagnose", lambda: svc.start_diagnosis(rid))
            if d is not None:
                self.export_info.content = f"Diagnosing {rid}: listed below when done"
                self.results.refresh_diagnoses()

        @self.export.on_click
        def _(event: viser.GuiEvent) -> None:
            rid = self._recording_ids.get(self.recording.value)
            if rid is None:
                self.export_info.content = "Pick a recording first."
                return
            self.export_info.content = f"Exporting {rid} ..."
            path = self._do(event, "Export", lambda: self.export_recording(rid))
            if path is not None:
                self.export_info.content = f"Exported: `{path}`"
                if event.client is not None:
                    event.client.send_file_download(path.name, path.read_bytes())

    # ------------------------------------------------------------------ lists
    def _label_of(self, rec: dict[str, Any]) -> str:
        """Dropdown label of stored mission ``rec`` (its example's label if it is one)."""
        key = _key(rec["name"], rec["content"])
        for label, (kind, value) in self._missions.items():
            if (kind, value) == ("stored", rec["id"]) or (kind == "default" and rec["id"] == (
                    self.svc.default_mission_id)):  # fmt: skip
                return label
        for e in self._examples:
            if _key(e["name"], e["content"]) == key:
                return f"{e['name']} (example {e['file']})"
        return stored_label(rec)

    def refresh_lists(self) -> None:
        """Missions, recordings, campaigns and diagnoses from the service (periodically)."""
        with self._lock:
            ms = self.svc.list_missions()
            did = self.svc.default_mission_id
            default = next((m for m in ms if m["id"] == did), None)
            self._missions = mission_choices(default, self._examples, ms)
            opts = tuple(self._missions)
            if tuple(self.mission.options) != opts:
                self.mission.options = opts
            recs = [r for r in self.svc.list_recordings() if r["complete"]]
            self._recording_ids = {f"{r['mission_name']} {r['airframe']} ({r['id']})": r["id"]
                                   for r in reversed(recs)}  # fmt: skip
            ropts = tuple(self._recording_ids) or ("(none)",)
            if tuple(self.recording.options) != ropts:
                self.recording.options = ropts
        self.results.refresh_campaigns()
        self.results.refresh_diagnoses()

    def export_recording(self, recording_id: str) -> Path:
        """Write the HTML playback file of a recording; returns its path."""
        from web.export import export_recording

        src = self.svc.recording_native_path(recording_id)
        _, html = export_recording(src, self.export_dir, recording_id)
        return html
