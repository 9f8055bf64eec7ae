"""What the real-time loop steps: a live flight (:class:`FlightRun`) or a replay
(:class:`ReplayRun`).

A :class:`FlightRun` owns an airframe's stepping session
(:class:`sim.airframes.base.Session`, whatever the airframe) and the
streaming :class:`~sim.recording.RecordingWriter` of its recording: after each tick it
appends the rows recorded since the last flush once ``flush_period_s`` of wall time has
passed or :data:`MAX_UNFLUSHED_SIM_S` of sim time is pending (and at the end), so a killed
server loses at most that much of the flight. A
:class:`ReplayRun` walks the rows of a stored recording on the same clock. Both expose
:meth:`telemetry`, the snapshot of their latest row (:mod:`server.realtime.snapshot`).

Many consumers read the same flight (the console at 60 Hz, MAVLink, REST, WebSockets) and
a fleet has many flights, so a :class:`FlightRun` builds the snapshot once per recorded
row (100 Hz) and hands out copies. Runs started in the same instant would all flush in the
same tick; ``flush_phase_s`` staggers them over the flush period.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from server.realtime.clock import RunClock
from server.realtime.snapshot import make_snapshot
from sim.airframes import Airframe, Session
from sim.recording import Recording, RecordingWriter
from sim.trajectory.reference import ReferenceTrajectory

MAX_UNFLUSHED_SIM_S = 0.5
"""Sim time a flight may record before it flushes, whatever the speed factor, s."""


class FlightRun:
    """A live flight stepped by the loop.

    Parameters
    ----------
    run_id : str
        Flight id.
    session : Session
        The flight; its reference may be longer than the mission (spare steps for "land
        now").
    writer : RecordingWriter
        Open writer of the flight's recording, columns ``session.column_names``.
    end_k : int
        Control step at which the flight ends (end of the mission's reference).
    clock : RunClock
        Its clock.
    phase_names : mapping
        Phase code -> name.
    flush_period_s : float
        Wall time between recording flushes, s.
    airframe : Airframe, optional
        The airframe flown (what can be asked of it: re-planning, MAVLink identity).
    flush_phase_s : float
        Offset of this run's flushes within the flush period, s (0 <= phase < period).
    """

    kind = "flight"

    def __init__(
        self,
        run_id: str,
        session: Session,
        writer: RecordingWriter,
        end_k: int,
        clock: RunClock,
        phase_names: Mapping[int, str],
        flush_period_s: float = 0.25,
        airframe: Airframe | None = None,
        flush_phase_s: float = 0.0,
    ) -> None:
        self.run_id = run_id
        self.session = session
        self.airframe = airframe
        self.writer = writer
        self.end_k = min(end_k, session.n_ctrl)
        self.clock = clock
        self.phase_names = dict(phase_names)
        self.flush_period_s = flush_period_s
        self.aborted = False
        self.landing_now = False
        self.refusal: str | None = None  # the last re-plan refusal (shown in the console)
        # what an accepted command will do later, e.g. "landing after the back-transition,
        # at t = 23.4 s" (flight status ``notice``, console status line, MAVLink STATUSTEXT)
        self.notice: str | None = None
        self.closed = False
        self._rows_written = 0
        self._last_flush_s = -np.inf
        self._flush_phase_s = float(flush_phase_s)
        self._row_period_s = session.rec_every * session.dt_s
        self._snap_rows = -1
        self._snap: dict[str, Any] = {}

    # ------------------------------------------------------------------ loop side
    @property
    def k(self) -> int:
        return self.session.k

    @property
    def finished(self) -> bool:
        return self.aborted or self.session.done or self.session.k >= self.end_k

    def advance(self, n_steps: int) -> int:
        if self.finished:
            return 0
        return self.session.step(min(n_steps, self.end_k - self.session.k))

    def flush(self) -> None:
        rows = self.session.rows(self._rows_written)
        if len(rows) and not self.writer.closed:
            self.writer.append(rows)
            self._rows_written += len(rows)

    def after_tick(self, wall_s: float) -> None:
        pending_s = (self.session.rows_recorded - self._rows_written) * self._row_period_s
        if self._last_flush_s == -np.inf:  # first tick: flush once the phase has passed
            self._last_flush_s = wall_s - self.flush_period_s + self._flush_phase_s
        if (
            self.finished
            or wall_s - self._last_flush_s >= self.flush_period_s
            or pending_s >= MAX_UNFLUSHED_SIM_S
        ):
            self.flush()
            self._last_flush_s = wall_s

    def close(self) -> None:
        if not self.closed:
            self.flush()
            self.writer.close()
            self.closed = True

    # ------------------------------------------------------------------ commands
    def replace_reference(self, ref: ReferenceTrajectory, k_ref0: int) -> None:
        """Fly ``ref`` (whose sample 0 belongs to step ``k_ref0``: already flown, or the
        session's :meth:`~sim.airframes.base.Session.replan_step` ahead) from then on, to
        its end."""
        k0 = max(self.session.k, k_ref0)
        cut = _slice_reference(ref, k0 - k_ref0)
        self.session.replace_reference_from_now(cut, k0)
        self.end_k = min(self.session.n_ctrl, k0 + len(cut))

    # ------------------------------------------------------------------ status
    @property
    def state(self) -> str:
        if self.aborted:
            return "aborted"
        if self.session.crashed:
            return "crashed"
        if self.finished:
            return "landed"
        if self.clock.paused:
            return "paused"
        return "landing" if self.landing_now else "flying"

    @property
    def t_s(self) -> float:
        return self.session.t_s

    @property
    def duration_s(self) -> float:
        return self.end_k * self.session.dt_s

    @property
    def rows_written(self) -> int:
        return self._rows_written

    def telemetry(self) -> dict[str, Any]:
        """Snapshot of the latest recorded row (a fresh top-level dict; built once per row,
        the regime read when the row is first asked for)."""
        rows = self.session.rows_recorded
        if rows != self._snap_rows:
            snap = make_snapshot(
                self.session.latest(), self.session.params.n_rotors, self.phase_names
            )
            snap["regime"] = self.session.regime() if snap.get("t_s") is not None else None
            self._snap, self._snap_rows = snap, rows
        return dict(self._snap)


def _slice_reference(ref: ReferenceTrajectory, start: int) -> ReferenceTrajectory:
    start = min(start, len(ref) - 1)
    if start == 0:
        return ref
    return ReferenceTrajectory(
        ref.t_s[start:] - ref.t_s[start],
        ref.p_W_m[start:].copy(),
        ref.v_W_mps[start:].copy(),
        ref.a_W_mps2[start:].copy(),
        ref.j_W_mps3[start:].copy(),
        ref.snap_W_mps4[start:].copy(),
        ref.psi_rad[start:].copy(),
        ref.phase[start:].copy(),
        ref.rate_hz,
    )


class ReplayRun:
    """A stored recording played back through the telemetry path of a live flight.

    Parameters
    ----------
    run_id : str
        Id of the replay (listed with the flights).
    recording : Recording
        The recording; its rows are the steps.
    clock : RunClock
        Clock with ``dt_s`` the recording's median sample period.
    """

    kind = "replay"

    def __init__(self, run_id: str, recording: Recording, clock: RunClock) -> None:
        self.run_id = run_id
        self.recording = recording
        self.clock = clock
        self.aborted = False
        self.landing_now = False
        self._names = recording.column_names
        self._data = np.stack([recording.columns[n] for n in self._names], axis=1)
        self._k = 0
        self.n_rows = int(self._data.shape[0])

    @staticmethod
    def sample_period_s(recording: Recording) -> float:
        t = recording.t_s
        d = np.diff(t[np.isfinite(t)]) if len(t) > 1 else np.zeros(0)
        d = d[d > 0]
        return float(np.median(d)) if d.size else 0.01

    @property
    def k(self) -> int:
        return self._k

    @property
    def finished(self) -> bool:
        return self.aborted or self._k >= self.n_rows - 1

    def advance(self, n_steps: int) -> int:
        k0 = self._k
        self._k = min(self.n_rows - 1, k0 + max(0, n_steps)) if self.n_rows else 0
        return self._k - k0

    def after_tick(self, wall_s: float) -> None:
        return None

    def close(self) -> None:
        return None

    @property
    def state(self) -> str:
        if self.aborted:
            return "aborted"
        if self.finished:
            return "replayed"
        return "paused" if self.clock.paused else "replaying"

    @property
    def t_s(self) -> float:
        return float(self._data[self._k, 0]) if self.n_rows else 0.0

    @property
    def duration_s(self) -> float:
        return float(self._data[-1, 0]) if self.n_rows else 0.0

    def telemetry(self) -> dict[str, Any]:
        if not self.n_rows:
            return make_snapshot({}, self.recording.n_rotors, self.recording.phase_names)
        row = dict(zip(self._names, self._data[self._k].tolist(), strict=True))
        return make_snapshot(row, self.recording.n_rotors, self.recording.phase_names)
