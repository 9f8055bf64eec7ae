"""The console's GUI panel: flight controls, view options, live plots, recordings.

Every action calls the same :class:`server.service.TwinService` method a REST route
calls (``start_flight``, ``pause_flight``, ``resume_flight``, ``abort_flight``,
``land_now``, ``set_flight_speed``, ``add_mission``, ``start_replay``, ...), from viser's
callback thread pool (plain ``def`` callbacks), so a flight started here is the same
flight REST lists, and vice versa. The GUI is server-wide: every open browser shares it,
except the View tab's Camera, which each browser chooses for itself.
Refusals (:class:`~server.service.errors.ServiceError`) are shown to the clicking browser
as a notification and in the status line.
"""

from __future__ import annotations

import logging
import threading
from collections.abc import Callable
from pathlib import Path
from typing import Any

import viser

from server.service.errors import ServiceError
from web import cameras
from web.plots import Plots
from web.results import ResultsPanel, api_base

log = logging.getLogger("twin.web")
TRAIL_COLOURS = ("tracking error", "speed")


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
    """

    def __init__(
        self,
        server: viser.ViserServer,
        svc: Any,
        export_dir: Path,
        current_run: Callable[[], str | None],
        on_scrub: Callable[[str, float], None],
    ) -> None:
        self.server = server
        self.svc = svc
        self.export_dir = export_dir
        self.current_run = current_run
        self.on_scrub = on_scrub
        self._mission_ids: dict[str, str | None] = {}
        self._recording_ids: dict[str, str] = {}
        self._lock = threading.Lock()
        gui = server.gui
        gui.configure_theme(control_width="medium", show_logo=False, show_share_button=False)
        gui.main_panel.dock_right()  # docked: never floats over the scene at 1024x640
        self.status = gui.add_markdown("**Twin** - no flight yet")
        tabs = gui.add_tab_group()
        with tabs.add_tab("Fly"):
            health = svc.health()
            from sim.flight import AIRFRAMES

            self.airframe = gui.add_dropdown("Airframe", tuple(AIRFRAMES),
                                             initial_value=health["default_airframe"])  # fmt: skip
            self.mission = gui.add_dropdown("Mission", ("(default)",))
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
            self.results = ResultsPanel(server, svc, api_base(svc.settings))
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
        try:
            return fn()
        except ServiceError as e:
            self.status.content = f"**{what} refused**: {e.message}"
            if event.client is not None:
                event.client.add_notification(f"{what} refused", e.message, color="red",
                                              auto_close_seconds=8.0)  # fmt: skip
        except Exception as e:  # never let a GUI click kill the callback pool
            log.exception("%s failed", what)
            self.status.content = f"**{what} failed**: {e}"
        return None

    def _run_id(self) -> str | None:
        return self.current_run()

    def _wire(self) -> None:
        svc = self.svc

        @self.start.on_click
        def _(event: viser.GuiEvent) -> None:
            mid = self._mission_ids.get(self.mission.value)
            self._do(event, "Start", lambda: svc.start_flight(
                mission_id=mid, airframe=self.airframe.value, wind_scenario=self.wind.value,
                seed=int(self.seed.value), estimator="ekf" if self.estimator.value else "truth",
                speed_factor=float(self.speed.value),
            ))  # fmt: skip

        def on_run(label: str, method: Callable[[str], Any]) -> Callable[[viser.GuiEvent], None]:
            def cb(event: viser.GuiEvent) -> None:
                rid = self._run_id()
                if rid is None:
                    self.status.content = f"**{label}**: no flight to act on"
                    return
                self._do(event, label, lambda: method(rid))

            return cb

        self.pause.on_click(on_run("Pause", svc.pause_flight))
        self.resume.on_click(on_run("Resume", svc.resume_flight))
        self.abort.on_click(on_run("Abort", svc.abort_flight))
        self.land.on_click(on_run("Land now", svc.land_now))

        @self.speed.on_update
        def _(event: viser.GuiEvent) -> None:
            rid = self._run_id()
            if rid is not None and event.client is not None:
                try:  # the displayed run may have ended: the factor then applies to Start only
                    svc.set_flight_speed(rid, float(self.speed.value))
                except ServiceError:
                    pass

        @self.upload.on_upload
        def _(event: viser.GuiEvent) -> None:
            f = self.upload.value
            ctype = "application/yaml" if f.name.endswith((".yaml", ".yml")) else "application/json"
            rec = self._do(event, "Upload", lambda: svc.add_mission(f.content, ctype))
            if rec is not None:
                self.refresh_lists()
                self.mission.value = self._label_of_mission(rec)  # type: ignore[misc]
                self.status.content = f"Mission **{rec['name']}** stored ({rec['id']})"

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
    @staticmethod
    def _label_of_mission(m: dict[str, Any]) -> str:
        return f"{m['name']} ({m['kind']}, {m['id']})"

    def refresh_lists(self) -> None:
        """Missions, recordings, campaigns and diagnoses from the service (periodically)."""
        with self._lock:
            ms = self.svc.list_missions()
            ids: dict[str, str | None] = {"(default)": None}
            ids.update({self._label_of_mission(m): m["id"] for m in ms})
            self._mission_ids = ids
            opts = tuple(self._mission_ids)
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
