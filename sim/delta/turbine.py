"""Wind-turbine inspection with the delta wing (issue 9): the inspection planner's hover work
flown on the hover flatness, the transits wing-borne.

The farm is planned by :func:`missions.turbine_plan.plan_mission` exactly as for the
annular wing (same passes, standoff, clearance proof); then the plan is re-flown for the
delta:

- **hover work** (ground, take-off, climbs, tower scan, blade passes, repositioning,
  landing): the hover flatness of Sec. 3.4 with flat outputs (x, y, z, phi), position and
  its derivatives up to snap from the planner's reference (continuous up to snap by
  construction, the higher derivatives by differencing the 500 Hz samples); in still air
  the camera is aimed with the heading: its zero pan looks out of the belly (z_B, FRD),
  so the belly's heading takes the place of the annular wing's twist psi
  (``phi = psi - pi/2``: vertical-Euler roll (3.52) is minus the NED heading of z_B);
- **transits**: each of the planner's transit legs (station to station at the transit
  altitude) becomes a wing-borne leg of :mod:`sim.delta.wingborne` at ``transit_speed``
  (>= 18 m/s; forward transition, cruise on the cruise branch, climbing flare), then a hover
  descent from the flare's height back to the transit altitude; before and after it the
  vehicle turns in hover so that its belly faces along the leg (the course of the
  longitudinal map, R_b^o = R_z(chi) R_y(theta)).

In wind the plan is made in the scenario's **mean** wind (the forecast; turbulence and
gusts are left to the feedback):

- the hover work's inputs are solved for the air-relative velocity and its thrust axis is
  tilted against the wing's normal and side force (:func:`sim.delta.flatness.
  hover_feedforward`); every hover activity keeps the span along the air it meets
  (:func:`edge_on_profile`; the hover's strong direction), the imaging ones too: the
  camera's gimbal pans to the planner's azimuth (:data:`DELTA_CAMERA`). With the belly
  aimed at the tower across the 7 m/s of ``turbine-kaimal`` the plan's own elevon
  feedforward was 28-30 of the 30 deg (issue 20); edge-on it is at most 5 deg there;
- each transit is designed in the air mass (:func:`air_course`) and flown from rest in the
  air: a drift ramp (:func:`_drift`) from rest over the ground to rest in the air (on the
  edge-on side the vehicle arrives with, so that it need not turn across the wind over the
  ground, unless that puts the longer drift too near the structure: :func:`blocks_clear`),
  a turn to the air course, the calm-designed leg drifted with the wind (its manoeuvres' exact
  feedforward sees the designed air-relative motion), a turn edge-on, a ramp back to rest
  over the ground and the descent (:func:`_transit_blocks`).

The re-timed reference is proved against the structure again (the wing-borne legs climb),
and the plan's activities are re-timed so that the turbine metrics (clearance, coverage,
per-phase energy) read the delta's flight on its own clock.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Final

import numpy as np
from numpy.typing import NDArray

from missions.errors import MissionError
from missions.schema import TurbineInspectionMission
from missions.turbine_plan import plan_mission
from sim.delta import closed_loop as cl
from sim.delta.mission import HOVER_PITCH_CROSSOVER_SCALE, wingborne_plan
from sim.delta.params import DeltaParams
from sim.delta.plan import CONTROL_RATE_HZ, DeltaPlan, hover_rows
from sim.delta.wingborne import (
    WINGBORNE_MIN_MPS,
    LegDesign,
    WingborneReference,
    design_leg,
    from_rest,
    leg_piece,
    ned_point_to_enu,
    piece_from_reference,
)
from sim.grid import ANGLE_TOL_RAD, round_half_up
from sim.trajectory.reference import (
    PHASE_HOVER,
    hold,
    sample_segments,
    straight_move,
)
from sim.turbine.camera import CameraModel
from sim.turbine.clearance import ClearanceField
from sim.turbine.planner import PROOF_ALLOWANCE_M, Activity, InspectionPlan, prove_clearance
from sim.wind.kernel import MEAN_DIR_X, MEAN_DIR_Y, MEAN_SPEED, mean_speed_at

A = NDArray[np.float64]

DELTA_TRANSIT_MPS: Final = 20.0
"""Default transit (cruise) speed of the delta, m/s: the cruise of ``missions/line_fast.json``
(trim alpha 1.455 deg, 2.1x the stall speed), above the issue's 18 m/s."""
DELTA_REPOSITION_MPS: Final = 2.0
"""Top speed of the delta's hover repositioning (orbits around a blade, moves between
passes), m/s: at 3 m/s with a 1 m/s descent the air meets the nose-up wing from behind
(alpha 110-125 deg) and the hover-designed pitch loop diverged (calm air, T1 blade 1)."""
HOVER_TRANSIT_MAX_MPS: Final = 4.0
"""Fastest transit the delta flies in hover mode (nose up, hover flatness), m/s."""
TURN_RATE_RADPS: Final = 0.5
"""Peak heading rate of the hover turns before and after a transit, rad/s (as the annular
wing's twist turns)."""
TURN_MIN_S: Final = 1.0
"""Shortest hover turn, s."""
DESCENT_HOLD_S: Final = 2.0
"""Hover after the flare and after the descent back to the transit altitude, s."""
DRIFT_ACCEL_MPS2: Final = 0.5
"""Peak acceleration of the drift ramps around a wing-borne transit in wind, m/s^2 (the
hover-mode repositioning's order)."""
DRIFT_MIN_S: Final = 2.0
"""Shortest drift ramp, s."""
FREE_KINDS: Final = ("ground", "takeoff", "hover", "reposition", "transit", "landing", "landed")
"""Planner activities that do not image: in wind the delta flies them edge-on to the air it
meets (:func:`edge_on_profile`); the others too if the camera pans all round
(:data:`DELTA_CAMERA`), else they aim the camera with the heading."""
CLEAR_CHECK_EVERY: Final = 10
"""Sample stride of the clearance check of a transit's blocks (:func:`blocks_clear`): 10
samples at 500 Hz are 2 cm at the 2 m/s of hover moves, 0.4 m at the 20 m/s cruise (the
whole plan is proved again afterwards)."""
TURN_SKIP_RAD: Final = 1e-6
"""Heading changes below this (rad) need no hover turn between blocks."""
EDGE_MIN_AIR_MPS: Final = 0.3
"""Below this air speed (m/s) the edge-on heading holds its last value."""
AIR_CRUISE_MIN_S: Final = 1.0
"""Shortest cruise of a wing-borne transit in the air mass, s."""
DELTA_CAMERA: Final = CameraModel(
    look_B=(0.0, 0.0, -1.0), up_B=(1.0, 0.0, 0.0), pan_max_rad=math.pi
)
"""The delta's camera in the recorded body frame (FLU): a pan-tilt gimbal on the nose,
which is the top of the vehicle in hover (+x up), its zero pan out of the belly (-z); it
pans all round (a slip-ring pan axis, as on the usual inspection gimbals: assumption, the
thesis has no payload). In still air the belly faces what is imaged (pan 0, as with a
camera fixed under the belly); in wind the wing keeps its span along the air through the
imaging work too (:func:`plan_delta_inspection`) and the gimbal pans to the plan's
azimuth."""


