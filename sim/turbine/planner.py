"""Inspection planner: a smooth reference that inspects every turbine of a farm and proves
that it keeps clear of the structure.

Flight order (every piece a rest-to-rest block, so the reference is continuous up to
snap; translations use the harmonic-jerk profile of seed 000 §3.8 eq. (70), the camera
is aimed by twist turns in place, :mod:`sim.trajectory.twist`):

1. ground idle, vertical take-off at home to the transit altitude, hover;
2. for each turbine: transit at the transit speed (forward flight for a tail-sitter) to
   an approach station upwind of the tower, hover; a tower scan (four vertical passes,
   alternately down and up, joined by orbits at 45 deg steps around the tower); for every
   blade the passes over the selected faces (leading edge out to the tip, pressure side
   back, trailing edge out, suction side back; faces joined by orbits around the section
   at 45 deg steps), each pass at the inspection speed and the standoff, with a twist
   turn first that points the body i axis (camera) along the look direction; back to the
   approach station;
3. transit home, hover, vertical landing.

Safety. Every straight piece is checked against the structure before it is accepted
(:class:`~sim.turbine.clearance.ClearanceField`, a lower bound of the distance): a pass
that comes too close near the blade root or the nacelle is shortened from that end, a
connection that cuts too close is re-routed over a detour, and if neither works the plan
is refused. Finally the sampled reference is checked as a whole: the distance lower bound
at every ``proof_decimation``-th sample minus half the largest step between checked
samples (distance is 1-Lipschitz) must be at least ``standoff - margin``; else
:class:`PlanError`.
"""

from __future__ import annotations

import functools
import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import numpy as np
from numpy.typing import NDArray

from sim.airframe import FlightEnvelope
from sim.grid import block_index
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
from sim.trajectory.twist import twist_turn
from sim.turbine.clearance import PART_NAMES, ClearanceField
from sim.turbine.geometry import Farm, FloatArray, PlacedTurbine
from sim.turbine.passes import (
    FACE_ORDER,
    PassLine,
    blade_pass,
    blade_viewpoints,
    face_direction_W,
    tower_azimuth_W,
    tower_pass,
    tower_viewpoint,
)
from sim.turbine.surface import SURF_TOWER, SURFACE_NAMES

GROUND_IDLE_S = 1.0
"""Time on the ground before take-off, s (as missions.compile)."""
LANDED_S = 2.0
"""Time on the ground after landing, s."""
STRUCTURE_CEILING_RADIUS_M = 122.0
"""Horizontal radius around a structure within which the ceiling is raised, m.

14 CFR 107.51(b): a small UAS may fly higher than 400 ft (122 m) above ground if it stays
within a 400 ft radius of a structure and not higher than 400 ft above its top — the rule
that makes turbine inspection legal. Far from the turbines the envelope's ceiling holds."""

PROOF_ALLOWANCE_M = 0.3
"""Extra clearance each straight piece must keep, m: the pieces are checked every 0.5 m
(0.25 m bound), the final proof at every 10th sample; this keeps the proof from failing
on a piece that only just passed its own check."""

INSPECTION_KINDS = ("tower_scan", "blade_pass", "look", "reposition", "aim")
"""Activity kinds that make up the inspection (hover-heavy) part of a flight."""

IMAGING_KINDS = ("tower_scan", "blade_pass", "look")
"""Activity kinds in which the camera takes the frames the coverage counts."""


PACKAGE_TOWER = "tower"
"""Package part: the tower scan of a turbine."""
PACKAGE_BLADE = "blade"
"""Package part prefix: ``blade0``, ``blade1``, ... the passes over one blade."""
Package = tuple[int, str]
"""A unit of inspection work: (turbine index, part)."""


class PlanError(ValueError):
    """A plan that cannot be flown safely; ``field`` names the mission field to change."""

    def __init__(self, reason: str, field: str = "standoff_m") -> None:
        super().__init__(reason)
        self.reason = reason
        self.field = field


