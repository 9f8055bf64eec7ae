"""Wing-borne line missions of the delta wing: take off, transition to the cruise branch,
cruise, decelerate, climbing-flare back to hover, turn, the same back, land.

Reference (thesis frames, NED; heading chi of the line), built in this order:

1. ground idle, vertical take-off to ``altitude_m - climb_forward`` and hover (the
   building blocks of :mod:`missions.compile`, harmonic-jerk profiles of seed 000 §3.8);
2. per leg: forward transition (:func:`sim.delta.maneuver.solve_maneuver`, hover ->
   level trim at the cruise speed, climbing ``climb_forward`` to the mission altitude),
   cruise at the trim (the cruise length is what is left of ``length_m``), a minimum-snap
   speed change on the cruise branch down to the flare speed if the flare cannot start at
   cruise speed, the climbing flare back to hover at rest;
3. at the far end: hover, descend to the leg start altitude at ``descent_rate_mps``,
   hover (the nose turns to the new course during the stops);
4. after the return leg: hover, vertical landing, on the ground.

Feedforward: the manoeuvre samples carry their own (theta, delta, w) (exact inversion in
the (theta, w) parametrisation); every other sample is solved by the unified map of
:mod:`sim.delta.transition` warm-started from its neighbours.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Final

import numpy as np
from numpy.typing import NDArray

from missions.compile import GROUND_IDLE_S, LANDED_S
from missions.errors import MissionError
from missions.schema import LineMission
from sim.delta.maneuver import (
    Maneuver,
    optimise_flare,
    solve_maneuver,
    within_limits,
)
from sim.delta.minsnap import min_snap
from sim.delta.model import pack
from sim.delta.params import DeltaParams
from sim.delta.trim import hover_prop_cmd, solve_level, stall_speed
from sim.memo import memoized
from sim.trajectory.reference import (
    PHASE_CRUISE,
    PHASE_GROUND,
    PHASE_HOVER,
    PHASE_LANDED,
    PHASE_MOVE,
    ReferenceTrajectory,
    hold,
    landing,
    sample_segments,
    straight_move,
    takeoff,
)

A = NDArray[np.float64]

WINGBORNE_MIN_MPS: Final = 10.0
"""Missions at or above this top speed fly wing-borne (cruise branch); below it they stay
on the thrust-supported branch (:mod:`sim.delta.mission`). The stall fold is at 9.35 m/s;
the 3-waypoint climbing flare stays within the elevon limit from ~14 m/s, below that the
optimised flare (:func:`sim.delta.maneuver.optimise_flare`) is used, feasible down to
10 m/s."""
FORWARD_T_S: Final = (4.0, 5.0, 6.0, 8.0, 3.0, 2.0)
"""Candidate durations of the forward transition, s (first within limits is used; the
short ones are needed at low cruise speeds, where the 4-8 s shooting has no solution)."""
OPT_FLARE_T_S: Final = (3.0, 3.5)
"""Candidate durations of the optimised (low-speed) flare, s."""
OPT_FLARE_KNOTS: Final = 5
"""Interior (theta, w) waypoints of the optimised flare."""
OPT_FLARE_CLIMB_M: Final = 4.0
"""Height the optimised flare may gain, m (its kinetic energy at 10 m/s is ~5.1 m)."""
OPT_FLARE_ELEVON_MARGIN_RAD: Final = math.radians(5.0)
"""Elevon authority left to the feedback at the optimised flare's worst sample, rad: at
10 m/s no flare in this family gets below ~24 deg of elevon (the wing's C_m_alpha alpha),
so this manoeuvre accepts 1 deg less than :data:`sim.delta.maneuver.ELEVON_MARGIN_RAD`."""
OPT_FLARE_OVERSPEED: Final = 1.2
"""The optimised flare's speed may exceed its entry (cruise = the mission's top) speed by
this factor: it must raise the thrust (slipstream on the elevons) before the nose comes
up, which accelerates it. Measured at 10 m/s: capped at the entry speed the best flare
needs ~30 deg of elevon; with 1.2 it needs 24.1 deg and peaks at 11.9 m/s."""
OPT_FLARE_TEMPLATES: Final = ((2.2, 0.9), (2.5, 0.75), (2.0, 0.8))
"""(peak pitch rad, peak propeller command) of the optimiser's initial guesses: throttle
back at the start, then high thrust with the nose tipped past vertical (braking on the
thrust, slipstream on the elevons), then back to hover."""
FLARE_T_S: Final = (8.0, 6.0, 10.0)
"""Candidate durations of the climbing flare, s."""
FLARE_SPEEDS_MPS: Final = (16.0, 14.0, 18.0)
"""Candidate flare entry speeds when the flare cannot start at cruise speed, m/s."""
CRUISE_DECEL_MPS2: Final = 1.5
"""Peak deceleration of the cruise-branch speed change before the flare, m/s^2."""
MINSNAP_PEAK_SLOPE: Final = 35.0 / 16.0
"""Peak of the derivative of the rest-to-rest degree-7 minimum-snap step (unit step, unit
time): the speed change of duration T over dV peaks at this times dV / T."""
FORWARD_GUESSES: Final = ((0.55, 0.6), (0.3, 0.8), (1.0, 0.5), (0.2, 0.45))
FLARE_GUESSES: Final = ((1.7, 0.45), (1.9, 0.6), (1.5, 0.4), (2.2, 0.65))


@dataclass(frozen=True)
class LegDesign:
    """The transitions of one leg (identical for both legs)."""

    cruise_mps: float
    flare_mps: float
    forward: Maneuver
    flare: Maneuver
    decel_s: float  # duration of the cruise-branch speed change (0 if none)

    @property
    def decel_distance_m(self) -> float:
        return 0.5 * (self.cruise_mps + self.flare_mps) * self.decel_s

    @property
    def min_length_m(self) -> float:
        return self.forward.distance_m + self.decel_distance_m + self.flare.distance_m


def _trim_z(p: DeltaParams, V: float) -> tuple[float, float, float]:
    tr = solve_level(p, V)
    return tr.alpha_rad, float(tr.u[0]), float(tr.u[2])


def design_leg(p: DeltaParams, cruise_mps: float, dt: float) -> LegDesign:
    """Forward transition to ``cruise_mps`` and a feasible flare (see module docstring).

    Memoized (:mod:`sim.memo`): the design is a pure function of its arguments and takes
    ~20 s at 10 m/s; the manoeuvres' arrays are returned read-only (also when read back
    from the memo directory, where unpickling makes them writeable again), since every
    plan of this airframe and speed shares them."""
    return _read_only(_memoized_leg(p, cruise_mps, dt))


@memoized
def _memoized_leg(p: DeltaParams, cruise_mps: float, dt: float) -> LegDesign:
    return _design_leg(p, cruise_mps, dt)


def _read_only(leg: LegDesign) -> LegDesign:
    for m in (leg.forward, leg.flare):
        for f in dataclasses.fields(m):
            v = getattr(m, f.name)
            if isinstance(v, np.ndarray):
                v.flags.writeable = False
    return leg


def _design_leg(p: DeltaParams, cruise_mps: float, dt: float) -> LegDesign:
    M = pack(p)
    w_h = hover_prop_cmd(p)
    th_c, _de_c, w_c = _trim_z(p, cruise_mps)
    fwd = None
    for T in FORWARD_T_S:
        m = solve_maneuver(M, math.pi / 2, th_c, w_h, w_c, 0.0, cruise_mps, T, dt,
                           FORWARD_GUESSES)  # fmt: skip
        if m is not None and within_limits(M, m):
            fwd = m
            break
    if fwd is None:
        raise MissionError(
            f"no forward transition to {cruise_mps:g} m/s within the actuator limits",
            field="top_speed_mps", value=cruise_mps,
        )  # fmt: skip
    speeds = [cruise_mps] + [v for v in FLARE_SPEEDS_MPS if v < cruise_mps]
    for vf in speeds:
        th_f, _de_f, w_f = _trim_z(p, vf)
        for T in FLARE_T_S:
            m = solve_maneuver(M, th_f, math.pi / 2, w_f, w_h, vf, 0.0, T, dt, FLARE_GUESSES)
            if m is not None and within_limits(M, m):
                dv = cruise_mps - vf
                td = 0.0 if dv <= 0.0 else MINSNAP_PEAK_SLOPE * dv / CRUISE_DECEL_MPS2
                td = round(td / dt) * dt
                return LegDesign(cruise_mps, vf, fwd, m, td)
    if cruise_mps < min(FLARE_SPEEDS_MPS):
        th_f, _de_f, w_f = _trim_z(p, cruise_mps)
        for T in OPT_FLARE_T_S:
            m = optimise_flare(M, th_f, w_f, w_h, cruise_mps, T, OPT_FLARE_KNOTS,
                               OPT_FLARE_CLIMB_M, dt, _flare_guesses(th_f, w_h),
                               OPT_FLARE_OVERSPEED * cruise_mps)  # fmt: skip
            if m is not None and within_limits(M, m, OPT_FLARE_ELEVON_MARGIN_RAD):
                return LegDesign(cruise_mps, cruise_mps, fwd, m, 0.0)
    raise MissionError(
        f"no climbing flare from {cruise_mps:g} m/s within the actuator limits",
        field="top_speed_mps", value=cruise_mps,
    )  # fmt: skip


def _flare_guesses(th0: float, w_hover: float) -> tuple[tuple[tuple[float, float], ...], ...]:
    """Initial interior waypoints of the optimised flare, one set per template of
    :data:`OPT_FLARE_TEMPLATES` (equally spaced in time, see there)."""
    out = []
    K = OPT_FLARE_KNOTS
    f_pitch, f_idle, f_thrust, f_back, w_idle = _TEMPLATE_SHAPE
    for th_pk, w_pk in OPT_FLARE_TEMPLATES:
        g = []
        for i in range(K):
            f = (i + 1) / (K + 1)  # fraction of the manoeuvre time
            back = 0.5 * (th_pk + math.pi / 2)
            th = th0 + (th_pk - th0) * min(1.0, f / f_pitch) if f < f_back else back
            w = w_idle if f < f_idle else (w_pk if f < f_thrust else 0.5 * (w_pk + w_hover))
            g.append((th, w))
        out.append(tuple(g))
    return tuple(out)


_TEMPLATE_SHAPE: Final = (0.45, 0.2, 0.75, 0.8, 0.2)
"""Time fractions of the guess templates: pitch reaches its peak at 0.45 T, propeller at
idle command 0.2 until 0.2 T, at its peak until 0.75 T; the pitch heads back from 0.8 T."""


@dataclass
class _Piece:
    P: A  # (n, 3) NED
    V: A
    Acc: A
    phase: NDArray[np.int64]
    Z: A  # (n, 3) fixed (theta, delta, w) or nan
    chi: A  # (n,) course of the manoeuvre samples (rad), nan elsewhere


def piece_from_reference(ref: ReferenceTrajectory) -> _Piece:
    """A hover reference (world ENU) as a piece in NED, with no flat-output pins."""

    def ned(a: A) -> A:
        return np.stack([a[:, 1], a[:, 0], -a[:, 2]], axis=1)

    n = len(ref)
    return _Piece(ned(ref.p_W_m), ned(ref.v_W_mps), ned(ref.a_W_mps2),
                  ref.phase.astype(np.int64), np.full((n, 3), np.nan),
                  np.full(n, np.nan))  # fmt: skip


def leg_piece(d: LegDesign, start_NED: A, chi: float, length_m: float, dt: float) -> _Piece:
    """Along-track pieces of one leg in NED (see module docstring)."""
    e = np.array([math.cos(chi), math.sin(chi)])
    s_list: list[A] = []  # columns: s, d, s', d', s'', d''
    z_list: list[A] = []
    ph: list[NDArray[np.int64]] = []
    f = d.forward
    s_list.append(np.column_stack([f.p_m, f.v_mps, f.a_mps2]))
    z_list.append(np.column_stack([f.theta_rad, f.delta_rad, f.w]))
    ph.append(np.full(f.t_s.size, PHASE_MOVE, dtype=np.int64))
    cruise_len = length_m - d.min_length_m
    s0, d0 = f.p_m[-1, 0], f.p_m[-1, 1]
    n_c = max(1, round(cruise_len / (d.cruise_mps * dt)))
    sc = s0 + d.cruise_mps * dt * np.arange(1, n_c + 1)
    one = np.ones(n_c)
    s_list.append(np.column_stack([sc, d0 * one, d.cruise_mps * one, 0 * one, 0 * one, 0 * one]))
    z_list.append(np.full((n_c, 3), np.nan))
    ph.append(np.full(n_c, PHASE_CRUISE, dtype=np.int64))
    s0 = sc[-1]
    if d.decel_s > 0.0:
        n_d = round(d.decel_s / dt)
        t = np.arange(1, n_d + 1, dtype=np.float64) * dt
        pp = min_snap(np.array([[d.cruise_mps], [d.flare_mps]]), np.array([0.0, d.decel_s]))
        dv = pp.derivatives(t, 1)
        v = dv[0, :, 0]
        # trapezoid from the last cruise sample
        sd = s0 + np.cumsum(0.5 * (v + np.concatenate([[d.cruise_mps], v[:-1]])) * dt)
        z = np.zeros(n_d)
        s_list.append(np.column_stack([sd, d0 + z, v, z, dv[1, :, 0], z]))
        z_list.append(np.full((n_d, 3), np.nan))
        ph.append(np.full(n_d, PHASE_CRUISE, dtype=np.int64))
        s0 = sd[-1]
    fl = d.flare
    body = np.column_stack([fl.p_m, fl.v_mps, fl.a_mps2])[1:]
    body[:, 0] += s0  # the flare's first sample is the last one above (trim at flare speed)
    body[:, 1] += d0
    s_list.append(body)
    z_list.append(np.column_stack([fl.theta_rad, fl.delta_rad, fl.w])[1:])
    ph.append(np.full(fl.t_s.size - 1, PHASE_MOVE, dtype=np.int64))
    S = np.concatenate(s_list)
    n = S.shape[0]
    P = np.zeros((n, 3))
    V = np.zeros((n, 3))
    Acc = np.zeros((n, 3))
    for arr, cols in ((P, (0, 1)), (V, (2, 3)), (Acc, (4, 5))):
        arr[:, 0] = S[:, cols[0]] * e[0]
        arr[:, 1] = S[:, cols[0]] * e[1]
        arr[:, 2] = S[:, cols[1]]
    P += start_NED
    Z = np.concatenate(z_list)
    course = np.where(np.isnan(Z[:, 0]), np.nan, chi)
    return _Piece(P, V, Acc, np.concatenate(ph), Z, course)


def from_rest(start_NED: A, leg: _Piece) -> _Piece:
    """``leg`` (from :func:`leg_piece`) preceded by its start sample, at rest in hover."""
    return _Piece(np.vstack([start_NED, leg.P]), np.vstack([np.zeros(3), leg.V]),
                  np.vstack([np.zeros(3), leg.Acc]),
                  np.concatenate([[PHASE_HOVER], leg.phase]),
                  np.vstack([np.full(3, np.nan), leg.Z]),
                  np.concatenate([[np.nan], leg.chi]))  # fmt: skip


def ned_point_to_enu(a: A) -> tuple[float, float, float]:
    """One NED point (m) as an ENU tuple (m)."""
    return (float(a[1]), float(a[0]), float(-a[2]))


def _cat(pieces: list[_Piece]) -> _Piece:
    out = [pieces[0]]
    for pc in pieces[1:]:
        out.append(_Piece(pc.P[1:], pc.V[1:], pc.Acc[1:], pc.phase[1:], pc.Z[1:], pc.chi[1:]))
    return _Piece(*(np.concatenate([getattr(o, k) for o in out])
                    for k in ("P", "V", "Acc", "phase", "Z", "chi")))  # fmt: skip


@dataclass(frozen=True)
class WingborneReference:
    t_s: A
    P: A  # NED
    V: A
    Acc: A
    phase: NDArray[np.int64]
    fixed: NDArray[np.bool_]
    Z_fixed: A
    course_rad: A  # (n,) course of the manoeuvre samples, nan elsewhere
    leg: LegDesign


def wingborne_reference(
    p: DeltaParams, m: LineMission, rate_hz: float = 500.0
) -> WingborneReference:
    """The whole wing-borne line mission (see module docstring)."""
    dt = 1.0 / rate_hz
    V = float(m.top_speed_mps)
    vs = stall_speed(p)
    if V < WINGBORNE_MIN_MPS:
        raise MissionError(
            f"is below the wing-borne minimum {WINGBORNE_MIN_MPS:g} m/s (stall {vs:.2f} m/s)",
            field="top_speed_mps", value=V,
        )  # fmt: skip
    leg = design_leg(p, V, dt)
    if m.length_m < leg.min_length_m + V * dt:
        raise MissionError(
            f"is too short for a wing-borne leg at {V:g} m/s: transitions need "
            f"{leg.min_length_m:.1f} m", field="length_m", value=m.length_m,
        )  # fmt: skip
    env = p.envelope
    climb = -leg.forward.p_m[-1, 1]
    flare_climb = -leg.flare.p_m[-1, 1]
    h_start = m.altitude_m - climb
    if h_start < env.rest_height_m + 1.0:
        raise MissionError(
            f"is too low: the forward transition climbs {climb:.1f} m and must start at "
            f">= {env.rest_height_m + 1.0:.2f} m", field="altitude_m", value=m.altitude_m,
        )  # fmt: skip
    if m.altitude_m + flare_climb > env.max_altitude_m:
        raise MissionError(
            f"plus the flare's climb of {flare_climb:.1f} m exceeds the ceiling "
            f"{env.max_altitude_m:g} m", field="altitude_m", value=m.altitude_m,
        )  # fmt: skip
    psi = math.radians(m.psi_deg)
    chi = math.radians(90.0 - m.heading_deg)  # ENU heading (from east) -> NED course
    x0, y0 = m.start_W_m
    a, tj = m.max_accel_mps2, m.jerk_pulse_s
    ground = (x0, y0, env.rest_height_m)
    air = (x0, y0, h_start)
    pre = sample_segments([
        hold(ground, GROUND_IDLE_S, PHASE_GROUND, psi),
        takeoff(ground, h_start, m.climb_rate_mps, a, tj, psi),
        hold(air, m.hover_s, PHASE_HOVER, psi),
    ], rate_hz)  # fmt: skip
    pieces = [piece_from_reference(pre)]
    start = pieces[0].P[-1].copy()
    out = leg_piece(leg, start, chi, m.length_m, dt)
    pieces.append(from_rest(start, out))
    far = ned_point_to_enu(out.P[-1])
    far_low = (far[0], far[1], h_start)
    mid = sample_segments([
        hold(far, m.hover_s, PHASE_HOVER, psi),
        straight_move(far, far_low, m.descent_rate_mps, a, tj, psi),
        hold(far_low, m.hover_s, PHASE_HOVER, psi),
    ], rate_hz)  # fmt: skip
    pieces.append(piece_from_reference(mid))
    start2 = pieces[-1].P[-1].copy()
    back = leg_piece(leg, start2, chi + math.pi, m.length_m, dt)
    pieces.append(from_rest(start2, back))
    end = ned_point_to_enu(back.P[-1])
    post = sample_segments([
        hold(end, m.hover_s, PHASE_HOVER, psi),
        landing(end, env.rest_height_m, m.descent_rate_mps, a, tj, psi),
        hold((end[0], end[1], env.rest_height_m), LANDED_S, PHASE_LANDED, psi),
    ], rate_hz)  # fmt: skip
    pieces.append(piece_from_reference(post))
    allp = _cat(pieces)
    n = allp.P.shape[0]
    fixed = ~np.isnan(allp.Z[:, 0])
    t = np.arange(n, dtype=np.float64) * dt
    return WingborneReference(t, allp.P, allp.V, allp.Acc, allp.phase, fixed,
                              np.nan_to_num(allp.Z), allp.chi, leg)  # fmt: skip
