"""The service layer of the twin server: one object every front end calls.

:class:`TwinService` owns the data directory (SQLite metadata + recording files), the
real-time loop and its runs (live flights and replays), telemetry and campaigns. Its
methods take and return plain Python values (dicts with units in the key names) and raise
:mod:`server.service.errors`; nothing here knows about HTTP, so the REST API, the viser
console and the MAVLink endpoint share it. Thread-safe: REST handlers call it from a
thread pool while the loop thread steps the runs.
"""

from __future__ import annotations

import logging
import threading
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import sim
from missions.compile import check_envelope, compile_mission, mission_segments
from missions.errors import MissionError
from missions.schema import (
    THESIS_KINDS,
    CircleMission,
    FlightMission,
    LineMission,
    ThesisScenario,
    TurbineInspectionMission,
)
from server.realtime.clock import WALL_CLOCK, Clock, RunClock, check_speed_factor
from server.realtime.heap import GcPauses, freeze_long_lived
from server.realtime.loop import RealtimeLoop
from server.realtime.runs import FlightRun, ReplayRun
from server.service import example_missions
from server.service.campaigns import CampaignRunner, summarise
from server.service.diagnoses import DiagnosisRunner
from server.service.errors import (
    BadInputError,
    ConflictError,
    LimitError,
    NotFoundError,
    ServiceError,
    TemporaryConflictError,
)
from server.service.estimator_health import run_estimator_health
from server.service.farm_runs import FarmRunner
from server.service.flight_factory import (
    ESTIMATORS,
    FlightSpec,
    build_flight_run,
    check_spec,
    compile_for,
    plan_for,
    plan_ready,
    wind_scenarios,
)
from server.service.land_now import land_now_reference
from server.service.mission_upload import (
    StoredMission,
    decode_mission,
    is_farm,
    load_stored,
    mission_error,
    validate_mission_data,
    validate_stored_mission,
)
from server.settings import TwinSettings
from server.storage.database import SCHEMA_VERSION, Database
from server.storage.layout import DataDir, PathEscapeError
from server.storage.repositories import (
    CampaignStore,
    FlightStore,
    MissionStore,
    RecordingStore,
    new_id,
)
from sim import airframes
from sim.airframes.base import ReplanRefusedError
from sim.recording import RecordingFormatError, read_recording
from sim.recording.format import MAGIC
from sim.trajectory.reference import (
    PHASE_GROUND,
    PHASE_LANDED,
    PHASE_LANDING,
    ReferenceTrajectory,
    sample_segments,
)

log = logging.getLogger("twin.service")
CLOSE_COMPILE_WAIT_S = 300.0
"""Longest wait of :meth:`TwinService.close` for a kernel compile in progress, s (one
airframe's kernels compile in ~1 min on these machines; the wait only ever happens on the
first start after an edit of sim/ or on a fresh machine)."""
Run = FlightRun | ReplayRun
WARM_UP_WAIT_S = 300.0
_KEEP_FINISHED = 8  # ended runs kept in memory for their last telemetry
FLUSH_PHASES = 8
"""Flush offsets flights are spread over (:meth:`TwinService._flush_phase_s`)."""
_HEALTH_MEMO_SIZE = 256