@dataclass(frozen=True)
class InspectionSettings:
    """What the planner needs besides the farm and the envelope (SI units, rad).

    Attributes mirror the ``turbine_inspection`` mission fields; ``surfaces`` is a set of
    :data:`sim.turbine.surface.SURFACE_NAMES` values.
    """

    home_W_m: tuple[float, float] = (0.0, 0.0)
    altitude_m: float = 40.0
    standoff_m: float = 8.0
    clearance_margin_m: float = 2.0
    inspection_speed_mps: float = 2.0
    reposition_speed_mps: float = 4.0
    transit_speed_mps: float = 10.0
    transit_wind_W_mps: tuple[float, float] = (0.0, 0.0)
    transit_max_airspeed_mps: float = math.inf
    max_accel_mps2: float = 3.0
    jerk_pulse_s: float = 1.0
    climb_rate_mps: float = 2.0
    descent_rate_mps: float = 1.0
    hover_s: float = 3.0
    psi0_rad: float = 0.0
    surfaces: frozenset[str] = frozenset(SURFACE_NAMES.values())
    twist_rate_radps: float = 0.5
    twist_accel_radps2: float = 0.5
    overrun_m: float = 2.0
    tower_z_low_m: float = 10.0
    approach_distance_m: float = 30.0
    proof_decimation: int = 10

    @property
    def required_clearance_m(self) -> float:
        """Clearance the reference must keep from every structure, ``standoff - margin``, m."""
        return self.standoff_m - self.clearance_margin_m


@dataclass(frozen=True)
class Activity:
    """One building block of the plan on the flight clock.

    Attributes
    ----------
    kind : str
        ``ground``, ``takeoff``, ``hover``, ``climb``, ``transit``, ``reposition``,
        ``aim``, ``tower_scan``, ``blade_pass``, ``landing`` or ``landed``.
    label : str
        What it is, e.g. ``"T1 blade 2 suction_side"``.
    t0_s, t1_s : float
        Start and end, s.
    elevation_rad : float
        Gimbal elevation commanded during the block, rad.
    turbine : int
        Index of the turbine worked on, -1 for none.
    length_m : float
        Path length, m.
    azimuth_rad : float
        Camera azimuth commanded during an imaging block (:data:`IMAGING_KINDS`), rad: the
        ENU heading the planner turns the look axis to (the twist psi it holds there); NaN
        for the other blocks. A gimbal that pans aims with it
        (:attr:`sim.turbine.camera.CameraModel.pan_max_rad`); one that does not follows the
        body's heading.
    """

    kind: str
    label: str
    t0_s: float
    t1_s: float
    elevation_rad: float
    turbine: int
    length_m: float
    azimuth_rad: float = math.nan


@dataclass(frozen=True, eq=False)
class InspectionPlan:
    """A planned inspection: sampled reference, its activities and the clearance proof.

    Attributes
    ----------
    reference : ReferenceTrajectory
        The reference (500 Hz).
    activities : tuple of Activity
        Blocks in flight order.
    passes : tuple of PassLine
        The camera passes flown.
    farm : Farm
        The turbines.
    settings : InspectionSettings
        Planner inputs.
    proved_clearance_m : float
        Proven lower bound of the reference's distance to the structure, m.
    closest_t_s : float
        Time of the closest approach, s.
    closest_part : str
        Part it approaches there (tower, nacelle, hub, blade).
    """

    reference: ReferenceTrajectory
    activities: tuple[Activity, ...]
    passes: tuple[PassLine, ...]
    farm: Farm
    settings: InspectionSettings
    proved_clearance_m: float
    closest_t_s: float
    closest_part: str
    clearance: ClearanceField = field(repr=False)

    def activity_index(self, t_s: FloatArray) -> NDArray[np.int64]:
        """Index into :attr:`activities` of the block active at each time (clamped)."""
        starts = np.array([a.t0_s for a in self.activities])
        idx = block_index(starts, t_s)  # a time on a block start (up to rounding) opens it
        return np.asarray(np.clip(idx, 0, len(self.activities) - 1))

    def elevation_rad(self, t_s: FloatArray) -> FloatArray:
        """Commanded gimbal elevation at each time, rad."""
        el = np.array([a.elevation_rad for a in self.activities])
        return np.asarray(el[self.activity_index(t_s)])

    def azimuth_rad(self, t_s: FloatArray) -> FloatArray:
        """Commanded camera azimuth at each time (ENU, rad; NaN outside imaging blocks)."""
        az = np.array([a.azimuth_rad for a in self.activities])
        return np.asarray(az[self.activity_index(t_s)])

    def kinds(self, t_s: FloatArray) -> NDArray[np.str_]:
        """Activity kind at each time."""
        k = np.array([a.kind for a in self.activities])
        return np.asarray(k[self.activity_index(t_s)])


