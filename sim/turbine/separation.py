"""Separation proof of a fleet's planned trajectories on one fleet clock.

Every vehicle's timeline is its position sampled every ``dt_s`` on the shared clock (padded
with the pad position before, between and after its sorties). The proof checks the
pairwise distance at every ``decimation``-th sample and subtracts what the two vehicles can
close in half a checked interval: a time ``t`` lies within ``h = decimation * dt / 2`` of a
checked time, in which vehicle i moves at most ``v_i h`` (``v_i`` its largest speed) and
the distance, being 1-Lipschitz in each position, drops by at most ``(v_i + v_j) h``. The
same argument as the clearance proof of :func:`sim.turbine.planner.prove_clearance`.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class SeparationProof:
    """Proved lower bound of the pairwise distance of a fleet at every instant.

    Attributes
    ----------
    min_m : float
        Lower bound of the smallest distance between any two vehicles, m.
    t_s : float
        Fleet time of the closest checked samples, s.
    pair : tuple of int
        Indices of the closest pair (i < j).
    p_W_m : tuple of float
        Midpoint of the closest pair there, m.
    bound_m : float
        What was subtracted for the unchecked instants, m.
    """

    min_m: float
    t_s: float
    pair: tuple[int, int]
    p_W_m: tuple[float, float, float]
    bound_m: float

    def describe(self, names: Sequence[str] | None = None) -> str:
        """One line: ``closest V1-V2 8.2 m at t = 812 s near (315, 40, 65)``."""
        i, j = self.pair
        a, b = (names[i], names[j]) if names is not None else (f"#{i}", f"#{j}")
        x, y, z = self.p_W_m
        return (
            f"closest {a}-{b} {self.min_m:.1f} m at t = {self.t_s:.0f} s near "
            f"({x:.0f}, {y:.0f}, {z:.0f})"
        )


def pairwise_distance_m(
    timelines: Sequence[FloatArray],
) -> tuple[FloatArray, list[tuple[int, int]]]:
    """Distance of every pair (i < j) at every sample, shape (pairs, T), m, and the pairs."""
    pairs = list(itertools.combinations(range(len(timelines)), 2))
    if not pairs:
        return np.zeros((0, 0)), pairs
    d = np.stack([np.linalg.norm(timelines[i] - timelines[j], axis=1) for i, j in pairs])
    return d, pairs


def prove_separation(
    timelines: Sequence[FloatArray],
    v_max_mps: Sequence[float],
    dt_s: float,
    decimation: int = 1,
) -> SeparationProof:
    """Lower bound of the distance between any two vehicles at every instant (module docstring).

    Parameters
    ----------
    timelines : sequence of ndarray (T, 3)
        Planned positions of each vehicle on the fleet clock, all the same length, m.
    v_max_mps : sequence of float
        Largest planned speed of each vehicle, m/s.
    dt_s : float
        Sample interval of the timelines, s.
    decimation : int, optional
        Check every ``decimation``-th sample (and the last).

    Returns
    -------
    SeparationProof
        ``min_m`` = min over checked samples and pairs of the distance less
        ``(v_i + v_j) * decimation * dt_s / 2``.
    """
    if len(timelines) < 2:
        return SeparationProof(float("inf"), 0.0, (0, 0), (0.0, 0.0, 0.0), 0.0)
    n = len(timelines[0])
    if any(len(tl) != n for tl in timelines):
        raise ValueError("timelines must all have the same length")
    idx = np.arange(0, n, max(1, decimation))
    if idx[-1] != n - 1:
        idx = np.append(idx, n - 1)
    sub = [np.asarray(tl, dtype=float)[idx] for tl in timelines]
    d, pairs = pairwise_distance_m(sub)
    h = 0.5 * max(1, decimation) * dt_s
    bounds = np.array([(v_max_mps[i] + v_max_mps[j]) * h for i, j in pairs])
    lower = d - bounds[:, None]
    k_pair, k_t = np.unravel_index(int(np.argmin(lower)), lower.shape)
    i, j = pairs[int(k_pair)]
    mid = 0.5 * (sub[i][k_t] + sub[j][k_t])
    return SeparationProof(
        float(lower[k_pair, k_t]),
        float(idx[k_t] * dt_s),
        (i, j),
        (float(mid[0]), float(mid[1]), float(mid[2])),
        float(bounds[k_pair]),
    )
