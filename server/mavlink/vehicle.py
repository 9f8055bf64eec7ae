"""One MAVLink vehicle system: its plan, arming state, parameters and live flight.

The vehicle is a thin state machine over :class:`~server.service.TwinService` (the same
calls the REST API makes): an accepted plan is converted
(:mod:`server.mavlink.mission_convert`) and stored as an ordinary mission; "mission start"
starts an ordinary live flight of it; land, pause and continue are the service's
land-now, pause and resume. Progress through the plan (MISSION_CURRENT,
MISSION_ITEM_REACHED) follows the flight's sim time through the compiled building blocks.
A plan converted to a ``farm_inspection`` (``MIS_FARM_VEH`` >= 2) starts a live farm
instead (:meth:`TwinService.farms`, the call ``POST /api/v1/farms`` makes): its sorties are
the server's live flights (systems 2, 3, ... of :mod:`server.mavlink.fleet`), this vehicle
pauses, resumes or aborts the whole farm and reports its state changes as STATUSTEXT
(:meth:`Vehicle.take_notes`). Not thread-safe: only the endpoint thread calls it.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

from pymavlink.dialects.v20 import ardupilotmega as mav

from missions.compile import mission_segments
from missions.errors import MissionError
from missions.farm_schema import FarmInspectionMission
from missions.schema import CircleMission, LineMission, WaypointsMission, parse_mission
from server.mavlink.divert import DivertError, Limits, Tail, divert_reference
from server.mavlink.frames import Home
from server.mavlink.mission_convert import Converted, PlanRefusedError, convert_plan
from server.mavlink.mission_items import MissionItem
from server.mavlink.params import ParamSet, airframe_of
from server.mavlink.telemetry import VehicleView
from server.realtime.clock import WALL_CLOCK, Clock
from server.service import ServiceError, TemporaryConflictError, TwinService

ENDED = frozenset({"landed", "aborted", "crashed"})
FARM_ENDED = frozenset({"done", "aborted", "failed"})
FARM_POLL_S = 0.25
"""Least time between two looks at a running farm's state, s."""
FARM_BUSY = "farm: command each sortie's own system"
"""Why land and re-plans of system 1 are refused during a farm (STATUSTEXT)."""
BATTERY_CAPACITY_MAH = 2500.0
"""Assumed 3S pack (the seeds give none); only drives BATTERY_STATUS remaining/consumed."""


