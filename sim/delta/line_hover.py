"""The delta wing's line in hover mode, and when a gusty forecast asks for it (issue 20).

When. The wing-borne line cruises on the cruise branch at the mission's top speed; a
tailwind gust of ``dV`` along the track, with the ground track held by the position loop,
takes ``dV`` off the airspeed. So a wing-borne leg needs its cruise ``dV_gust`` above the
stall fold (the level-trim family's lowest speed, :func:`sim.delta.trim.stall_speed`):

    V_cruise - V_stall >= dV_gust

with ``dV_gust`` the forecast gust increment (:func:`sim.wind.forecast.gust_forecast_mps`:
largest 1-cosine gust plus 3 sigma_u of turbulence). ``missions/line.json`` at 10 m/s has
0.65 m/s above the 9.35 m/s fold; ``paper-outdoor`` forecasts 3 m/s gusts and sigma_u =
0.39 m/s at 10 m, dV_gust = 4.17 m/s: its wing-borne line crashed in 99 of 100 seeds
(docs/controller.md), 7 of them on the return leg where only the turbulence is left
(3 sigma_u = 1.17 m/s > 0.65 m/s). ``line_fast.json`` (20 m/s, margin 10.65 m/s) and the
turbine's 20 m/s transits stay wing-borne; a steady wind without gusts (dV_gust = 0) keeps
the air-relative wing-borne line of :mod:`sim.delta.line_wind`.

How. Otherwise the line is flown nose up on the hover flatness (Sec. 3.4, flat outputs x,
y, z, phi) in the forecast mean wind, as the turbine inspection's hover work
(:func:`sim.delta.turbine.hover_block`): take-off, hover, a straight move to the far end at
:data:`LINE_HOVER_MPS` (the mission's ``top_speed_mps`` is an upper bound) with
:data:`sim.delta.turbine.DRIFT_ACCEL_MPS2`, hover, the move back, hover, landing; the span
kept along the air the vehicle meets, ``w - V`` (:func:`sim.delta.turbine.edge_on_profile`),
the hover's strong direction (a broadside wind is what the elevons cannot hold,
docs/delta-model.md "Wind" item 1). A forecast of turbulence without a mean wind (``light``)
is a gust forecast too: the line is then planned with the span along its course (the air
of the move, both ways: one constant heading; ``edge_on_profile`` would flip the wing by
pi where the air of the move reverses at the far end, 10/10 crashes at ~80 s in light).

In flight. The plan knows only the mean; a gust 45-50 deg off the mean wind brought 3.8 m/s
onto the wing face (paper-outdoor seeds 14, 37, 47 of 100). The rows of the airborne
reference carry the weathervane gain :data:`WEATHERVANE_GAIN_PER_S`
(:func:`weathervane_gains`, column ``R_WV``), so the closed loop turns the span toward the
air the vehicle *measures*, rate- and acceleration-limited
(:func:`sim.delta.closed_loop.weathervane`, module docstring item 5); on and near the ground
it holds.

Why slower than the 2 m/s hover repositioning. The span follows the *mean* air ``w - V``; a
gust ``g`` along the mean wind ``w`` (the scenarios draw them around it) turns the air the
wing meets by ``atan((|w| + g) / U) - atan(|w| / U)`` for a crosswind move at ``U``, and
the air's component normal to the wing is ``|w + g - V|`` times the sine of that. With
``|w| = 2`` and ``g = 4`` m/s (paper-outdoor's 3 m/s gust plus 3 sigma_u): 2.83 m/s of
normal air at ``U = 2`` m/s (the broadside hover holds about 3.5 m/s with both elevons at
30 deg, and the two hover-mode crashes of 20 seeds at 2 m/s met 3.9 m/s), 1.77 m/s at 1 m/s.
"""

from __future__ import annotations

import math
from typing import Final

import numpy as np
from numpy.typing import NDArray

from missions.compile import GROUND_IDLE_S, LANDED_S
from missions.schema import LineMission
from sim.delta import closed_loop as cl
from sim.delta.params import DeltaParams
from sim.delta.plan import CONTROL_RATE_HZ, DeltaPlan
from sim.delta.trim import stall_speed
from sim.delta.turbine import (
    DELTA_REPOSITION_MPS,
    DRIFT_ACCEL_MPS2,
    at_rest,
    edge_on_phi,
    edge_on_profile,
    hover_block,
    wind_NED,
)
from sim.delta.wingborne import piece_from_reference
from sim.trajectory.reference import (
    PHASE_GROUND,
    PHASE_HOVER,
    PHASE_LANDED,
    hold,
    landing,
    sample_segments,
    straight_move,
    takeoff,
)

A = NDArray[np.float64]

LINE_HOVER_MPS: Final = 1.0
"""Top speed of the hover-mode line, m/s (module docstring: the normal air a gust along the
mean wind brings grows with the crosswind move's speed)."""