@dataclass
class _Builder:
    farm: Farm
    st: InspectionSettings
    env: FlightEnvelope
    clear: ClearanceField
    cur: FloatArray
    psi: float
    segs: list[tuple[Segment, str, str, float, int, float, float]] = field(default_factory=list)
    passes: list[PassLine] = field(default_factory=list)
    elev: float = 0.0

    # ---------------------------------------------------------------- checks
    def line_clearance(self, a: FloatArray, b: FloatArray) -> float:
        # samples 0.5 m apart: the line's distance is at most 0.25 m below the sampled one
        n = max(2, math.ceil(float(np.linalg.norm(b - a)) / 0.5) + 1)
        f = np.linspace(0.0, 1.0, n)[:, None]
        return float(self.clear.distance_m(a + f * (b - a)).min())

    def path_clear(self, pts: Sequence[FloatArray]) -> bool:
        need = self.st.required_clearance_m + PROOF_ALLOWANCE_M
        return all(self.line_clearance(a, b) >= need for a, b in itertools.pairwise(pts))

    # ---------------------------------------------------------------- blocks
    def add(self, seg: Segment, kind: str, label: str, turbine: int, length: float) -> None:
        az = self.psi if kind in IMAGING_KINDS else math.nan
        self.segs.append((seg, kind, label, self.elev, turbine, length, az))

    def move(self, p: FloatArray, speed: float, kind: str, label: str, turbine: int) -> None:
        p = np.asarray(p, dtype=float)
        d = p - self.cur
        dist = float(np.linalg.norm(d))
        if dist < 1e-6:
            return
        v = min(speed, self.env.max_speed_mps)
        uz = abs(float(d[2])) / dist
        rate = self.st.climb_rate_mps if d[2] > 0 else self.st.descent_rate_mps
        rate = min(rate, self.env.max_climb_rate_mps)
        if uz > 1e-9:
            v = min(v, rate / uz)
        a = min(self.st.max_accel_mps2, self.env.max_accel_mps2)
        seg = straight_move(tuple(self.cur), tuple(p), v, a, self.st.jerk_pulse_s, self.psi)
        self.add(seg, kind, label, turbine, dist)
        self.cur = p

    def hover(self, duration: float, label: str, turbine: int) -> None:
        if duration > 0:
            self.add(
                hold(tuple(self.cur), duration, PHASE_HOVER, self.psi), "hover", label, turbine, 0.0
            )

    def aim(self, line: PassLine, turbine: int) -> None:
        self.elev = line.elevation_rad
        if math.hypot(float(line.look_W[0]), float(line.look_W[1])) < 0.25:
            return  # looking (nearly) straight up or down: the gimbal alone aims
        turn = twist_turn(
            tuple(self.cur),
            self.psi,
            line.psi_rad,
            self.st.twist_rate_radps,
            self.st.twist_accel_radps2,
            self.st.jerk_pulse_s,
        )
        if turn.duration_s > 0:
            self.add(turn, "aim", f"aim {line.label}", turbine, 0.0)
            self.psi = turn.psi1_rad

    def look_at(self, target: FloatArray, label: str, ti: int, dwell_s: float) -> None:
        """Aim the camera at ``target`` from the current point and dwell (oblique look)."""
        d = np.asarray(target, dtype=float) - self.cur
        dist = float(np.linalg.norm(d))
        line = PassLine(self.cur, self.cur, d / dist, label)
        self.aim(line, ti)
        self.add(hold(tuple(self.cur), dwell_s, PHASE_HOVER, self.psi), "look", label, ti, 0.0)

    def connect(self, p: FloatArray, turbine: PlacedTurbine, ti: int, label: str) -> None:
        """Move to ``p`` straight if clear, else over the first clear detour."""
        p = np.asarray(p, dtype=float)
        routes: list[list[FloatArray]] = [[self.cur, p]]
        up = np.array([0.0, 0.0, 1.0])
        lat = np.cross(up, turbine.u_W)
        dirs = (turbine.u_W, -turbine.u_W, up, -up, lat, -lat)
        for scale in (1.5, 3.0, 5.0):
            L = scale * self.st.standoff_m
            routes += [[self.cur, self.cur + L * d, p + L * d, p] for d in dirs]
            routes += [
                [self.cur, self.cur + L * d1, p + L * d2, p]
                for d1 in dirs
                for d2 in dirs
                if d1 is not d2
            ]
        for r in routes:
            if self.path_clear(r):
                for q in r[1:]:
                    self.move(q, self.st.reposition_speed_mps, "reposition", label, ti)
                return
        raise PlanError(
            f"no route from {np.round(self.cur, 1).tolist()} to {np.round(p, 1).tolist()} "
            f"near turbine '{turbine.name}' keeps the required clearance "
            f"{self.st.required_clearance_m:g} m (standoff_m - clearance_margin_m)"
        )

    def fly_pass(self, line: PassLine, kind: str, turbine: PlacedTurbine, ti: int) -> None:
        if float(np.linalg.norm(self.cur - line.start_W_m)) > 1e-6:
            self.connect(line.start_W_m, turbine, ti, f"to {line.label}")
        self.aim(line, ti)
        self.move(line.end_W_m, self.st.inspection_speed_mps, kind, line.label, ti)
        self.passes.append(line)


