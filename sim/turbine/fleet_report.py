"""Fleet report of a flown farm inspection: per sortie, per vehicle, per turbine and fleet-wide.

From each flown sortie (:func:`sortie_flown`): crash, flown energy (``power_W``
integrated) against the pack, minimum clearance to the structure (the
:class:`~sim.turbine.clearance.ClearanceField` lower bound less the vehicle's bounding
radius, as :func:`sim.turbine.metrics.turbine_flight_metrics`) and the surface patches the
camera imaged (:func:`sim.turbine.metrics.coverage`). The report (:func:`fleet_report`)
takes per turbine the union of the imaged patches over every sortie (blade area fraction,
the coverage metric; the tower beside it), the flown separation (pairwise distance of the
flown centres of mass on the fleet clock, every recorded row, a vehicle standing where it
landed between sorties) next to the planned proof, and the farm time (the last landing on
the fleet clock) against one vehicle doing every package.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from sim.turbine.camera import CameraModel, area_fraction
from sim.turbine.clearance import PART_NAMES
from sim.turbine.farm_planner import FarmPlan, SortiePlan
from sim.turbine.metrics import MIN_CLEARANCE_M, coverage
from sim.turbine.separation import pairwise_distance_m
from sim.turbine.surface import PART_BLADE, PART_TOWER

COVERAGE_REQUIRED = 0.95
"""Blade area fraction each turbine must reach (issue 22)."""


@dataclass(frozen=True, eq=False)
class SortieFlown:
    """What one flown sortie leaves for the fleet report.

    Attributes
    ----------
    sortie : SortiePlan
    t_s : ndarray (T,)
        Recorded times on the sortie's clock, s.
    p_W_m : ndarray (T, 3)
        Flown centre of mass, m.
    crashed : bool
    crash_reason : str
    energy_Wh : float
        Flown electrical energy, Wh.
    min_clearance_m : float
        Smallest distance of the bounding sphere to the structure, m.
    min_clearance_t_s : float
    min_clearance_part : str
    seen : ndarray of bool
        Patches of the farm (:func:`sim.turbine.metrics.farm_patches`) imaged.
    max_position_error_m : float
        Largest distance of the flown from the reference position, m.
    """

    sortie: SortiePlan
    t_s: NDArray[np.float64]
    p_W_m: NDArray[np.float64]
    crashed: bool
    crash_reason: str
    energy_Wh: float
    min_clearance_m: float
    min_clearance_t_s: float
    min_clearance_part: str
    seen: NDArray[np.bool_]
    max_position_error_m: float

    @property
    def flight_time_s(self) -> float:
        """Recorded length, s."""
        return float(self.t_s[-1]) if len(self.t_s) else 0.0


def _vec(c: dict[str, np.ndarray], g: str) -> NDArray[np.float64]:
    return np.stack([c[f"{g}_{k}"] for k in "xyz"], axis=1)


def sortie_flown(
    sortie: SortiePlan,
    columns: dict[str, np.ndarray],
    crashed: bool,
    crash_reason: str,
    vehicle_radius_m: float,
    camera: CameraModel,
) -> SortieFlown:
    """Reduce a flown sortie's recorded columns to what the report needs."""
    t = np.asarray(columns["t_s"], dtype=float)
    p = _vec(columns, "p_W_m")
    dt = float(np.median(np.diff(t))) if len(t) > 1 else 0.0
    parts = sortie.plan.clearance.by_part(p)
    d = parts.min(axis=1) - vehicle_radius_m
    k = int(np.argmin(d))
    _, seen = coverage(columns, sortie.plan, camera)
    err = np.linalg.norm(p - _vec(columns, "p_ref_W_m"), axis=1)
    return SortieFlown(
        sortie,
        t,
        p,
        crashed,
        crash_reason,
        float(np.sum(columns["power_W"]) * dt / 3600.0),
        float(d[k]),
        float(t[k]),
        PART_NAMES[int(np.argmin(parts[k]))],
        np.asarray(seen, dtype=bool),
        float(err.max()),
    )