@dataclass(frozen=True, eq=False)
class DeltaInspection:
    """The delta's flight plan and the inspection plan on its clock."""

    plan: DeltaPlan
    inspection: InspectionPlan


def transit_speed_mps(m: TurbineInspectionMission) -> float:
    """The delta's transit speed: the mission's, else :data:`DELTA_TRANSIT_MPS`.

    From :data:`~sim.delta.wingborne.WINGBORNE_MIN_MPS` up the transits fly wing-borne;
    below :data:`HOVER_TRANSIT_MAX_MPS` they stay in hover mode (the report's comparison
    flight); in between the wing cannot fly them."""
    v = DELTA_TRANSIT_MPS if m.transit_speed_mps is None else float(m.transit_speed_mps)
    if HOVER_TRANSIT_MAX_MPS < v < WINGBORNE_MIN_MPS:
        raise MissionError(
            f"is between the delta wing's hover-mode limit {HOVER_TRANSIT_MAX_MPS:g} m/s and "
            f"its wing-borne minimum {WINGBORNE_MIN_MPS:g} m/s",
            field="transit_speed_mps",
            value=v,
        )
    return v


def _ned(a: A) -> A:
    return np.stack([a[:, 1], a[:, 0], -a[:, 2]], axis=1)


def _septic(n: int) -> tuple[A, A, A]:
    """Rest-to-rest unit step over ``n`` samples (degree-7 smooth step) and its first two
    derivatives with respect to the normalised time."""
    s = np.linspace(0.0, 1.0, n)
    y = s**4 * (35.0 - 84.0 * s + 70.0 * s**2 - 20.0 * s**3)
    dy = 140.0 * s**3 * (1.0 - s) ** 3
    ddy = 420.0 * s**2 * (1.0 - s) ** 2 * (1.0 - 2.0 * s)
    return y, dy, ddy