class Vehicle:
    """State of one vehicle system.

    Parameters
    ----------
    service : TwinService
        The service layer that flies and stores missions.
    home : Home
        Geodetic origin of W.
    system_id : int
        MAVLink system id.
    airframe : str
        Initial airframe.
    speed_factor : float
        Initial ``TWIN_SPEED_FAC``.
    """

    def __init__(
        self,
        service: TwinService,
        home: Home,
        system_id: int = 1,
        airframe: str = "white",
        speed_factor: float = 1.0,
        clock: Clock = WALL_CLOCK,
    ) -> None:
        self.service = service
        self.clock = clock
        self.home = home
        self.system_id = system_id
        self.params = ParamSet(airframe, speed_factor)
        self.items: list[MissionItem] = []
        self.converted: Converted | None = None
        self.mission_id: str | None = None
        self.armed = False
        self.flight_id: str | None = None
        self.current_seq = 0
        self.reached: list[int] = []
        self._passed: set[int] = set()  # reached, or missed by more than the acceptance
        self._flown: Converted | None = None  # the plan of the running flight, if any
        self._seg_end_s: list[float] = []
        self._boot = clock.now()
        self._last_snap: dict[str, Any] = {}
        self._last_t_s: float | None = None
        self.consumed_mAh = 0.0
        self.farm_id: str | None = None
        self.farm_state: str | None = None  # last seen (FarmRunner.status "state")
        self._next_farm_poll_s = -math.inf
        self._notes: list[tuple[str, int]] = []

    # ------------------------------------------------------------------ plan
    def set_plan(self, items: list[MissionItem]) -> None:
        """Convert and store a plan (raises :class:`PlanRefusedError`); replaces the old one."""
        if self.flying:
            raise PlanRefusedError(mav.MAV_MISSION_DENIED, "cannot replace the plan in flight")
        if not items:
            self.clear_plan()
            return
        conv = convert_plan(items, self.home, self.params)
        try:
            rec = self.service.store_mission_model(conv.mission)
        except ServiceError as e:
            raise PlanRefusedError(mav.MAV_MISSION_INVALID, str(e)) from None
        env = airframe_of(self.params.airframe).envelope
        t, ends = 0.0, []
        if isinstance(conv.mission, LineMission | CircleMission | WaypointsMission):
            for seg in mission_segments(conv.mission, env):  # known building blocks
                t += seg.duration_s
                ends.append(t)
        self.items, self.converted, self.mission_id = list(items), conv, str(rec["id"])
        self._seg_end_s = ends
        self.current_seq, self.reached, self._passed = 0, [], set()

    def clear_plan(self) -> None:
        if self.flying:
            raise PlanRefusedError(mav.MAV_MISSION_DENIED, "cannot clear the plan in flight")
        self.items, self.converted, self.mission_id = [], None, None
        self.current_seq, self.reached, self._passed = 0, [], set()

    # ------------------------------------------------------------------ flight
    @property
    def flying(self) -> bool:
        """A flight of this vehicle is in the air, or its farm has not ended."""
        if self.farm_active:
            return True
        return self.flight_id is not None and self._last_snap.get("state") not in ENDED

    @property
    def farm_active(self) -> bool:
        return self.farm_id is not None and self.farm_state not in FARM_ENDED

    def take_notes(self) -> list[tuple[str, int]]:
        """STATUSTEXTs (text, MAV_SEVERITY) queued since the last call (farm states)."""
        out, self._notes = self._notes, []
        return out

    def arm(self, arm: bool) -> int:
        if arm:
            self.armed = True
            return mav.MAV_RESULT_ACCEPTED
        if self.farm_active:
            return mav.MAV_RESULT_DENIED  # a farm is aborted by DO_FLIGHTTERMINATION
        if self.flying and self.view().height_m() > 0.2:
            return mav.MAV_RESULT_DENIED  # disarming in the air would drop it
        if self.flying and self.flight_id is not None:
            self._call(self.service.abort_flight, self.flight_id)
        self.armed = False
        return mav.MAV_RESULT_ACCEPTED

    def start_mission(self) -> tuple[int, str]:
        if self.flying:
            return mav.MAV_RESULT_DENIED, "already flying"
        if self.mission_id is None:
            return mav.MAV_RESULT_DENIED, "no mission uploaded"
        if not self.armed:
            return mav.MAV_RESULT_DENIED, "not armed"
        if not getattr(self.service, "ready", True):  # kernel still loading: do not block
            return mav.MAV_RESULT_TEMPORARILY_REJECTED, "warming up, try again shortly"
        p = self.params
        if self.converted is not None and isinstance(self.converted.mission, FarmInspectionMission):
            return self._start_farm()
        try:  # a slow planner (the delta wing) runs in the background: do not block
            if not self.service.prepare_flight(mission_id=self.mission_id, airframe=p.airframe):
                return mav.MAV_RESULT_TEMPORARILY_REJECTED, "planning the flight, try again shortly"
        except ServiceError as e:
            return mav.MAV_RESULT_FAILED, str(e)
        try:
            st = self.service.start_flight(
                mission_id=self.mission_id,
                airframe=p.airframe,
                seed=int(p.value("TWIN_SEED")),
                allocation=p.allocation,
                aeroelastic_noise=bool(p.value("TWIN_NOISE")),
                speed_factor=p.value("TWIN_SPEED_FAC"),
                wind_scenario=p.wind_scenario,
            )
        except ServiceError as e:
            return mav.MAV_RESULT_FAILED, str(e)
        self._started(str(st["id"]), self.converted)
        return mav.MAV_RESULT_ACCEPTED, f"flight {self.flight_id} started"

    def _start_farm(self) -> tuple[int, str]:
        """Start the stored ``farm_inspection`` plan as a live farm, the call REST's
        ``POST /api/v1/farms`` makes, with ``TWIN_AIRFRAME``, ``TWIN_WIND``, ``TWIN_SEED``
        and ``TWIN_SPEED_FAC``. Refusals (an airframe without power model, more vehicles
        than free flight slots, ...) are ``FAILED`` with the service's message."""
        p = self.params
        assert self.mission_id is not None
        try:
            st = self.service.farms.start(
                mission_id=self.mission_id,
                airframe=p.airframe,
                wind_scenario=p.wind_scenario,
                seed=int(p.value("TWIN_SEED")),
                speed_factor=p.value("TWIN_SPEED_FAC"),
            )
        except ServiceError as e:
            return mav.MAV_RESULT_FAILED, str(e)
        self.farm_id, self.farm_state = str(st["id"]), None
        self._next_farm_poll_s = -math.inf
        self._poll_farm()
        return mav.MAV_RESULT_ACCEPTED, ""

    def adopt(self, flight_id: str, mission_id: str | None) -> None:
        """Take over a live flight started elsewhere (REST, the console): this system
        reports and commands it from now on. Its plan is the stored mission; the MAVLink
        item list stays empty (a download gives 0 items)."""
        self.mission_id = mission_id
        self.armed = True
        self._started(flight_id, None)
        self.update()

    def _started(self, flight_id: str, plan: Converted | None) -> None:
        self.flight_id = flight_id
        self._flown = plan
        self.current_seq, self.reached, self._passed = 0, [], set()
        self._last_snap = {"state": "flying"}
        self._last_t_s = None

    def takeoff(self, height_m: float | None) -> tuple[int, str]:
        """NAV_TAKEOFF: a live flight of its own that climbs vertically to ``height_m``
        (None: ``MIS_TKO_ALT``) where the vehicle stands, hovers ``MIS_TKO_HOVER_S`` and then
        lands there unless re-planned (land, return, reposition, orbit) before. The uploaded
        plan is kept for a later mission start."""
        if self.flying:
            return mav.MAV_RESULT_DENIED, "already flying"
        if not self.armed:
            return mav.MAV_RESULT_DENIED, "not armed"
        if not getattr(self.service, "ready", True):
            return mav.MAV_RESULT_TEMPORARILY_REJECTED, "warming up, try again shortly"
        p = self.params
        h = p.value("MIS_TKO_ALT") if height_m is None else float(height_m)
        x, y = self.view().p()[:2]
        data = {
            "version": 1,
            "kind": "waypoints",
            "name": "mavlink-takeoff",
            "start_W_m": (x, y),
            "altitude_m": h,
            "climb_rate_mps": p.value("MIS_CLIMB_MPS"),
            "descent_rate_mps": p.value("MIS_DESC_MPS"),
            "max_accel_mps2": p.value("MIS_ACC_MPS2"),
            "jerk_pulse_s": p.value("MIS_JERK_S"),
            "hover_s": p.value("MIS_HOLD_S"),
            "legs": [
                {"type": "waypoint", "position_W_m": [x, y, h],
                 "hold_s": p.value("MIS_TKO_HOVER_S")},
                {"type": "land"},
            ],
        }  # fmt: skip
        try:
            m = parse_mission(data, "takeoff")
        except MissionError as e:
            return mav.MAV_RESULT_DENIED, str(e)
        try:
            rec = self.service.store_mission_model(m)
            st = self.service.start_flight(
                mission_id=str(rec["id"]),
                airframe=p.airframe,
                seed=int(p.value("TWIN_SEED")),
                allocation=p.allocation,
                aeroelastic_noise=bool(p.value("TWIN_NOISE")),
                speed_factor=p.value("TWIN_SPEED_FAC"),
                wind_scenario=p.wind_scenario,
            )
        except ServiceError as e:
            return mav.MAV_RESULT_DENIED, str(e)
        self._started(str(st["id"]), None)
        return mav.MAV_RESULT_ACCEPTED, f"take-off to {h:g} m, flight {self.flight_id}"

    def _call(self, fn: Any, *args: Any, notice: bool = False) -> tuple[int, str]:
        """(MAV_RESULT, text) of a service call; ``notice``: an accepted call's text is the
        flight status ``notice`` (e.g. "landing after the back-transition, at t = 23.4 s")."""
        try:
            st = fn(*args)
        except TemporaryConflictError as e:  # e.g. the loop flew past the splice meanwhile
            return mav.MAV_RESULT_TEMPORARILY_REJECTED, str(e)
        except ServiceError as e:
            return mav.MAV_RESULT_DENIED, str(e)
        text = st.get("notice") if notice and isinstance(st, dict) else None
        return mav.MAV_RESULT_ACCEPTED, text or ""

    def land(self) -> tuple[int, str]:
        if self.farm_active:
            return mav.MAV_RESULT_DENIED, FARM_BUSY
        if not self.flying or self.flight_id is None:
            return mav.MAV_RESULT_DENIED, "not flying"
        return self._call(self.service.land_now, self.flight_id, notice=True)

    def divert(self, make_tail: Callable[[Limits], Tail]) -> tuple[int, str]:
        """Re-plan the rest of the flight (:mod:`server.mavlink.divert`) through the service."""
        if self.farm_active:
            return mav.MAV_RESULT_DENIED, FARM_BUSY
        if not self.flying or self.flight_id is None:
            return mav.MAV_RESULT_DENIED, "not flying"
        p = self.params
        lim = Limits(
            speed_mps=p.value("MIS_CRUISE_MPS"),
            accel_mps2=p.value("MIS_ACC_MPS2"),
            jerk_pulse_s=p.value("MIS_JERK_S"),
            descent_rate_mps=p.value("MIS_DESC_MPS"),
            hold_s=p.value("MIS_HOLD_S"),
            envelope=airframe_of(p.airframe).envelope,
        )
        try:
            tail = make_tail(lim)
        except DivertError as e:
            return mav.MAV_RESULT_DENIED, str(e)

        def build(p0: Any, v0: Any, a0: Any, psi: float, rate_hz: float) -> Any:
            return divert_reference(p0, v0, a0, psi, tail, lim, rate_hz)

        return self._call(self.service.divert_flight, self.flight_id, build, notice=True)

    def pause(self, pause: bool) -> tuple[int, str]:
        """Pause or continue the flight, or the whole farm (its fleet clock and every
        flying sortie at once: :meth:`FarmRunner.pause`)."""
        if self.farm_active and self.farm_id is not None:
            farms = self.service.farms
            r = self._call(farms.pause if pause else farms.resume, self.farm_id)
            self._next_farm_poll_s = -math.inf  # its STATUSTEXT now
            self._poll_farm()
            return r
        if not self.flying or self.flight_id is None:
            return mav.MAV_RESULT_DENIED, "not flying"
        fn = self.service.pause_flight if pause else self.service.resume_flight
        return self._call(fn, self.flight_id)

    def terminate(self) -> tuple[int, str]:
        """DO_FLIGHTTERMINATION: abort the farm (its flying sorties end where they are,
        the others never start: :meth:`FarmRunner.abort`) or the flight, now."""
        if self.farm_active and self.farm_id is not None:
            r = self._call(self.service.farms.abort, self.farm_id)
            self._next_farm_poll_s = -math.inf
            self._poll_farm()
            return r
        if not self.flying or self.flight_id is None:
            return mav.MAV_RESULT_DENIED, "not flying"
        return self._call(self.service.abort_flight, self.flight_id)

    # ------------------------------------------------------------------ state
    def _poll_farm(self) -> None:
        """Follow the farm's state (every :data:`FARM_POLL_S`); queue a STATUSTEXT per
        change: planning, flying, paused, done (the fleet report's headline numbers),
        aborted, failed (the reason). Disarms when the farm has ended."""
        now = self.clock.now()
        if self.farm_id is None or self.farm_state in FARM_ENDED or now < self._next_farm_poll_s:
            return
        self._next_farm_poll_s = now + FARM_POLL_S
        try:
            st = self.service.farms.status(self.farm_id)
        except ServiceError:
            st = {"state": "aborted"}
        state = str(st["state"])
        if state == self.farm_state or state == "reporting":
            return
        self.farm_state = state
        self._notes += farm_notes(st)
        if state in FARM_ENDED:
            self.armed = False

    def update(self) -> list[int]:
        """Poll the flight; returns the seqs of the items reached since the last call."""
        self._poll_farm()
        if self.flight_id is None:
            return []
        try:
            snap = self.service.telemetry(self.flight_id)
        except ServiceError:
            snap = {**self._last_snap, "state": "aborted"}
        t = snap.get("t_s")
        if t is not None and self._last_t_s is not None and t > self._last_t_s:
            amps = (snap.get("power_W") or 0.0) / max(self.battery_V, 1e-3)
            self.consumed_mAh += amps * (t - self._last_t_s) / 3.6
        self._last_t_s = t if t is not None else self._last_t_s
        was_flying = self._last_snap.get("state") not in ENDED
        self._last_snap = snap
        if was_flying and snap.get("state") in ENDED:
            self.armed = False  # auto-disarm once, when the flight ends
        return self._progress(t, snap.get("p_W_m"))

    def _missed_after_s(self, seg: int) -> float:
        """End of the first block after ``seg`` that lasts (its hold, or the next move), s."""
        ends = self._seg_end_s
        for k in range(seg + 1, len(ends)):
            if ends[k] > ends[seg]:
                return ends[k]
        return ends[-1]

    def _progress(self, t_s: float | None, p_W_m: Any = None) -> list[int]:
        """Items reached by now: the reference has arrived (its block has ended) and, for a
        waypoint, the vehicle is within the item's acceptance radius. A waypoint still not
        within it when the next block ends is passed over without MISSION_ITEM_REACHED."""
        plan = self._flown
        if plan is None or t_s is None:
            return []
        new: list[int] = []
        for seq, seg in sorted(plan.reached_segment.items()):
            if seq in self._passed or seg >= len(self._seg_end_s):
                continue
            if t_s < self._seg_end_s[seg] - 1e-6:
                continue
            target = plan.targets.get(seq)
            if target is not None:
                point, acc = target
                close = p_W_m is not None and math.dist(point, p_W_m) <= acc
                if not close:
                    if t_s >= self._missed_after_s(seg):
                        self._passed.add(seq)  # missed: skipped, not reported
                    continue
            self._passed.add(seq)
            self.reached.append(seq)
            new.append(seq)
        pending = [s for s in plan.reached_segment if s not in self._passed]
        self.current_seq = min(pending) if pending else len(self.items)
        return new

    @property
    def battery_V(self) -> float:
        return airframe_of(self.params.airframe).battery_V

    @property
    def mav_type(self) -> int:
        """The airframe's MAV_TYPE (:meth:`sim.airframes.base.Airframe.mavlink`):
        VTOL_TAILSITTER_QUADROTOR (20, older name VTOL_QUADROTOR) for the annular wing,
        VTOL_TAILSITTER_DUOROTOR (19, VTOL_DUOROTOR) for the delta wing."""
        return airframe_of(self.params.airframe).mavlink().mav_type

    def time_boot_ms(self) -> int:
        return int((self.clock.now() - self._boot) * 1e3) & 0xFFFFFFFF

    def view(self) -> VehicleView:
        snap = self._last_snap if self.flight_id is not None else {}
        if snap.get("state") in ENDED:  # keep showing where it stands, on the ground
            snap = {**snap, "phase": "landed", "v_W_mps": [0.0, 0.0, 0.0]}
        rest = float(self.params.value("ENV_REST_H"))
        return VehicleView(
            time_boot_ms=self.time_boot_ms(),
            snap=snap,
            home=self.home,
            mav_type=self.mav_type,
            armed=self.armed,
            flying_mission=self.flying,
            n_rotors=airframe_of(self.params.airframe).n_rotors,
            battery_V=self.battery_V,
            battery_remaining=max(0.0, 1.0 - self.consumed_mAh / BATTERY_CAPACITY_MAH),
            consumed_mAh=self.consumed_mAh,
            mission_seq=self.current_seq,
            mission_total=len(self.items),
            rest_height_m=rest,
        )