# ----------------------------------------------------------------------- turbine parts


def _tower_passes(b: _Builder, t: PlacedTurbine, ti: int) -> None:
    st = b.st
    z_low = st.tower_z_low_m
    tops = []
    for k in range(4):
        z_hi = t.params.tower_height_m + 2.0
        while z_hi > z_low + 5.0:
            ln = tower_pass(t, k, st.standoff_m, z_low, z_hi, "")
            if b.path_clear([ln.start_W_m, ln.end_W_m]):
                break
            z_hi -= 1.0
        else:
            raise PlanError(
                f"no tower pass of turbine '{t.name}' keeps the required clearance "
                f"{st.required_clearance_m:g} m (standoff_m - clearance_margin_m) plus the "
                f"planner's {PROOF_ALLOWANCE_M:g} m sampling allowance"
            )
        tops.append(z_hi)
    for k in range(4):
        down = k % 2 == 0
        lab = f"{t.name} tower {['upwind', 'left', 'downwind', 'right'][k]}"
        z0, z1 = (tops[k], z_low) if down else (z_low, tops[k])
        line = tower_pass(t, k, st.standoff_m, z0, z1, lab)
        if k > 0:
            # orbit at the current height from the previous azimuth to this one
            z = float(b.cur[2])
            if not down:
                z = min(z, z_low)
            else:
                z = min(z, tops[k])
            e0, e1 = tower_azimuth_W(t, k - 1), tower_azimuth_W(t, k)
            em = (e0 + e1) / np.linalg.norm(e0 + e1)
            pts = [b.cur, tower_viewpoint(t, e0, z, st.standoff_m)]
            pts += [
                tower_viewpoint(t, em, z, st.standoff_m),
                tower_viewpoint(t, e1, z, st.standoff_m),
            ]
            if not b.path_clear(pts):
                raise PlanError(f"cannot orbit the tower of turbine '{t.name}' at {z:.0f} m")
            for q in pts[1:]:
                b.move(q, st.reposition_speed_mps, "reposition", f"orbit {lab}", ti)
        b.fly_pass(line, "tower_scan", t, ti)


