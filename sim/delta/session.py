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

import time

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
    """

    def __init__(
        self,
        params: DeltaParams,
        plan: DeltaPlan,
        wind: WindInput | None = None,
        record_rate_hz: float = 100.0,
        physics_rate_hz: float = 1000.0,
    ) -> None:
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
        return self.done and not self.crashed and int(self.plan.phase[-1]) == PHASE_LANDED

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
        t0 = time.perf_counter()
        self.k = int(
            cl.run_segment(
                self.M, self.x, self.cs, self.ref, self.feet, k0, k1, self.substeps, self._dt,
                self.wind_mean, self.wind_seq, self.u, self.rec, self.rec_every, self.flags,
            )
        )  # fmt: skip
        self.wall_s += time.perf_counter() - t0
        return self.k - k0

    def run_to_end(self) -> None:
        self.step(self.n_ctrl - self.k)

    # ------------------------------------------------------------------ records
    def _convert(self, stop: int) -> None:
        """Convert the kernel rows up to ``stop`` (each row once, in batches)."""
        n0 = self._n_conv
        if stop <= n0:
            return
        cols = record_columns(self.params, self.plan, self.rec[n0:stop], self.rec_every, n0)
        for j, name in enumerate(self.column_names):
            self._conv[n0:stop, j] = cols[name]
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
        b = self.ref[:, cl.R_BLEND]
        trend = float(b[min(self.n_ctrl - 1, k + TREND_STEPS)] - b[max(0, k - TREND_STEPS)])
        return regime_of_blend(float(b[k]), trend)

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
        k = max(0, min(k, self.n_ctrl - 1))
        r = self.ref[k]

        def enu(a: np.ndarray) -> np.ndarray:
            return np.array([a[1], a[0], -a[2]])

        return (enu(r[cl.R_P : cl.R_P + 3]), enu(r[cl.R_V : cl.R_V + 3]),
                enu(self.plan.a_ref_I[k]), 0.0, int(self.plan.phase[k]))  # fmt: skip

    def replace_reference_from_now(self, ref: ReferenceTrajectory) -> None:
        """Not available: a delta plan carries its feedforward and scheduled gains, which a
        re-planned position reference does not give (raises NotImplementedError)."""
        raise NotImplementedError(
            "the delta wing flies its plan to its own landing; in-flight re-planning "
            "(land now, divert) is not implemented for it"
        )
