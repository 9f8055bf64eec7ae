"""Wind-turbine inspection with the delta wing (issue 9): the inspection planner's hover work
flown on the hover flatness, the transits wing-borne.

The farm is planned by :func:`missions.turbine_plan.plan_mission` exactly as for the
annular wing (same passes, standoff, clearance proof); then the plan is re-flown for the
delta:

- **hover work** (ground, take-off, climbs, tower scan, blade passes, repositioning,
  landing): the hover flatness of Sec. 3.4 with flat outputs (x, y, z, phi), position and
  its derivatives up to snap from the planner's reference (continuous up to snap by
  construction, the higher derivatives by differencing the 500 Hz samples), and the camera
  aimed with the heading: the camera looks out of the belly (z_B, FRD) on a stabilised
  gimbal, so the belly's heading takes the place of the annular wing's twist psi
  (``phi = psi - pi/2``: vertical-Euler roll (3.52) is minus the NED heading of z_B);
- **transits**: each of the planner's transit legs (station to station at the transit
  altitude) becomes a wing-borne leg of :mod:`sim.delta.wingborne` at ``transit_speed``
  (>= 18 m/s; forward transition, cruise on the cruise branch, climbing flare), then a hover
  descent from the flare's height back to the transit altitude; before and after it the
  vehicle turns in hover so that its belly faces along the leg (the course of the
  longitudinal map, R_b^o = R_z(chi) R_y(theta)).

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
from sim.delta.mission import wingborne_plan
from sim.delta.params import DeltaParams
from sim.delta.plan import CONTROL_RATE_HZ, DeltaPlan, hover_rows
from sim.delta.wingborne import (
    WINGBORNE_MIN_MPS,
    WingborneReference,
    _cat,
    _enu,
    _from_ref,
    _leg,
    design_leg,
    from_rest,
)
from sim.trajectory.reference import (
    PHASE_HOVER,
    hold,
    sample_segments,
    straight_move,
)
from sim.turbine.camera import CameraModel
from sim.turbine.planner import Activity, InspectionPlan, _proof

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
DELTA_CAMERA: Final = CameraModel(look_B=(0.0, 0.0, -1.0), up_B=(1.0, 0.0, 0.0))
"""The delta's camera in the recorded body frame (FLU): out of the belly (-z), the nose
(+x) up in hover."""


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


def _hover_block(
    p: DeltaParams, P: A, V: A, Acc: A, phi: A, phase: NDArray[np.int64], feedback: bool
) -> tuple[A, A, NDArray[np.int64], A]:
    """Rows of a hover-flatness block, its acceleration, phases and first flat state."""
    dt = 1.0 / CONTROL_RATE_HZ
    rows, ff = hover_rows(p, _derivs(P, V, Acc, dt), phi, feedback)
    return rows, Acc, phase, ff.x[0]


def _phi_of(psi: A, dt: float) -> A:
    """Heading-roll phi (3, n) from the planner's twist psi: the belly takes the body i
    axis' heading (ENU azimuth psi; NED heading pi/2 - psi; phi = -heading)."""
    phi = np.unwrap(psi - 0.5 * math.pi)
    return np.stack([phi, np.gradient(phi, dt), np.gradient(np.gradient(phi, dt), dt)])


def _transit_block(
    p: DeltaParams,
    start_NED: A,
    end_NED: A,
    V: float,
    descent_rate_mps: float,
    max_accel_mps2: float,
    jerk_pulse_s: float,
    feedback: bool,
) -> tuple[DeltaPlan, float, float]:
    """Wing-borne leg from ``start`` to ``end`` (both at rest, same altitude), descent back to
    the altitude after the flare; returns the plan, the leg's course chi (rad, NED) and the
    time at which the flare ends (s from the block start)."""
    dt = 1.0 / CONTROL_RATE_HZ
    d = end_NED[:2] - start_NED[:2]
    L = float(np.hypot(*d))
    chi = math.atan2(d[1], d[0])
    leg = design_leg(p, V, dt)
    if L < leg.min_length_m + V * dt:
        raise MissionError(
            f"leaves {L:.1f} m between turbines, too short for a wing-borne transit at "
            f"{V:g} m/s (its transitions need {leg.min_length_m:.1f} m)",
            field="transit_speed_mps",
            value=V,
        )
    first = from_rest(start_NED, _leg(leg, start_NED, chi, L, dt))
    t_flare_end = (first.P.shape[0] - 1) * dt
    top = _enu(first.P[-1])
    target = _enu(end_NED)
    psi = 0.5 * math.pi - chi  # ENU azimuth of the course (only used by the segment helpers)
    mid = sample_segments(
        [
            hold(top, DESCENT_HOLD_S, PHASE_HOVER, psi),
            straight_move(top, target, descent_rate_mps, max_accel_mps2, jerk_pulse_s, psi),
            hold(target, DESCENT_HOLD_S, PHASE_HOVER, psi),
        ],
        CONTROL_RATE_HZ,
    )
    allp = _cat([first, _from_ref(mid)])
    n = allp.P.shape[0]
    fixed = ~np.isnan(allp.Z[:, 0])
    wr = WingborneReference(
        np.arange(n, dtype=np.float64) * dt, allp.P, allp.V, allp.Acc, allp.phase, fixed,
        np.nan_to_num(allp.Z), allp.chi, leg,
    )  # fmt: skip
    return wingborne_plan(p, wr, feedback), chi, t_flare_end