def _shortest_root_station(b: _Builder, t: PlacedTurbine, blade: int, face: int) -> float:
    st = b.st
    par = t.params
    r = par.hub_radius_m + 1.0
    while r < 0.5 * par.rotor_radius_m:
        ln = blade_pass(t, blade, face, st.standoff_m, r, st.overrun_m, "")
        if b.path_clear([ln.start_W_m, ln.end_W_m]):
            return r
        r += 1.0
    raise PlanError(
        f"no pass along blade {blade} {SURFACE_NAMES[face]} of turbine '{t.name}' keeps the "
        f"required clearance {st.required_clearance_m:g} m"
    )


def _orbit_dirs(t: PlacedTurbine, blade: int, f0: int, f1: int) -> list[FloatArray]:
    """Directions from face f0 to face f1 forward around the section at 45 deg steps."""
    i0, i1 = FACE_ORDER.index(f0), FACE_ORDER.index(f1)
    dirs = [face_direction_W(t, blade, f0)]
    i = i0
    while i != i1:
        j = (i + 1) % 4
        a, c = face_direction_W(t, blade, FACE_ORDER[i]), face_direction_W(t, blade, FACE_ORDER[j])
        dirs += [(a + c) / np.linalg.norm(a + c), c]
        i = j
    return dirs


def _orbit_blade(
    b: _Builder,
    t: PlacedTurbine,
    ti: int,
    blade: int,
    f0: int,
    f1: int,
    r_from: float,
    r_max: float,
) -> None:
    dirs = _orbit_dirs(t, blade, f0, f1)
    r = r_from
    while r <= r_max + 1e-9:
        pts = [b.cur] + [
            blade_viewpoints(t, blade, d, np.array([r]), b.st.standoff_m)[0] for d in dirs
        ]
        if b.path_clear(pts):
            for q in pts[1:]:
                b.move(
                    q, b.st.reposition_speed_mps, "reposition", f"{t.name} blade {blade} orbit", ti
                )
            return
        r += 2.0
    raise PlanError(f"cannot move around blade {blade} of turbine '{t.name}' with clearance")


def _blade_passes(b: _Builder, t: PlacedTurbine, ti: int, blade: int) -> None:
    st = b.st
    faces = [f for f in FACE_ORDER if SURFACE_NAMES[f] in st.surfaces]
    if not faces:
        return
    r_tip = t.params.rotor_radius_m + st.overrun_m
    roots = {f: _shortest_root_station(b, t, blade, f) for f in faces}
    for i, f in enumerate(faces):
        lab = f"{t.name} blade {blade} {SURFACE_NAMES[f]}"
        out = blade_pass(t, blade, f, st.standoff_m, roots[f], st.overrun_m, lab)
        line = out if i % 2 == 0 else PassLine(out.end_W_m, out.start_W_m, out.look_W, lab)
        if i > 0:
            prev = faces[i - 1]
            if i % 2 == 1:  # at the tip
                _orbit_blade(b, t, ti, blade, prev, f, r_tip, r_tip)
            else:  # at the root side
                r0 = max(roots[prev], roots[f])
                _orbit_blade(b, t, ti, blade, prev, f, r0, 0.5 * t.params.rotor_radius_m)
        if i % 2 == 0:
            b.connect(line.start_W_m, t, ti, f"to {line.label}")
            _root_looks(b, t, ti, blade, f, roots[f], lab)
        b.fly_pass(line, "blade_pass", t, ti)
        if i % 2 == 1:
            _root_looks(b, t, ti, blade, f, roots[f], lab)


ROOT_LOOK_STEP_M = 2.5
"""Spanwise spacing of the oblique looks at a blade root that a pass could not reach, m."""
ROOT_LOOK_DWELL_S = 1.0
"""Dwell of each oblique look, s (two frames at 2 Hz)."""