def wind_NED(wind_mean: A | None, P_NED: A) -> A | None:
    """Forecast mean wind (n, 3, NED, m/s) at the reference positions, None in still air."""
    if wind_mean is None or float(wind_mean[MEAN_SPEED]) <= 0.0:
        return None
    U = np.array([mean_speed_at(wind_mean, float(-d)) for d in P_NED[:, 2]])
    out = np.zeros((P_NED.shape[0], 3))
    out[:, 0] = U * float(wind_mean[MEAN_DIR_Y])  # ENU y = north
    out[:, 1] = U * float(wind_mean[MEAN_DIR_X])
    return out


def _drift(p_NED: A, w_NED: A, up: bool, dt: float) -> tuple[A, A, A]:
    """Hover ramp between rest over the ground and rest in the air mass (drifting at the
    mean wind ``w_NED``): ``v = s(t) w`` with ``s`` the degree-7 step (``up``: 0 -> 1) or its
    reverse; position, velocity, acceleration (n, 3) starting at ``p_NED``."""
    w = np.array([w_NED[0], w_NED[1], 0.0])
    T = max(DRIFT_MIN_S, 35.0 / 16.0 * float(np.hypot(*w[:2])) / DRIFT_ACCEL_MPS2)
    n = round(T / dt) + 1
    T = (n - 1) * dt
    y, dy, _ddy = _septic(n)
    s, sd = (y, dy / T) if up else (1.0 - y, -dy / T)
    dist = np.concatenate([[0.0], np.cumsum(0.5 * (s[1:] + s[:-1]) * dt)])
    return p_NED + dist[:, None] * w, s[:, None] * w, sd[:, None] * w


def air_course(
    leg: LegDesign, start_NED: A, end_NED: A, w_NED: A, dt: float
) -> tuple[float, float, float]:
    """Course (rad, NED) and along-track length (m) of the wing-borne leg in the air mass
    that, drifted with the uniform wind ``w_NED``, joins ``start`` to ``end`` over the
    ground; and the distance (m) to back off along ``-e(chi)`` before the transit when even
    the shortest leg (:data:`AIR_CRUISE_MIN_S` of cruise) would overshoot.

    The ground displacement is ``L e(chi) + w (T_leg(L) + T_ramps)`` with
    ``T_leg = T_fixed + (L - L_min) / V``; solved by fixed-point iteration (the map
    contracts by ``|w| / V``, 0.14 at 2.7 m/s and 20 m/s; V the leg's cruise speed)."""
    V = leg.cruise_mps
    D = end_NED[:2] - start_NED[:2]
    w = np.asarray(w_NED[:2], dtype=np.float64)
    ramps = 0.0
    if float(np.hypot(*w)) > 0.0:
        for up in (True, False):
            P, _v, _a = _drift(start_NED, w_NED, up, dt)
            ramps += float(np.hypot(*(P[-1, :2] - P[0, :2]))) / float(np.hypot(*w))
    T_fix = (
        leg.forward.duration_s + leg.decel_s + leg.flare.duration_s
        - leg.min_length_m / V
    )  # fmt: skip
    L = float(np.hypot(*D))
    r = D
    for _ in range(60):
        r = D - w * (T_fix + L / V + ramps)
        L = float(np.hypot(*r))
    L_min = leg.min_length_m + AIR_CRUISE_MIN_S * V
    backoff = 0.0
    if L < L_min and float(np.hypot(*w)) > 0.0:
        # a tailwind drifts the vehicle over most of a short transit: back off (in hover,
        # away from the destination) by what the shortest leg would overshoot
        r = D - w * (T_fix + L_min / V + ramps)
        backoff = L_min - float(np.hypot(*r))
        L = L_min
    return math.atan2(r[1], r[0]), L, backoff


def _turn(p_NED: A, phi0: float, phi1: float, dt: float) -> tuple[A, A]:
    """A hover turn in place from heading-roll ``phi0`` to ``phi1`` (shortest way):
    position samples (n, 3) and phi with two derivatives (3, n)."""
    dphi = (phi1 - phi0 + math.pi) % (2.0 * math.pi) - math.pi
    T = max(TURN_MIN_S, 35.0 / 16.0 * abs(dphi) / TURN_RATE_RADPS)
    n = round(T / dt) + 1
    T = (n - 1) * dt
    y, dy, ddy = _septic(n)
    phi = np.stack([phi0 + dphi * y, dphi * dy / T, dphi * ddy / T**2])
    return np.repeat(p_NED[None, :], n, axis=0), phi


def _derivs(P: A, V: A, Acc: A, dt: float) -> A:
    """(5, n, 3): position, velocity, acceleration from the reference, jerk and snap by
    central differences of the acceleration (the references are continuous up to snap)."""
    j = np.gradient(Acc, dt, axis=0) if len(Acc) > 2 else np.zeros_like(Acc)
    s = np.gradient(j, dt, axis=0) if len(Acc) > 2 else np.zeros_like(Acc)
    return np.stack([P, V, Acc, j, s])