def flown_timelines(
    flown: list[list[SortieFlown]], dt_s: float
) -> tuple[NDArray[np.float64], list[NDArray[np.float64]]]:
    """Fleet clock (s) and every flying vehicle's flown position on it every ``dt_s``,
    standing where it last landed (before the first sortie: where it takes off)."""
    active = [f for f in flown if f]
    if not active:
        return np.zeros(0), []
    end = max(s.sortie.start_s + s.flight_time_s for f in active for s in f)
    n = round(end / dt_s) + 1
    t = np.arange(n, dtype=float) * dt_s
    out: list[NDArray[np.float64]] = []
    for f in active:
        tl = np.tile(np.asarray(f[0].p_W_m[0], dtype=float), (n, 1))
        for s in f:
            k = np.clip(np.round((s.sortie.start_s + s.t_s) / dt_s).astype(int), 0, n - 1)
            tl[k] = s.p_W_m
            tl[k[-1] + 1 :] = s.p_W_m[-1]
        out.append(tl)
    return t, out


def fleet_report(
    plan: FarmPlan, flown: list[list[SortieFlown]], dt_s: float = 0.01
) -> dict[str, Any]:
    """The fleet report (module docstring); units in the key names.

    ``requirements`` holds the issue's checks: no crash, flown separation >= the mission's
    ``min_separation_m``, clearance >= :data:`MIN_CLEARANCE_M`, blade coverage >=
    :data:`COVERAGE_REQUIRED` per turbine (``inspected_fraction``: the tower's for a
    tower-only mission), every sortie's flown energy within the pack.
    """
    fleet = plan.fleet
    first = next((s for f in flown for s in f), None)
    vehicles: list[dict[str, Any]] = []
    for v, f in zip(plan.vehicles, flown, strict=True):
        sorties = [
            {
                "index": s.sortie.index,
                "start_s": s.sortie.start_s,
                "planned_duration_s": s.sortie.duration_s,
                "flight_time_s": s.flight_time_s,
                "pad_W_m": list(s.sortie.pad_W_m),
                "packages": [
                    f"{plan.farm.turbines[ti].name} {part}" for ti, part in s.sortie.packages
                ],
                "planned_energy_Wh": s.sortie.energy_Wh,
                "energy_Wh": s.energy_Wh,
                "pack_fraction": s.energy_Wh / fleet.pack_Wh,
                "within_pack": bool(s.energy_Wh <= fleet.pack_Wh),
                "reference_min_clearance_m": s.sortie.plan.proved_clearance_m,
                "min_clearance_m": s.min_clearance_m,
                "min_clearance_t_s": s.min_clearance_t_s,
                "min_clearance_part": s.min_clearance_part,
                "max_position_error_m": s.max_position_error_m,
                "crashed": s.crashed,
                "crash_reason": s.crash_reason,
            }
            for s in f
        ]
        vehicles.append(
            {
                "name": v.name,
                "layer_altitude_m": v.layer_altitude_m,
                "turbines": [plan.farm.turbines[i].name for i in v.turbines],
                "n_sorties": len(f),
                "time_s": max((s.sortie.start_s + s.flight_time_s for s in f), default=0.0),
                "flight_time_s": sum(s.flight_time_s for s in f),
                "energy_Wh": sum(s.energy_Wh for s in f),
                "max_sortie_energy_Wh": max((s.energy_Wh for s in f), default=0.0),
                "min_clearance_m": min((s.min_clearance_m for s in f), default=math.inf),
                "sorties": sorties,
            }
        )
    turbines: list[dict[str, Any]] = []
    blades_asked = False
    if first is not None:
        patches = coverage_patches(first)
        seen = np.zeros(len(patches.area_m2), dtype=bool)
        for f in flown:
            for s in f:
                seen |= s.seen
        blade = patches.part == PART_BLADE
        tower = patches.part == PART_TOWER
        owner = {ti: v.name for v in plan.vehicles for ti in v.turbines}
        blades_asked = bool(set(first.sortie.plan.settings.surfaces) - {"tower"})
        for i, tb in enumerate(plan.farm.turbines):
            mine = patches.turbine == i
            turbines.append(
                {
                    "name": tb.name,
                    "vehicle": owner.get(i, ""),
                    "coverage_fraction": area_fraction(patches, seen, blade & mine),
                    "coverage_tower_fraction": area_fraction(patches, seen, tower & mine),
                }
            )
            turbines[-1]["inspected_fraction"] = (
                turbines[-1]["coverage_fraction"]
                if blades_asked
                else turbines[-1]["coverage_tower_fraction"]
            )
    t, tls = flown_timelines(flown, dt_s)
    names = [v.name for v, f in zip(plan.vehicles, flown, strict=True) if f]
    sep: dict[str, Any] = {"min_separation_flown_m": math.inf}
    if len(tls) >= 2:
        d, pairs = pairwise_distance_m(tls)
        kp, kt = np.unravel_index(int(np.argmin(d)), d.shape)
        i, j = pairs[int(kp)]
        sep = {
            "min_separation_flown_m": float(d[kp, kt]),
            "min_separation_flown_t_s": float(t[kt]),
            "min_separation_flown_pair": [names[i], names[j]],
        }
    farm_time = max((v["time_s"] for v in vehicles), default=0.0)
    crashes = sum(s.crashed for f in flown for s in f)
    min_clear = min((v["min_clearance_m"] for v in vehicles), default=math.inf)
    # the blade metric; a tower-only mission is judged on the tower
    cov_min = min((tb["inspected_fraction"] for tb in turbines), default=math.nan)
    all_in_pack = all(s.energy_Wh <= fleet.pack_Wh for f in flown for s in f)
    proof = plan.separation
    out: dict[str, Any] = {
        "n_vehicles": len(plan.vehicles),
        "n_turbines": len(plan.farm.turbines),
        "n_sorties": sum(len(f) for f in flown),
        "crashes": int(crashes),
        "pack_Wh": fleet.pack_Wh,
        "usable_Wh": fleet.usable_Wh,
        "battery_swap_s": fleet.battery_swap_s,
        "min_separation_m": fleet.min_separation_m,
        "reference_min_separation_m": proof.min_m,
        "reference_min_separation_t_s": proof.t_s,
        "reference_min_separation_pair": [
            plan.vehicles[proof.pair[0]].name,
            plan.vehicles[proof.pair[1]].name,
        ],
        "required_reference_separation_m": fleet.required_separation_m,
        "start_delays_s": list(plan.delays_s),
        **sep,
        "min_clearance_m": min_clear,
        "min_coverage_fraction": cov_min,
        "planned_farm_time_s": plan.makespan_s,
        "farm_time_s": farm_time,
        "estimated_farm_time_s": plan.estimated_makespan_s,
        "single_vehicle_time_s": plan.single_vehicle_time_s,
        "speed_up_vs_single_vehicle": plan.single_vehicle_time_s / plan.estimated_makespan_s
        if plan.estimated_makespan_s > 0
        else math.nan,
        "vehicles": vehicles,
        "turbines": turbines,
    }
    out["coverage_metric"] = "blade" if blades_asked else "tower (no blade surface asked)"
    out["requirements"] = {
        "no_crash": crashes == 0,
        "separation": bool(out["min_separation_flown_m"] >= fleet.min_separation_m),
        "clearance": bool(min_clear >= MIN_CLEARANCE_M),
        # the requirement is on the blade metric; a tower-only farm has none (None)
        "coverage": bool(cov_min >= COVERAGE_REQUIRED) if blades_asked else None,
        "energy_within_pack": bool(all_in_pack),
    }
    out["requirement_met"] = all(v for v in out["requirements"].values() if v is not None)
    return out


def coverage_patches(s: SortieFlown) -> Any:
    """The farm's surface patches that :attr:`SortieFlown.seen` indexes."""
    from sim.turbine.metrics import farm_patches

    return farm_patches(s.sortie.plan)