def _root_looks(
    b: _Builder, t: PlacedTurbine, ti: int, blade: int, face: int, r_start: float, label: str
) -> None:
    """Oblique looks from the pass's root end at the part of the face it cannot fly over.

    Where the pass had to start at ``r_start`` beyond the hub (the nacelle, the tower or
    another blade in the way), the camera, still at the safe root end, is aimed back at
    the face at stations ``r_start - k * ROOT_LOOK_STEP_M`` down to the hub radius; the
    incidence there is ``atan(dr / standoff)``, inside the camera's limit for
    ``dr <= standoff tan(60 deg)``. The vehicle does not move, so clearance is unchanged.
    """
    par = t.params
    n = face_direction_W(t, blade, face)
    r = r_start - ROOT_LOOK_STEP_M
    while r > par.hub_radius_m:
        target = blade_viewpoints(t, blade, n, np.array([r]), 0.0)[0]
        b.look_at(target, f"{label} root look r={r:.1f} m", ti, ROOT_LOOK_DWELL_S)
        r -= ROOT_LOOK_STEP_M


def approach_station_W_m(t: PlacedTurbine, st: InspectionSettings) -> FloatArray:
    """Approach station of a turbine: ``approach_distance_m`` upwind of the tower surface at
    the transit altitude, m."""
    r0 = 0.5 * t.params.tower_base_diameter_m
    p = np.asarray(t.base_W_m) + (r0 + st.approach_distance_m) * t.u_W
    return np.array([p[0], p[1], st.altitude_m])


def transit_ground_speed_mps(
    direction_W: FloatArray, speed_mps: float, wind_W_mps: tuple[float, float], max_air_mps: float
) -> float:
    """Ground speed (m/s) of a transit leg along the horizontal unit ``direction_W``: the
    planned ``speed_mps``, cut so that the airspeed in the forecast mean wind ``wind_W_mps``
    (m/s, W), ``|g d - w|``, is at most ``max_air_mps``: the largest root of
    ``g^2 - 2 g (d . w) + |w|^2 = A^2``. A leg into a 7 m/s headwind at the annular wing's
    10.8 m/s would need 17.8 m/s of air, beyond its 14.4 m/s cruise limit (docs/envelope.md);
    every `turbine-kaimal` flight lost the return transit that way.

    Raises
    ------
    PlanError
        If the crosswind alone exceeds ``max_air_mps`` (no ground speed keeps the limit).
    """
    d = np.asarray(direction_W, dtype=float)[:2]
    w = np.asarray(wind_W_mps, dtype=float)
    dw = float(d @ w)
    disc = dw * dw - float(w @ w) + max_air_mps * max_air_mps
    if disc <= 0.0:
        raise PlanError(
            f"the forecast wind {float(np.hypot(*w)):.1f} m/s needs more than the largest "
            f"transit airspeed {max_air_mps:.1f} m/s across a transit leg",
            field="transit_speed_mps",
        )
    return float(min(speed_mps, dw + math.sqrt(disc)))


def _transit(b: _Builder, p: FloatArray, label: str) -> None:
    st = b.st
    if abs(float(b.cur[2]) - st.altitude_m) > 1e-9:
        b.move(
            np.array([b.cur[0], b.cur[1], st.altitude_m]),
            st.reposition_speed_mps,
            "climb",
            label,
            -1,
        )
    speed = st.transit_speed_mps
    dh = np.asarray(p[:2], dtype=float) - np.asarray(b.cur[:2], dtype=float)
    n = float(np.hypot(*dh))
    if n > 1e-9 and math.isfinite(st.transit_max_airspeed_mps):
        speed = transit_ground_speed_mps(
            dh / n, speed, st.transit_wind_W_mps, st.transit_max_airspeed_mps
        )
    b.move(p, speed, "transit", label, -1)


# ----------------------------------------------------------------------------- public