def hover_block(
    p: DeltaParams,
    P: A,
    V: A,
    Acc: A,
    phi: A,
    phase: NDArray[np.int64],
    feedback: bool,
    wind: A | None = None,
) -> tuple[A, A, NDArray[np.int64], A]:
    """Rows of a hover-flatness block (inputs for the air-relative velocity in the forecast
    mean wind ``wind``, (n, 3) NED at the samples, from :func:`wind_NED`), its
    acceleration, phases and first flat state."""
    dt = 1.0 / CONTROL_RATE_HZ
    rows, ff = hover_rows(
        p, _derivs(P, V, Acc, dt), phi, feedback, wind, HOVER_PITCH_CROSSOVER_SCALE
    )
    return rows, Acc, phase, ff.x[0]


def _phi_of(psi: A, dt: float) -> A:
    """Heading-roll phi (3, n) from the planner's twist psi: the belly takes the body i
    axis' heading (ENU azimuth psi; NED heading pi/2 - psi; phi = -heading)."""
    phi = np.unwrap(psi - 0.5 * math.pi)
    return np.stack([phi, np.gradient(phi, dt), np.gradient(np.gradient(phi, dt), dt)])


@dataclass(frozen=True)
class HoverMoves:
    """Limits of the hover moves around a wing-borne leg (the mission's)."""

    descent_rate_mps: float
    max_accel_mps2: float
    jerk_pulse_s: float


Block = tuple[str, str, A, A, NDArray[np.int64]]
"""``(kind, label, rows, a_ref, phase)``: one block of a plan; its first sample repeats the
last one of the block before (:func:`concat_blocks`)."""


def concat_blocks(blocks: list[Block]) -> tuple[A, A, NDArray[np.int64]]:
    """Rows, reference acceleration and phases of consecutive blocks, the first sample of
    each block after the first dropped (it repeats the last one of the block before)."""
    rows = [b[2][(1 if i else 0) :] for i, b in enumerate(blocks)]
    a_I = [b[3][(1 if i else 0) :] for i, b in enumerate(blocks)]
    ph = [b[4][(1 if i else 0) :] for i, b in enumerate(blocks)]
    return np.concatenate(rows), np.concatenate(a_I), np.concatenate(ph)


def air_rest_offset(w_NED: A, chi: float, dt: float) -> A:
    """Ground displacement (3, NED, m) from rest over the ground to the start of a
    wing-borne leg of air course ``chi`` in :func:`air_leg_blocks`: the drift ramp
    (:func:`_drift`) and the drifting turn from edge-on (:func:`edge_on_phi`) to the course;
    zeros in still air."""
    if float(np.hypot(w_NED[0], w_NED[1])) <= 0.0:
        return np.zeros(3)
    P, _v, _a = _drift(np.zeros(3), w_NED, True, dt)
    tp, _phi = _turn(P[-1], edge_on_phi(w_NED, chi), -chi, dt)
    w3 = np.array([w_NED[0], w_NED[1], 0.0])
    return P[-1] + (tp.shape[0] - 1) * dt * w3


def turn_block(
    p: DeltaParams, p_NED: A, phi0: float, phi1: float, feedback: bool, wind_mean: A | None
) -> Block | None:
    """A hover turn in place at ``p_NED`` from heading-roll ``phi0`` to ``phi1`` (rad,
    shortest way, :func:`_turn`) in the forecast mean wind; None when the change is below
    :data:`TURN_SKIP_RAD`."""
    if abs((phi1 - phi0 + math.pi) % (2 * math.pi) - math.pi) < TURN_SKIP_RAD:
        return None
    dt = 1.0 / CONTROL_RATE_HZ
    tp, tphi = _turn(p_NED, phi0, phi1, dt)
    z = np.zeros_like(tp)
    r, aa, ph, _x = hover_block(p, tp, z, z, tphi, _hover_phase(tp), feedback,
                                wind_NED(wind_mean, tp))  # fmt: skip
    return ("aim", "turn in place", r, aa, ph)


