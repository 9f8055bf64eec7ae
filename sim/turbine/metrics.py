"""Metrics of a flown inspection: clearance, camera coverage, transit speed, energy.

Computed from the recorded columns of a flight (``t_s``, ``p_W_m_*``, ``v_W_mps_*``,
``q_WB_*``, ``power_W``, ``phase``) and its :class:`~sim.turbine.planner.InspectionPlan`:

- ``min_clearance_m``: smallest distance from the flown centre of mass to the structure
  (:class:`~sim.turbine.clearance.ClearanceField`, a lower bound) minus the vehicle's
  bounding radius; below :data:`MIN_CLEARANCE_M` the flight has failed;
- ``coverage_fraction``: area fraction of the blade surface imaged by the camera
  (:mod:`sim.turbine.camera`) in frames taken at :data:`FRAME_RATE_HZ` along the flown
  trajectory and attitude; also per surface and for the tower;
- ``transit_speed_mps``: mean flown speed over the constant-speed part of the transits;
- energy (``power_W`` integrated) and time per activity kind, and per km of transit.
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any, Final

import numpy as np

from sim.rotations import quat_to_rotmat
from sim.trajectory.phases import PHASE_CRUISE
from sim.turbine.camera import CameraModel, area_fraction, imaged_mask, optical_axis_W
from sim.turbine.clearance import PART_NAMES
from sim.turbine.planner import IMAGING_KINDS, INSPECTION_KINDS, InspectionPlan
from sim.turbine.surface import (
    PART_BLADE,
    PART_TOWER,
    SURFACE_NAMES,
    SurfacePatches,
    turbine_patches,
)

MIN_CLEARANCE_M: Final = 3.0
"""Minimum safety distance to the structure (field notes: 3 m is usual)."""
FRAME_RATE_HZ: Final = 2.0
"""Camera frame rate used for the coverage measure, Hz (1 m between frames at 2 m/s)."""


def farm_patches(plan: InspectionPlan) -> SurfacePatches:
    """Surface samples of every turbine of the plan's farm."""
    return SurfacePatches.concatenate(
        [turbine_patches(t, i) for i, t in enumerate(plan.farm.turbines)]
    )


def _vec(c: dict[str, np.ndarray], g: str, comps: str = "xyz") -> np.ndarray:
    return np.stack([c[f"{g}_{k}"] for k in comps], axis=1)


def plan_optical_axis_W(
    plan: InspectionPlan,
    t_s: np.ndarray,
    R_WB: np.ndarray,
    camera: CameraModel,
    gimbal: str | None = None,
) -> np.ndarray:
    """Optical axes (W, shape (n, 3)) of ``camera`` at times ``t_s`` (s) with attitudes
    ``R_WB`` (n, 3, 3), aimed by the plan's commanded elevation and azimuth
    (:func:`~sim.turbine.camera.optical_axis_W`; ``gimbal`` overrides the camera's)."""
    return optical_axis_W(
        R_WB, plan.elevation_rad(t_s), gimbal or camera.gimbal, camera.look_B, camera.up_B,
        plan.azimuth_rad(t_s), camera.pan_max_rad,
    )  # fmt: skip