def prove_clearance(
    ref: ReferenceTrajectory, field_: ClearanceField, decimation: int
) -> tuple[float, float, str]:
    """Proved minimum clearance (m) of ``ref`` from the structures of ``field_``, checked every
    ``decimation`` samples less half the longest step between checked samples; the time (s)
    and part name where it is reached."""
    idx = np.arange(0, len(ref), max(1, decimation))
    if idx[-1] != len(ref) - 1:
        idx = np.append(idx, len(ref) - 1)
    p = np.asarray(ref.p_W_m)[idx]
    parts = field_.by_part(p)
    d = parts.min(axis=1)
    steps = np.linalg.norm(np.diff(p, axis=0), axis=1)
    half_step = 0.5 * float(steps.max()) if len(steps) else 0.0
    k = int(np.argmin(d))
    return float(d[k]) - half_step, float(ref.t_s[idx[k]]), PART_NAMES[int(np.argmin(parts[k]))]


def _check_ceiling(ref: ReferenceTrajectory, farm: Farm, env: FlightEnvelope) -> None:
    p = np.asarray(ref.p_W_m)
    high = p[:, 2] > env.max_altitude_m
    if not high.any():
        return
    ok = np.zeros(int(high.sum()), dtype=bool)
    ph = p[high]
    for t in farm.turbines:
        top = float(t.hub_W_m[2]) + t.params.rotor_radius_m
        near = np.hypot(ph[:, 0] - t.base_W_m[0], ph[:, 1] - t.base_W_m[1])
        ok |= (near <= STRUCTURE_CEILING_RADIUS_M) & (ph[:, 2] <= top + STRUCTURE_CEILING_RADIUS_M)
    if not ok.all():
        raise PlanError(
            f"the reference climbs to {float(ph[~ok, 2].max()):.1f} m away from any turbine, "
            f"above the ceiling {env.max_altitude_m:g} m of airframe '{env.airframe_id}'",
            field="altitude_m",
        )


def turbine_packages(farm: Farm, settings: InspectionSettings) -> tuple[Package, ...]:
    """Every package of the farm in inspection order: per turbine the tower (if the tower
    surface is asked for), then each blade (if any blade surface is)."""
    blade_faces = any(SURFACE_NAMES[f] in settings.surfaces for f in FACE_ORDER)
    out: list[Package] = []
    for ti, t in enumerate(farm.turbines):
        if SURFACE_NAMES[SURF_TOWER] in settings.surfaces:
            out.append((ti, PACKAGE_TOWER))
        if blade_faces:
            out += [(ti, f"{PACKAGE_BLADE}{k}") for k in range(t.params.n_blades)]
    return tuple(out)


def blade_of_package(part: str) -> int:
    """Blade index of a ``bladeK`` package part."""
    if not part.startswith(PACKAGE_BLADE):
        raise ValueError(f"package part {part!r} is not 'tower' or 'bladeK'")
    return int(part[len(PACKAGE_BLADE) :])


def _group_packages(packages: Sequence[Package]) -> list[tuple[int, list[str]]]:
    """Consecutive packages of one turbine grouped (one visit per group)."""
    groups: list[tuple[int, list[str]]] = []
    for ti, part in packages:
        if groups and groups[-1][0] == ti:
            groups[-1][1].append(part)
        else:
            groups.append((ti, [part]))
    return groups


@functools.lru_cache(maxsize=8)
def plan_inspection(
    farm: Farm, settings: InspectionSettings, envelope: FlightEnvelope, rate_hz: float = 500.0
) -> InspectionPlan:
    """Plan the inspection of ``farm`` (module docstring) and prove its clearance.

    Parameters
    ----------
    farm : Farm
        Turbines in inspection order.
    settings : InspectionSettings
        Standoff, speeds, surfaces, home, transit altitude, ...
    envelope : FlightEnvelope
        Limits of the airframe (speed, acceleration, climb rate, ceiling, rest height).
    rate_hz : float, optional
        Sample rate of the reference, Hz.

    Returns
    -------
    InspectionPlan
        Reference, activities and the proven clearance (>= ``standoff - margin``).

    Raises
    ------
    PlanError
        If no plan keeps the required clearance or the ceiling is exceeded.
    """
    return plan_sortie(farm, turbine_packages(farm, settings), settings, envelope, rate_hz)


