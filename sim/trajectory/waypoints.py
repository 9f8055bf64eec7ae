"""Waypoint route: a chain of rest-to-rest building blocks through points and circles.

A route starts at rest at ``start_W_m`` and flies, in order,

- :class:`GoTo`: a straight move (seed 000 §3.8 eq. (70) harmonic-jerk profile along the
  segment, :func:`~sim.trajectory.line.straight_move`) that arrives at rest on the point,
  then a hover of ``hold_s`` (stop-and-go corner);
- :class:`Loiter`: a straight move to the circle point nearest the current position
  (radially, at rest on arrival), then :func:`~sim.trajectory.circle.circle`: from rest the
  arc length speeds up along the tangent (the acceleration turns from tangential to
  centripetal as the speed grows, ``a_W = -(v^2/r) e_r + sigma a e_t``), ``turns`` laps at
  cruise, braking to rest on the circle.

Every block starts and ends at rest, so the composed reference is continuous in p, v, a,
jerk and snap (:mod:`sim.trajectory.segment`). A straight leg that climbs or descends flies
at most the climb (descent) rate vertically: its speed is ``min(v, w / |sin gamma|)`` with
``gamma`` the leg's flight-path angle and ``w`` the rate limit.

Stop-and-go was chosen over blended corners because the reference then passes exactly
through every waypoint (the point a ground station is told was reached) and never asks
more than ``a_max`` of the vehicle (two overlapping ramps can add up to ``2 a_max``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

from sim.trajectory.circle import circle
from sim.trajectory.line import Hold, straight_move
from sim.trajectory.phases import PHASE_HOVER
from sim.trajectory.segment import Segment, Vec3, as_vec3

SAME_POINT_M = 1e-9
"""Two points closer than this are the same (no move between them), m."""


@dataclass(frozen=True)
class GoTo:
    """Fly straight to ``p_W_m`` at up to ``speed_mps``, stop, hover ``hold_s``."""

    p_W_m: Vec3
    speed_mps: float
    hold_s: float = 0.0


@dataclass(frozen=True)
class Loiter:
    """Fly ``turns`` laps of a horizontal circle at ``speed_mps`` (centre z: its height)."""

    center_W_m: Vec3
    radius_m: float
    turns: int
    speed_mps: float
    direction: Literal["ccw", "cw"] = "ccw"


RouteLeg = GoTo | Loiter


@dataclass(frozen=True)
class RouteLimits:
    """Motion limits of a route (SI units)."""

    a_max_mps2: float
    """Path (tangential) acceleration limit, m/s^2."""
    T_j_s: float
    """Jerk pulse duration of eq. (70), s."""
    climb_rate_mps: float
    """Largest upward speed component of a straight leg, m/s."""
    descent_rate_mps: float
    """Largest downward speed component of a straight leg, m/s."""


@dataclass(frozen=True)
class Route:
    """Building blocks of a route and where each leg is reached.

    Attributes
    ----------
    segments : list of Segment
        Blocks in flight order (zero-duration blocks included, so indices are stable).
    arrival_index : list of int
        For each leg, the index in ``segments`` of the block at whose end the leg is
        reached (a GoTo: its move; a Loiter: its circle); ``-1`` when the leg is reached
        before the first block (a GoTo to the start point).
    end_W_m : Vec3
        Where the route ends (at rest), m.
    """

    segments: list[Segment]
    arrival_index: list[int]
    end_W_m: Vec3


def leg_speed_mps(p0: Vec3, p1: Vec3, speed_mps: float, lim: RouteLimits) -> float:
    """Speed of a straight leg: ``speed_mps`` capped so the vertical rate stays within
    ``climb_rate_mps`` (up) or ``descent_rate_mps`` (down), m/s."""
    d = math.dist(p0, p1)
    if d <= SAME_POINT_M:
        return speed_mps
    sin_gamma = (p1[2] - p0[2]) / d
    rate = lim.climb_rate_mps if sin_gamma > 0.0 else lim.descent_rate_mps
    if abs(sin_gamma) * speed_mps > rate:
        return rate / abs(sin_gamma)
    return speed_mps


def loiter_entry_W_m(p_W_m: Vec3, leg: Loiter) -> tuple[Vec3, float]:
    """Circle point nearest ``p_W_m`` (horizontally; east if above the centre) and its
    polar angle about the centre, from +x_W towards +y_W (m, rad)."""
    cx, cy, cz = leg.center_W_m
    dx, dy = p_W_m[0] - cx, p_W_m[1] - cy
    theta = math.atan2(dy, dx) if math.hypot(dx, dy) > SAME_POINT_M else 0.0
    r = leg.radius_m
    return (cx + r * math.cos(theta), cy + r * math.sin(theta), cz), theta


def _move(p0: Vec3, p1: Vec3, speed_mps: float, lim: RouteLimits, psi_rad: float) -> Segment:
    v = leg_speed_mps(p0, p1, speed_mps, lim)
    return straight_move(p0, p1, v, lim.a_max_mps2, lim.T_j_s, psi_rad)


def route(
    start_W_m: Vec3 | Sequence[float],
    legs: Sequence[RouteLeg],
    lim: RouteLimits,
    psi_rad: float = 0.0,
) -> Route:
    """Compose the blocks of a route (module docstring).

    Parameters
    ----------
    start_W_m : Vec3
        Start point, at rest, world frame W (ENU), m.
    legs : sequence of GoTo or Loiter
        Legs in flight order.
    lim : RouteLimits
        Acceleration, jerk-pulse and vertical-rate limits.
    psi_rad : float, optional
        Twist (yaw) reference, rad.

    Returns
    -------
    Route
        Blocks, the block index at which each leg is reached, and the end point.

    Raises
    ------
    ValueError
        If a speed, radius or turn count is not positive (from the building blocks).
    """
    p = as_vec3(tuple(start_W_m), "start_W_m")
    segs: list[Segment] = []
    arrival: list[int] = []
    for leg in legs:
        if isinstance(leg, GoTo):
            goal = as_vec3(leg.p_W_m, "p_W_m")
            if math.dist(p, goal) > SAME_POINT_M:
                segs.append(_move(p, goal, leg.speed_mps, lim, psi_rad))
            arrival.append(len(segs) - 1)
            segs.append(Hold(goal, float(leg.hold_s), PHASE_HOVER, float(psi_rad)))
            p = goal
        else:
            entry, theta0 = loiter_entry_W_m(p, leg)
            if math.dist(p, entry) > SAME_POINT_M:
                segs.append(_move(p, entry, leg.speed_mps, lim, psi_rad))
            arc = circle(
                leg.center_W_m,
                leg.radius_m,
                leg.speed_mps,
                lim.a_max_mps2,
                lim.T_j_s,
                leg.turns,
                leg.direction,
                theta0_rad=theta0,
                psi_rad=psi_rad,
            )
            segs.append(arc)
            arrival.append(len(segs) - 1)
            p = arc.end_W_m
    return Route(segs, arrival, p)
