"""A delta-wing flight in progress, stepped a few control periods at a time.

:class:`DeltaSession` is to :func:`sim.delta.simulate.simulate_plan` what
:class:`sim.annular.simulate.AnnularSession` is to :func:`sim.annular.simulate.simulate`:
the same compiled closed loop (:func:`sim.delta.closed_loop.run_segment`: 500 Hz SVD-PID on
the flatness feedforward, 1 kHz RK4 of (2.63)-(2.66)), advanced in segments. The loop keeps
its whole state in the arrays passed in (state, controller memory, last input, flags), so
stepping a plan in any split of segments flies it bit for bit as one call
(tests/sim/delta/test_session.py). Recorded kernel rows are converted to the standard
columns (:func:`sim.delta.simulate.record_columns`) on demand, a few rows at a time.

The flight regime (hover, transition, wing-borne) is read from the reference's scheduled
blend weight (``R_BLEND``: 1 on the hover branch, 0 on the cruise branch, smoothstep in
between; :mod:`sim.delta.mission`), its direction from the blend's trend.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from sim.annular.simulate import FlightResult
from sim.delta import closed_loop as cl
from sim.delta.model import pack
from sim.delta.params import DeltaParams
from sim.delta.plan import CONTROL_RATE_HZ, DeltaPlan
from sim.delta.simulate import CRASH_REASONS, column_names, record_columns
from sim.trajectory.reference import PHASE_LANDED, ReferenceTrajectory
from sim.wind.input import WindInput

HOVER_BLEND = 0.99
"""Blend weight above which the reference is on the hover (thrust-borne) branch."""
WINGBORNE_BLEND = 0.01
"""Blend weight below which the reference is on the cruise (wing-borne) branch."""
TREND_STEPS = 50
"""Control steps (0.1 s) over which the blend's trend gives a transition's direction."""


def regime_of_blend(blend: float, trend: float) -> str:
    """Flight regime of a reference blend weight and its trend (later minus earlier).

    Returns one of :data:`sim.airframes.base.REGIMES`."""
    if blend >= HOVER_BLEND:
        return "hover"
    if blend <= WINGBORNE_BLEND:
        return "wing-borne"
    return "transition to hover" if trend > 0.0 else "transition to wing-borne"


class DeltaSession:
    """A delta-wing flight of one plan.

    Parameters
    ----------
    params : DeltaParams
        The airframe.
    plan : DeltaPlan
        What to fly, as planned (hover plans already weathervaned to the forecast mean
        wind, :func:`sim.delta.weathervane.weathervane_hover`); not modified.
    wind : WindInput or None
        Wind of the flight (None: still air), sampled at ``physics_rate_hz``.
    record_rate_hz : float
        Rate of the recorded rows, Hz.
    physics_rate_hz : float
        RK4 rate, Hz (an integer multiple of the 500 Hz control rate).
    timer : callable, optional
        Seconds of a clock the caller chooses; the stepping is timed with it
        (``FlightResult.wall_time_s``). None: not timed (0); the session reads no clock.
    """

    def __init__(
        self,
        params: DeltaParams,
        plan: DeltaPlan,
        wind: WindInput | None = None,
        record_rate_hz: float = 100.0,
        physics_rate_hz: float = 1000.0,
        timer: Callable[[], float] | None = None,
    ) -> None:
        self.timer = timer
        w = wind or WindInput.calm()
        self.wind_mean = np.array(w.mean, dtype=np.float64)
        self.wind_seq = np.ascontiguousarray(w.seq, dtype=np.float64)
        self.params = params
        self.plan = plan
        self.M = pack(params)
        self._dt = 1.0 / CONTROL_RATE_HZ
        self.substeps = round(physics_rate_hz / CONTROL_RATE_HZ)
        self.rec_every = max(1, round(CONTROL_RATE_HZ / record_rate_hz))
        self._record_rate_hz = CONTROL_RATE_HZ / self.rec_every
        self.n_ctrl = int(plan.ref.shape[0])
        self.ref = np.ascontiguousarray(plan.ref)
        # (first step, plan): the plan, then re-planned remainders (row i of a part is
        # step first + i); the shared plan itself is never written
        self._parts: list[tuple[int, DeltaPlan]] = [(0, plan)]
        self.x = plan.x0.astype(np.float64).copy()
        self.cs = np.zeros(cl.N_MEM)
        self.u = plan.ref[0, cl.R_UFF : cl.R_UFF + 4].copy()
        self.rec = np.full(((self.n_ctrl + self.rec_every - 1) // self.rec_every, cl.N_REC), np.nan)
        self.flags = np.zeros(cl.N_FLAGS)
        self.feet = np.ascontiguousarray(np.array(params.feet_B_m, dtype=np.float64))
        self.column_names = column_names()
        self.k = 0
        self.wall_s = 0.0
        self._conv = np.full((self.rec.shape[0], len(self.column_names)), np.nan)
        self._n_conv = 0  # rows of _conv converted so far

    # ------------------------------------------------------------------ state
    @property
    def dt_s(self) -> float:
        """Control period, s."""
        return self._dt

    @property
    def t_s(self) -> float:
        """Simulated time of the state, s."""
        return self.k * self._dt

    @property
    def record_rate_hz(self) -> float:
        return self._record_rate_hz

    @property
    def crashed(self) -> bool:
        return bool(self.flags[cl.FL_CRASHED])

    @property
    def crash_reason(self) -> str:
        return CRASH_REASONS[int(self.flags[cl.FL_CRASH_CODE])] if self.crashed else ""

    @property
    def done(self) -> bool:
        return self.crashed or self.k >= self.n_ctrl

    @property
    def landed(self) -> bool:
        """Flown to its end on the ground (the plan's last phase ``landed``), not crashed."""
        last = self._parts[-1][1]
        return self.done and not self.crashed and int(last.phase[-1]) == PHASE_LANDED

    @property
    def rows_recorded(self) -> int:
        return (self.k + self.rec_every - 1) // self.rec_every

    # ------------------------------------------------------------------ stepping
    def step(self, n_steps: int) -> int:
        """Advance up to ``n_steps`` control periods; returns the number done."""
        k0 = self.k
        k1 = min(self.n_ctrl, k0 + max(0, n_steps))
        if self.done or k1 <= k0:
            return 0
        timer = self.timer
        t0 = timer() if timer is not None else 0.0
        while self.k < k1 and not self.crashed:
            i = self._part_index(self.k)
            first, part = self._parts[i]
            stop = k1 if i + 1 == len(self._parts) else min(k1, self._parts[i + 1][0])
            ref = self.ref if i == 0 else part.ref
            self.k = int(
                cl.run_segment(
                    self.M, self.x, self.cs, ref, self.feet, self.k, stop, self.substeps,
                    self._dt, self.wind_mean, self.wind_seq, self.u, self.rec, self.rec_every,
                    self.flags, first,
                )
            )  # fmt: skip
        if timer is not None:
            self.wall_s += timer() - t0
        return self.k - k0

    def _part_index(self, k: int) -> int:
        """Index in ``_parts`` of the part that holds step ``k``."""
        i = 0
        while i + 1 < len(self._parts) and self._parts[i + 1][0] <= k:
            i += 1
        return i

    def _rows_of(self, k: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(reference rows, reference accelerations NED, phases) of steps ``k``."""
        k = np.clip(np.asarray(k, dtype=np.int64), 0, self.n_ctrl - 1)
        rows = np.empty((k.size, cl.N_REF))
        acc = np.empty((k.size, 3))
        phase = np.empty(k.size, dtype=np.int64)
        for i, (first, part) in enumerate(self._parts):
            end = self._parts[i + 1][0] if i + 1 < len(self._parts) else self.n_ctrl
            sel = (k >= first) & (k < end)
            j = k[sel] - first
            rows[sel] = part.ref[j]
            acc[sel] = part.a_ref_I[j]
            phase[sel] = part.phase[j]
        return rows, acc, phase

    def run_to_end(self) -> None:
        self.step(self.n_ctrl - self.k)

    # ------------------------------------------------------------------ records
    def _convert(self, stop: int) -> None:
        """Convert the kernel rows up to ``stop`` (each row once, in batches)."""
        n0 = self._n_conv
        if stop <= n0:
            return
        for i, (first, part) in enumerate(self._parts):
            # parts start on record rows (first % rec_every == 0: replace_reference_from_now)
            r0 = max(n0, first // self.rec_every)
            end = self.n_ctrl if i + 1 == len(self._parts) else self._parts[i + 1][0]
            r1 = min(stop, -(-end // self.rec_every))
            if r1 <= r0:
                continue
            cols = record_columns(
                self.params, part, self.rec[r0:r1], self.rec_every, r0 - first // self.rec_every
            )
            for j, name in enumerate(self.column_names):
                self._conv[r0:r1, j] = cols[name]
        self._n_conv = stop

    def rows(self, start: int, stop: int | None = None) -> np.ndarray:
        """Recorded rows ``start:stop`` in the layout :attr:`column_names` (a copy)."""
        n = self.rows_recorded
        stop = n if stop is None else min(stop, n)
        start = max(0, min(start, stop))
        self._convert(stop)
        return self._conv[start:stop].copy()

    def latest(self) -> dict[str, float]:
        """The last recorded row as a name -> value dict (empty before the first row)."""
        n = self.rows_recorded
        if n == 0:
            return {}
        row = self.rows(n - 1, n)[0]
        return {name: float(v) for name, v in zip(self.column_names, row, strict=True)}

    def regime(self) -> str:
        """Flight regime of the reference at the current step (module docstring)."""
        k = min(self.k, self.n_ctrl - 1)
        rows = self._rows_of(np.array([k, k - TREND_STEPS, k + TREND_STEPS]))[0]
        b = rows[:, cl.R_BLEND]
        return regime_of_blend(float(b[0]), float(b[2] - b[1]))

    def result(self) -> FlightResult:
        rows = self.rows(0)
        cols = {name: rows[:, j].copy() for j, name in enumerate(self.column_names)}
        return FlightResult(
            cols, self.crashed, CRASH_REASONS[int(self.flags[cl.FL_CRASH_CODE])],
            float(self.flags[cl.FL_CRASH_T]), float(self.flags[cl.FL_MAX_IMPACT]), self.t_s,
            self.wall_s,
        )  # fmt: skip

    # ------------------------------------------------------------------ reference
    def reference_sample(self, k: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, float, int]:
        """(p_W_m, v_W_mps, a_W_mps2, psi_rad, phase) of the reference at step ``k`` (ENU)."""
        rows, acc, phase = self._rows_of(np.array([k]))
        r = rows[0]

        def enu(a: np.ndarray) -> np.ndarray:
            return np.array([a[1], a[0], -a[2]])

        return (enu(r[cl.R_P : cl.R_P + 3]), enu(r[cl.R_V : cl.R_V + 3]), enu(acc[0]), 0.0,
                int(phase[0]))  # fmt: skip

    def reference_row(self, k: int) -> np.ndarray:
        """The controller's reference row of step ``k`` (layout ``R_*`` of
        :mod:`sim.delta.closed_loop`; re-planned rows from their splice on), a copy."""
        return self._rows_of(np.array([k]))[0][0]

    def _blend_and_speed(self) -> tuple[np.ndarray, np.ndarray]:
        """Blend weight ``R_BLEND`` and reference speed ``|R_V|`` (m/s) of every step's row
        (two columns of each part: no copy of whole rows)."""
        blend = np.empty(self.n_ctrl)
        speed = np.empty(self.n_ctrl)
        for i, (first, part) in enumerate(self._parts):
            end = self._parts[i + 1][0] if i + 1 < len(self._parts) else self.n_ctrl
            rows = part.ref[: end - first]
            blend[first:end] = rows[:, cl.R_BLEND]
            speed[first:end] = np.linalg.norm(rows[:, cl.R_V : cl.R_V + 3], axis=1)
        return blend, speed

    def replan_step(self, action: str = "re-plan", defer: bool = False) -> int:
        """First step a re-plan may change: :func:`sim.delta.replan.lead_steps` ahead, on a
        record row, if the plan is in a settled hover there
        (:func:`sim.delta.replan.settled_hover_mask`). Otherwise (wing-borne, in a
        transition, or just out of a flare) with ``defer`` the first settled hover step of
        the plan after that (a record row: the plan flies its own back-transition first);
        without ``defer``, or if the plan never comes back to a settled hover, raises
        :class:`~sim.airframes.base.ReplanRefusedError` (the message says until when)."""
        from sim.airframes.base import ReplanRefusedError  # here: sim.airframes imports us
        from sim.delta.replan import HOVER_BLEND, lead_steps, settled_hover_mask

        k_s = self.k + lead_steps(self.rec_every)
        k_s = min(self.n_ctrl - 1, -(-k_s // self.rec_every) * self.rec_every)
        blend, speed = self._blend_and_speed()
        ok = settled_hover_mask(blend, speed)
        if ok[k_s]:
            return k_s
        later = k_s + np.flatnonzero(ok[k_s:])
        later = later[later % self.rec_every == 0]
        if defer and later.size:
            return int(later[0])
        if defer:
            raise ReplanRefusedError(
                f"the delta can {action} only from hover, and its plan does not come back to "
                "a settled hover after its next flare"
            )
        where = "wing-borne" if blend[k_s] < HOVER_BLEND else "in its back-transition"
        until = "to its end" if not later.size else f"until t = {later[0] * self._dt:.1f} s"
        raise ReplanRefusedError(f"the delta can {action} only from hover; it is {where} {until}")

    def replace_reference_from_now(
        self, ref: ReferenceTrajectory, k_start: int | None = None
    ) -> None:
        """Fly ``ref`` (ENU, sample 0 at step ``k_start``, default :meth:`replan_step`)
        from ``k_start`` on: hover rows of :func:`sim.delta.replan.hover_tail_rows`, the
        last one held to the session's end. ``k_start`` may lie far ahead (a deferred re-plan:
        the plan is flown unchanged up to it). Raises ReplanRefusedError outside a settled
        hover (:func:`sim.delta.replan.settled_hover_mask`) or if ``k_start`` has been flown
        already."""
        from sim.airframes.base import ReplanRefusedError
        from sim.delta.replan import hover_tail_rows, settled_hover_mask
        from sim.trajectory.reference import PHASE_GROUND

        k_s = self.replan_step() if k_start is None else int(k_start)
        if k_s < self.k or k_s >= self.n_ctrl:
            raise ReplanRefusedError(f"step {k_s} is not ahead of the flight (now {self.k})")
        k_a = (k_s // self.rec_every) * self.rec_every  # the part starts on a record row
        old_rows, old_acc, old_phase = self._rows_of(np.arange(k_a, k_s + 1))
        if int(old_phase[-1]) == PHASE_GROUND:
            return  # standing before take-off: the run ends with the shorter reference
        if not settled_hover_mask(*self._blend_and_speed())[k_s]:
            raise ReplanRefusedError(
                f"step {k_s} (t = {k_s * self._dt:.2f} s) is not in a settled hover of the plan"
            )
        m = min(len(ref), self.n_ctrl - k_s)
        from sim.delta.replan import check_hover_speed

        check_hover_speed(ref.v_W_mps[:m])

        def ned(a: np.ndarray) -> np.ndarray:
            return np.stack([a[:m, 1], a[:m, 0], -a[:m, 2]], 1)

        d = np.stack([ned(ref.p_W_m), ned(ref.v_W_mps), ned(ref.a_W_mps2), ned(ref.j_W_mps3),
                      ned(ref.snap_W_mps4)])  # fmt: skip
        around = self._rows_of(np.arange(k_s - 2, k_s + 3))[0]
        new = hover_tail_rows(self.params, around, d, self.wind_mean)
        n_tail = self.n_ctrl - k_a
        hold = np.minimum(np.arange(n_tail - (k_s - k_a)), m - 1)
        rows = np.concatenate([old_rows[:-1], new[hold]])
        acc = np.concatenate([old_acc[:-1], d[2][hold]])
        phase = np.concatenate([old_phase[:-1], np.asarray(ref.phase[:m], np.int64)[hold]])
        tail = DeltaPlan(
            np.arange(k_a, self.n_ctrl, dtype=np.float64) * self._dt, np.ascontiguousarray(rows),
            self.x.copy(), acc, phase, self.plan.kind,
        )  # fmt: skip
        self._parts = [pp for pp in self._parts if pp[0] < k_a] + [(k_a, tail)]
