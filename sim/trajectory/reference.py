"""Sampled reference trajectory and the composer that builds it from rest-to-rest segments.

A :class:`ReferenceTrajectory` holds position and its derivatives up to snap, a twist (yaw)
reference and a phase code, sampled at a fixed rate on the grid ``t_k = k / rate_hz``. It
is made by :func:`sample_segments` from building blocks that each start and stop at rest
(:class:`~sim.trajectory.line.Hold`, :class:`~sim.trajectory.line.StraightMove`,
:class:`~sim.trajectory.circle.CircleMove`), so p, v, a, jerk and snap are continuous at
the joins. Translations follow the harmonic-jerk model of seed 000 §3.8 eq. (70).

The phase codes and building blocks are re-exported here so a caller needs one import.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np
from numpy.typing import NDArray

from sim.grid import block_index, index_at, samples_to_cover
from sim.trajectory.circle import CircleMove, circle
from sim.trajectory.line import Hold, StraightMove, landing, straight_move, takeoff
from sim.trajectory.phases import (
    PHASE_CRUISE,
    PHASE_GROUND,
    PHASE_HOVER,
    PHASE_LANDED,
    PHASE_LANDING,
    PHASE_MOVE,
    PHASE_NAMES,
    PHASE_TAKEOFF,
    phase_name,
    phase_names,
)
from sim.trajectory.segment import FloatArray, Segment, as_vec3

__all__ = [
    "PHASE_CRUISE",
    "PHASE_GROUND",
    "PHASE_HOVER",
    "PHASE_LANDED",
    "PHASE_LANDING",
    "PHASE_MOVE",
    "PHASE_NAMES",
    "PHASE_TAKEOFF",
    "CircleMove",
    "Hold",
    "ReferenceTrajectory",
    "Segment",
    "StraightMove",
    "circle",
    "hold",
    "landing",
    "phase_name",
    "phase_names",
    "sample_segments",
    "straight_move",
    "takeoff",
]

_JOIN_TOL_M = 1e-9


def _readonly(a: NDArray[np.generic]) -> None:
    a.flags.writeable = False


@dataclass(frozen=True, eq=False)
class ReferenceTrajectory:
    """Reference sampled at a fixed rate (world frame W: ENU, z up; SI units).

    Attributes
    ----------
    t_s : FloatArray
        Sample times ``k / rate_hz``, s, shape (N,).
    p_W_m : FloatArray
        Position, m, shape (N, 3).
    v_W_mps : FloatArray
        Velocity, m/s, shape (N, 3).
    a_W_mps2 : FloatArray
        Acceleration, m/s^2, shape (N, 3).
    j_W_mps3 : FloatArray
        Jerk, m/s^3, shape (N, 3).
    snap_W_mps4 : FloatArray
        Snap, m/s^4, shape (N, 3).
    psi_rad : FloatArray
        Twist (yaw) reference about z_W, rad, shape (N,).
    phase : NDArray[np.int8]
        Phase code per sample (``PHASE_*``), shape (N,).
    rate_hz : float
        Sample rate, Hz.
    t_joins_s : FloatArray
        Times at which one building block hands over to the next, s, shape (M,).

    Notes
    -----
    Arrays are made read-only on construction.
    """

    t_s: FloatArray
    p_W_m: FloatArray
    v_W_mps: FloatArray
    a_W_mps2: FloatArray
    j_W_mps3: FloatArray
    snap_W_mps4: FloatArray
    psi_rad: FloatArray
    phase: NDArray[np.int8]
    rate_hz: float
    t_joins_s: FloatArray = field(default_factory=lambda: np.zeros(0))

    phase_names: ClassVar[Mapping[int, str]] = PHASE_NAMES

    def __post_init__(self) -> None:
        n = self.t_s.shape[0]
        if self.t_s.shape != (n,) or n < 1:
            raise ValueError(f"t_s must have shape (N,) with N >= 1, got {self.t_s.shape}")
        for name in ("p_W_m", "v_W_mps", "a_W_mps2", "j_W_mps3", "snap_W_mps4"):
            if getattr(self, name).shape != (n, 3):
                shape = getattr(self, name).shape
                raise ValueError(f"{name} must have shape ({n}, 3), got {shape}")
        for name in ("psi_rad", "phase"):
            if getattr(self, name).shape != (n,):
                shape = getattr(self, name).shape
                raise ValueError(f"{name} must have shape ({n},), got {shape}")
        if self.phase.dtype != np.int8:
            raise ValueError(f"phase must be int8, got {self.phase.dtype}")
        if not (math.isfinite(self.rate_hz) and self.rate_hz > 0.0):
            raise ValueError(f"rate_hz must be finite and > 0, got {self.rate_hz!r}")
        for name in (
            "t_s",
            "p_W_m",
            "v_W_mps",
            "a_W_mps2",
            "j_W_mps3",
            "snap_W_mps4",
            "psi_rad",
            "phase",
            "t_joins_s",
        ):
            _readonly(getattr(self, name))

    def __len__(self) -> int:
        return int(self.t_s.shape[0])

    @property
    def dt_s(self) -> float:
        """Sample period ``1 / rate_hz``, s."""
        return 1.0 / self.rate_hz

    @property
    def duration_s(self) -> float:
        """Time of the last sample, s."""
        return float(self.t_s[-1])

    @property
    def speed_mps(self) -> FloatArray:
        """Speed ``|v_W|``, m/s, shape (N,)."""
        return np.asarray(np.linalg.norm(self.v_W_mps, axis=1))

    def phase_mask(self, code: int) -> NDArray[np.bool_]:
        """Samples whose phase equals ``code``, shape (N,)."""
        return np.asarray(self.phase == code)

    def index_at(self, t_s: float) -> int:
        """Index of the last sample at or before ``t_s`` (clamped to the range)."""
        return int(np.clip(index_at(t_s, self.rate_hz), 0, len(self) - 1))


def hold(
    p_W_m: tuple[float, float, float] | FloatArray,
    duration_s: float,
    phase: int = PHASE_HOVER,
    psi_rad: float = 0.0,
) -> Hold:
    """Hold (hover, or idle on the ground) at a point.

    Parameters
    ----------
    p_W_m : Vec3 or FloatArray
        Point held, world frame, m.
    duration_s : float
        Duration, s (>= 0).
    phase : int, optional
        Phase code; PHASE_HOVER by default.
    psi_rad : float, optional
        Twist (yaw) reference, rad.

    Returns
    -------
    Hold
        The building block.
    """
    return Hold(as_vec3(p_W_m, "p_W_m"), float(duration_s), phase, float(psi_rad))


def sample_segments(segments: Sequence[Segment], rate_hz: float) -> ReferenceTrajectory:
    """Compose segments end to end and sample them on ``t_k = k / rate_hz``.

    Parameters
    ----------
    segments : sequence of Segment
        Building blocks in flight order; each must start where the previous one ends.
        Zero-duration blocks are dropped.
    rate_hz : float
        Sample rate, Hz (> 0).

    Returns
    -------
    ReferenceTrajectory
        Samples from ``t = 0`` up to the first grid point at or after the end of the last
        block (which is then extended at rest).

    Raises
    ------
    ValueError
        If there is no segment with a positive duration, the rate is not positive, or two
        consecutive blocks do not meet (gap larger than 1e-9 m).
    """
    if not (math.isfinite(rate_hz) and rate_hz > 0.0):
        raise ValueError(f"rate_hz must be finite and > 0, got {rate_hz!r}")
    segs = [s for s in segments if s.duration_s > 0.0]
    if not segs:
        raise ValueError("need at least one segment with a positive duration")
    for i, (prev, nxt) in enumerate(itertools.pairwise(segs)):
        gap = math.dist(prev.end_W_m, nxt.start_W_m)
        if gap > _JOIN_TOL_M:
            raise ValueError(f"segment {i + 1} starts {gap:.3g} m away from where segment {i} ends")
    durations = np.array([s.duration_s for s in segs])
    starts = np.concatenate([[0.0], np.cumsum(durations)])
    total = float(starts[-1])
    n = samples_to_cover(total, rate_hz)
    t = np.arange(n, dtype=float) / rate_hz
    # a sample on a join (up to rounding) belongs to the segment it opens (sim.grid)
    which = np.clip(block_index(starts, t), 0, len(segs) - 1)

    p = np.empty((n, 3))
    v, a, j, snap = np.empty((n, 3)), np.empty((n, 3)), np.empty((n, 3)), np.empty((n, 3))
    psi = np.empty(n)
    phase = np.empty(n, dtype=np.int8)
    # ``which`` is non-decreasing, so the samples of block k are one contiguous slice
    bounds = np.searchsorted(which, np.arange(len(segs) + 1), side="left")
    for k, seg in enumerate(segs):
        m = slice(int(bounds[k]), int(bounds[k + 1]))
        if m.start == m.stop:
            continue
        smp = seg.evaluate(t[m] - starts[k])
        p[m], v[m], a[m], j[m] = smp.p_W_m, smp.v_W_mps, smp.a_W_mps2, smp.j_W_mps3
        snap[m], psi[m], phase[m] = smp.snap_W_mps4, smp.psi_rad, smp.phase
    return ReferenceTrajectory(
        t, p, v, a, j, snap, psi, phase, float(rate_hz), t_joins_s=starts[1:-1].copy()
    )