WEATHERVANE_GAIN_PER_S: Final = 1.0
"""Gain of the in-flight weathervane on the measured air (1/s: the span follows the air's
direction with a 1 s time constant, rate-limited to
:data:`sim.delta.closed_loop.WV_RATE_RADPS`; module docstring)."""
WEATHERVANE_MIN_HEIGHT_M: Final = 1.0
"""Reference height above the rest height below which the weathervane holds, m (on and
near the ground a roll about the nose would turn the feet on the ground)."""


def weathervane_gains(height_m: A, phase: NDArray[np.int64], rest_height_m: float) -> A:
    """Per-row weathervane gain (1/s, ``R_WV`` of :mod:`sim.delta.closed_loop`):
    :data:`WEATHERVANE_GAIN_PER_S` where the reference is airborne (not ground or landed,
    at least :data:`WEATHERVANE_MIN_HEIGHT_M` above ``rest_height_m``), else 0 (held)."""
    air = (
        (phase != PHASE_GROUND)
        & (phase != PHASE_LANDED)
        & (np.asarray(height_m) >= rest_height_m + WEATHERVANE_MIN_HEIGHT_M)
    )
    return np.where(air, WEATHERVANE_GAIN_PER_S, 0.0)


def stall_margin_mps(p: DeltaParams, cruise_mps: float) -> float:
    """Cruise speed above the stall fold of the level-trim family, m/s."""
    return cruise_mps - stall_speed(p)


def wingborne_holds_gusts(p: DeltaParams, cruise_mps: float, gust_mps: float) -> bool:
    """True when the cruise at ``cruise_mps`` keeps the forecast gust increment ``gust_mps``
    (m/s) above the stall fold (module docstring); no gusts forecast: True."""
    return gust_mps <= 0.0 or stall_margin_mps(p, cruise_mps) >= gust_mps


def plan_line_in_hover(
    p: DeltaParams, m: LineMission, feedback: bool, wind_mean: A, gust_mps: float = 0.0
) -> DeltaPlan:
    """The line ``m`` flown in hover mode in the forecast mean wind ``wind_mean`` (layout
    ``MEAN_*`` of :mod:`sim.wind.kernel`); ``gust_mps`` (the forecast that chose it) only
    goes to the plan's info. Module docstring."""
    dt = 1.0 / CONTROL_RATE_HZ
    env = p.envelope
    speed = min(float(m.top_speed_mps), LINE_HOVER_MPS, DELTA_REPOSITION_MPS)
    accel = min(float(m.max_accel_mps2), DRIFT_ACCEL_MPS2)
    psi = math.radians(m.psi_deg)
    h = math.radians(m.heading_deg)
    x0, y0 = m.start_W_m
    ground = (x0, y0, env.rest_height_m)
    air = (x0, y0, m.altitude_m)
    far = (x0 + m.length_m * math.cos(h), y0 + m.length_m * math.sin(h), m.altitude_m)
    a, tj = m.max_accel_mps2, m.jerk_pulse_s
    ref = sample_segments([
        hold(ground, GROUND_IDLE_S, PHASE_GROUND, psi),
        takeoff(ground, m.altitude_m, m.climb_rate_mps, a, tj, psi),
        hold(air, m.hover_s, PHASE_HOVER, psi),
        straight_move(air, far, speed, accel, tj, psi),
        hold(far, m.hover_s, PHASE_HOVER, psi),
        straight_move(far, air, speed, accel, tj, psi),
        hold(air, m.hover_s, PHASE_HOVER, psi),
        landing(air, env.rest_height_m, m.descent_rate_mps, a, tj, psi),
        hold(ground, LANDED_S, PHASE_LANDED, psi),
    ], CONTROL_RATE_HZ)  # fmt: skip
    pc = piece_from_reference(ref)
    w = wind_NED(wind_mean, pc.P)
    chi = math.radians(90.0 - m.heading_deg)  # NED course of the line
    if w is None:  # turbulence without a mean wind: the span along the (straight) course
        w = np.zeros_like(pc.P)
        n = pc.P.shape[0]
        along = np.array([math.cos(chi), math.sin(chi), 0.0])
        phi = np.stack([np.full(n, edge_on_phi(along, chi)), np.zeros(n), np.zeros(n)])
    else:
        phi = edge_on_profile(w, pc.V, edge_on_phi(w[0], chi), dt)
    rows, a_I, phase, x_first = hover_block(p, pc.P, pc.V, pc.Acc, phi, pc.phase, feedback, w)
    if feedback:
        rows[:, cl.R_WV] = weathervane_gains(-pc.P[:, 2], pc.phase, env.rest_height_m)
    t = np.arange(rows.shape[0], dtype=np.float64) * dt
    return DeltaPlan(
        t, rows, at_rest(x_first), a_I, phase, "mission",
        info={
            "wingborne": False,
            "hover_mode_line": True,
            "line_speed_mps": speed,
            "gust_forecast_mps": float(gust_mps),
            "stall_margin_mps": stall_margin_mps(p, float(m.top_speed_mps)),
        },
    )  # fmt: skip
