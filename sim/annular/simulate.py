"""Fly a reference trajectory with the annular-wing twin.

:class:`AnnularSession` is the stepping interface (the real-time server advances it a few
control periods per tick; it can replace the rest of the reference, e.g. "land now");
:func:`simulate` runs a session to the end as fast as possible (``twin fly``, campaigns).
Both are glue between the pure pieces: they pack parameters, draw the aeroelastic noise
from the caller's seeded ``numpy.random.Generator``, run the compiled closed loop
(:mod:`sim.annular.closed_loop`) and return named, unit-carrying columns. No clock is read
except to report the wall time a call took.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from sim.annular.allocation_inner import ALLOC_ALGORITHM1, ALLOC_HOVER
from sim.annular.closed_loop import (
    FL_CRASH_CODE,
    FL_CRASH_T,
    FL_CRASHED,
    FL_MAX_IMPACT,
    N_FLAGS,
    initial_state,
    noise_ticks_per_control_step,
    record_layout,
    record_width,
    run_segment,
)
from sim.annular.controller import controller_memory_size, reset_memory
from sim.annular.model import pack, pack_gains
from sim.annular.params import DEFAULT_GAINS, AnnularGains, AnnularParams
from sim.effects.kernel import initial_eta
from sim.estimation.loop import disabled_estimator, est_record_layout, make_estimator
from sim.rotations import tilt_angle_rad
from sim.sensors.params import SensorSuite
from sim.trajectory.reference import PHASE_LANDED, ReferenceTrajectory
from sim.wind.input import WindInput

ALLOCATIONS = {"algorithm1": ALLOC_ALGORITHM1, "hover": ALLOC_HOVER}
CRASH_REASONS = {
    0: "",
    1: "non-finite state",
    2: "hard impact with the ground",
    3: "ground contact while tilted more than 45 deg",
    4: "position error above 50 m",
}

_SUFFIXES = {3: ("x", "y", "z"), 4: ("w", "x", "y", "z")}
_GROUP_SUFFIXES = {"eta_wing": ("L", "D", "P")}
_PER_ROTOR = {"rotor_radps", "motor_V", "rotor_cmd_radps", "motor_A", "esc_radps"}
ESTIMATORS = ("truth", "ekf")
HOVER_TILT_DEG = 30.0
"""Tilt of k from the vertical below which the flight regime is hover, deg."""
WINGBORNE_TILT_DEG = 60.0
"""Tilt above which the regime is wing-borne, deg."""
TRANSITION_SPEED_MPS = 5.0
"""Horizontal speed above which a transition is towards wing-borne flight, m/s."""


def _names(layout: list[tuple[str, int]]) -> list[str]:
    names: list[str] = []
    for group, width in layout:
        if width == 1:
            names.append(group)
        elif group in _PER_ROTOR:
            names.extend(f"{group}_{i}" for i in range(width))
        elif group in _GROUP_SUFFIXES:
            names.extend(f"{group}_{s}" for s in _GROUP_SUFFIXES[group])
        else:
            names.extend(f"{group}_{s}" for s in _SUFFIXES[width])
    return names


def column_names(n_rotors: int) -> list[str]:
    """Named columns of a record row (units in the names, DESIGN.md §6)."""
    return _names(record_layout(n_rotors))


def est_column_names(n_rotors: int) -> list[str]:
    """Named columns of the estimator part (sensors, estimate, covariance, NEES/NIS)."""
    return _names(est_record_layout(n_rotors))


@dataclass(frozen=True)
class FlightOptions:
    """How to fly (not what: that is the reference)."""

    allocation: str = "algorithm1"
    aeroelastic_noise: bool = True
    # RK4 step of the physics: one per control period; the flown trajectory is within
    # 2 um of a 4 kHz integration (tests/sim/annular/test_integration_step.py)
    physics_rate_hz: float = 500.0
    record_rate_hz: float = 100.0
    wind: WindInput | None = field(default=None, compare=False)
    initial_state: np.ndarray | None = field(default=None, compare=False)
    estimator: str = "truth"  # "truth": fly on the true state; "ekf": sensors + EKF (Sec. 3.1)
    sensors: SensorSuite | None = field(default=None, compare=False)
    # plant effects (sim.effects.layout, (NFX,) array) the controller does not know about
    effects: np.ndarray | None = field(default=None, compare=False)
    # estimate the wind for the allocation (sim.annular.wind_observer); False: the paper's
    # cascade, which assumes still air (Sec. 3.3)
    wind_observer: bool = True
    # "twin": the default controller (sim.annular.gust); "paper": seed 000's cascade
    controller: str = "twin"
    # seconds of a clock the caller chooses (a benchmark's time.perf_counter): the session
    # times its stepping with it (FlightResult.wall_time_s); None: not timed (0). The
    # simulation itself reads no clock.
    timer: Callable[[], float] | None = field(default=None, compare=False)


@dataclass
class FlightResult:
    columns: dict[str, np.ndarray]
    crashed: bool
    crash_reason: str
    crash_time_s: float
    max_impact_speed_mps: float
    sim_time_s: float
    wall_time_s: float


class AnnularSession:
    """A flight in progress: state, controller memory and recording buffer.

    Parameters
    ----------
    params, ref, opts, rng, gains
        As for :func:`simulate`. ``ref`` fixes the flight's length: the recording buffer
        and the pre-drawn noise cover ``len(ref)`` control steps.
    """

    def __init__(
        self,
        params: AnnularParams,
        ref: ReferenceTrajectory,
        opts: FlightOptions,
        rng: np.random.Generator,
        gains: AnnularGains = DEFAULT_GAINS,
    ) -> None:
        if opts.allocation not in ALLOCATIONS:
            raise ValueError(
                f"allocation: unknown value {opts.allocation!r}; use one of {sorted(ALLOCATIONS)}"
            )
        if abs(ref.rate_hz - gains.control_rate_hz) > 1e-9:
            raise ValueError(
                f"reference sampled at {ref.rate_hz} Hz, "
                f"controller runs at {gains.control_rate_hz} Hz"
            )
        self.substeps = round(opts.physics_rate_hz / gains.control_rate_hz)
        self.rec_every = round(gains.control_rate_hz / opts.record_rate_hz)
        if (
            self.substeps < 1
            or abs(self.substeps * gains.control_rate_hz - opts.physics_rate_hz) > 1e-6
        ):
            raise ValueError("physics_rate_hz must be an integer multiple of the control rate")
        self.params = params
        self.opts = opts
        self.M = pack(params, opts.effects)
        self.G = pack_gains(gains, opts.wind_observer, opts.controller)
        n = params.n_rotors
        self.n_ctrl = len(ref)
        n_eta = self.n_ctrl * noise_ticks_per_control_step(self.M, self.G)
        self.eta_normals = (
            rng.standard_normal((n_eta, 3)) if opts.aeroelastic_noise else np.zeros((1, 3))
        )
        if opts.initial_state is not None:
            self.x = np.array(opts.initial_state, dtype=np.float64)
        else:
            self.x = initial_state(
                n, np.array([ref.p_W_m[0, 0], ref.p_W_m[0, 1], params.rest_height_m])
            )
        self.cs = np.zeros(controller_memory_size(n))
        reset_memory(self.cs, n)
        self.u = np.zeros(n)
        self.eta = initial_eta(self.x, n)  # aeroelastic noise (3) + effect states
        n_rec = (self.n_ctrl + self.rec_every - 1) // self.rec_every
        self.rec = np.full((n_rec, record_width(n)), np.nan)
        self.flags = np.zeros(N_FLAGS)
        wind = opts.wind or WindInput.calm()
        self.wind_mean = np.array(wind.mean, dtype=np.float64)
        self.wind_seq = np.ascontiguousarray(wind.seq, dtype=np.float64)
        self.ref_p = np.array(ref.p_W_m, dtype=np.float64)
        self.ref_v = np.array(ref.v_W_mps, dtype=np.float64)
        self.ref_a = np.array(ref.a_W_mps2, dtype=np.float64)
        self.ref_psi = np.array(ref.psi_rad, dtype=np.float64)
        self.ref_phase = np.array(ref.phase, dtype=np.int64)
        if opts.estimator not in ESTIMATORS:
            raise ValueError(
                f"estimator: unknown value {opts.estimator!r}; use one of {sorted(ESTIMATORS)}"
            )
        if opts.estimator == "ekf":
            rng_sensors, rng_init = rng.spawn(2)
            self.est = make_estimator(
                opts.sensors or SensorSuite(), n, self.x, self.n_ctrl, n_rec,
                gains.control_rate_hz, rng_sensors, rng_init,
            )  # fmt: skip
        else:
            self.est = disabled_estimator(n, self.x.shape[0])
        self.k = 0
        self.wall_s = 0.0
        self.column_names = column_names(n) + (est_column_names(n) if self.est.on else [])

    # ------------------------------------------------------------------ state
    @property
    def dt_s(self) -> float:
        return float(self.G.dt)

    @property
    def t_s(self) -> float:
        """Simulated time of the state, s."""
        return self.k * self.G.dt

    @property
    def crashed(self) -> bool:
        return bool(self.flags[FL_CRASHED])

    @property
    def crash_reason(self) -> str:
        return CRASH_REASONS[int(self.flags[FL_CRASH_CODE])] if self.crashed else ""

    @property
    def done(self) -> bool:
        return self.crashed or self.k >= self.n_ctrl

    @property
    def landed(self) -> bool:
        """Flown to its end with the reference's last phase ``landed``, not crashed."""
        return self.done and not self.crashed and int(self.ref_phase[-1]) == PHASE_LANDED

    @property
    def record_rate_hz(self) -> float:
        return float(self.opts.record_rate_hz)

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
        timer = self.opts.timer
        t0 = timer() if timer is not None else 0.0
        self.k = run_segment(
            self.M, self.G, self.x, self.cs, self.ref_p, self.ref_v, self.ref_a, self.ref_psi,
            self.ref_phase, k0, k1, self.substeps, self.wind_mean, self.wind_seq, self.eta,
            self.eta_normals, self.opts.aeroelastic_noise, ALLOCATIONS[self.opts.allocation],
            self.u, self.rec, self.rec_every, self.flags, self.est,
        )  # fmt: skip
        if timer is not None:
            self.wall_s += timer() - t0
        return self.k - k0

    def run_to_end(self) -> None:
        self.step(self.n_ctrl - self.k)

    def reference_sample(self, k: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, float, int]:
        """(p_W_m, v_W_mps, a_W_mps2, psi_rad, phase) of the reference at step ``k``."""
        k = max(0, min(k, self.n_ctrl - 1))
        return (self.ref_p[k].copy(), self.ref_v[k].copy(), self.ref_a[k].copy(),
                float(self.ref_psi[k]), int(self.ref_phase[k]))  # fmt: skip

    def regime(self) -> str:
        """Flight regime from the tilt of k from the vertical in the last recorded row:
        hover below :data:`HOVER_TILT_DEG`, wing-borne above :data:`WINGBORNE_TILT_DEG`,
        in between a transition, towards wing-borne while the horizontal speed exceeds
        :data:`TRANSITION_SPEED_MPS` (before the first row: hover)."""
        row = self.latest()
        if not row:
            return "hover"
        q = np.array([row["q_WB_w"], row["q_WB_x"], row["q_WB_y"], row["q_WB_z"]])
        tilt = math.degrees(float(tilt_angle_rad(q[None, :])[0]))
        if not math.isfinite(tilt) or tilt < HOVER_TILT_DEG:
            return "hover"
        if tilt > WINGBORNE_TILT_DEG:
            return "wing-borne"
        speed = math.hypot(row["v_W_mps_x"], row["v_W_mps_y"])
        return "transition to wing-borne" if speed > TRANSITION_SPEED_MPS else "transition to hover"

    def replan_step(self, action: str = "re-plan", defer: bool = False) -> int:
        """The current step: the cascade inverts its reference online, so a re-plan may
        start at once (never refused, never deferred)."""
        return self.k

    def replace_reference_from_now(
        self, ref: ReferenceTrajectory, k_start: int | None = None
    ) -> None:
        """Fly ``ref`` from step ``k_start`` on (default: the current step; a step already
        flown counts as the current one, the caller cuts ``ref``); sample 0 of ``ref`` is
        that step.

        The flight's length is fixed at creation: the new reference is cut, or held at its
        last sample, to fill the remaining steps.
        """
        k = self.k if k_start is None else max(self.k, int(k_start))
        m = self.n_ctrl - k
        idx = np.minimum(np.arange(m), len(ref) - 1)
        self.ref_p[k:] = ref.p_W_m[idx]
        self.ref_v[k:] = ref.v_W_mps[idx]
        self.ref_a[k:] = ref.a_W_mps2[idx]
        self.ref_psi[k:] = ref.psi_rad[idx]
        self.ref_phase[k:] = ref.phase[idx]

    def rows(self, start: int, stop: int | None = None) -> np.ndarray:
        """Recorded rows ``start:stop`` (layout :attr:`column_names`), a copy."""
        stop = self.rows_recorded if stop is None else min(stop, self.rows_recorded)
        if self.est.on:
            return np.hstack([self.rec[start:stop], self.est.rec[start:stop]])
        return self.rec[start:stop].copy()

    def latest(self) -> dict[str, float]:
        """The last recorded row as a name -> value dict (empty before the first row)."""
        n = self.rows_recorded
        if n == 0:
            return {}
        row = self.rows(n - 1, n)[0]
        return {name: float(v) for name, v in zip(self.column_names, row, strict=True)}

    def result(self) -> FlightResult:
        # one transposed copy: each column is a contiguous row of it (one copy per column
        # cost ~70 strided copies per flight)
        n = self.rows_recorded
        rec = np.hstack([self.rec[:n], self.est.rec[:n]]) if self.est.on else self.rec[:n]
        rec_T = np.ascontiguousarray(rec.T)
        cols = dict(zip(self.column_names, rec_T, strict=True))
        return FlightResult(
            columns=cols,
            crashed=self.crashed,
            crash_reason=CRASH_REASONS[int(self.flags[FL_CRASH_CODE])],
            crash_time_s=float(self.flags[FL_CRASH_T]),
            max_impact_speed_mps=float(self.flags[FL_MAX_IMPACT]),
            sim_time_s=self.t_s,
            wall_time_s=self.wall_s,
        )


def simulate(
    params: AnnularParams,
    ref: ReferenceTrajectory,
    opts: FlightOptions,
    rng: np.random.Generator,
    gains: AnnularGains = DEFAULT_GAINS,
) -> FlightResult:
    """Fly ``ref`` closed loop to its end (or a crash). All randomness comes from ``rng``."""
    s = AnnularSession(params, ref, opts, rng, gains)
    s.run_to_end()
    return s.result()
