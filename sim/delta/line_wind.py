"""The delta wing's wing-borne line in a forecast mean wind (issue 20): two air-mass legs
between hovers, each cruising on the ground line with a crab into the wind.

The calm line (:mod:`sim.delta.wingborne`) flies its ground course with the nose along it;
in a crosswind ``w_perp`` that is a sideslip of ``atan(w_perp / V)`` (11.3 deg in
``paper-outdoor``'s 2 m/s at 10 m/s), which stalled the wing (docs/controller.md). Here each
leg is the turbine's air-mass transit (:func:`sim.delta.turbine.air_leg_blocks`: drift ramp
to rest in the air, a drifting turn to the air course, the calm-designed leg drifted with
the wind, a turn edge-on, a ramp back to rest over the ground, a descent), with the air
course and length chosen so that the **cruise lies on the ground line**
(:func:`line_air_course`; design note docs/design/delta-replan-and-line-wind-plan.md B):

- crab: ``V e_a + w = V_g e_g`` gives ``chi_a = chi_g - asin(w_perp / V)`` with
  ``w_perp = w . n_g`` (``n_g`` at course ``chi_g + 90 deg``, NED) and the ground speed
  ``V_g = w . e_g + sqrt(V^2 - w_perp^2)``;
- along-track air length: the flare ends ``length_m`` along the line from its start,
  ``e_g . q + L cos c + w_par (T_fix + L / V) = length_m``, so
  ``L = (length_m - e_g . q - w_par T_fix) / (cos c + w_par / V)`` with ``c = chi_a - chi_g``,
  ``T_fix`` the leg's duration minus ``L_min / V`` and ``q`` the ground drift from rest to
  the leg's air-rest start (:func:`sim.delta.turbine.air_rest_offset`);
- cross-track start offset: the leg starts ``u = -n_g . (q + s_f e_a + w t_f)`` to the
  side of the line (upwind), ``s_f``, ``t_f`` the forward transition's along-track distance
  and time, reached by a hover reposition at 2 m/s edge-on.

The hover work (ground, take-off, holds, the turn at the far end, landing) is the hover
flatness in the forecast wind, edge-on (:func:`sim.delta.turbine.hover_block`). The return
leg is the mirror (course ``chi_g + pi``, crab on the other side) and lands at the start.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from missions.compile import GROUND_IDLE_S, LANDED_S
from missions.errors import MissionError
from missions.schema import LineMission
from sim.delta.params import DeltaParams
from sim.delta.plan import CONTROL_RATE_HZ, DeltaPlan
from sim.delta.turbine import (
    Block,
    HoverMoves,
    air_leg_blocks,
    air_rest_offset,
    at_rest,
    concat_blocks,
    hover_block,
    turn_block,
    wind_NED,
)
from sim.delta.wingborne import (
    LegDesign,
    ned_point_to_enu,
    piece_from_reference,
    wingborne_reference,
)
from sim.trajectory.reference import (
    PHASE_GROUND,
    PHASE_HOVER,
    PHASE_LANDED,
    Segment,
    hold,
    landing,
    sample_segments,
    takeoff,
)
from sim.wind.kernel import MEAN_SPEED

A = NDArray[np.float64]

MAX_CRAB_RAD = math.radians(30.0)
"""Largest crab the line plan accepts, rad (``|w_perp| < V sin 30 deg``): a guard, the
wing's sideslip-free cruise needs the crosswind well below the airspeed."""


@dataclass(frozen=True)
class LineCourse:
    """One leg of the line in the air mass (NED)."""

    chi_air_rad: float  # air course (nose) of the leg
    length_air_m: float  # along-track length in the air mass
    offset_NED: A  # (3,) leg start (rest over the ground) minus the line start
    ground_speed_mps: float  # cruise ground speed, along the line
    crab_rad: float  # chi_air - chi_ground