def plan_delta_inspection(
    p: DeltaParams, m: TurbineInspectionMission, feedback: bool = True
) -> DeltaInspection:
    """Plan ``m`` for the delta (module docstring).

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
        new_acts.append(Activity(kind, label, clock, clock + dur, el, ti, length))
        clock += dur

    def hover_span(a: Activity, phi_in: float | None, phi_out: float | None) -> float:
        """Fly the planner's samples of ``a``; turns from ``phi_in`` before, to ``phi_out``
        after; returns the heading-roll at the end."""
        i0, i1 = idx(a.t0_s), idx(a.t1_s)
        sl = slice(i0, i1 + 1)
        phi = phi_all[:, sl].copy()
        if phi_in is not None:
            # keep the planner's heading profile, shifted by whole turns to the entry side
            k = round((phi_in - phi[0, 0]) / (2 * math.pi))
            phi[0] += 2 * math.pi * k
            tp, tphi = _turn(P[i0], phi_in, float(phi[0, 0]), dt)
            z = np.zeros_like(tp)
            r, aa, ph, _x = _hover_block(p, tp, z, z, tphi, _hover_phase(tp), feedback)
            act("aim", f"turn from the transit course before {a.label}", add(r, aa, ph))
        r, aa, ph, x_first = _hover_block(
            p, P[sl], Vel[sl], Acc[sl], phi, ref.phase[sl].astype(np.int64), feedback
        )
        if not x0:
            x0.append(x_first)
        act(a.kind, a.label, add(r, aa, ph), a)
        end = float(phi[0, -1])
        if phi_out is not None:
            tp, tphi = _turn(P[i1], end, phi_out, dt)
            z = np.zeros_like(tp)
            r, aa, ph, _x = _hover_block(p, tp, z, z, tphi, _hover_phase(tp), feedback)
            act("aim", f"turn to the course after {a.label}", add(r, aa, ph))
            end = float(tphi[0, -1])
        return end

    phi_cur: float | None = None  # heading-roll after a transit (None: follow the planner)
    n_act = len(acts)
    wingborne = V >= WINGBORNE_MIN_MPS  # else hover-mode transits (the planner's moves)
    for i, a in enumerate(acts):
        if a.kind == "transit" and wingborne:
            continue
        nxt = acts[i + 1] if i + 1 < n_act else None
        phi_out = None
        if wingborne and nxt is not None and nxt.kind == "transit":
            d = P[idx(nxt.t1_s), :2] - P[idx(nxt.t0_s), :2]
            phi_out = -math.atan2(d[1], d[0])
        hover_span(a, phi_cur, phi_out)
        phi_cur = None
        if wingborne and nxt is not None and nxt.kind == "transit":
            tb, chi, t_fl = _transit_block(
                p, P[idx(nxt.t0_s)], P[idx(nxt.t1_s)], V, m.descent_rate_mps,
                m.max_accel_mps2, m.jerk_pulse_s, feedback,
            )  # fmt: skip
            dur = add(tb.ref, tb.a_ref_I, tb.phase)
            act("transit", nxt.label, t_fl, nxt)
            act("reposition", f"descend after the flare ({nxt.label})", dur - t_fl)
            phi_cur = -chi
    R = np.concatenate(rows)
    plan = DeltaPlan(
        np.arange(R.shape[0], dtype=np.float64) * dt, R, _at_rest(x0[0]), np.concatenate(a_I),
        np.concatenate(phases), "turbine_inspection",
        info={"transit_speed_mps": V},
    )  # fmt: skip
    from sim.delta.fly import reference_of  # (fly imports this module lazily)

    new_ref = reference_of(plan)
    proved, t_close, part = _proof(new_ref, base.clearance, base.settings.proof_decimation)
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


def _at_rest(x: A) -> A:
    """The first flat state with zero velocity and body rates (the vehicle on the ground)."""
    x0 = x.copy()
    x0[3:6] = 0.0
    x0[9:12] = 0.0
    return x0


def _hover_phase(P: A) -> NDArray[np.int64]:
    return np.full(P.shape[0], PHASE_HOVER, dtype=np.int64)