@functools.lru_cache(maxsize=64)
def plan_sortie(
    farm: Farm,
    packages: tuple[Package, ...],
    settings: InspectionSettings,
    envelope: FlightEnvelope,
    rate_hz: float = 500.0,
) -> InspectionPlan:
    """Plan one flight from ``settings.home_W_m`` that inspects ``packages`` and lands there.

    The flight order of the module docstring, restricted to the packages: a turbine is
    visited once per run of consecutive packages on it (station, its packages, back to the
    station). Clearance is proved against the **whole** farm. :func:`plan_inspection` is the
    case of every package.

    Parameters
    ----------
    farm : Farm
        All turbines (the clearance field is built from all of them).
    packages : tuple of (int, str)
        ``(turbine index, part)`` with part ``tower`` or ``bladeK``, in flight order.
    settings, envelope, rate_hz
        As :func:`plan_inspection`.

    Returns
    -------
    InspectionPlan
        The sortie's reference on its own clock (t = 0 at the ground idle).

    Raises
    ------
    PlanError
        If no plan keeps the required clearance or the ceiling is exceeded.
    """
    st = settings
    z0 = envelope.rest_height_m
    home = np.array([st.home_W_m[0], st.home_W_m[1], z0])
    b = _Builder(farm, st, envelope, ClearanceField(farm), home.copy(), st.psi0_rad)
    b.add(hold(tuple(home), GROUND_IDLE_S, PHASE_GROUND, b.psi), "ground", "ground idle", -1, 0.0)
    b.add(
        takeoff(
            tuple(home), st.altitude_m, st.climb_rate_mps, st.max_accel_mps2, st.jerk_pulse_s, b.psi
        ),
        "takeoff",
        "take-off",
        -1,
        st.altitude_m - z0,
    )
    b.cur = np.array([home[0], home[1], st.altitude_m])
    b.hover(st.hover_s, "hover after take-off", -1)
    for ti, parts in _group_packages(packages):
        t = farm.turbines[ti]
        station = approach_station_W_m(t, st)
        _transit(b, station, f"transit to {t.name}")
        b.hover(st.hover_s, f"hover at {t.name}", ti)
        for part in parts:
            if part == PACKAGE_TOWER:
                _tower_passes(b, t, ti)
            else:
                _blade_passes(b, t, ti, blade_of_package(part))
        b.connect(station, t, ti, f"leave {t.name}")
    _transit(b, np.array([home[0], home[1], st.altitude_m]), "transit home")
    b.hover(st.hover_s, "hover before landing", -1)
    b.add(
        landing(tuple(b.cur), z0, st.descent_rate_mps, st.max_accel_mps2, st.jerk_pulse_s, b.psi),
        "landing",
        "landing",
        -1,
        st.altitude_m - z0,
    )
    b.cur = home.copy()
    b.add(hold(tuple(home), LANDED_S, PHASE_LANDED, b.psi), "landed", "landed", -1, 0.0)

    segs = [s for s in b.segs if s[0].duration_s > 0.0]
    ref = sample_segments([s[0] for s in segs], rate_hz)
    acts = []
    t0 = 0.0
    for seg, kind, label, elev, ti, length, az in segs:
        acts.append(Activity(kind, label, t0, t0 + seg.duration_s, elev, ti, length, az))
        t0 += seg.duration_s
    # the gimbal is commanded to the next pass's elevation while repositioning / aiming
    fixed = list(acts)
    nxt = 0.0
    for i in range(len(fixed) - 1, -1, -1):
        a = fixed[i]
        if a.kind in IMAGING_KINDS:
            nxt = a.elevation_rad
        elif a.kind in ("reposition", "aim"):
            fixed[i] = replace(a, elevation_rad=nxt)
    proved, t_close, part = prove_clearance(ref, b.clear, st.proof_decimation)
    if proved < st.required_clearance_m:
        raise PlanError(
            f"the reference comes within {proved:.2f} m of the {part} at t = {t_close:.1f} s, "
            f"less than standoff_m - clearance_margin_m = {st.required_clearance_m:g} m"
        )
    _check_ceiling(ref, farm, envelope)
    return InspectionPlan(
        ref, tuple(fixed), tuple(b.passes), farm, st, proved, t_close, part, b.clear
    )