def air_leg_blocks(
    p: DeltaParams,
    leg: LegDesign,
    start_NED: A,
    chi: float,
    L: float,
    move: tuple[A, float] | None,
    end_NED: A,
    moves: HoverMoves,
    w_NED: A,
    wind_mean: A | None,
    feedback: bool,
    phi_near: float | None = None,
) -> tuple[list[Block], float, float]:
    """A wing-borne leg of air course ``chi`` (rad, NED) and air length ``L`` (m) from
    ``start_NED`` (at rest) to ``end_NED`` (at rest) in the forecast mean wind ``w_NED``
    (zeros in still air); returns the blocks and the heading-rolls its hover parts begin
    and end with (rad; the hover turns before and after aim at them): edge-on to the wind
    (:func:`edge_on_phi`), in still air along the course. In wind the vehicle turns to the
    leg's course after the first ramp and back after the flare, both at rest in the air
    mass (no air load). Of the two edge-on headings it begins with the one nearer
    ``phi_near`` (the heading-roll it arrives with, rad; None: the one nearer the course),
    so that it need not turn in place over the ground, across the wind, before the ramp;
    it ends with the one nearer the course.

    0. ``move`` = (unit vector, distance m): a hover reposition (at
       :data:`DELTA_REPOSITION_MPS`, edge-on to the air it meets) to where the leg starts;
    1. drift ramp (hover flatness): from rest over the ground to rest in the air mass;
    2. the wing-borne leg of :mod:`sim.delta.wingborne`, designed in the air mass and
       drifted with the wind, so that its manoeuvres' exact feedforward sees the designed
       air-relative motion;
    3. drift ramp back to rest over the ground;
    4. hover descent from the flare's height to ``end``.
    """
    dt = 1.0 / CONTROL_RATE_HZ
    windy = float(np.hypot(w_NED[0], w_NED[1])) > 0.0
    phi_leg = -chi
    phi = edge_on_phi(w_NED, chi) if windy else phi_leg  # after the flare
    near = chi if phi_near is None else -phi_near  # a belly heading (NED)
    phi0 = edge_on_phi(w_NED, near) if windy else phi_leg  # before the first ramp
    blocks: list[Block] = []

    def hover(kind: str, label: str, P: A, Vel: A, Acc: A, ph: NDArray[np.int64],
              phis: A | None = None) -> None:  # fmt: skip
        if phis is None:
            z = np.zeros(P.shape[0])
            phis = np.stack([np.full(P.shape[0], phi), z, z])
        r, aa, ph2, _x = hover_block(p, P, Vel, Acc, phis, ph, feedback, wind_NED(wind_mean, P))
        blocks.append((kind, label, r, aa, ph2))

    def drifting_turn(p0: A, phi_a: float, phi_b: float, label: str) -> A:
        """Turn in place in the air mass (no air load), drifting at the wind."""
        tp, tphi = _turn(p0, phi_a, phi_b, dt)
        t = np.arange(tp.shape[0]) * dt
        w3 = np.array([w_NED[0], w_NED[1], 0.0])
        P = tp + t[:, None] * w3
        hover("aim", label, P, np.tile(w3, (P.shape[0], 1)), np.zeros_like(P),
              _hover_phase(P), tphi)  # fmt: skip
        return P[-1].copy()

    start = start_NED.copy()
    psi = 0.5 * math.pi - chi  # ENU azimuth of the course (only used by the segment helpers)
    phi_in = phi0
    if move is not None:
        e_move, dist = move
        back = start + dist * e_move
        pre = piece_from_reference(sample_segments(
            [straight_move(ned_point_to_enu(start), ned_point_to_enu(back), DELTA_REPOSITION_MPS,
                           DRIFT_ACCEL_MPS2, moves.jerk_pulse_s, psi)],
            CONTROL_RATE_HZ,
        ))  # fmt: skip
        # edge-on to the air the move itself meets (wind minus the move's top speed)
        phi_in = edge_on_phi(w_NED - DELTA_REPOSITION_MPS * e_move, near)
        z = np.zeros(pre.P.shape[0])
        hover("reposition", "back off upwind of the transit", pre.P, pre.V, pre.Acc, pre.phase,
              np.stack([np.full(pre.P.shape[0], phi_in), z, z]))  # fmt: skip
        start = pre.P[-1].copy()
        tp, tphi = _turn(start, phi_in, phi0, dt)
        zz = np.zeros_like(tp)
        hover("aim", "turn edge-on to the wind", tp, zz, zz, _hover_phase(tp), tphi)
    if windy:
        P, Vel, Acc = _drift(start, w_NED, True, dt)
        z = np.zeros(P.shape[0])
        hover("reposition", "drift with the wind before the transit", P, Vel, Acc,
              _hover_phase(P), np.stack([np.full(P.shape[0], phi0), z, z]))  # fmt: skip
        start = drifting_turn(P[-1].copy(), phi0, phi_leg, "turn to the course in the air mass")
    air = from_rest(start, leg_piece(leg, start, chi, L, dt))
    n = air.P.shape[0]
    t = np.arange(n, dtype=np.float64) * dt
    w3 = np.array([w_NED[0], w_NED[1], 0.0])
    Pg = air.P + t[:, None] * w3
    Vg = air.V + w3
    fixed = ~np.isnan(air.Z[:, 0])
    wr = WingborneReference(t, Pg, Vg, air.Acc, air.phase, fixed, np.nan_to_num(air.Z),
                            air.chi, leg)  # fmt: skip
    tb = wingborne_plan(p, wr, feedback, np.tile(w3, (n, 1)) if windy else None)
    blocks.append(("transit", "", tb.ref, tb.a_ref_I, tb.phase))
    top = Pg[-1].copy()
    if windy:
        top = drifting_turn(top, phi_leg, phi, "turn edge-on to the wind after the flare")
        P, Vel, Acc = _drift(top, w_NED, False, dt)
        hover("reposition", "stop drifting after the flare", P, Vel, Acc, _hover_phase(P))
        top = P[-1].copy()
    mid = piece_from_reference(sample_segments(
        [
            hold(ned_point_to_enu(top), DESCENT_HOLD_S, PHASE_HOVER, psi),
            straight_move(ned_point_to_enu(top), ned_point_to_enu(end_NED), moves.descent_rate_mps,
                          moves.max_accel_mps2, moves.jerk_pulse_s, psi),
            hold(ned_point_to_enu(end_NED), DESCENT_HOLD_S, PHASE_HOVER, psi),
        ],
        CONTROL_RATE_HZ,
    ))  # fmt: skip
    hover("reposition", "descend after the flare", mid.P, mid.V, mid.Acc, mid.phase)
    return blocks, phi_in, phi


