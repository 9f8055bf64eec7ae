"""``twin fly`` extras for a ``turbine_inspection`` mission (every airframe): the
hover-mode-transit comparison flight, the inspection figures and report sections.

The comparison flies the same farm, seed and wind with the transit at
:data:`HOVER_TRANSIT_SPEED_MPS` (a hover-like speed: the tail-sitter stays near its hover
attitude), so the energy per km of transit in forward flight and in hover mode can be
compared on the same vehicle model.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Final

import numpy as np

from missions.scenarios.schema import WindScenario
from missions.schema import TurbineInspectionMission
from missions.turbine_plan import plan_mission
from sim.flight import Flight, fly
from sim.report.fig_turbine import (
    plot_clearance,
    plot_coverage_map,
    plot_inspection_3d,
    plot_phase_energy,
)
from sim.report.flight_report import BuiltFigure
from sim.report.html import TextSection
from sim.turbine.camera import CameraModel
from sim.turbine.metrics import MIN_CLEARANCE_M, coverage

HOVER_TRANSIT_SPEED_MPS: Final = 3.0
"""Transit speed of the hover-mode comparison flight, m/s."""

_COMPARED = (
    "transit_speed_mps",
    "transit_distance_m",
    "transit_time_s",
    "transit_energy_Wh",
    "transit_energy_Wh_per_km",
    "energy_Wh",
    "flight_time_s",
    "min_clearance_m",
    "coverage_fraction",
    "crashed",
    "failed",
)


def _cols_p(flight: Flight) -> np.ndarray:
    c = flight.result.columns
    return np.stack([c["p_W_m_x"], c["p_W_m_y"], c["p_W_m_z"]], axis=1)


@dataclass(frozen=True)
class TurbineVehicle:
    """What the inspection figures need of the vehicle (given by each airframe's fly path)."""

    radius_m: float
    """Radius of the vehicle's bounding sphere, m (clearances are to its surface)."""
    camera: CameraModel
    """The inspection camera."""
    mount: str
    """Where the camera sits and how it is aimed, for the report."""


def turbine_report(
    primary: Flight,
    out: Path,
    summary: dict[str, Any],
    write_recording: Any,
    vehicle: TurbineVehicle,
    *,
    wind: WindScenario | None,
    estimator: str,
) -> tuple[list[BuiltFigure], list[TextSection]]:
    """Fly the hover-mode comparison, add its numbers to ``summary``; figures and sections."""
    mission = primary.mission
    assert isinstance(mission, TurbineInspectionMission)
    hover_mission = mission.model_copy(
        update={"transit_speed_mps": HOVER_TRANSIT_SPEED_MPS, "name": f"{mission.name}-hover"}
    )
    hov = fly(
        hover_mission,
        primary.airframe.airframe_id,
        allocation=primary.options.allocation,
        seed=primary.seed,
        aeroelastic_noise=primary.options.aeroelastic_noise,
        wind=wind,
        estimator=estimator,
    )
    write_recording(hov, out / "recording-hover-transit.csv")
    fwd_km = primary.metrics["transit_energy_Wh_per_km"]
    hov_km = hov.metrics["transit_energy_Wh_per_km"]
    summary["hover_transit_comparison"] = {k: hov.metrics[k] for k in _COMPARED}
    summary["transit_energy_per_km_ratio_forward_to_hover"] = fwd_km / hov_km
    plan = primary.inspection or plan_mission(mission, primary.airframe.envelope)
    c = primary.result.columns
    p = _cols_p(primary)
    radius, cam, mount = vehicle.radius_m, vehicle.camera, vehicle.mount
    clear = plan.clearance.distance_m(p) - radius
    patches, seen = coverage(c, plan, cam)
    figs = [
        BuiltFigure(
            "turbine_farm_3d",
            "The farm in 3-D (world ENU): towers, nacelles, blade edges (locked rotor), "
            "reference (dashed) and flown path.",
            plot_inspection_3d(plan, p),
        ),
        BuiltFigure(
            "turbine_t1_3d",
            f"Close-up of turbine '{plan.farm.turbines[0].name}': tower scan, four passes "
            "per blade and the moves between them.",
            plot_inspection_3d(plan, p, turbine=0),
        ),
        BuiltFigure(
            "turbine_clearance",
            "Flown distance from the vehicle (bounding sphere) to the nearest structure, "
            f"against the planner's standoff - margin and the {MIN_CLEARANCE_M:g} m limit "
            "(blade distances beyond the 25 m query cut-off are shown at the cut-off).",
            plot_clearance(c["t_s"], clear, plan.settings.required_clearance_m, MIN_CLEARANCE_M),
        ),
        BuiltFigure(
            "turbine_coverage",
            "Coverage map: every surface patch imaged (green) or not (red) by the camera along "
            "the flown trajectory and attitude. Blades unrolled: distance from the hub centre "
            "against the direction of the surface normal around the section (LE leading "
            "edge, PS pressure side, TE trailing edge, SS suction side); tower: azimuth "
            "against height.",
            plot_coverage_map(plan, patches, seen),
        ),
        BuiltFigure(
            "turbine_phase_energy",
            "Time and energy per activity: this flight (forward-flight transit) against the "
            f"same farm flown with hover-mode transit at {HOVER_TRANSIT_SPEED_MPS:g} m/s.",
            plot_phase_energy(primary.metrics["phases"], hov.metrics["phases"]),
        ),
    ]
    m = primary.metrics
    rows = []
    for kind, v in m["phases"].items():
        h = hov.metrics["phases"].get(kind, {"time_s": 0.0, "energy_Wh": 0.0})
        rows.append(
            (
                kind,
                f"{v['time_s']:.1f}",
                f"{v['energy_Wh']:.2f}",
                f"{h['time_s']:.1f}",
                f"{h['energy_Wh']:.2f}",
            )
        )
    cov = m["coverage_by_surface"]
    st = plan.settings
    secs = [
        TextSection(
            "Turbine inspection: clearance, coverage and transit energy",
            f"{len(plan.farm.turbines)} NREL 5 MW turbines, standoff {st.standoff_m:g} m, "
            f"inspection speed {st.inspection_speed_mps:g} m/s, {m['n_passes']} "
            f"camera passes. The planner proved the reference keeps at least "
            f"{m['reference_min_clearance_m']:.2f} m from every structure (required: standoff "
            f"- margin = {plan.settings.required_clearance_m:g} m). Flown: minimum clearance "
            f"{m['min_clearance_m']:.2f} m to the {m['min_clearance_part']} at "
            f"t = {m['min_clearance_t_s']:.1f} s (limit {MIN_CLEARANCE_M:g} m); "
            f"{'FAILED: ' + m['failure_reason'] if m['failed'] else 'no violation'}.\n\n"
            f"Camera: field of view half-angle {np.degrees(cam.half_fov_rad):.0f} deg, range "
            f"{cam.range_m:g} m, incidence limit {np.degrees(cam.incidence_max_rad):.0f} deg, "
            f"on a stabilised pitch-roll gimbal {mount}; with a pitch-only gimbal the blade "
            "coverage would be "
            f"{100 * m['coverage_fraction_pitch_only_gimbal']:.1f} %). Blade "
            f"surface imaged: {100 * m['coverage_fraction']:.1f} % (leading edge "
            f"{100 * cov['leading_edge']:.1f} %, trailing edge {100 * cov['trailing_edge']:.1f} %, "
            f"pressure side {100 * cov['pressure_side']:.1f} %, suction side "
            f"{100 * cov['suction_side']:.1f} %); "
            f"tower {100 * m['coverage_tower_fraction']:.1f} %.\n\n"
            f"Transit: {m['transit_distance_m']:.0f} m at a mean cruise speed of "
            f"{m['transit_speed_mps']:.2f} m/s used {m['transit_energy_Wh']:.2f} Wh, "
            f"{fwd_km:.2f} Wh/km; the same farm with hover-mode transit at "
            f"{HOVER_TRANSIT_SPEED_MPS:g} m/s: {hov.metrics['transit_energy_Wh']:.2f} Wh, "
            f"{hov_km:.2f} Wh/km — forward flight needs {100 * fwd_km / hov_km:.0f} % of the "
            f"hover-mode energy per km. Whole flight: {m['energy_Wh']:.1f} Wh in "
            f"{m['flight_time_s'] / 60:.1f} min (hover-mode transit: "
            f"{hov.metrics['energy_Wh']:.1f} Wh in {hov.metrics['flight_time_s'] / 60:.1f} min).",
            (
                "activity",
                "time [s]",
                "energy [Wh]",
                "time, hover transit [s]",
                "energy, hover transit [Wh]",
            ),
            tuple(rows),
        ),
        TextSection(
            "Turbine geometry (NREL 5 MW reference, Jonkman et al. 2009)",
            "Every value with its unit and source (sim/turbine/params.py).",
            ("parameter", "value", "unit", "source"),
            tuple(tuple(r) for r in plan.farm.turbines[0].params.describe()),
        ),
    ]
    return figs, secs
