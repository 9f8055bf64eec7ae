"""The console: a viser server beside FastAPI, drawing the service's telemetry.

:class:`Console` owns the :class:`viser.ViserServer` (its own thread and event loop, on
its own port; see ``shared/notes/field-notes.md``), the world, the vehicle model and the
GUI, and one publisher thread. The publisher polls the service at :data:`FRAME_HZ`
(``TwinService.telemetry`` of the displayed run: the one picked in the Fleet tab's Follow,
by default the newest active run, so a flight started by REST or from any browser shows in
every browser), draws every other live flight (:mod:`web.fleet_view`, at
:data:`FLEET_HZ`), poses the vehicle inside
``server.atomic()`` (viser keeps the latest pose per node and sends about 60 frames a
second), grows the trail, and at lower rates redraws plots, status and camera targets.
It never steps the simulation: the real-time loop does.
"""

from __future__ import annotations

import logging
import math
import threading
import time
from pathlib import Path
from typing import Any

import numpy as np
import viser

from server.service.errors import ServiceError
from sim.recording import read_recording
from web import cameras, derived, runinfo, turbines
from web.fleet_view import FleetView, fleet_markdown
from web.gui import ConsolePanel
from web.history import RunHistory
from web.vehicles import AnnularModel, DeltaModel, make_vehicle
from web.world import World

log = logging.getLogger("twin.web")
FRAME_HZ = 60.0
SLOW_PERIOD_S = 0.25
LIST_PERIOD_S = 2.0
FLEET_HZ = 20.0
FLEET_LIST_PERIOD_S = 1.0
LIVE_STATES = ("flying", "paused", "landing", "replaying")
SHOWN_KINDS = ("flight", "replay")
"""Runs of the loop the scene follows (not a farm's fleet clock)."""


def flight_headline(st: dict[str, Any]) -> str:
    """First line of the status: kind, id, state, mission, airframe, and while it still
    applies the flight's ``notice`` (an accepted command that acts later, e.g. "landing
    after the back-transition, at t = 23.4 s")."""
    line = f"**{st['kind']} {st['id']}**: {st['state']}, {st['mission_name']}, {st['airframe']}"
    if st.get("notice") and st.get("state") in ("landing", "flying", "paused"):
        line += f" - {st['notice']}"
    return line