def _transit_blocks(
    p: DeltaParams,
    leg: LegDesign,
    start_NED: A,
    end_NED: A,
    m: TurbineInspectionMission,
    w_NED: A,
    wind_mean: A | None,
    feedback: bool,
    phi_near: float | None = None,
) -> tuple[list[Block], float, float]:
    """A transit from ``start`` to ``end`` (both at rest, same altitude) in the forecast mean
    wind ``w_NED`` (zeros in still air): course and air length from :func:`air_course`
    (backing off upwind when even the shortest leg would overshoot), the blocks from
    :func:`air_leg_blocks`."""
    dt = 1.0 / CONTROL_RATE_HZ
    chi, L, backoff = air_course(leg, start_NED, end_NED, w_NED, dt)
    V = leg.cruise_mps
    if L < leg.min_length_m + V * dt:
        raise MissionError(
            f"leaves {L:.1f} m (in the air mass) between turbines, too short for a wing-borne "
            f"transit at {V:g} m/s (its transitions need {leg.min_length_m:.1f} m)",
            field="transit_speed_mps",
            value=V,
        )
    move = None
    if backoff > 0.0:
        move = (-np.array([math.cos(chi), math.sin(chi), 0.0]), backoff)
    moves = HoverMoves(m.descent_rate_mps, m.max_accel_mps2, m.jerk_pulse_s)
    return air_leg_blocks(p, leg, start_NED, chi, L, move, end_NED, moves, w_NED, wind_mean,
                          feedback, phi_near)  # fmt: skip


def blocks_clear(blocks: list[Block], clearance: ClearanceField, need_m: float) -> bool:
    """Whether every reference position of ``blocks`` (every :data:`CLEAR_CHECK_EVERY`-th
    sample) keeps at least ``need_m`` (m) from the structure (``clearance``'s lower bound)."""
    for _kind, _label, r, _aa, _ph in blocks:
        P_W = _ned(r[::CLEAR_CHECK_EVERY, cl.R_P : cl.R_P + 3])
        if P_W.shape[0] and float(clearance.distance_m(P_W).min()) < need_m:
            return False
    return True


def edge_on_profile(w_NED: A, V_NED: A, phi_near: float, dt: float) -> A:
    """Heading-roll phi (3, n) with two derivatives that keeps the span along the air the
    vehicle meets, ``w - V`` (the forecast mean wind minus the reference velocity, NED); of
    the two edge-on headings the one nearer ``phi_near``; held where the air is slower than
    :data:`EDGE_MIN_AIR_MPS`."""
    r = w_NED[:, :2] - V_NED[:, :2]
    ok = np.hypot(r[:, 0], r[:, 1]) >= EDGE_MIN_AIR_MPS
    n = r.shape[0]
    if not ok.any():
        return np.stack([np.full(n, phi_near), np.zeros(n), np.zeros(n)])
    a = np.arctan2(r[:, 1], r[:, 0])
    idx = np.where(ok, np.arange(n), 0)
    np.maximum.accumulate(idx, out=idx)
    first = int(np.flatnonzero(ok)[0])
    idx[:first] = first
    a = np.unwrap(a[idx])
    phi = -(a + (_edge_on_belly(float(a[0]), -phi_near) - a[0]))
    phi += 2 * math.pi * round_half_up((phi_near - phi[0]) / (2 * math.pi))
    d1 = np.gradient(phi, dt) if n > 2 else np.zeros(n)
    d2 = np.gradient(d1, dt) if n > 2 else np.zeros(n)
    return np.stack([phi, d1, d2])


