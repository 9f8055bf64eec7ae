"""Excitation flights for system identification: what separates effects line and circle
missions cannot show.

- ``doublets``: from a hover, repeated blocks of lateral position doublets along x and y
  (short rest-to-rest moves with a fast jerk pulse: roll/pitch rate doublets), a yaw
  sweep +A, -A, back to 0 (minimum-jerk quintic ``10 s^3 - 15 s^4 + 6 s^5``, so the twist
  reference has continuous rate and acceleration), and a vertical up/down step (thrust
  changes). Yaw accelerations separate ``inertia_error`` (moment ``dJ dw/dt``) from
  ``torque_coefficient_error`` (moment ``dQ``, which also carries the rotors' own
  acceleration torque ``J_P dOmega/dt``); rate doublets show ``inertia_error`` on x, y;
  thrust steps show ``motor_lag``.
- ``sprints``: repeated rest-to-rest sprints out and back along x at ``sprint_mps``: the
  angle of attack sweeps from 90 deg (hover) to ~12 deg (cruise) and back at every
  acceleration and braking, so a lift lag (``aero_hysteresis``) shows.
- ``low_hover``: a staircase of hovers from 0.25 m to 3 m c.o.m. height and back,
  repeated, for ``ground_effect`` (``(R / 4 h)^2`` falls from 1.0 % to 0.01 %).

Each is a take-off, the blocks repeated ``repeats`` times (so every held-out time fold of
:mod:`sim.diagnosis.explain` sees the excitation) and a landing, built from the same
rest-to-rest blocks as missions (:mod:`sim.trajectory.reference`).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from sim.airframe import FlightEnvelope
from sim.trajectory.reference import (
    PHASE_GROUND,
    PHASE_HOVER,
    PHASE_LANDED,
    ReferenceTrajectory,
    Segment,
    hold,
    landing,
    sample_segments,
    straight_move,
    takeoff,
)

KINDS = ("doublets", "low_hover", "sprints")


@dataclass(frozen=True)
class Excitation:
    """An excitation flight (see module docstring); ``kind`` is ``doublets`` or ``low_hover``.

    Attributes
    ----------
    kind : flight kind.
    name : id written into recordings.
    altitude_m : hover height of ``doublets``, m.
    repeats : blocks flown.
    doublet_m : length of each lateral / vertical doublet move, m.
    doublet_accel_mps2 : acceleration limit of the doublet moves, m/s^2.
    doublet_jerk_s : jerk pulse of the doublet moves, s.
    yaw_deg : yaw-sweep amplitude, deg.
    yaw_time_s : duration of one yaw transition, s.
    heights_m : hover heights of ``low_hover`` (c.o.m. above the ground), m.
    hold_s : hold after each move / at each height, s.
    sprint_m : length of each sprint of ``sprints``, m.
    sprint_mps : top speed of the sprints, m/s.
    sprint_accel_mps2 : acceleration limit of the sprints, m/s^2.
    """

    kind: str = "doublets"
    name: str = "excitation-doublets"
    altitude_m: float = 3.0
    repeats: int = 6
    doublet_m: float = 2.5
    doublet_accel_mps2: float = 4.0
    doublet_jerk_s: float = 0.6
    yaw_deg: float = 60.0
    yaw_time_s: float = 2.5
    heights_m: tuple[float, ...] = (0.25, 0.45, 0.8, 1.5, 3.0)
    hold_s: float = 1.0
    sprint_m: float = 40.0
    sprint_mps: float = 10.0
    sprint_accel_mps2: float = 4.0

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"field 'kind': value {self.kind!r} (known: {', '.join(KINDS)})")
        if self.repeats < 1:
            raise ValueError(f"field 'repeats': value {self.repeats!r} must be >= 1")
        if min(self.heights_m) <= 0.0:
            raise ValueError(f"field 'heights_m': value {self.heights_m!r} must be > 0")

    def model_dump(self, mode: str = "json") -> dict[str, Any]:
        """The description recorded in a recording's metadata (mission content)."""
        d = asdict(self)
        d["heights_m"] = list(self.heights_m)
        return {"excitation": True, **d}

    def reference(self, envelope: FlightEnvelope, rate_hz: float = 500.0) -> ReferenceTrajectory:
        """The sampled reference (ENU, from ground idle to landed)."""
        build = {"doublets": self._doublets, "low_hover": self._low_hover,
                 "sprints": self._sprints}[self.kind]  # fmt: skip
        segs, yaw = build(envelope)
        ref = sample_segments(segs, rate_hz)
        psi = _yaw_profile(ref.t_s, [s.duration_s for s in segs if s.duration_s > 0.0],
                           [y for s, y in zip(segs, yaw, strict=True) if s.duration_s > 0.0],
                           self.yaw_time_s)  # fmt: skip
        return ReferenceTrajectory(
            ref.t_s, ref.p_W_m, ref.v_W_mps, ref.a_W_mps2, ref.j_W_mps3, ref.snap_W_mps4,
            psi, ref.phase, ref.rate_hz, ref.t_joins_s,
        )  # fmt: skip

    def _doublets(self, env: FlightEnvelope) -> tuple[list[Segment], list[tuple[float, float]]]:
        z0, alt = env.rest_height_m, self.altitude_m
        c = (0.0, 0.0, alt)
        a, tj, d = self.doublet_accel_mps2, self.doublet_jerk_s, self.doublet_m
        v = math.sqrt(a * d / 2.0)  # a triangular-ish profile: the move never cruises long
        A = math.radians(self.yaw_deg)
        segs: list[Segment] = [
            hold((0.0, 0.0, z0), 2.0, PHASE_GROUND),
            takeoff((0.0, 0.0, z0), alt, 1.5, 3.0, 1.0),
            hold(c, 3.0, PHASE_HOVER),
        ]
        yaw: list[tuple[float, float]] = [(0.0, 0.0)] * 3
        for _ in range(self.repeats):
            for e in ((d, 0.0, 0.0), (0.0, d, 0.0), (0.0, 0.0, d)):
                p1 = (c[0] + e[0], c[1] + e[1], c[2] + e[2])
                segs += [straight_move(c, p1, v, a, tj), hold(p1, self.hold_s),
                         straight_move(p1, c, v, a, tj), hold(c, self.hold_s)]  # fmt: skip
                yaw += [(0.0, 0.0)] * 4
            th = self.yaw_time_s + self.hold_s
            segs += [hold(c, th), hold(c, th), hold(c, th)]
            yaw += [(0.0, A), (A, -A), (-A, 0.0)]
        segs += [landing(c, z0, 1.0, 3.0, 1.0), hold((0.0, 0.0, z0), 2.0, PHASE_LANDED)]
        yaw += [(0.0, 0.0)] * 2
        return segs, yaw

    def _low_hover(self, env: FlightEnvelope) -> tuple[list[Segment], list[tuple[float, float]]]:
        z0 = env.rest_height_m
        hs = list(self.heights_m)
        stair = hs + hs[-2::-1]
        segs: list[Segment] = [
            hold((0.0, 0.0, z0), 2.0, PHASE_GROUND),
            takeoff((0.0, 0.0, z0), hs[0], 0.5, 2.0, 1.0),
            hold((0.0, 0.0, hs[0]), 2.0 * self.hold_s),
        ]
        cur = hs[0]
        for _ in range(self.repeats):
            for h in stair[1:]:
                segs += [straight_move((0.0, 0.0, cur), (0.0, 0.0, h), 0.8, 2.0, 0.5),
                         hold((0.0, 0.0, h), 3.0 * self.hold_s)]  # fmt: skip
                cur = h
        segs += [landing((0.0, 0.0, cur), z0, 0.5, 2.0, 1.0),
                 hold((0.0, 0.0, z0), 2.0, PHASE_LANDED)]  # fmt: skip
        return segs, [(0.0, 0.0)] * len(segs)

    def _sprints(self, env: FlightEnvelope) -> tuple[list[Segment], list[tuple[float, float]]]:
        z0, alt = env.rest_height_m, self.altitude_m
        a, c, d = self.sprint_accel_mps2, (0.0, 0.0, alt), self.sprint_m
        segs: list[Segment] = [
            hold((0.0, 0.0, z0), 2.0, PHASE_GROUND),
            takeoff((0.0, 0.0, z0), alt, 1.5, 3.0, 1.0),
            hold(c, 3.0, PHASE_HOVER),
        ]
        for _ in range(self.repeats):
            p1 = (d, 0.0, alt)
            segs += [straight_move(c, p1, self.sprint_mps, a, self.doublet_jerk_s),
                     hold(p1, self.hold_s),
                     straight_move(p1, c, self.sprint_mps, a, self.doublet_jerk_s),
                     hold(c, self.hold_s)]  # fmt: skip
        segs += [landing(c, z0, 1.0, 3.0, 1.0), hold((0.0, 0.0, z0), 2.0, PHASE_LANDED)]
        return segs, [(0.0, 0.0)] * len(segs)