def camera_frames(
    c: dict[str, np.ndarray],
    plan: InspectionPlan,
    rate_hz: float = FRAME_RATE_HZ,
    gimbal: str = "pitch-roll",
    camera: CameraModel | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Frame times (s), camera positions (m) and optical axes of the flown inspection."""
    t = c["t_s"]
    kinds = plan.kinds(t)
    insp = np.isin(kinds, IMAGING_KINDS)
    step = max(1, round(1.0 / (rate_hz * float(np.median(np.diff(t))))))
    idx = np.flatnonzero(insp)[::step]
    R = quat_to_rotmat(_vec(c, "q_WB", "wxyz")[idx])
    cam = camera or CameraModel()
    axis = plan_optical_axis_W(plan, t[idx], R, cam, gimbal)
    return t[idx], _vec(c, "p_W_m")[idx], axis


def coverage(
    c: dict[str, np.ndarray], plan: InspectionPlan, camera: CameraModel | None = None
) -> tuple[SurfacePatches, np.ndarray]:
    """Surface samples of the farm and which of them the flown camera imaged."""
    cam = camera or CameraModel()
    patches = farm_patches(plan)
    _, pos, axis = camera_frames(c, plan, gimbal=cam.gimbal, camera=cam)
    return patches, imaged_mask(patches, pos, axis, cam)


def turbine_flight_metrics(
    c: dict[str, np.ndarray],
    plan: InspectionPlan,
    vehicle_radius_m: float,
    camera: CameraModel | None = None,
) -> dict[str, Any]:
    """Inspection metrics of one flight (module docstring; units in the key names)."""
    t = c["t_s"]
    p = _vec(c, "p_W_m")
    speed = np.linalg.norm(_vec(c, "v_W_mps"), axis=1)
    power = c["power_W"]
    dt = float(np.median(np.diff(t)))
    parts = plan.clearance.by_part(p)
    d = parts.min(axis=1) - vehicle_radius_m
    k = int(np.argmin(d))
    cam = camera or CameraModel()
    patches, seen = coverage(c, plan, cam)
    _, seen_pitch = coverage(c, plan, replace(cam, gimbal="pitch"))
    blade = patches.part == PART_BLADE
    tower = patches.part == PART_TOWER
    kinds = plan.kinds(t)
    per_kind: dict[str, dict[str, float]] = {}
    for kind in dict.fromkeys(a.kind for a in plan.activities):
        m = kinds == kind
        dist = sum(a.length_m for a in plan.activities if a.kind == kind)
        per_kind[kind] = {
            "time_s": float(m.sum() * dt),
            "energy_Wh": float(power[m].sum() * dt / 3600.0),
            "distance_m": float(dist),
        }
    transit = kinds == "transit"
    cruise = transit & (c["phase"].astype(int) == PHASE_CRUISE)
    tr = per_kind.get("transit", {"time_s": 0.0, "energy_Wh": 0.0, "distance_m": 0.0})
    insp = np.isin(kinds, INSPECTION_KINDS)
    out: dict[str, Any] = {
        "min_clearance_m": float(d[k]),
        "min_clearance_t_s": float(t[k]),
        "min_clearance_part": PART_NAMES[int(np.argmin(parts[k]))],
        "clearance_required_m": MIN_CLEARANCE_M,
        "clearance_violation": bool(d[k] < MIN_CLEARANCE_M),
        "reference_min_clearance_m": float(plan.proved_clearance_m),
        "coverage_fraction": area_fraction(patches, seen, blade),
        "coverage_tower_fraction": area_fraction(patches, seen, tower),
        "coverage_fraction_pitch_only_gimbal": area_fraction(patches, seen_pitch, blade),
        "coverage_by_surface": {
            name: area_fraction(patches, seen, patches.surface == code)
            for code, name in SURFACE_NAMES.items()
        },
        "coverage_by_turbine": {
            tb.name: area_fraction(patches, seen, blade & (patches.turbine == i))
            for i, tb in enumerate(plan.farm.turbines)
        },
        "transit_speed_mps": float(speed[cruise].mean()) if cruise.any() else math.nan,
        "transit_distance_m": tr["distance_m"],
        "transit_time_s": tr["time_s"],
        "transit_energy_Wh": tr["energy_Wh"],
        "transit_energy_Wh_per_km": tr["energy_Wh"] / (tr["distance_m"] / 1000.0)
        if tr["distance_m"] > 0
        else math.nan,
        "inspection_time_s": float(insp.sum() * dt),
        "inspection_energy_Wh": float(power[insp].sum() * dt / 3600.0),
        "n_passes": len(plan.passes),
        "phases": per_kind,
    }
    return out