class Console:
    """The browser console of one :class:`~server.service.TwinService`.

    Parameters
    ----------
    svc : TwinService
        The service layer (already started).
    host : str
        Address viser binds (127.0.0.1 by default: viser has no authentication).
    port : int
        Port asked for; if busy viser takes the next free one (see :attr:`port`).
    """

    def __init__(self, svc: Any, host: str = "127.0.0.1", port: int = 8080) -> None:
        self.svc = svc
        self.server = viser.ViserServer(host=host, port=port, label="Tail-sitter twin",
                                        verbose=False)  # fmt: skip
        self.host = host
        self.port = self.server.get_port()
        self.world = World(self.server)
        self.vehicle: AnnularModel | DeltaModel = make_vehicle(self.server, "white")
        self._airframe = "white"
        self.run_id: str | None = None
        self.run_status: dict[str, Any] = {}
        self.history: RunHistory | None = None
        self._scrub: tuple[str, float] | None = None
        self._mean_wind: np.ndarray | None = None
        self.footprint: turbines.Footprint | None = None
        self.footprint_patches = 0
        self._scrub_cache: tuple[str, list[dict[str, Any]]] | None = None
        self._stop = threading.Event()
        self.frames_published = 0
        self.follow_id: str | None = None  # the flight picked to follow (None: the newest)
        self.fleet = FleetView(self.server)
        self.members: list[dict[str, Any]] = []
        export_dir = Path(svc.data.root)
        self.panel = ConsolePanel(self.server, svc, export_dir / "exports", lambda: self.run_id,
                                  self._on_scrub, self.set_follow)  # fmt: skip
        self._thread = threading.Thread(target=self._main, name="twin-console", daemon=True)
        self._thread.start()

    # ------------------------------------------------------------------ lifecycle
    def stop(self) -> None:
        self._stop.set()
        self._thread.join(5.0)
        self.server.stop()

    # ------------------------------------------------------------------ run selection
    def _newest_active(self) -> str | None:
        """The newest active flight or replay (a farm's fleet clock is a run of the loop
        too, but nothing to draw: its sorties are flights)."""
        runs = [r for r in self.svc.loop.active() if getattr(r, "kind", "") in SHOWN_KINDS]
        return runs[-1].run_id if runs else None

    def set_follow(self, flight_id: str | None) -> None:
        """Follow ``flight_id`` (``None``: the newest active run); server-wide, like the
        scene. Pause, Land now and Abort act on the followed run."""
        self.follow_id = flight_id

    def _wanted(self) -> str | None:
        """The run to show: the followed flight while it is active, else the newest."""
        if self.follow_id is not None and any(
            r.run_id == self.follow_id for r in self.svc.loop.active()
        ):
            return self.follow_id
        return self._newest_active()

    def _fleet(self, lists: bool) -> None:
        """Draw every live flight; refresh the Fleet tab when ``lists``."""
        self.members = self.svc.fleet_members()
        with self.server.atomic():
            self.fleet.update(self.members, self.run_id)
        if lists:
            self.panel.set_fleet(self.members, self.run_id,
                                 fleet_markdown(self.members, self.run_id))  # fmt: skip

    def _follow(self, run_id: str) -> None:
        """Switch the scene to ``run_id``: vehicle model, reference path, fresh trail."""
        st = self.svc.flight_status(run_id)
        self.run_id, self.run_status = run_id, st
        self._scrub = None
        airframe = st.get("airframe") or "white"
        with self.server.atomic():
            if airframe != self._airframe:
                self.server.scene.remove_by_name("/vehicle")
                self.vehicle = make_vehicle(self.server, airframe)
                self._airframe = airframe
            self.world.set_reference(runinfo.reference_path(self.svc, st))
            self.world.set_trail(np.zeros((0, 9)))
            mission = runinfo.mission_content(self.svc, st)
            self.world.set_mission(mission)
        self.footprint = turbines.Footprint.for_mission(mission, airframe) if (
            self.world.n_turbines) else None  # fmt: skip
        self._mean_wind = runinfo.mean_wind_W_mps(st.get("wind_scenario"))
        self.history = RunHistory(run_id, self.vehicle.n_rotors)

    def _on_scrub(self, recording_id: str, fraction: float) -> None:
        self._scrub = (recording_id, fraction)

    # ------------------------------------------------------------------ publisher thread
    def _main(self) -> None:
        period = 1.0 / FRAME_HZ
        next_slow = next_list = next_active = next_fleet = next_fleet_list = 0.0
        while not self._stop.is_set():
            t0 = time.perf_counter()
            try:
                if t0 >= next_active:
                    next_active = t0 + 0.1
                    wanted = self._wanted()
                    if wanted is not None and wanted != self.run_id:
                        self._follow(wanted)
                if t0 >= next_fleet:
                    next_fleet = t0 + 1.0 / FLEET_HZ
                    lists = t0 >= next_fleet_list
                    if lists:
                        next_fleet_list = t0 + FLEET_LIST_PERIOD_S
                    self._fleet(lists)
                snap = self._frame()
                if t0 >= next_slow:
                    next_slow = t0 + SLOW_PERIOD_S
                    self._slow(snap)
                if t0 >= next_list:
                    next_list = t0 + LIST_PERIOD_S
                    self.panel.refresh_lists()
            except Exception:
                log.exception("console frame failed")
            self._stop.wait(max(0.0, period - (time.perf_counter() - t0)))

    def _frame(self) -> dict[str, Any] | None:
        """One frame: the displayed run's latest snapshot (or the scrubbed one) drawn."""
        if self._scrub is not None:
            return self._scrub_frame(*self._scrub)
        if self.run_id is None or self.history is None:
            return None
        try:
            snap = self.svc.telemetry(self.run_id)
        except ServiceError:
            return None
        if not self.history.append(snap):
            return snap
        with self.server.atomic():
            self.vehicle.update(snap)
        self.frames_published += 1
        return snap

    def _scrub_frame(self, recording_id: str, fraction: float) -> dict[str, Any] | None:
        if self._scrub_cache is None or self._scrub_cache[0] != recording_id:
            try:
                path = self.svc.recording_native_path(recording_id)
                snaps = runinfo.recording_snapshots(path, 30.0)
            except (ServiceError, OSError, ValueError):
                return None
            self._scrub_cache = (recording_id, snaps)
            self.world.set_reference(runinfo.recording_reference(read_recording(path)))
        snaps = self._scrub_cache[1]
        if not snaps:
            return None
        snap = snaps[min(len(snaps) - 1, int(fraction * (len(snaps) - 1) + 0.5))]
        with self.server.atomic():
            self.vehicle.update(snap)
        return snap

    def _slow(self, snap: dict[str, Any] | None) -> None:
        """Plots, trail, wind arrows, camera, status line (a few times a second)."""
        if self.run_id is not None and self.history is not None and self._scrub is None:
            a = self.history.array()
            self.world.set_trail(a, self.panel.trail_colour.value)  # type: ignore[arg-type]
            self.panel.plots.update(a)
            try:
                self.run_status = self.svc.flight_status(self.run_id)
            except ServiceError:
                pass
        if snap is not None:
            p = snap.get("p_W_m")
            if p is not None and None not in p:
                self.world.set_wind(p, derived.wind_mps(snap), self._mean_wind)
            self._cameras(snap)
        if self.footprint is not None and self._scrub is None:
            inspecting = self.run_status.get("state") in ("flying", "replaying")
            self.footprint_patches = self.footprint.draw(self.server, snap if inspecting else None)
        self.panel.status_line.show(self.status_text(snap))

    def _cameras(self, snap: dict[str, Any]) -> None:
        """Each browser's camera in its own mode (the View tab's Camera is per browser)."""
        zoom = cameras.TURBINE_ZOOM_OUT if self.world.n_turbines else 1.0
        poses: dict[str, tuple[np.ndarray, np.ndarray] | None] = {}
        for cid, client in self.server.get_clients().items():
            mode = self.panel.camera_mode(cid)
            if mode not in poses:
                poses[mode] = cameras.camera_pose(mode, snap, zoom)
            pose = poses[mode]
            if pose is not None:
                with client.atomic():
                    client.camera.position = tuple(pose[0])
                    client.camera.look_at = tuple(pose[1])

    def status_text(self, snap: dict[str, Any] | None) -> str:
        """Status line and warnings (saturation, clearance, crash, estimator health)."""
        st = self.run_status
        if self._scrub is not None:
            t = snap.get("t_s") if snap else None
            return f"**Scrubbing** recording {self._scrub[0]}" + (f" at t = {t:.2f} s" if t else "")
        if not st:
            return "**Twin** - no flight yet: press Start"
        lines = [flight_headline(st)]
        if snap is not None and snap.get("t_s") is not None:
            t, dur = snap["t_s"], st.get("duration_s") or 0.0
            sp, err = derived.speed_mps(snap), derived.tracking_error_m(snap)
            regime = f", {snap['regime']}" if snap.get("regime") else ""
            lines.append(
                f"t = {t:.1f} / {dur:.1f} s, speed {sp or 0:.1f} m/s, "
                f"error {err if err is not None else float('nan'):.2f} m, "
                f"tilt {derived.tilt_deg(snap):.0f} deg{regime}"
            )
        warn = self.warnings(snap)
        if warn:
            lines.append("⚠ " + "; ".join(warn))
        lines.append(estimator_line(st.get("estimator", "truth"), snap))
        return "  \n".join(lines)

    def warnings(self, snap: dict[str, Any] | None) -> list[str]:
        out: list[str] = []
        if snap is None:
            return out
        params = self.vehicle.params
        w = [x for x in derived.rotor_speeds(snap) if math.isfinite(x)]
        hi = getattr(params, "rotor_max_radps", None)
        if w and hi is not None and max(w) >= 0.98 * hi:
            out.append(f"rotor saturation ({max(w):.0f} of {hi:.0f} rad/s)")
        p = snap.get("p_W_m")
        phase = snap.get("phase") or ""
        if (
            p is not None
            and None not in p
            and p[2] < 1.0
            and "land" not in phase
            and "ground" not in phase
            and snap.get("contact") is not True
        ):
            out.append(f"low clearance: {p[2]:.1f} m above ground")  # fmt: skip
        if self.run_status.get("crashed"):
            out.append(f"crashed: {self.run_status.get('crash_reason') or 'unknown'}")
        out.extend((snap.get("estimator") or {}).get("warnings") or [])
        return out


