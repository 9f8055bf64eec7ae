"""Missions (take-off, line, landing) for the delta wing: the transition the thesis left
undone (Ch. 6), with the unified longitudinal feedforward of :mod:`sim.delta.transition`
and gain-scheduled SVD-PID (Sec. 5.1) plus an outer position loop.

1. The mission is compiled with :func:`missions.compile.compile_mission` (same path, same
   building blocks as for the annular wing) with its acceleration limit clamped to the
   airframe's ``transition_accel_mps2`` (documented in :mod:`sim.delta.params`).
2. Feedforward: unified map (theta, delta, w) per 500 Hz sample, course chi along the path
   turning smoothly during the stops.
3. Feedback: SVD decoupler and Bode PIDs designed at the level-trim family points
   (``SCHEDULE_MPS``, by continuation from hover), picked per sample by the reference
   airspeed; channel 4 is the position error along the nose axis x_B (altitude in hover,
   along-track in forward flight); an outer PD position loop tilts the attitude reference.
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Final

import numpy as np
from numpy.typing import NDArray
from scipy.ndimage import uniform_filter1d

from missions.compile import compile_mission
from missions.schema import LineMission
from sim.delta import closed_loop as cl
from sim.delta.design import design
from sim.delta.model import Model, body_loads, pack
from sim.delta.params import DeltaParams
from sim.delta.plan import DeltaPlan, base_rows, fill_design, retune_channel, retune_pitch
from sim.delta.transition import (
    course_profile,
    longitudinal_feedforward,
    normal_sensitivity,
    trim_family,
)
from sim.delta.trim import solve_level
from sim.delta.wingborne import WingborneReference
from sim.trajectory.reference import ReferenceTrajectory

A = NDArray[np.float64]

SCHEDULE_MPS: Final = (0.0, 2.0, 4.0, 6.0, 8.0)
"""Airspeeds of the gain schedule (all on the thrust-supported branch of the trim family)."""
HOVER_PITCH_CROSSOVER_SCALE: Final = 0.5
"""Crossover of the hover-family designs' pitch PID (Sec. 5.1.2 at the thrust-supported
trims) in missions, as a fraction of the design's w_gc (:func:`sim.delta.plan.
retune_pitch`: K_P x 0.25, K_D x 0.5, K_I x 0.125); the Chapter 5 scenarios keep the
thesis's gains. Measured (calm hover, 0.05 rad/s pitch-rate kick, 500 Hz control,
600 deg/s elevon rate): the thesis's design diverges with its pitch gains times 1.2 (the
elevon rate limit takes the loop's 27.9 dB of small-signal gain margin: with 6000 deg/s it
holds 3x); the other three channels hold 3x, the cruise designs 3x in every channel. In
paper-outdoor the 1x hover diverged in a 2 m/s orbit at 155 m and in the flare of a
crosswind transit (docs/delta-model.md "Wind"). Until 2026-12-25 the missions halved all
three pitch gains instead: the same K_D (the rate-limited path) but 34.5 deg of phase
margin (below the 45 deg of issue 20; the re-tune has 53.1 deg, ``twin margins --airframe
delta``)."""
THRUST_CROSSOVER_SCALE: Final = 0.2
"""Crossover of the thrust channel's PID (the position along the nose axis, Sec. 5.1.2) in
the twin's mission plans, as a fraction of the design's w_gc (:func:`sim.delta.plan.
retune_channel`: K_P x 0.04, K_D x 0.2, K_I x 0.008), on every row. The design puts all
four loops at ~36 rad/s (``twin margins --airframe delta``): along the nose that is ~20
propeller-command units per metre in hover (5 cm takes the whole hover thrust away), so in
``turbine-kaimal`` the cruise props banged between 0 and 0.94 (std 0.28, 18 % of the time
at 0, thrust 14.5 N rms at 3-8 Hz) and a 0.6 m climb overshoot at the top of a flare took
both props to 0 for 1.5 s: no slipstream on the elevons, the wing tumbled (seed 0, 94 s;
docs/turbine-inspection.md). Measured on the first 200 s of the inspection in
``turbine-kaimal``, seeds 0-9, with the floor :data:`PROP_FLOOR_OF_FF`: crashes 7 with the
design's gains (all at the first flare's top), 4 at scale 0.5, 1 at 0.3, 0 at 0.2 and at
0.15; without the floor seed 0 crashed at the flare's top at scale 0.5 and 0.3 as with the
design's gains."""
PROP_FLOOR_OF_FF: Final = 0.8
"""Floor under each propeller command on the hover branch of the twin's mission plans, as
a fraction of its feedforward (times the blend weight: 0 in wing-borne flight). The
elevons of a hover, and of a flare's top at 2-4 m/s of air, act in the propellers'
slipstream only; the floor keeps 0.8 of the planned command (PX4's ``MPC_THR_MIN`` idea).
Seeds 0-9 to 200 s as :data:`THRUST_CROSSOVER_SCALE`, at scale 0.3: floor 0.7 -> 3
crashes, 0.8 -> 1; with an outer-loop integrator tried beside it (not kept): 0.6 -> 3,
0.8 -> 2, 0.9 -> 4 (two of them in the drift ramp at 42-44 s)."""
MANOEUVRE_DESIGN_STEP: Final = 25
"""Samples between the designs along a manoeuvre (50 ms at 500 Hz; 0.6 ms per design)."""
SCHEDULE_BLEND_SAMPLES: Final = 251
"""Moving-average window of the scheduled feedback, samples (0.5 s)."""
OUTER_KP: Final = 1.5  # 1/s^2: outer position loop, natural frequency ~1.2 rad/s
OUTER_KD: Final = 2.0  # 1/s
CRUISE_SCHEDULE_MPS: Final = (10.0, 12.0, 14.0, 16.0, 18.0, 20.0, 22.5, 25.0, 30.0)
"""Airspeeds of the cruise-branch gain schedule (level trims, low alpha)."""
HOVER_BRANCH_PITCH_RAD: Final = math.radians(50.0)
"""Reference pitch above which the hover-family design is scheduled, below it the cruise."""
BLEND_PITCH_RAD: Final = (math.radians(30.0), math.radians(60.0))
"""Pitch range over which the outer loop's lateral correction blends from roll (forward
flight) to yaw about z_B (hover)."""


def _ned(a: np.ndarray) -> np.ndarray:
    return np.stack([a[:, 1], a[:, 0], -a[:, 2]], axis=1)


def twin_feedback(plan: DeltaPlan) -> DeltaPlan:
    """The plan with the twin's changes to the feedback (``--controller twin``): the thrust
    channel re-tuned for :data:`THRUST_CROSSOVER_SCALE` of its crossover on every row and
    the propeller floor :data:`PROP_FLOOR_OF_FF` on the hover branch; a new plan, ``plan``
    is not changed. The pitch re-tune of the hovers (:data:`HOVER_PITCH_CROSSOVER_SCALE`)
    is the plans' own."""
    ref = plan.ref.copy()
    retune_channel(ref, 0, THRUST_CROSSOVER_SCALE)
    ref[:, cl.R_TFLOOR] = PROP_FLOOR_OF_FF * np.clip(ref[:, cl.R_BLEND], 0.0, 1.0)
    return replace(plan, ref=ref)


def mission_reference(p: DeltaParams, mission: LineMission) -> ReferenceTrajectory:
    """The mission's reference with the acceleration clamped to the airframe's limit."""
    a = min(mission.max_accel_mps2, p.transition_accel_mps2)
    return compile_mission(replace_accel(mission, a), p.envelope)


def replace_accel(m: LineMission, a: float) -> LineMission:
    return m.model_copy(update={"max_accel_mps2": a})


def mission_plan(p: DeltaParams, ref: ReferenceTrajectory, feedback: bool = True) -> DeltaPlan:
    """Plan (feedforward + scheduled feedback) along a compiled reference (ENU)."""
    M = pack(p)
    P, V, Acc = _ned(ref.p_W_m), _ned(ref.v_W_mps), _ned(ref.a_W_mps2)
    chi = course_profile(V, ref.dt_s)
    ff = longitudinal_feedforward(M, P, V, Acc, chi, ref.dt_s)
    x = ff.x.copy()
    # body rates including the course turn: w_B = R_o^b (0, 0, chi') + (0, q, 0)
    chid = np.gradient(chi, ref.dt_s)
    x[:, 9] += -np.sin(ff.theta) * chid
    x[:, 11] += np.cos(ff.theta) * chid
    refrows = base_rows(x, ff.u, V, ff.R_bo, feedback)
    refrows[:, cl.R_CPOS] = 1.0
    refrows[:, cl.R_KPO] = OUTER_KP if feedback else 0.0
    refrows[:, cl.R_KDO] = OUTER_KD
    refrows[:, cl.R_INVN] = 1.0 / p.g_mps2
    refrows[:, cl.R_BLEND] = 1.0
    fam = trim_family(M, np.array(SCHEDULE_MPS))
    speed = np.linalg.norm(V, axis=1)
    which = np.argmin(np.abs(speed[:, None] - np.array(SCHEDULE_MPS)[None, :]), axis=1)
    for i in range(len(SCHEDULE_MPS)):
        rows = which == i
        if rows.any():
            fill_design(refrows, design(M, fam.x[i], fam.u[i], 1.0, 0.0), rows)
            retune_pitch(refrows, HOVER_PITCH_CROSSOVER_SCALE, rows)
    x0 = x[0].copy()
    x0[3:6] = 0.0
    x0[9:12] = 0.0
    return DeltaPlan(
        ref.t_s.copy(), refrows, x0, Acc, ref.phase.astype(np.int64), "mission",
        info={
            "ff_residual_max": float(ff.residual.max()),
            "planned_accel_mps2": float(min(p.transition_accel_mps2, 1e9)),
            "max_pitch_from_vertical_deg": float(np.degrees(np.abs(ff.theta - math.pi / 2)).max()),
        },
    )  # fmt: skip


def design_along_manoeuvres(
    M: Model, refrows: A, x: A, u: A, fixed: NDArray[np.bool_], hover: NDArray[np.bool_]
) -> None:
    """Sec. 5.1 design at the reference state itself, every :data:`MANOEUVRE_DESIGN_STEP`
    samples of the manoeuvres (forward transition, flare), instead of at the nearest trim.

    The manoeuvres pass through states far from every trim of the schedule (the flare
    crosses pitch 50 deg at ~12 m/s, decelerating at 0.3 g): the 8 m/s hover-family or the
    10 m/s cruise design there left the flare of a headwind transit in paper-outdoor to
    diverge (turbulence x0.5 already), designed along the flare it held x1.5. ``x`` holds
    the air-relative body velocity (the linearisation sees the air the wing meets); the
    pitch PID is re-tuned by :data:`HOVER_PITCH_CROSSOVER_SCALE` where the nose is on the hover
    branch, as the family's designs."""
    idx = np.flatnonzero(fixed)
    if idx.size == 0:
        return
    keys = idx[::MANOEUVRE_DESIGN_STEP]
    for j, k in enumerate(keys):
        end = keys[j + 1] if j + 1 < len(keys) else idx[-1] + 1
        rows = np.zeros(refrows.shape[0], dtype=bool)
        rows[k:end] = True
        rows &= fixed
        fill_design(refrows, design(M, x[k], u[k], 1.0, 0.0), rows)
        retune_pitch(refrows, HOVER_PITCH_CROSSOVER_SCALE, rows & hover)


def blend_schedule(refrows: A) -> None:
    """Blend the scheduled feedback (outer-loop pitch gain, decoupler, PID gains and filter)
    over :data:`SCHEDULE_BLEND_SAMPLES` instead of switching between designs: a switch with
    the PID states non-zero steps the actuators (measured: the crosswind transit of the
    turbine inspection diverged at the hover/cruise design switch in turbulence)."""
    cols = slice(cl.R_INVN, cl.R_TL + 1)
    refrows[:, cols] = uniform_filter1d(
        refrows[:, cols], SCHEDULE_BLEND_SAMPLES, axis=0, mode="nearest"
    )


def wing_weight_fraction(p: DeltaParams, speed_mps: float) -> float:
    """Share of the weight the wing carries at the level trim (2.58): 1 - T sin(theta) / (m g)
    with T the total thrust (2.46) and theta the pitch (= alpha in level flight)."""
    M = pack(p)
    tr = solve_level(p, speed_mps)
    _F, _tau, aux = body_loads(M, tr.x, tr.u)
    return float(1.0 - (aux[4] + aux[5]) * math.sin(tr.alpha_rad) / (p.mass_kg * p.g_mps2))


def wingborne_plan(
    p: DeltaParams, wr: WingborneReference, feedback: bool = True, wind_NED: A | None = None
) -> DeltaPlan:
    """Plan of a wing-borne line (:mod:`sim.delta.wingborne`): manoeuvre samples carry their
    own feedforward, the rest is the unified map; gains scheduled by branch and airspeed,
    the outer loop's pitch gain by the normal-acceleration sensitivity of the reference.

    ``wind_NED`` (n, 3): the forecast mean wind at the reference samples. The feedforward,
    course, schedule and n_theta then see the air-relative velocity ``V - wind`` (exact for
    a uniform steady wind: the air-mass frame moves at constant velocity), the reference
    rows keep the ground position and velocity the feedback tracks. A reference built in
    the air mass and drifted with the wind (:mod:`sim.delta.turbine`) keeps the manoeuvres'
    own feedforward exact."""
    M = pack(p)
    dt = float(wr.t_s[1] - wr.t_s[0])
    P, V_ground, Acc = wr.P, wr.V, wr.Acc
    V = V_ground if wind_NED is None else V_ground - wind_NED
    # the manoeuvres keep their leg's course even where the flare's along-track velocity
    # passes through zero (an overshoot near its end): course from a unit velocity there
    V_course = V.copy()
    man = ~np.isnan(wr.course_rad)
    V_course[man, 0] = np.cos(wr.course_rad[man])
    V_course[man, 1] = np.sin(wr.course_rad[man])
    chi = course_profile(V_course, dt)
    ff = longitudinal_feedforward(M, P, V, Acc, chi, dt, fixed=wr.fixed, Z_fixed=wr.Z_fixed)
    x = ff.x.copy()
    chid = np.gradient(chi, dt)
    x[:, 9] += -np.sin(ff.theta) * chid
    x[:, 11] += np.cos(ff.theta) * chid
    refrows = base_rows(x, ff.u, V_ground, ff.R_bo, feedback)
    refrows[:, cl.R_CPOS] = 1.0
    refrows[:, cl.R_KPO] = OUTER_KP if feedback else 0.0
    refrows[:, cl.R_KDO] = OUTER_KD
    n_th = np.zeros(P.shape[0])
    c = np.ascontiguousarray
    normal_sensitivity(M, c(V), c(chi), c(ff.theta), c(ff.u), n_th)
    g = p.g_mps2
    refrows[:, cl.R_INVN] = np.maximum(n_th, 0.0) / np.maximum(n_th, g) ** 2
    lo, hi = BLEND_PITCH_RAD
    s = np.clip((ff.theta - lo) / (hi - lo), 0.0, 1.0)
    refrows[:, cl.R_BLEND] = s * s * (3.0 - 2.0 * s)
    speed = np.linalg.norm(V, axis=1)
    hover_rows = ff.theta > HOVER_BRANCH_PITCH_RAD
    fam = trim_family(M, np.array(SCHEDULE_MPS))
    which = np.argmin(np.abs(speed[:, None] - np.array(SCHEDULE_MPS)[None, :]), axis=1)
    for i in range(len(SCHEDULE_MPS)):
        rows = hover_rows & (which == i)
        if rows.any():
            fill_design(refrows, design(M, fam.x[i], fam.u[i], 1.0, 0.0), rows)
            retune_pitch(refrows, HOVER_PITCH_CROSSOVER_SCALE, rows)
    cs = np.array(CRUISE_SCHEDULE_MPS)
    which_c = np.argmin(np.abs(speed[:, None] - cs[None, :]), axis=1)
    for i, vc in enumerate(CRUISE_SCHEDULE_MPS):
        rows = ~hover_rows & (which_c == i)
        if rows.any():
            tr = solve_level(p, vc)
            fill_design(refrows, design(M, tr.x, tr.u, 1.0, 0.0), rows)
    design_along_manoeuvres(M, refrows, x, ff.u, wr.fixed, hover_rows)
    blend_schedule(refrows)
    x0 = x[0].copy()
    x0[3:6] = 0.0
    x0[9:12] = 0.0
    free = ~wr.fixed
    leg = wr.leg
    air = np.degrees(np.pi / 2 - ff.theta)
    return DeltaPlan(
        wr.t_s.copy(), refrows, x0, Acc.copy(), wr.phase.astype(np.int64), "mission",
        info={
            "ff_residual_max": float(ff.residual[free].max()),
            "maneuver_residual_max": float(ff.residual[wr.fixed].max()),
            "cruise_speed_mps": leg.cruise_mps,
            "flare_speed_mps": leg.flare_mps,
            "forward_transition_s": leg.forward.duration_s,
            "forward_transition_m": leg.forward.distance_m,
            "forward_transition_climb_m": leg.forward.climb_m,
            "flare_s": leg.flare.duration_s,
            "flare_m": leg.flare.distance_m,
            "flare_climb_m": leg.flare.climb_m,
            "max_pitch_from_vertical_deg": float(np.abs(air).max()),
            "min_cruise_pitch_deg": float(np.degrees(ff.theta).min()),
            "flare_max_speed_mps": float(np.linalg.norm(leg.flare.v_mps, axis=1).max()),
            "flare_max_elevon_deg": float(np.degrees(np.abs(leg.flare.delta_rad).max())),
            "cruise_alpha_deg": float(np.degrees(solve_level(p, leg.cruise_mps).alpha_rad)),
            "cruise_wing_weight_fraction": wing_weight_fraction(p, leg.cruise_mps),
            "wingborne": True,
        },
        targets={"theta_ref_rad": ff.theta.copy(), "n_theta_mps2": n_th},
    )  # fmt: skip