def _yaw_profile(
    t: np.ndarray, durations: list[float], yaw: list[tuple[float, float]], T: float
) -> np.ndarray:
    """Twist reference: in each block from ``yaw[k][0]`` to ``yaw[k][1]`` by a minimum-jerk
    quintic over the first ``T`` seconds (or the block, if shorter), held after."""
    starts = np.concatenate([[0.0], np.cumsum(durations)])
    psi = np.zeros_like(t)
    for k, (y0, y1) in enumerate(yaw):
        m = (t >= starts[k]) & (t < starts[k + 1])
        if k == len(yaw) - 1:
            m |= t >= starts[k + 1]
        Tk = min(T, durations[k])
        s = np.clip((t[m] - starts[k]) / Tk, 0.0, 1.0)
        psi[m] = y0 + (y1 - y0) * (10 * s**3 - 15 * s**4 + 6 * s**5)
    return psi


def excitation_from_dict(d: dict[str, Any]) -> Excitation:
    """Inverse of :meth:`Excitation.model_dump`."""
    kw = {k: v for k, v in d.items() if k != "excitation"}
    if "heights_m" in kw:
        kw["heights_m"] = tuple(float(h) for h in kw["heights_m"])
    return Excitation(**kw)


def doublets() -> Excitation:
    """The proof's rate-doublet / yaw-sweep flight."""
    return Excitation()


def sprints() -> Excitation:
    """The proof's angle-of-attack sweep flight."""
    return Excitation(kind="sprints", name="excitation-sprints", altitude_m=10.0)


def low_hover() -> Excitation:
    """The proof's ground-effect staircase."""
    return Excitation(kind="low_hover", name="excitation-low-hover", repeats=3)