def farm_notes(st: dict[str, Any]) -> list[tuple[str, int]]:
    """STATUSTEXTs (at most 50 characters each, MAV_SEVERITY) of a farm that has just
    entered ``st["state"]`` (a :meth:`FarmRunner.status`)."""
    state = st["state"]
    info, warn = mav.MAV_SEVERITY_INFO, mav.MAV_SEVERITY_WARNING
    if state == "planning":
        n = st.get("n_vehicles")
        return [(f"farm planning: {n} vehicles", info)]
    if state == "flying":
        planned = st.get("planned_farm_time_s")
        return [(f"farm flying: {planned:.0f} s planned" if planned else "farm flying", info)]
    if state == "paused":
        return [("farm paused", info)]
    if state == "failed":
        why = (st.get("error") or {}).get("detail") or "unknown"
        return [(f"farm failed: {why}", mav.MAV_SEVERITY_ERROR)]
    rep = st.get("report") or {}
    if state == "aborted":
        return [("farm aborted", warn)]
    if not rep:
        return [("farm done", info)]
    met = rep.get("requirement_met")
    return [
        (f"farm done: {rep['farm_time_s']:.0f} s, {rep['crashes']} crashes", info),
        (f"farm clearance {_num(rep.get('min_clearance_m'))} m", info),
        (f"farm separation {_num(rep.get('min_separation_flown_m'))} m", info),
        (f"farm coverage {_num(rep.get('min_coverage_fraction'), 3)}", info),
        (f"farm requirement {'met' if met else 'NOT met'}", info if met else warn),
    ]


def _num(x: Any, digits: int = 2) -> str:
    return "-" if x is None else f"{float(x):.{digits}f}"