class TwinService:
    """Missions, flights, telemetry, recordings, replays and campaigns of one server.

    Parameters
    ----------
    settings : TwinSettings
        Data directory, limits, loop timing.
    clock : Clock, optional
        Time source of the real-time loop (the wall clock by default; tests pass a
        :class:`~server.realtime.clock.ManualClock` and start with ``loop_thread=False``).
    """

    def __init__(self, settings: TwinSettings, clock: Clock = WALL_CLOCK) -> None:
        self.settings = settings
        self.data = DataDir(settings.data_dir).ensure()
        self.db = Database(self.data.database)
        self.missions = MissionStore(self.db)
        self.flights = FlightStore(self.db)
        self.recordings = RecordingStore(self.db)
        self.campaign_store = CampaignStore(self.db)
        self.campaigns = CampaignRunner(self.campaign_store)
        self.diagnoses = DiagnosisRunner(self.data)
        self.loop = RealtimeLoop(
            settings.tick_period_s,
            settings.max_catch_up_s,
            on_finished=self._on_finished,
            clock=clock,
            fleet_tick_period_s=settings.fleet_tick_period_s,
            fleet_threshold_runs=settings.fleet_threshold_runs,
        )
        self._runs: dict[str, Run] = {}
        self._planning: dict[str, FlightSpec] = {}  # flights in state "planning"
        self._started = 0
        self._health_memo: dict[str, tuple[int, Any]] = {}
        self._lock = threading.RLock()
        self.started_unix_s = time.time()
        self.ready = False
        self._ready = threading.Event()
        self._warm: dict[str, threading.Event] = {}  # airframe -> its kernels are loaded
        self._closing = threading.Event()  # close() called: warm no further airframe
        self._warm_thread: threading.Thread | None = None
        self.default_mission_id: str | None = None
        self.interrupted_at_start = self.flights.mark_interrupted()
        self.campaign_store.interrupt_running()
        self.farms = FarmRunner(self)  # farm_inspection missions flown by a live fleet
        self.gc_pauses = GcPauses()  # every collection's pause, in sim_status

    # ------------------------------------------------------------------ lifecycle
    def start(self, loop_thread: bool = True) -> None:
        """Store the default mission (``default_mission_file``, else the paper's line
        ``missions/line.json``), start the loop, and load the compiled kernel in the
        background (``health()["ready"]`` tells when; flights wait for it).

        With ``loop_thread=False`` the loop's thread is not started: the caller (a test on
        a manual clock) steps the runs with ``self.loop.tick()``."""
        path = self.settings.default_mission_file or example_missions.default_mission_path()
        self.default_mission_id = self._ensure_mission_file(path, "default_mission_file")
        self.gc_pauses.install()
        if loop_thread:
            self.loop.start()
        self._warm_thread = threading.Thread(
            target=self._warm_up_logged, name="twin-warm-up", daemon=True
        )
        self._warm_thread.start()

    def wait_ready(self, timeout_s: float | None = None) -> bool:
        """Block until the kernel is loaded; returns whether it is."""
        return self._ready.wait(timeout_s)

    def _warm_up_logged(self) -> None:
        try:
            self.warm_up()
        except Exception:
            log.exception("warming up the compiled kernel failed")

    def warm_up(self) -> None:
        """Load the compiled kernels (numba cache; compiles after an edit of sim/) before
        the first real-time flight, so that the loop thread never waits for the compiler
        (:meth:`sim.airframes.base.Airframe.warm_up`): the default airframe's first (then
        the server is ready), then every other airframe (a flight of one waits for it)."""
        names = [self.settings.default_airframe, *airframes.airframe_names()]
        for name in dict.fromkeys(names):
            if self._closing.is_set():  # shutting down: no further compile
                break
            try:
                af = airframes.get_airframe(name)
            except airframes.AirframeError:
                continue
            try:
                af.warm_up()
            finally:
                self._warm_event(name).set()
                if not self.ready:
                    self.ready = True
                    self._ready.set()
        freeze_long_lived()  # the kernels and their numba objects: never scanned again
        self.ready = True
        self._ready.set()

    def _warm_event(self, airframe: str) -> threading.Event:
        with self._lock:
            return self._warm.setdefault(airframe, threading.Event())

    def close(self, compile_wait_s: float = CLOSE_COMPILE_WAIT_S) -> None:
        """Abort running flights (their recordings are closed), stop loop and workers, and
        wait (at most ``compile_wait_s``) for a kernel compile in progress: LLVM runs
        without the GIL (llvmlite calls it through ctypes), so an interpreter that
        finalises under it can abort the process (an LLVM assertion, seen once on a fresh
        clone's first Ctrl-C)."""
        self._closing.set()
        self.farms.abort_all()
        with self.loop.lock:
            runs = [r for r in self._runs.values() if not r.finished]
            for r in runs:
                r.aborted = True
        self.loop.stop()
        for r in runs:
            self._on_finished(r)
        self.campaigns.close()
        self.diagnoses.close()
        self.db.close()
        self.gc_pauses.uninstall()
        w = self._warm_thread
        if w is not None and w.is_alive():
            log.warning(
                "shutting down: waiting up to %.0f s for the kernel compile in progress "
                "(first start after an install or an edit of sim/)",
                compile_wait_s,
            )
            w.join(compile_wait_s)

    def _ensure_mission_file(self, path: Path, field: str) -> str:
        """Id of the stored copy of mission file ``path`` (stored if not yet there)."""
        try:
            m = load_stored(path)
        except MissionError as e:
            raise BadInputError(str(e), field=field) from None
        for row in self.missions.list():
            if row["name"] == m.name and row["content"] == m.model_dump(mode="json"):
                return str(row["id"])
        return str(self._store_mission(m)["id"])

    # ------------------------------------------------------------------ missions
    def _mission_duration_s(self, m: FlightMission | ThesisScenario) -> float:
        """Duration of the mission's reference; refuses a mission no airframe can fly
        (the error names the field the default airframe's envelope rejects). A Chapter 5
        scenario lasts its ``duration_s``."""
        if m.kind in THESIS_KINDS:
            return float(m.duration_s)
        names = [
            self.settings.default_airframe,
            *(a for a in airframes.airframe_names() if a != self.settings.default_airframe),
        ]
        first: MissionError | None = None
        for name in names:
            env = airframes.get_airframe(name).envelope
            try:
                if isinstance(m, TurbineInspectionMission):  # planned, then sampled
                    return compile_mission(m, env).duration_s
                check_envelope(m, env)
                return float(sum(s.duration_s for s in mission_segments(m, env)))
            except MissionError as e:
                first = first or e
            except (ValueError, ArithmeticError) as e:
                raise BadInputError(
                    f"mission cannot be compiled: {e}", field="body", reason=str(e)
                ) from None
        assert first is not None
        raise mission_error(first)

    def _store_mission(self, m: StoredMission) -> dict[str, Any]:
        if is_farm(content := m.model_dump(mode="json")):  # a fleet: planned when started
            return self.get_mission(self.missions.add(m.name, m.kind, content, None))
        dur = self._mission_duration_s(m)
        limit = self.settings.max_mission_duration_s
        if dur > limit:
            field = (
                "laps" if isinstance(m, CircleMission)
                else "duration_s" if m.kind in THESIS_KINDS else "hover_s"
            )  # fmt: skip
            raise BadInputError(
                f"field '{field}': the mission lasts {dur:.1f} s, above the server's limit "
                f"of {limit:g} s (max_mission_duration_s)",
                field=field,
                reason=f"mission lasts {dur:.1f} s > {limit:g} s",
            )
        content = m.model_dump(mode="json")
        mid = self.missions.add(m.name, m.kind, content, dur)
        return self.get_mission(mid)

    def store_mission_model(self, m: StoredMission) -> dict[str, Any]:
        """Store an already validated mission (e.g. converted from a MAVLink plan) with
        the same envelope and duration checks as an upload (a farm: planned when it is
        started); returns the stored record."""
        return self._store_mission(m)

    def add_mission(self, body: bytes, content_type: str | None) -> dict[str, Any]:
        """Validate and store an uploaded JSON/YAML mission; returns the stored record."""
        if len(body) > self.settings.max_upload_bytes:
            raise LimitError(
                f"mission upload of {len(body)} bytes exceeds the limit of "
                f"{self.settings.max_upload_bytes} bytes",
                field="body",
                status=413,
            )
        return self._store_mission(decode_mission(body, content_type))

    def list_missions(self) -> list[dict[str, Any]]:
        return self.missions.list()

    def example_missions(self) -> list[dict[str, Any]]:
        """The example missions shipped with the twin (:mod:`.example_missions`): ``file``
        (relative to ``missions/``), ``name``, ``kind`` and ``content`` (as stored)."""
        out = []
        for f in example_missions.example_files():
            m = load_stored(example_missions.ROOT / f)
            out.append({"file": f, "name": m.name, "kind": m.kind,
                        "content": m.model_dump(mode="json")})  # fmt: skip
        return out

    def ensure_example_mission(self, file: str) -> str:
        """Id of the stored copy of example ``file`` (stored on first use, then reused).
        The thesis scenarios (``thesis/*.json``) are stored too; only the delta wing flies
        them (a start with another airframe is refused naming the airframe)."""
        path = example_missions.example_path(file)
        if path is None:
            raise NotFoundError(f"no example mission {file!r}", field="file")
        return self._ensure_mission_file(path, "file")

    def get_mission(self, mission_id: str) -> dict[str, Any]:
        m = self.missions.get(mission_id)
        if m is None:
            raise NotFoundError(f"no mission with id {mission_id!r}", field="mission_id")
        return m

    def delete_mission(self, mission_id: str) -> None:
        if not self.missions.delete(mission_id):
            raise NotFoundError(f"no mission with id {mission_id!r}", field="mission_id")

    # ------------------------------------------------------------------ flights
    def _active_flights(self) -> int:
        return sum(1 for r in self.loop.active() if isinstance(r, FlightRun))

    def prepare_flight(
        self,
        *,
        mission_id: str | None = None,
        airframe: str | None = None,
        wind_scenario: str = "calm",
    ) -> bool:
        """Whether a flight of this mission, airframe and wind would start at once (its
        plan is ready). If not, the plan is started in the background: the delta wing's
        planner takes tens of seconds, which a command thread (MAVLink) must not wait for."""
        mission_id = mission_id or self.default_mission_id
        stored = self.get_mission(mission_id or "")
        spec = FlightSpec(
            mission=validate_stored_mission(stored["content"], f"mission {mission_id}"),
            airframe=airframe or self.settings.default_airframe,
            wind_scenario=wind_scenario,
        )
        return plan_ready(spec)

    def start_flight(
        self,
        *,
        mission_id: str | None = None,
        airframe: str | None = None,
        wind_scenario: str = "calm",
        seed: int = 0,
        estimator: str = "truth",
        allocation: str = "algorithm1",
        aeroelastic_noise: bool = True,
        speed_factor: float | None = 1.0,
        wait_for_plan: bool = True,
    ) -> dict[str, Any]:
        """Start a live flight of a stored mission; returns its status.

        ``wait_for_plan=False`` (REST): if the plan is not ready (a slow planner, the delta
        wing: tens of seconds), the flight is listed at once in state ``planning`` and
        starts flying when its plan is ready (a background thread); a plan that fails
        leaves it ``aborted`` with the reason in ``crash_reason``."""
        mission_id = mission_id or self.default_mission_id
        if mission_id is None:
            raise BadInputError("field 'mission_id': missing (required)", field="mission_id")
        stored = self.missions.get(mission_id)
        if stored is None:
            raise NotFoundError(f"no mission with id {mission_id!r}", field="mission_id")
        try:
            speed = check_speed_factor(speed_factor)
        except ValueError as e:
            raise BadInputError(str(e), field="speed_factor") from None
        spec = FlightSpec(
            mission=validate_stored_mission(stored["content"], f"mission {mission_id}"),
            airframe=airframe or self.settings.default_airframe,
            wind_scenario=wind_scenario,
            seed=seed,
            estimator=estimator,
            allocation=allocation,
            aeroelastic_noise=aeroelastic_noise,
            speed_factor=speed,
        )
        check_spec(spec)
        if not self.wait_ready(WARM_UP_WAIT_S) or not self._warm_event(spec.airframe).wait(
            WARM_UP_WAIT_S
        ):
            raise ConflictError("the simulator kernel is still being compiled; retry shortly")
        if not wait_for_plan and not plan_ready(spec):
            with self._lock:
                self._check_flight_limit()
                fid = self.flights.add(
                    id=new_id("f"), mission_id=mission_id, mission_name=spec.mission.name,
                    airframe=spec.airframe, wind_scenario=spec.wind_scenario, seed=spec.seed,
                    estimator=spec.estimator, allocation=spec.allocation, state="planning",
                    recording_id=None, duration_s=0.0,
                )  # fmt: skip
                self._planning[fid] = spec
            threading.Thread(
                target=self._start_when_planned, args=(fid, spec, mission_id), daemon=True,
                name=f"plan-{fid}",
            ).start()  # fmt: skip
            return self.flight_status(fid)
        with self._lock:
            self._check_flight_limit()
            return self._launch(new_id("f"), spec, mission_id, new_row=True)

    def flight_slots_used(self) -> int:
        """Live flights flying or planning, plus the slots farms hold for their vehicles."""
        return self._active_flights() + len(self._planning) + self.farms.reserved_slots()

    def register_run(self, run: FlightRun) -> None:
        """Keep a flight run started outside :meth:`start_flight` (a farm's sortie) for its
        status and telemetry."""
        with self._lock:
            self._keep(run)

    def _check_flight_limit(self) -> None:
        n = self.flight_slots_used()
        if n >= self.settings.max_concurrent_flights:
            raise LimitError(
                f"{self.settings.max_concurrent_flights} flights are flying already "
                "(max_concurrent_flights)",
                status=429,
            )

    def _start_when_planned(self, fid: str, spec: FlightSpec, mission_id: str) -> None:
        """Planning thread of a ``planning`` flight: plan (or wait for the plan), then fly."""
        try:
            plan_for(spec)
            with self._lock:
                self._planning.pop(fid, None)
                self._launch(fid, spec, mission_id, new_row=False)
        except Exception as e:  # the flight row says why; the thread must not die silently
            self._planning.pop(fid, None)
            reason = e.message if isinstance(e, ServiceError) else str(e)
            log.warning("flight %s: planning failed: %s", fid, reason)
            self.flights.update(
                fid, state="aborted", crash_reason=f"planning failed: {reason}",
                ended_unix_s=time.time(),
            )  # fmt: skip

    def _launch(
        self, fid: str, spec: FlightSpec, mission_id: str, *, new_row: bool
    ) -> dict[str, Any]:
        """Build the run of flight ``fid`` and add it to the loop (the caller holds _lock)."""
        rid = fid
        run = build_flight_run(
            spec,
            fid,
            self.data.recording_path(rid),
            wall_s=self.loop.now(),
            flush_period_s=self.settings.recording_flush_period_s,
            extra_meta={"mission_id": mission_id},
            flush_phase_s=self._flush_phase_s(),
        )
        if new_row:
            self.flights.add(
                id=fid,
                mission_id=mission_id,
                mission_name=spec.mission.name,
                airframe=spec.airframe,
                wind_scenario=spec.wind_scenario,
                seed=spec.seed,
                estimator=spec.estimator,
                allocation=spec.allocation,
                state="flying",
                recording_id=rid,
                duration_s=run.duration_s,
            )
        else:
            self.flights.update(fid, state="flying", recording_id=rid, duration_s=run.duration_s)
        self.recordings.add(rid, fid, spec.airframe, spec.mission.name)
        self._keep(run)
        self.loop.add(run)
        return self.flight_status(fid)

    def _flush_phase_s(self) -> float:
        """Offset of the next flight's recording flushes: flights started together flush in
        :data:`FLUSH_PHASES` different ticks, not all in one."""
        self._started += 1
        return (
            (self._started % FLUSH_PHASES) * self.settings.recording_flush_period_s / (FLUSH_PHASES)
        )

    def _keep(self, run: Run) -> None:
        self._runs[run.run_id] = run
        done = [k for k, r in self._runs.items() if r.finished]
        for k in done[: max(0, len(done) - _KEEP_FINISHED)]:
            del self._runs[k]

    def _on_finished(self, run: Run) -> None:
        """Loop thread: a run ended (landed, crashed, aborted, replayed)."""
        run.close()
        cols: dict[str, Any] = {
            "state": run.state,
            "sim_time_s": run.t_s,
            "ended_unix_s": time.time(),
        }
        if isinstance(run, FlightRun):
            s = run.session
            cols.update(crashed=int(s.crashed), crash_reason=s.crash_reason)
            self.recordings.mark_complete(run.run_id)
        self.flights.update(run.run_id, **cols)

    def _run(self, flight_id: str) -> Run:
        run = self._runs.get(flight_id)
        if run is None:
            row = self.flights.get(flight_id)
            if row is None:
                raise NotFoundError(f"no flight with id {flight_id!r}", field="flight_id")
            if row["state"] in ("planning", "scheduled"):  # scheduled: a farm's next sortie
                raise TemporaryConflictError(
                    f"flight {flight_id!r} is {row['state']} (not flying yet); retry shortly",
                    field="flight_id",
                )
            raise ConflictError(
                f"flight {flight_id!r} is not running in this server (it has ended)",
                field="flight_id",
            )
        return run

    def _live(self, flight_id: str) -> Run:
        run = self._run(flight_id)
        if run.finished:
            raise ConflictError(f"flight {flight_id!r} has ended ({run.state})", field="flight_id")
        return run

    def flight_status(self, flight_id: str) -> dict[str, Any]:
        row = self.flights.get(flight_id)
        if row is None:
            raise NotFoundError(f"no flight with id {flight_id!r}", field="flight_id")
        return self._status(row)

    def _status(self, row: dict[str, Any]) -> dict[str, Any]:
        run = self._runs.get(row["id"])
        out = {
            "id": row["id"],
            "kind": "replay" if row["replay_of"] else "flight",
            "state": row["state"],
            "mission_id": row["mission_id"],
            "mission_name": row["mission_name"],
            "airframe": row["airframe"],
            "wind_scenario": row["wind_scenario"],
            "seed": row["seed"],
            "estimator": row["estimator"],
            "allocation": row["allocation"],
            "recording_id": row["recording_id"],
            "replay_of": row["replay_of"],
            "t_s": row["sim_time_s"],
            "duration_s": row["duration_s"],
            "speed_factor": None,
            "crashed": bool(row["crashed"]),
            "crash_reason": row["crash_reason"],
            "created_unix_s": row["created_unix_s"],
            "ended_unix_s": row["ended_unix_s"],
            "notice": None,
        }
        if run is not None:
            with self.loop.lock:
                out.update(
                    state=run.state,
                    t_s=run.t_s,
                    duration_s=run.duration_s,
                    speed_factor=run.clock.speed_factor,
                )
                if isinstance(run, FlightRun):
                    out["crashed"] = run.session.crashed
                    out["notice"] = run.notice
        return out

    def list_flights(self) -> list[dict[str, Any]]:
        return [self._status(r) for r in self.flights.list()]

    def pause_flight(self, flight_id: str) -> dict[str, Any]:
        run = self._live(flight_id)
        with self.loop.lock:
            run.clock.pause(self.loop.now(), run.k)
        self.flights.update(flight_id, state=run.state)
        return self.flight_status(flight_id)

    def resume_flight(self, flight_id: str) -> dict[str, Any]:
        run = self._live(flight_id)
        with self.loop.lock:
            run.clock.resume(self.loop.now(), run.k)
        self.flights.update(flight_id, state=run.state)
        return self.flight_status(flight_id)

    def set_flight_speed(self, flight_id: str, speed_factor: float | None) -> dict[str, Any]:
        run = self._live(flight_id)
        if isinstance(run, FlightRun) and speed_factor is None:
            raise BadInputError(
                "field 'speed_factor': a live flight runs at 0.1x to 10x (null is for replays)",
                field="speed_factor",
            )
        try:
            with self.loop.lock:
                run.clock.set_speed(self.loop.now(), run.k, speed_factor)
        except ValueError as e:
            raise BadInputError(str(e), field="speed_factor") from None
        return self.flight_status(flight_id)

    def abort_flight(self, flight_id: str) -> dict[str, Any]:
        """Stop a flight now (the recording keeps everything flown so far)."""
        run = self._live(flight_id)
        with self.loop.lock:
            run.aborted = True
            removed = self.loop.remove(run.run_id)
        if removed is not None:
            self._on_finished(run)
        return self.flight_status(flight_id)

    def _reference_now(
        self, flight_id: str, refusal: str, action: str = "re-plan"
    ) -> tuple[FlightRun, int, Any, Any, Any, float, int, bool]:
        """(run, k0, p, v, a, psi, phase, deferred) of the reference at the step a re-plan
        starts (:meth:`~sim.airframes.base.Session.replan_step`: now, or a few control
        periods ahead; ``deferred``: later, where the session can re-plan, e.g. the delta
        wing-borne after its plan's next flare); ``refusal`` is the message for a replay,
        which cannot be re-planned. A session that cannot re-plan at all in the rest of its
        plan is a 409 (ConflictError) with its reason."""
        run = self._live(flight_id)
        if not isinstance(run, FlightRun):
            raise ConflictError(refusal, field="flight_id")
        if run.airframe is not None and not run.airframe.replans_in_flight:
            raise ConflictError(
                f"airframe {run.airframe.name!r} cannot re-plan in flight (land now, divert): "
                "it flies its plan to its own landing; abort stops it where it is",
                field="flight_id",
            )
        s = run.session
        with self.loop.lock:
            deferred = False
            try:
                k0 = min(s.replan_step(action), s.n_ctrl - 1)
            except ReplanRefusedError:
                try:
                    k0 = min(s.replan_step(action, defer=True), s.n_ctrl - 1)
                except ReplanRefusedError as e:
                    run.refusal = str(e)
                    raise ConflictError(str(e), field="flight_id") from None
                deferred = True
            p0, v0, a0, psi, phase = s.reference_sample(k0)
        return run, k0, p0, v0, a0, psi, phase, deferred

    def _replace(self, run: FlightRun, ref: ReferenceTrajectory, k0: int) -> None:
        """Install ``ref`` from step ``k0`` (the caller holds the loop lock); a session that
        refuses (the loop flew past a wing-borne boundary meanwhile) is a 409."""
        try:
            run.replace_reference(ref, k0)
        except ReplanRefusedError as e:
            run.refusal = str(e)
            raise TemporaryConflictError(str(e), field="flight_id") from None
        run.refusal = None

    def land_now(self, flight_id: str) -> dict[str, Any]:
        """Replace the rest of the flight by a smooth stop and a vertical landing.

        The loop's lock is held from reading the reference at the splice step to installing
        the new one, so the loop cannot fly past the splice meanwhile (a loop faster than
        real time, e.g. at 10x, would otherwise have the stop and the landing cut off)."""
        self._live(flight_id)  # 404 first
        mission_id = (self.flights.get(flight_id) or {}).get("mission_id")
        stored = self.missions.get(mission_id) if mission_id else None
        content = stored["content"] if stored else {}
        # the Chapter 5 scenarios of the delta wing have no landing parameters: the line's
        stored_m = validate_stored_mission(content) if content else LineMission()
        m = stored_m if isinstance(stored_m, FlightMission) else LineMission()
        with self.loop.lock:
            run = self._land_now_locked(flight_id, m)
        if run is not None:
            self.flights.update(flight_id, state="landing", duration_s=run.duration_s)
        return self.flight_status(flight_id)

    def _land_now_locked(self, flight_id: str, m: FlightMission) -> FlightRun | None:
        """Install the land-now reference (the caller holds the loop's lock); the run, or
        None if it is already on its way down."""
        run, k0, p0, v0, a0, psi, phase, deferred = self._reference_now(
            flight_id, "a replay cannot land", "land now"
        )
        s = run.session
        if phase in (PHASE_LANDING, PHASE_LANDED) or run.landing_now:
            return None  # already on its way down
        rest = s.params.envelope.rest_height_m
        if phase == PHASE_GROUND:
            from sim.trajectory.reference import hold

            ref = sample_segments([hold((p0[0], p0[1], rest), 2.0, PHASE_LANDED, psi)], 500.0)
        else:
            ref = land_now_reference(
                p0, v0, a0, psi,
                rest_height_m=rest,
                descent_rate_mps=m.descent_rate_mps,
                max_accel_mps2=m.max_accel_mps2,
                jerk_pulse_s=m.jerk_pulse_s,
                rate_hz=1.0 / s.dt_s,
            )  # fmt: skip
        self._replace(run, ref, k0)
        run.landing_now = True
        if deferred:
            run.notice = f"landing after the back-transition, at t = {k0 * s.dt_s:.1f} s"
        return run

    def divert_flight(
        self, flight_id: str, build: Callable[..., ReferenceTrajectory]
    ) -> dict[str, Any]:
        """Replace the rest of a flying flight by ``build(p0, v0, a0, psi, rate_hz)`` (a
        reference from the current reference state that ends on the ground; e.g. the
        MAVLink return/reposition/orbit of server/mavlink/divert.py). Refused on the ground,
        while landing, or if it does not fit in the steps the flight has left. The loop's
        lock is held from reading the reference to installing the new one (as in
        :meth:`land_now`)."""
        with self.loop.lock:
            run = self._divert_locked(flight_id, build)
        self.flights.update(flight_id, duration_s=run.duration_s)
        return self.flight_status(flight_id)

    def _divert_locked(
        self, flight_id: str, build: Callable[..., ReferenceTrajectory]
    ) -> FlightRun:
        run, k0, p0, v0, a0, psi, phase, deferred = self._reference_now(
            flight_id, "a replay cannot be re-planned", "divert"
        )
        s = run.session
        if phase in (PHASE_GROUND, PHASE_LANDING, PHASE_LANDED) or run.landing_now:
            raise ConflictError("the flight is not in the air", field="flight_id")
        try:
            ref = build(p0, v0, a0, psi, 1.0 / s.dt_s)
        except ValueError as e:
            raise BadInputError(str(e), field="command", reason=str(e)) from None
        k_from = max(s.k, k0)
        if k_from + len(ref) > s.n_ctrl:
            raise ConflictError(
                f"the new plan needs {len(ref) * s.dt_s:.0f} s from t = "
                f"{k_from * s.dt_s:.1f} s, more than the "
                f"{(s.n_ctrl - k_from) * s.dt_s:.0f} s this flight has left then",
                field="command",
            )
        self._replace(run, ref, k0)
        run.notice = (
            f"diverting after the back-transition, at t = {k0 * s.dt_s:.1f} s"
            if deferred
            else None
        )
        return run

    def telemetry(self, flight_id: str) -> dict[str, Any]:
        """Latest snapshot of a running (or recently ended) flight or replay; ``estimator``
        is the EKF's health (:mod:`server.service.estimator_health`), null on the true state."""
        run = self._run(flight_id)
        snap = run.telemetry()
        snap.update(flight_id=flight_id, state=run.state, estimator=self._health(run))
        return snap

    def fleet_members(self) -> list[dict[str, Any]]:
        """Every live flight in start order, in one pass under the loop's lock: ``index``
        (1-based, its row in the console's fleet list), ``flight_id``, ``airframe``,
        ``state``, ``t_s``, ``duration_s``, ``p_W_m``, ``q_WB_wxyz`` (null before the first
        row). The console draws and lists these; replays are not members."""
        out: list[dict[str, Any]] = []
        with self.loop.lock:
            for run in self.loop.active():
                if not isinstance(run, FlightRun):
                    continue
                snap = run.telemetry()
                af = run.airframe
                out.append(
                    {
                        "index": len(out) + 1,
                        "flight_id": run.run_id,
                        "airframe": af.name if af is not None else None,
                        "state": run.state,
                        "t_s": run.t_s,
                        "duration_s": run.duration_s,
                        "p_W_m": snap.get("p_W_m"),
                        "q_WB_wxyz": snap.get("q_WB_wxyz"),
                    }
                )
        return out

    def _health(self, run: Run) -> Any:
        """The estimator health of ``run``'s latest row, computed once per row."""
        key = getattr(getattr(run, "session", None), "rows_recorded", None)
        memo = self._health_memo.get(run.run_id)
        if key is not None and memo is not None and memo[0] == key:
            return memo[1]
        h = run_estimator_health(run)
        if key is not None:
            if len(self._health_memo) > _HEALTH_MEMO_SIZE:
                self._health_memo.clear()
            self._health_memo[run.run_id] = (key, h)
        return h

    # ------------------------------------------------------------------ replay
    def start_replay(self, recording_id: str, speed_factor: float | None = 1.0) -> dict[str, Any]:
        """Play a stored recording through the telemetry path; listed with the flights."""
        path = self._recording_file(recording_id)
        try:
            speed = check_speed_factor(speed_factor)
        except ValueError as e:
            raise BadInputError(str(e), field="speed_factor") from None
        try:
            rec = read_recording(path)
        except (RecordingFormatError, OSError) as e:
            raise ConflictError(f"recording {recording_id!r} cannot be read: {e}") from None
        with self._lock:
            rid = new_id("r")
            clock = RunClock(ReplayRun.sample_period_s(rec), self.loop.now(), 0, speed)
            run = ReplayRun(rid, rec, clock)
            mission = rec.meta.get("mission") or {}
            self.flights.add(
                id=rid,
                mission_id=None,
                mission_name=str(mission.get("name", "")),
                airframe=str(rec.meta.get("airframe", "")),
                wind_scenario=str(rec.meta.get("wind_scenario") or "unknown"),
                seed=int(rec.meta.get("seed") or 0),
                estimator=str((rec.meta.get("extra") or {}).get("estimator", "unknown")),
                allocation=str(rec.meta.get("allocation") or "unknown"),
                state="replaying",
                replay_of=recording_id,
                duration_s=run.duration_s,
            )
            self._keep(run)
            self.loop.add(run)
        return self.flight_status(rid)

    # ------------------------------------------------------------------ recordings
    def _recording_file(self, recording_id: str) -> Path:
        try:
            path = self.data.recording_path(recording_id)
        except PathEscapeError as e:
            raise NotFoundError(str(e), field="recording_id") from None
        if self.recordings.get(recording_id) is None or not path.is_file():
            raise NotFoundError(f"no recording with id {recording_id!r}", field="recording_id")
        return path

    def _recording_info(self, row: dict[str, Any]) -> dict[str, Any]:
        path = self.data.recording_path(row["id"])
        size = path.stat().st_size if path.is_file() else 0
        run = self._runs.get(row["flight_id"] or "")
        recording = isinstance(run, FlightRun) and not run.closed
        return {
            "id": row["id"],
            "flight_id": row["flight_id"],
            "airframe": row["airframe"],
            "mission_name": row["mission_name"],
            "complete": bool(row["complete"]),
            "recording": recording,
            "size_bytes": size,
            "created_unix_s": row["created_unix_s"],
        }

    def list_recordings(self) -> list[dict[str, Any]]:
        return [self._recording_info(r) for r in self.recordings.list()]

    def recording_metadata(self, recording_id: str) -> dict[str, Any]:
        path = self._recording_file(recording_id)
        info = self._recording_info(self.recordings.get(recording_id) or {})
        import json

        with path.open("r", encoding="ascii", errors="replace") as fh:
            first = fh.readline()
            header = fh.readline().strip()
        meta: Any = None
        if first.startswith(MAGIC):
            try:
                meta = json.loads(first[len(MAGIC) :])
            except ValueError:
                meta = None
        info.update(metadata=meta, columns=header.split(",") if header else [])
        return info

    def recording_native_path(self, recording_id: str) -> Path:
        """Path of the native file for a download (always inside the data directory)."""
        return self._recording_file(recording_id)

    def recording_csv(self, recording_id: str) -> Iterator[bytes]:
        """Plain CSV (header + rows, no metadata line) of a recording, in chunks."""
        path = self._recording_file(recording_id)

        def chunks() -> Iterator[bytes]:
            with path.open("rb") as fh:
                first = fh.readline()
                if not first.startswith(MAGIC.encode()):
                    yield first
                while True:
                    block = fh.read(1 << 16)
                    if not block:
                        return
                    yield block

        return chunks()

    def delete_recording(self, recording_id: str) -> None:
        path = self._recording_file(recording_id)
        info = self._recording_info(self.recordings.get(recording_id) or {})
        if info["recording"]:
            raise ConflictError(
                f"recording {recording_id!r} is being written by a flight; abort it first",
                field="recording_id",
            )
        self.recordings.delete(recording_id)
        path.unlink(missing_ok=True)

    # ------------------------------------------------------------------ loop control
    def sim_status(self) -> dict[str, Any]:
        runs = self.loop.active()
        return {
            "loop_running": self.loop.running,
            "tick_period_s": self.settings.tick_period_s,
            "active_runs": [r.run_id for r in runs],
            "paused_runs": [r.run_id for r in runs if r.clock.paused],
            **self.loop.stats.summary(),
            **self.gc_pauses.summary(),
        }

    def pause_all(self) -> dict[str, Any]:
        with self.loop.lock:
            for r in self.loop.active():
                r.clock.pause(self.loop.now(), r.k)
        return self.sim_status()

    def resume_all(self) -> dict[str, Any]:
        with self.loop.lock:
            for r in self.loop.active():
                r.clock.resume(self.loop.now(), r.k)
        return self.sim_status()

    def set_speed_all(self, speed_factor: float | None) -> dict[str, Any]:
        try:
            check_speed_factor(speed_factor)
        except ValueError as e:
            raise BadInputError(str(e), field="speed_factor") from None
        with self.loop.lock:
            for r in self.loop.active():
                sf = speed_factor
                if sf is None and not isinstance(r, ReplayRun):
                    continue  # live flights (and farms) stay on the wall clock
                r.clock.set_speed(self.loop.now(), r.k, sf)
        return self.sim_status()

    def reset(self) -> dict[str, Any]:
        """Abort every farm and run and clear the loop statistics."""
        self.farms.abort_all()
        for r in self.loop.active():
            try:
                self.abort_flight(r.run_id)
            except (ConflictError, NotFoundError):  # ended; a farm's fleet clock ending
                pass
        with self.loop.lock:
            self.loop.stats.reset()
        return self.sim_status()

    # ------------------------------------------------------------------ campaigns
    def submit_campaign(
        self,
        *,
        mission_id: str | None,
        airframe: str | None,
        n_runs: int,
        seed0: int = 0,
        allocation: str = "algorithm1",
        aeroelastic_noise: bool = True,
        wind_scenario: str = "calm",
    ) -> dict[str, Any]:
        if n_runs > self.settings.max_campaign_runs:
            raise BadInputError(
                f"field 'n_runs': value {n_runs} exceeds the limit "
                f"{self.settings.max_campaign_runs}",
                field="n_runs",
            )
        mission_id = mission_id or self.default_mission_id
        if mission_id is None:
            raise BadInputError("field 'mission_id': missing (required)", field="mission_id")
        stored = self.get_mission(mission_id)
        spec = FlightSpec(
            mission=validate_mission_data(stored["content"]),
            airframe=airframe or self.settings.default_airframe,
            allocation=allocation,
            wind_scenario=wind_scenario,
        )
        af = check_spec(spec)  # names and mission kind checked before anything is queued
        if af.reuses_plan:  # cheap to plan: the envelope is checked too
            compile_for(spec)
        cid = self.campaigns.submit(
            {
                "mission_id": mission_id,
                "mission": stored["content"],
                "airframe": spec.airframe,
                "n_runs": n_runs,
                "seed0": seed0,
                "allocation": allocation,
                "aeroelastic_noise": aeroelastic_noise,
                "wind_scenario": wind_scenario,
            }
        )
        return self.campaign_progress(cid)

    def campaign_progress(self, campaign_id: str) -> dict[str, Any]:
        c = self.campaign_store.get(campaign_id)
        if c is None:
            raise NotFoundError(f"no campaign with id {campaign_id!r}", field="campaign_id")
        spec = c["spec"]
        return {
            "id": c["id"],
            "state": c["state"],
            "mission_id": spec.get("mission_id"),
            "airframe": spec.get("airframe"),
            "wind_scenario": spec.get("wind_scenario", "calm"),
            "n_runs": c["n_runs"],
            "runs_done": c["runs_done"],
            "progress_fraction": c["runs_done"] / c["n_runs"] if c["n_runs"] else 1.0,
            "created_unix_s": c["created_unix_s"],
        }

    def list_campaigns(self) -> list[dict[str, Any]]:
        rows = self.db.query("SELECT id FROM campaigns ORDER BY created_unix_s, id")
        return [self.campaign_progress(r["id"]) for r in rows]

    def campaign_results(self, campaign_id: str) -> dict[str, Any]:
        prog = self.campaign_progress(campaign_id)
        runs = self.campaign_store.runs(campaign_id)
        return {**prog, "summary": summarise(runs), "runs": runs}

    # ------------------------------------------------------------------ diagnoses
    def start_diagnosis(self, recording_id: str) -> dict[str, Any]:
        """Diagnose a complete stored recording in the background (``twin diagnose`` in a
        child process, :mod:`server.service.diagnoses`); returns the diagnosis' status."""
        path = self._recording_file(recording_id)
        info = self._recording_info(self.recordings.get(recording_id) or {})
        if info["recording"] or not info["complete"]:
            raise ConflictError(
                f"recording {recording_id!r} is still being written; diagnose it when the "
                "flight has ended",
                field="recording_id",
            )
        return self.diagnoses.start(recording_id, path)

    def list_diagnoses(self) -> list[dict[str, Any]]:
        return self.diagnoses.list_all()

    def diagnosis(self, diagnosis_id: str) -> dict[str, Any]:
        return self.diagnoses.get(diagnosis_id)

    def diagnosis_report_path(self, diagnosis_id: str) -> Path:
        """Path of a diagnosis' HTML report (always inside the data directory)."""
        return self.diagnoses.report_path(diagnosis_id)

    # ------------------------------------------------------------------ health
    def health(self) -> dict[str, Any]:
        return {
            "status": "ok" if self.loop.running else "degraded",
            "ready": self.ready,
            "version": sim.__version__,
            "schema_version": SCHEMA_VERSION,
            "uptime_s": time.time() - self.started_unix_s,
            "loop_running": self.loop.running,
            "active_flights": self._active_flights(),
            "default_mission_id": self.default_mission_id,
            "default_airframe": self.settings.default_airframe,
            "estimators": list(ESTIMATORS),
            "wind_scenarios": wind_scenarios(),
            "interrupted_flights_at_start": self.interrupted_at_start,
        }