def line_air_course(
    leg: LegDesign, chi_g: float, length_m: float, w_NED: A, pre_drift_NED: A, dt: float
) -> LineCourse:
    """Air course, air length and start offset of a line leg whose cruise lies on the ground
    line of course ``chi_g`` (rad, NED) in the uniform wind ``w_NED`` (m/s); formulas in the
    module docstring. ``pre_drift_NED``: ground drift ``q`` (m) from rest over the ground to
    the leg's air-rest start.

    Raises
    ------
    MissionError
        ``top_speed_mps`` if the crosswind needs a crab above :data:`MAX_CRAB_RAD`;
        ``length_m`` if the air length is shorter than the leg's transitions plus one step.
    """
    V = leg.cruise_mps
    e_g = np.array([math.cos(chi_g), math.sin(chi_g), 0.0])
    n_g = np.array([-math.sin(chi_g), math.cos(chi_g), 0.0])
    w = np.array([w_NED[0], w_NED[1], 0.0])
    w_perp = float(w @ n_g)
    w_par = float(w @ e_g)
    if abs(w_perp) >= V * math.sin(MAX_CRAB_RAD):
        raise MissionError(
            f"is too slow for the forecast crosswind {abs(w_perp):.2f} m/s: the crab would "
            f"exceed {math.degrees(MAX_CRAB_RAD):g} deg",
            field="top_speed_mps",
            value=V,
        )
    crab = -math.asin(w_perp / V)
    chi_a = chi_g + crab
    e_a = np.array([math.cos(chi_a), math.sin(chi_a), 0.0])
    V_g = w_par + math.sqrt(V * V - w_perp * w_perp)
    T_fix = leg.forward.duration_s + leg.decel_s + leg.flare.duration_s - leg.min_length_m / V
    q = np.array([pre_drift_NED[0], pre_drift_NED[1], 0.0])
    L = (length_m - float(e_g @ q) - w_par * T_fix) / (math.cos(crab) + w_par / V)
    if L < leg.min_length_m + V * dt:
        raise MissionError(
            f"is too short for a wing-borne leg at {V:g} m/s in the forecast wind: "
            f"{L:.1f} m in the air mass, transitions need {leg.min_length_m:.1f} m",
            field="length_m",
            value=length_m,
        )
    # the forward transition's last sample: along-track s_f, at t_f after the air-rest start
    # (from_rest prepends that rest sample to the transition's own samples)
    s_f = leg.forward.distance_m
    t_f = leg.forward.t_s.size * dt
    u = -float(n_g @ (q + s_f * e_a + w * t_f))
    return LineCourse(chi_a, L, u * n_g, V_g, crab)