def edge_on_phi(w_NED: A, chi: float) -> float:
    """Heading-roll (rad) that puts the span along the wind ``w_NED`` (the hover's strong
    direction, docs/delta-model.md "Wind"): the belly perpendicular to the wind, on the
    side nearer the course ``chi`` (the belly's NED heading is ``-phi``)."""
    return -_edge_on_belly(math.atan2(float(w_NED[1]), float(w_NED[0])), chi)


def _edge_on_belly(a_air: float, near: float) -> float:
    """Of the two belly headings perpendicular to the air's azimuth ``a_air`` (NED, rad),
    the one nearer ``near``; ``a_air + pi/2`` when both are equally near up to
    :data:`sim.grid.ANGLE_TOL_RAD` (``near`` along the air or against it, e.g. a course
    straight into the wind), so the choice never hangs on the last bit of ``atan2``."""

    def gap(h: float) -> float:
        return abs((h - near + math.pi) % (2 * math.pi) - math.pi)

    plus, minus = a_air + math.pi / 2, a_air - math.pi / 2
    return minus if gap(minus) < gap(plus) - ANGLE_TOL_RAD else plus


def plan_delta_inspection(
    p: DeltaParams,
    m: TurbineInspectionMission,
    feedback: bool = True,
    wind_mean: A | None = None,
) -> DeltaInspection:
    """Plan ``m`` for the delta (module docstring) in the forecast mean wind ``wind_mean``
    (layout ``MEAN_*`` of :mod:`sim.wind.kernel`; None: still air).

    Raises
    ------
    MissionError
        The planner's refusals, a transit too short or too slow for the wing, or a re-timed
        reference that does not keep ``standoff_m - clearance_margin_m`` from the structure.
    """
    V = transit_speed_mps(m)
    upd = {
        # hover-mode transits at most at the repositioning speed (same pitch-loop limit)
        "transit_speed_mps": V if V >= WINGBORNE_MIN_MPS else min(V, DELTA_REPOSITION_MPS),
        "reposition_speed_mps": min(m.reposition_speed_mps, DELTA_REPOSITION_MPS),
    }
    base = plan_mission(m.model_copy(update=upd), p.envelope)
    ref = base.reference
    dt = ref.dt_s
    P, Vel, Acc = _ned(ref.p_W_m), _ned(ref.v_W_mps), _ned(ref.a_W_mps2)
    phi_all = _phi_of(ref.psi_rad, dt)
    acts = base.activities
    idx = lambda t: min(len(ref) - 1, round(t / dt))  # noqa: E731
    rows: list[A] = []
    a_I: list[A] = []
    phases: list[NDArray[np.int64]] = []
    new_acts: list[Activity] = []
    x0: list[A] = []
    clock = 0.0

    def add(r: A, a: A, ph: NDArray[np.int64]) -> float:
        """Append a block (its first sample repeats the last one of the previous block)."""
        first = 1 if rows else 0
        rows.append(r[first:])
        a_I.append(a[first:])
        phases.append(ph[first:])
        return (r.shape[0] - 1) * dt

    def act(kind: str, label: str, dur: float, src: Activity | None = None) -> None:
        nonlocal clock
        el = src.elevation_rad if src else 0.0
        ti = src.turbine if src else -1
        length = src.length_m if src else 0.0
        az = src.azimuth_rad if src else math.nan
        new_acts.append(Activity(kind, label, clock, clock + dur, el, ti, length, az))
        clock += dur

    def turn(p_NED: A, phi0: float, phi1: float, label: str) -> float:
        """A hover turn in place (skipped when already there); returns the final phi."""
        if abs((phi1 - phi0 + math.pi) % (2 * math.pi) - math.pi) < TURN_SKIP_RAD:
            return phi0
        blk = turn_block(p, p_NED, phi0, phi1, feedback, wind_mean)
        assert blk is not None
        _kind, _label, r, aa, ph = blk
        act("aim", label, add(r, aa, ph))
        return phi0 + (phi1 - phi0 + math.pi) % (2 * math.pi) - math.pi

    def hover_span(a: Activity, phi_in: float | None) -> float:
        """Fly the planner's samples of ``a``, turning from ``phi_in`` before; returns the
        heading-roll at the end. In wind, the activities that do not
        image (:data:`FREE_KINDS`) keep the span along the air the vehicle meets, and so do
        the imaging ones when the camera pans all round (:data:`DELTA_CAMERA`)."""
        i0, i1 = idx(a.t0_s), idx(a.t1_s)
        sl = slice(i0, i1 + 1)
        w_sl = wind_NED(wind_mean, P[sl])
        if w_sl is not None and (a.kind in FREE_KINDS or DELTA_CAMERA.pan_max_rad >= math.pi):
            near = float(phi_all[0, i0]) if phi_in is None else phi_in
            phi = edge_on_profile(w_sl, Vel[sl], near, dt)
        else:
            phi = phi_all[:, sl].copy()
        if phi_in is not None:
            # keep the heading profile, shifted by whole turns to the entry side
            k = round_half_up((phi_in - phi[0, 0]) / (2 * math.pi))  # half a turn: up
            phi[0] += 2 * math.pi * k
            turn(P[i0], phi_in, float(phi[0, 0]), f"turn before {a.label}")
        r, aa, ph, x_first = hover_block(
            p, P[sl], Vel[sl], Acc[sl], phi, ref.phase[sl].astype(np.int64), feedback, w_sl
        )
        if not x0:
            x0.append(x_first)
        act(a.kind, a.label, add(r, aa, ph), a)
        return float(phi[0, -1])

    phi_cur: float | None = None  # heading-roll at the end of the last block
    need_m = base.settings.required_clearance_m + PROOF_ALLOWANCE_M
    n_act = len(acts)
    wingborne = V >= WINGBORNE_MIN_MPS  # else hover-mode transits (the planner's moves)
    leg = design_leg(p, V, dt) if wingborne else None  # the same transitions on every leg
    for i, a in enumerate(acts):
        if a.kind == "transit" and wingborne:
            continue
        nxt = acts[i + 1] if i + 1 < n_act else None
        phi_cur = hover_span(a, phi_cur)
        if leg is not None and nxt is not None and nxt.kind == "transit":
            s0, s1 = P[idx(nxt.t0_s)], P[idx(nxt.t1_s)]
            w = wind_NED(wind_mean, s0[None, :])
            w_NED = np.zeros(3) if w is None else w[0]
            # begin on the edge-on side the vehicle is on (no turn across the wind over the
            # ground; the turn to the course is then made drifting in the air mass) unless
            # that longer drift comes too close to the structure: then the side nearer
            # the course, as in still air
            for near in (phi_cur, None):
                blocks, phi_in, phi_h = _transit_blocks(
                    p, leg, s0, s1, m, w_NED, wind_mean, feedback, near
                )
                if near is None or blocks_clear(blocks, base.clearance, need_m):
                    break
            turn(P[idx(a.t1_s)], phi_cur, phi_in, f"turn to the course after {a.label}")
            for kind, label, r, aa, ph in blocks:
                dur = add(r, aa, ph)
                if kind == "transit":
                    act("transit", nxt.label, dur, nxt)
                else:
                    act(kind, f"{label} ({nxt.label})", dur)
            phi_cur = phi_h
    R = np.concatenate(rows)
    plan = DeltaPlan(
        np.arange(R.shape[0], dtype=np.float64) * dt, R, at_rest(x0[0]), np.concatenate(a_I),
        np.concatenate(phases), "turbine_inspection",
        info={"transit_speed_mps": V},
    )  # fmt: skip
    from sim.delta.fly import reference_of  # (fly imports this module lazily)

    new_ref = reference_of(plan)
    proved, t_close, part = prove_clearance(new_ref, base.clearance, base.settings.proof_decimation)
    if proved < base.settings.required_clearance_m:
        raise MissionError(
            f"cannot be flown safely by the delta: its reference comes within {proved:.2f} m "
            f"of the {part} at t = {t_close:.1f} s, less than standoff_m - "
            f"clearance_margin_m = {base.settings.required_clearance_m:g} m",
            field="standoff_m",
            value=m.standoff_m,
        )
    insp = replace(
        base, reference=new_ref, activities=tuple(new_acts), proved_clearance_m=proved,
        closest_t_s=t_close, closest_part=part,
    )  # fmt: skip
    plan.info["inspection_duration_s"] = float(plan.t_s[-1])
    return DeltaInspection(plan, insp)


def at_rest(x: A) -> A:
    """The first flat state with zero velocity and body rates (the vehicle on the ground)."""
    x0 = x.copy()
    x0[3:6] = 0.0
    x0[9:12] = 0.0
    return x0


def _hover_phase(P: A) -> NDArray[np.int64]:
    return np.full(P.shape[0], PHASE_HOVER, dtype=np.int64)