def estimator_line(kind: str, snap: dict[str, Any] | None) -> str:
    """Status line of the estimator: the true state, or the EKF's health from the snapshot
    (``snapshot["estimator"]``, :mod:`server.service.estimator_health`)."""
    if kind != "ekf":
        return f"estimator: {kind} (true state)"
    h = (snap or {}).get("estimator")
    if not h:
        return "estimator: EKF (no estimate yet)"
    label = {"ok": "EKF ok", "inconsistent": "EKF inconsistent", "gps_lost": "EKF on IMU only"}
    parts = [label.get(h["status"], f"EKF {h['status']}")]
    if h.get("est_error_m") is not None:
        parts.append(f"est. error {h['est_error_m']:.2f} m")
    if h.get("nees_nav") is not None and h.get("nees_in_bounds_fraction") is not None:
        parts.append(f"NEES {h['nees_nav']:.1f} ({100 * h['nees_in_bounds_fraction']:.0f} % "
                     f"in bounds, {h['nees_window_s']:g} s)")  # fmt: skip
    if h.get("gps") is not None:
        age = h.get("gps_fix_age_s")
        parts.append(f"GPS {h['gps']}" + (f" (fix {age:.1f} s old)" if age is not None else ""))
    return ", ".join(parts)


def start_console(svc: Any, host: str, port: int) -> Console:
    """Start the console (blocking until viser listens); used from the FastAPI lifespan."""
    return Console(svc, host=host, port=port)
