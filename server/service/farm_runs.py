"""Live farms: a ``farm_inspection`` mission flown by a fleet of live flights.

:meth:`FarmRunner.start` checks the request (the stored mission is a farm, the airframe
has a power model, the wind is known, the fleet fits in the free flight slots), then a
worker thread plans the farm once (:func:`missions.farm_plan.plan_farm_mission`: the same
plan as ``twin farm``, kept for the next start of the same mission and airframe) and flies
it: each vehicle's sorties in order, each sortie one live flight of the server (its own
MAVLink system, a member of the console's fleet, its own recording in the normal format,
rows of :class:`~server.storage.repositories.FlightStore` in state ``scheduled`` until it
takes off) on the real-time loop. The fleet clock of the plan's separation proof is a run
of the loop (:class:`~server.realtime.farm_clock.FarmClockRun`), which launches every
sortie at its planned start in lockstep with the others, so speed factor, pause and
resume act on the farm as on one flight. A vehicle that crashes or is aborted flies no
further sortie. When every vehicle is done the fleet report is built from the live
recordings (:func:`sim.turbine.fleet_report.fleet_report`, the keys of ``twin farm
--json``'s report; each sortie placed at its actual start on the fleet clock, which is its
planned start unless it was launched late).

Farms live in memory (a restarted server lists none; their flights and recordings stay).
Pause or abort a farm, not one of its flights: a flight paused alone leaves the fleet
clock, and the separation proof no longer describes what flies.
"""

from __future__ import annotations

import collections
import dataclasses
import json
import logging
import math
import threading
import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from missions.errors import MissionError
from missions.farm_flight import sortie_flight_plan, sortie_seed
from missions.farm_plan import plan_farm_mission, power_curve
from missions.farm_schema import FarmInspectionMission
from missions.scenarios import load_scenario
from missions.turbine_plan import check_turbine_envelope
from server.realtime.clock import RunClock, check_speed_factor
from server.realtime.farm_clock import FarmClockRun, Launch
from server.service.errors import (
    BadInputError,
    ConflictError,
    LimitError,
    NotFoundError,
    ServiceError,
)
from server.service.flight_factory import FlightSpec, check_wind_scenario, run_of_plan
from server.service.mission_upload import FARM_KIND, mission_error, validate_stored_mission
from server.storage.repositories import new_id
from sim import airframes
from sim.recording import read_recording
from sim.turbine.camera import CameraModel
from sim.turbine.farm_planner import FarmPlan
from sim.turbine.fleet_report import SortieFlown, fleet_report, sortie_flown

if TYPE_CHECKING:
    from server.service.twin_service import TwinService

log = logging.getLogger("twin.farms")
DEFAULT_EXAMPLE = "farm_inspection.json"
"""The example a start without ``mission_id`` or ``example`` flies (3 vehicles, 6 turbines)."""
PLAN_CACHE_SIZE = 2
"""Farm plans kept (one per mission content and airframe)."""
POLL_S = 0.25
"""Longest wait of a farm's worker between looks at its fleet clock, s."""
WARM_UP_WAIT_S = 300.0
FARM_STATES = ("planning", "flying", "paused", "reporting", "done", "aborted", "failed")



def live_speed_factor(speed_factor: float | None) -> float:
    """A farm's speed factor, checked: it flies live (0.1x to 10x), never as fast as
    possible; raises :class:`BadInputError` naming ``speed_factor``."""
    try:
        speed = check_speed_factor(speed_factor)
    except ValueError as e:
        raise BadInputError(str(e), field="speed_factor") from None
    if speed is None:
        raise BadInputError(
            "field 'speed_factor': a farm flies live, at 0.1x to 10x (null is for replays)",
            field="speed_factor",
        )
    return speed

@dataclass
class VehicleProgress:
    """One vehicle of a live farm."""

    name: str
    n_sorties: int
    sortie: int = 0  # index of the sortie flying or next (n_sorties when done)
    state: str = "waiting"  # waiting | flying | paused | landing | battery swap | done | ...
    flight_ids: list[str] = field(default_factory=list)
    flown: list[tuple[int, str, float, bool, str, float]] = field(default_factory=list)
    """(sortie index, flight id, actual start on the fleet clock s, crashed, reason,
    largest drift from the fleet clock s)."""