def plan_line_in_wind(p: DeltaParams, m: LineMission, feedback: bool, wind_mean: A) -> DeltaPlan:
    """The wing-borne line ``m`` planned in the forecast mean wind ``wind_mean`` (layout
    ``MEAN_*`` of :mod:`sim.wind.kernel`, speed > 0); module docstring.

    Raises
    ------
    MissionError
        The calm line's refusals (:func:`sim.delta.wingborne.wingborne_reference`) and
        :func:`line_air_course`'s.
    """
    if float(wind_mean[MEAN_SPEED]) <= 0.0:
        raise ValueError("plan_line_in_wind needs a wind; calm lines use wingborne_plan")
    dt = 1.0 / CONTROL_RATE_HZ
    wr = wingborne_reference(p, m, CONTROL_RATE_HZ)  # checks and the leg design
    leg = wr.leg
    env = p.envelope
    h_start = m.altitude_m + leg.forward.p_m[-1, 1]  # p_m down: the climb is -p_m
    chi_g = math.radians(90.0 - m.heading_deg)
    x0, y0 = m.start_W_m
    start_NED = np.array([y0, x0, -h_start])  # NED line start (hover)
    w_c = wind_NED(wind_mean, np.array([[0.0, 0.0, -m.altitude_m]]))
    assert w_c is not None
    w = w_c[0]
    moves = HoverMoves(m.descent_rate_mps, m.max_accel_mps2, m.jerk_pulse_s)

    def leg_blocks(start: A, chi: float) -> tuple[list[Block], float, float, LineCourse]:
        c0 = line_air_course(leg, chi, m.length_m, w, np.zeros(3), dt)
        q = air_rest_offset(w, c0.chi_air_rad, dt)
        c = line_air_course(leg, chi, m.length_m, w, q, dt)
        e_g = np.array([math.cos(chi), math.sin(chi), 0.0])
        end = start + m.length_m * e_g
        off = float(np.hypot(c.offset_NED[0], c.offset_NED[1]))
        move = None if off <= 0.0 else (c.offset_NED / off, off)
        blocks, phi_in, phi_out = air_leg_blocks(
            p, leg, start, c.chi_air_rad, c.length_air_m, move, end, moves, w, wind_mean,
            feedback,
        )  # fmt: skip
        return blocks, phi_in, phi_out, c

    out, phi_in, phi_far, c_out = leg_blocks(start_NED, chi_g)
    far = start_NED + m.length_m * np.array([math.cos(chi_g), math.sin(chi_g), 0.0])
    back, phi_back, phi_end, c_back = leg_blocks(far, chi_g + math.pi)

    def hover(label: str, segs: list[Segment], phi0: float) -> tuple[Block, A]:
        pc = piece_from_reference(sample_segments(segs, CONTROL_RATE_HZ))
        n = pc.P.shape[0]
        z = np.zeros(n)
        phis = np.stack([np.full(n, phi0), z, z])
        r, aa, ph, x_first = hover_block(p, pc.P, pc.V, pc.Acc, phis, pc.phase, feedback,
                                         wind_NED(wind_mean, pc.P))  # fmt: skip
        return ("hover", label, r, aa, ph), x_first

    psi = math.radians(m.psi_deg)
    a, tj = m.max_accel_mps2, m.jerk_pulse_s
    ground = (x0, y0, env.rest_height_m)
    air = (x0, y0, h_start)
    pre, x_first = hover("ground, take-off and hover", [
        hold(ground, GROUND_IDLE_S, PHASE_GROUND, psi),
        takeoff(ground, h_start, m.climb_rate_mps, a, tj, psi),
        hold(air, m.hover_s, PHASE_HOVER, psi),
    ], phi_in)  # fmt: skip
    blocks: list[Block] = [pre, *out]
    blocks.append(
        hover(
            "hover at the far end",
            [hold(ned_point_to_enu(far), m.hover_s, PHASE_HOVER, psi)],
            phi_far,
        )[0]
    )
    turn = turn_block(p, far, phi_far, phi_back, feedback, wind_mean)
    if turn is not None:
        blocks.append(turn)
    blocks += back
    blocks.append(hover("hover and land", [
        hold(air, m.hover_s, PHASE_HOVER, psi),
        landing(air, env.rest_height_m, m.descent_rate_mps, a, tj, psi),
        hold(ground, LANDED_S, PHASE_LANDED, psi),
    ], phi_end)[0])  # fmt: skip
    R, a_I, phase = concat_blocks(blocks)
    t = np.arange(R.shape[0], dtype=np.float64) * dt
    return DeltaPlan(
        t, R, at_rest(x_first), a_I, phase, "mission",
        info={
            "cruise_speed_mps": leg.cruise_mps,
            "crab_deg": math.degrees(abs(c_out.crab_rad)),
            "cruise_ground_mps": c_out.ground_speed_mps,
            "upwind_offset_m": float(np.hypot(*c_out.offset_NED[:2])),
            "air_length_m": c_out.length_air_m,
            "return_crab_deg": math.degrees(abs(c_back.crab_rad)),
            "wingborne": True,
            "air_relative": True,
        },
    )  # fmt: skip