@dataclass
class Farm:
    """A live farm run (what :meth:`FarmRunner.status` reports)."""

    id: str
    mission_id: str
    mission: FarmInspectionMission
    airframe: str
    wind_scenario: str
    seed: int
    speed_factor: float
    state: str = "planning"
    error: dict[str, Any] | None = None
    plan: FarmPlan | None = None  # dropped when the farm ends (the plan cache keeps two)
    planned_farm_time_s: float | None = None
    single_vehicle_time_s: float | None = None
    clock_run: FarmClockRun | None = None
    vehicles: list[VehicleProgress] = field(default_factory=list)
    report: dict[str, Any] | None = None
    created_unix_s: float = field(default_factory=time.time)
    ended_unix_s: float | None = None
    plan_wall_s: float | None = None
    fly_started_s: float | None = None  # the loop's clock
    fly_wall_s: float | None = None
    abort_requested: bool = False

    @property
    def active(self) -> bool:
        return self.state in ("planning", "flying", "paused")


class _PlanCache:
    """Farm plans by (airframe, mission content), least recently used dropped."""

    def __init__(self, size: int) -> None:
        self.size = size
        self._plans: collections.OrderedDict[tuple[str, str], FarmPlan] = collections.OrderedDict()
        self._lock = threading.Lock()

    def get(self, m: FarmInspectionMission, airframe: str) -> FarmPlan:
        key = (airframe, json.dumps(m.model_dump(mode="json"), sort_keys=True))
        with self._lock:
            if key in self._plans:
                self._plans.move_to_end(key)
                return self._plans[key]
        plan = plan_farm_mission(m, airframe)
        with self._lock:
            self._plans[key] = plan
            while len(self._plans) > self.size:
                self._plans.popitem(last=False)
        return plan


PLANS = _PlanCache(PLAN_CACHE_SIZE)


def finite(obj: Any) -> Any:
    """``obj`` with NaN and infinities as ``None`` and numpy scalars as Python numbers
    (JSON for the REST answer)."""
    if isinstance(obj, dict):
        return {k: finite(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [finite(v) for v in obj]
    if isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


class FarmRunner:
    """The live farms of one :class:`~server.service.twin_service.TwinService`.

    Parameters
    ----------
    svc : TwinService
        Its loop, stores, data directory and settings; flights it starts are registered
        with :meth:`TwinService.register_run`.
    """

    def __init__(self, svc: TwinService) -> None:
        self.svc = svc
        self._farms: dict[str, Farm] = {}
        self._lock = threading.RLock()

    # ------------------------------------------------------------------ requests
    def start(
        self,
        *,
        mission_id: str | None = None,
        example: str | None = None,
        airframe: str = "white",
        wind_scenario: str = "calm",
        seed: int = 0,
        speed_factor: float | None = 1.0,
    ) -> dict[str, Any]:
        """Check a farm start and begin planning it (a worker thread); its status.

        Raises
        ------
        BadInputError
            Naming ``mission_id`` (not a farm), ``example``, ``airframe`` (unknown, or no
            power model: the delta wing), ``wind_scenario``, ``speed_factor`` or a mission
            field outside the airframe's envelope.
        NotFoundError
            No such mission or example.
        LimitError
            ``vehicles``: more vehicles than free flight slots (HTTP 429).
        """
        if mission_id is not None and example is not None:
            raise BadInputError(
                "field 'example': give mission_id or example, not both", field="example"
            )
        if mission_id is None:
            try:
                mission_id = self.svc.ensure_example_mission(example or DEFAULT_EXAMPLE)
            except NotFoundError as e:
                raise NotFoundError(e.message, field="example") from None
        stored = self.svc.get_mission(mission_id)
        kind = stored["content"].get("kind")
        if kind != FARM_KIND:
            raise BadInputError(
                f"field 'mission_id': mission {mission_id!r} is of kind {kind!r}, not "
                f"{FARM_KIND!r} (fly it with POST /api/v1/flights)",
                field="mission_id",
            )
        m = validate_stored_mission(stored["content"], f"mission {mission_id}")
        assert isinstance(m, FarmInspectionMission)
        try:
            af = airframes.get_airframe(airframe)
        except airframes.AirframeError as e:
            raise BadInputError(str(e), field="airframe") from None
        try:
            power_curve(af.name)
            check_turbine_envelope(m, af.envelope)
        except MissionError as e:
            raise mission_error(e) from None
        check_wind_scenario(wind_scenario)
        speed = live_speed_factor(speed_factor)
        with self._lock:
            limit = self.svc.settings.max_concurrent_flights
            free = limit - self.svc.flight_slots_used()
            if m.vehicles > free:
                raise LimitError(
                    f"field 'vehicles': the farm flies {m.vehicles} vehicles at once, "
                    f"{max(0, free)} of the server's {limit} flight slots are free "
                    "(max_concurrent_flights)",
                    field="vehicles",
                    status=429,
                )
            farm = Farm(new_id("farm"), mission_id, m, af.name, wind_scenario, seed, speed)
            self._farms[farm.id] = farm
        threading.Thread(
            target=self._work, args=(farm,), name=f"twin-{farm.id}", daemon=True
        ).start()
        return self.status(farm.id)

    def _farm(self, farm_id: str) -> Farm:
        f = self._farms.get(farm_id)
        if f is None:
            raise NotFoundError(f"no farm with id {farm_id!r}", field="farm_id")
        return f

    def list(self) -> list[dict[str, Any]]:
        return [self.status(fid) for fid in list(self._farms)]

    def status(self, farm_id: str) -> dict[str, Any]:
        """Progress of a farm: per vehicle sortie i of n and state; the report when done."""
        f = self._farm(farm_id)
        cr = f.clock_run
        with self.svc.loop.lock:
            fleet_t = cr.t_s if cr is not None else 0.0
            state = f.state
            if state in ("flying", "paused") and cr is not None:
                state = "paused" if cr.clock.paused else "flying"
            vehicles = [self._vehicle_status(f, i, v) for i, v in enumerate(f.vehicles)]
        return finite(
            {
                "id": f.id,
                "state": state,
                "mission_id": f.mission_id,
                "mission_name": f.mission.name,
                "airframe": f.airframe,
                "wind_scenario": f.wind_scenario,
                "seed": f.seed,
                "speed_factor": cr.clock.speed_factor if cr is not None else f.speed_factor,
                "n_vehicles": int(f.mission.vehicles),
                "n_turbines": len(f.mission.turbines),
                "fleet_t_s": fleet_t,
                "planned_farm_time_s": f.planned_farm_time_s,
                "single_vehicle_time_s": f.single_vehicle_time_s,
                "plan_wall_s": f.plan_wall_s,
                "fly_wall_s": f.fly_wall_s,
                "vehicles": vehicles,
                "error": f.error,
                "report": f.report,
                "created_unix_s": f.created_unix_s,
                "ended_unix_s": f.ended_unix_s,
            }
        )

    def _vehicle_status(self, f: Farm, i: int, v: VehicleProgress) -> dict[str, Any]:
        """(under the loop lock)"""
        cr = f.clock_run
        state, flight = v.state, None
        if cr is not None and i in cr.flying:
            run = cr.flying[i].run
            state, flight = run.state, run.run_id
        elif cr is not None and i in cr.pending:
            state = "waiting" if v.sortie == 0 else "battery swap"
            flight = cr.pending[i].run.run_id
        return {
            "name": v.name,
            "sortie": min(v.sortie + 1, v.n_sorties),
            "n_sorties": v.n_sorties,
            "sorties_flown": len(v.flown),
            "state": state,
            "flight_id": flight,
            "flight_ids": list(v.flight_ids),
        }

    def pause(self, farm_id: str) -> dict[str, Any]:
        return self._set_paused(farm_id, True)

    def resume(self, farm_id: str) -> dict[str, Any]:
        return self._set_paused(farm_id, False)

    def _set_paused(self, farm_id: str, paused: bool) -> dict[str, Any]:
        f = self._farm(farm_id)
        cr = f.clock_run
        if f.state not in ("flying", "paused") or cr is None:
            raise ConflictError(f"farm {farm_id!r} is {f.state}, not flying", field="farm_id")
        loop = self.svc.loop
        with loop.lock:
            now = loop.now()
            runs: list[Any] = [cr, *(ln.run for ln in cr.flying.values())]
            for r in runs:
                (r.clock.pause if paused else r.clock.resume)(now, r.k)
        for ln in list(cr.flying.values()):
            self.svc.flights.update(ln.run.run_id, state=ln.run.state)
        return self.status(farm_id)

    def set_speed(self, farm_id: str, speed_factor: float | None) -> dict[str, Any]:
        """Change the speed factor of the fleet clock and of every flying sortie at once."""
        f = self._farm(farm_id)
        cr = f.clock_run
        speed = live_speed_factor(speed_factor)
        f.speed_factor = speed
        if cr is not None:
            loop = self.svc.loop
            with loop.lock:
                now = loop.now()
                runs: list[Any] = [cr, *(ln.run for ln in cr.flying.values())]
                for r in runs:
                    r.clock.set_speed(now, r.k, speed)
        return self.status(farm_id)

    def abort(self, farm_id: str) -> dict[str, Any]:
        """Stop the farm now: its flying sorties are aborted (their recordings keep what
        was flown), the scheduled ones never start."""
        f = self._farm(farm_id)
        if not f.active:
            raise ConflictError(f"farm {farm_id!r} has ended ({f.state})", field="farm_id")
        self._abort(f)
        return self.status(farm_id)

    def _abort(self, f: Farm) -> None:
        f.abort_requested = True
        cr = f.clock_run
        flying: list[Launch] = []
        if cr is not None:
            with self.svc.loop.lock:
                cr.aborted = True
                self.svc.loop.remove(cr.run_id)
                flying = list(cr.flying.values())
            cr.changed.set()
        for ln in flying:
            try:
                self.svc.abort_flight(ln.run.run_id)  # recording closed, row updated now
            except ServiceError:  # ended meanwhile, or launched a moment ago (not yet
                with self.svc.loop.lock:  # registered): the loop finishes it next tick
                    ln.run.aborted = True
        if f.state in ("planning", "flying", "paused"):
            f.state = "aborted"
            f.ended_unix_s = time.time()

    def abort_all(self) -> None:
        """Abort every active farm (``/sim/reset``, shutdown)."""
        for f in list(self._farms.values()):
            if f.active:
                self._abort(f)

    def reserved_slots(self) -> int:
        """Flight slots active farms hold and their flights do not use now (a farm holds
        one per vehicle until it ends)."""
        n = 0
        for f in list(self._farms.values()):
            if not f.active:
                continue
            cr = f.clock_run
            n += max(0, int(f.mission.vehicles) - (len(cr.flying) if cr is not None else 0))
        return n

    def farm_of_flight(self, flight_id: str) -> str | None:
        """The active farm flying ``flight_id`` (one of its sorties), if any."""
        for f in list(self._farms.values()):
            if f.active and any(flight_id in v.flight_ids for v in f.vehicles):
                return f.id
        return None

    def sortie_reference_W_m(self, flight_id: str) -> np.ndarray | None:
        """Reference positions (n, 3) of the sortie flown by ``flight_id``, m; ``None`` if
        it is not a farm's sortie (the console draws it)."""
        for f in list(self._farms.values()):
            if f.plan is None:
                continue
            for vp, v in zip(f.plan.vehicles, f.vehicles, strict=False):
                if flight_id in v.flight_ids:
                    si = v.flight_ids.index(flight_id)
                    return np.asarray(vp.sorties[si].plan.reference.p_W_m)
        return None

    # ------------------------------------------------------------------ worker
    def _work(self, f: Farm) -> None:
        try:
            self._fly(f)
        except Exception as e:  # the farm says why; the thread must not die silently
            log.exception("farm %s failed", f.id)
            f.error = {"detail": e.message if isinstance(e, ServiceError) else str(e),
                       "field": getattr(e, "field", None)}  # fmt: skip
            self._abort(f)
            f.state = "failed"
        finally:
            if f.ended_unix_s is None:
                f.ended_unix_s = time.time()

    def _fly(self, f: Farm) -> None:
        t0 = time.perf_counter()
        try:
            plan = PLANS.get(f.mission, f.airframe)
        except MissionError as e:
            err = mission_error(e)
            f.error = {"detail": err.message, "field": err.field}
            f.state = "failed"
            return
        f.plan_wall_s = time.perf_counter() - t0
        f.plan = plan
        f.planned_farm_time_s = plan.makespan_s
        f.single_vehicle_time_s = plan.single_vehicle_time_s
        f.vehicles = [VehicleProgress(v.name, len(v.sorties)) for v in plan.vehicles]
        if not self.svc.wait_ready(WARM_UP_WAIT_S):
            raise ConflictError("the simulator kernel is still being compiled; retry shortly")
        af = airframes.get_airframe(f.airframe)
        af.warm_up()  # loaded once per process (numba cache): never in the loop thread
        if f.abort_requested:
            return
        scenario = None if f.wind_scenario == "calm" else load_scenario(f.wind_scenario)
        first = {i: self._prepare(f, i, 0, scenario) for i, v in enumerate(plan.vehicles)
                 if v.sorties}  # fmt: skip
        loop = self.svc.loop
        dt_s = next(iter(first.values())).run.clock.dt_s if first else 0.002
        cr = FarmClockRun(
            f.id,
            RunClock(dt_s, loop.now(), 0, f.speed_factor),
            lambda run: loop.add(run, due_from_now=False),
            self.svc.settings.max_catch_up_s,
        )
        with loop.lock:
            if f.abort_requested:
                self._drop_pending(first.values())
                return
            cr.pending.update(first)
            f.clock_run = cr
            f.state = "flying"
            f.fly_started_s = loop.now()
            loop.add(cr)
        for i, v in enumerate(f.vehicles):
            if i not in first:
                v.state = "done"
        while True:
            cr.changed.wait(POLL_S)
            cr.changed.clear()
            with loop.lock:
                launched, ended = cr.take_events()
            for ln in launched:
                self._launched(f, ln)
            for ln in ended:
                self._ended(f, ln, scenario)
            if f.abort_requested:
                with loop.lock:
                    pend = list(cr.pending.values())
                    cr.pending.clear()
                self._drop_pending(pend)
                break
            with loop.lock:  # a sortie that ended while the last ones were handled is
                busy = bool(cr.pending or cr.flying or cr.launched or cr.ended)  # not done
            if not busy:
                break
        f.fly_wall_s = loop.now() - (f.fly_started_s or loop.now())
        with loop.lock:
            cr.complete = True
        if any(v.flown for v in f.vehicles):
            if not f.abort_requested:
                f.state = "reporting"
            f.report = self._report(f)
        if not f.abort_requested:
            f.state = "done"
        f.ended_unix_s = time.time()
        f.plan = None

    def _prepare(self, f: Farm, vi: int, si: int, scenario: Any) -> Launch:
        """Build sortie ``si`` of vehicle ``vi`` (session, recording, a ``scheduled`` row)."""
        assert f.plan is not None
        v = f.plan.vehicles[vi]
        s = v.sorties[si]
        af = airframes.get_airframe(f.airframe)
        seed = sortie_seed(f.seed, vi, si)
        spec = FlightSpec(mission=f.mission, airframe=af.name, wind_scenario=f.wind_scenario,
                          seed=seed, speed_factor=f.speed_factor)  # fmt: skip
        fid = new_id("f")
        name = f"{f.mission.name} {v.name} sortie {si + 1}/{len(v.sorties)}"
        run = run_of_plan(
            spec, af, sortie_flight_plan(s), scenario, fid, self.svc.data.recording_path(fid),
            wall_s=self.svc.loop.now(), flush_period_s=self.svc.settings.recording_flush_period_s,
            extra_meta={"mission_id": f.mission_id, "farm_id": f.id, "vehicle": v.name,
                        "sortie": si, "fleet_start_s": s.start_s},
            flush_phase_s=self.svc.settings.recording_flush_period_s * (vi % 8) / 8.0,
            mission_name=name,
        )  # fmt: skip
        self.svc.flights.add(
            id=fid, mission_id=f.mission_id, mission_name=name, airframe=af.name,
            wind_scenario=f.wind_scenario, seed=seed, estimator=spec.estimator,
            allocation=spec.allocation, state="scheduled", recording_id=fid,
            duration_s=run.duration_s,
        )  # fmt: skip
        f.vehicles[vi].flight_ids.append(fid)
        return Launch(vi, si, run, round(s.start_s / run.clock.dt_s))

    def _drop_pending(self, launches: Any) -> None:
        """Sorties prepared and never flown: rows ``aborted``, empty files removed."""
        for ln in launches:
            ln.run.aborted = True
            ln.run.close()
            self.svc.data.recording_path(ln.run.run_id).unlink(missing_ok=True)
            self.svc.flights.update(
                ln.run.run_id, state="aborted", recording_id=None,
                crash_reason="farm aborted before this sortie", ended_unix_s=time.time(),
            )  # fmt: skip

    def _launched(self, f: Farm, ln: Launch) -> None:
        run = ln.run
        self.svc.register_run(run)
        row = self.svc.flights.get(run.run_id) or {}
        self.svc.recordings.add(run.run_id, run.run_id, f.airframe,
                                str(row.get("mission_name", f.mission.name)))  # fmt: skip
        self.svc.flights.update(run.run_id, state="flying")
        v = f.vehicles[ln.vehicle]
        v.sortie, v.state = ln.sortie, "flying"

    def _ended(self, f: Farm, ln: Launch, scenario: Any) -> None:
        run = ln.run
        deadline = time.monotonic() + 10.0
        while not run.closed and time.monotonic() < deadline:  # the loop closes it next
            time.sleep(0.01)
        assert f.plan is not None and ln.fleet_start_k is not None
        v = f.vehicles[ln.vehicle]
        crashed = bool(run.session.crashed)
        dt = run.clock.dt_s
        why = str(run.session.crash_reason or "")
        v.flown.append(
            (ln.sortie, run.run_id, ln.fleet_start_k * dt, crashed, why, ln.max_drift_k * dt)
        )
        n = len(f.plan.vehicles[ln.vehicle].sorties)
        if run.state != "landed" or crashed:
            v.state, v.sortie = ("crashed" if crashed else run.state), n
            return
        if ln.sortie + 1 >= n or f.abort_requested:
            v.state, v.sortie = "done", n
            return
        nxt = self._prepare(f, ln.vehicle, ln.sortie + 1, scenario)
        v.sortie, v.state = ln.sortie + 1, "battery swap"
        with self.svc.loop.lock:
            if f.clock_run is not None and not f.clock_run.finished:
                f.clock_run.pending[ln.vehicle] = nxt
                return
        self._drop_pending([nxt])

    # ------------------------------------------------------------------ report
    def _report(self, f: Farm) -> dict[str, Any]:
        """The fleet report of the flown sorties (keys of ``twin farm --json``'s report)."""
        assert f.plan is not None
        af = airframes.get_airframe(f.airframe)
        cam = CameraModel()
        flown: list[list[SortieFlown]] = []
        flights: list[list[tuple[str, float]]] = []
        for vp, v in zip(f.plan.vehicles, f.vehicles, strict=True):
            out, ids = [], []
            for si, fid, start_s, crashed, why, drift_s in v.flown:
                rec = read_recording(self.svc.data.recording_path(fid))
                s = dataclasses.replace(vp.sorties[si], start_s=start_s)
                out.append(sortie_flown(s, rec.columns, crashed, why, af.half_span_m, cam))
                ids.append((fid, drift_s))
            flown.append(out)
            flights.append(ids)
        rep = fleet_report(f.plan, flown)
        for vr, ids in zip(rep["vehicles"], flights, strict=True):
            for sr, (fid, drift_s) in zip(vr["sorties"], ids, strict=True):
                sr["flight_id"] = sr["recording_id"] = fid
                sr["lockstep_drift_max_s"] = drift_s
        complete = all(len(v.flown) == v.n_sorties for v in f.vehicles)
        rep.update(
            {
                "mission": f.mission.name,
                "mission_id": f.mission_id,
                "airframe": f.airframe,
                "wind": None if f.wind_scenario == "calm" else f.wind_scenario,
                "seed": f.seed,
                "plan_wall_s": f.plan_wall_s,
                "fly_wall_s": f.fly_wall_s,
                "live": True,
                "farm_id": f.id,
                "speed_factor": f.speed_factor,
                "all_sorties_flown": complete,
                "lockstep_drift_max_s": max(
                    (x[5] for v in f.vehicles for x in v.flown), default=0.0
                ),
            }
        )
        if not complete:
            rep["requirement_met"] = False
        return finite(rep)
