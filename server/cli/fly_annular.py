"""``twin fly`` for the annular wing (white, blue): the flight, optionally the other inner
allocation on the same seed (Figure 14), the recordings, the report and the summary."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any, cast

from missions.schema import TurbineInspectionMission
from server.cli.fly_common import (
    FlyRequest,
    crash_verdict,
    default_out_dir,
    finish_fly,
    write_fly_recording,
)
from server.cli.fly_turbine import TurbineVehicle, turbine_report
from server.cli.output import human_console
from sim.annular.params import AnnularParams
from sim.annular.table1 import table1_check
from sim.flight import Flight, fly
from sim.recording import read_recording
from sim.report.flight_report import write_flight_report
from sim.report.html import TextSection
from sim.sensors.scenario import fault_records
from sim.turbine.camera import CameraModel

OTHER_ALLOCATION = {"algorithm1": "hover", "hover": "algorithm1"}


def write_flight_recording(flight: Flight, path: Path) -> Path:
    """Write an annular-wing ``flight`` in the native recording format
    (docs/recording-format.md)."""
    opts = flight.options
    return write_fly_recording(
        flight,
        path,
        airframe=flight.airframe.airframe_id,
        n_rotors=flight.airframe.n_rotors,
        allocation=opts.allocation,
        physics_rate_hz=opts.physics_rate_hz,
        extra={
            "aeroelastic_noise": opts.aeroelastic_noise,
            "estimator": opts.estimator,
            # a configured suite (scenario sensors block): switches and fault windows
            **(
                {"sensors": fault_records(opts.sensors)}
                if opts.sensors is not None and opts.estimator == "ekf"
                else {}
            ),
        },
    )


def turbine_vehicle(airframe: AnnularParams) -> TurbineVehicle:
    """Bounding radius and camera of the annular wing for the inspection figures."""
    return TurbineVehicle(
        0.5 * airframe.wing_diameter_m,
        CameraModel(),
        "on the body i axis (aimed in azimuth by the twist psi)",
    )


def _fly_one(r: FlyRequest, allocation: str) -> Flight:
    return fly(
        r.mission,
        r.airframe,
        allocation=allocation,
        seed=r.seed,
        aeroelastic_noise=r.aeroelastic_noise,
        wind=r.wind,
        estimator=r.estimator,
        wind_observer=r.wind_observer,
        controller=r.controller,
        timer=time.perf_counter,  # the summary's real_time_factor
    )


def run_fly_annular(r: FlyRequest) -> dict[str, Any]:
    """Fly, write ``recording.csv``, ``report.html`` and ``summary.json``; return the summary."""
    console = human_console(r.quiet)
    mission = r.mission
    out = r.out_dir or default_out_dir(mission.name, r.airframe, r.allocation, r.seed, r.wind)
    out.mkdir(parents=True, exist_ok=True)
    flights = [_fly_one(r, r.allocation)]
    if r.compare_allocation:
        flights.append(_fly_one(r, OTHER_ALLOCATION[r.allocation]))
    primary = flights[0]
    rec_paths = []
    for f in flights:
        name = "recording.csv" if f is primary else f"recording-{f.options.allocation}.csv"
        rec_paths.append(write_flight_recording(f, out / name))
    summary: dict[str, Any] = {
        "mission": mission.name,
        "mission_file": str(r.mission_path),
        "airframe": r.airframe,
        "allocation": r.allocation,
        "seed": r.seed,
        "wind": r.wind.name if r.wind is not None else "calm",
        "aeroelastic_noise": r.aeroelastic_noise,
        "estimator": r.estimator,
        "wind_observer": r.wind_observer,
        "controller": r.controller,
        **primary.metrics,
        **crash_verdict(r.airframe, primary),
    }
    params = cast(AnnularParams, primary.airframe)  # fly_path: the delta wing flies fly_delta
    t1 = table1_check(params)
    summary["table1"] = t1
    turbine_figs: list[Any] = []
    turbine_secs: list[TextSection] = []
    if isinstance(mission, TurbineInspectionMission):  # hover-transit comparison, figures
        turbine_figs, turbine_secs = turbine_report(
            primary, out, summary, write_flight_recording, turbine_vehicle(params),
            wind=r.wind, estimator=r.estimator,
        )  # fmt: skip
    if r.compare_allocation:
        other_m = flights[1].metrics
        summary["comparison"] = {
            flights[1].options.allocation: {
                k: other_m[k]
                for k in (
                    "rms_position_error_m",
                    "max_position_error_m",
                    "max_speed_mps",
                    "crashed",
                )
            },
            "rms_ratio": other_m["rms_position_error_m"] / primary.metrics["rms_position_error_m"],
        }
    runs = [
        (f.options.allocation, read_recording(p)) for f, p in zip(flights, rec_paths, strict=True)
    ]
    report = write_flight_report(
        out,
        runs,
        summary,
        f"{mission.name} — airframe {r.airframe}, allocation {r.allocation}, seed {r.seed}",
        sections=[*turbine_secs, *report_sections(primary, summary)],
        extra_figures=turbine_figs,
    )
    return finish_fly(console, out, summary, rec_paths[0], report)


def report_sections(flight: Flight, summary: dict[str, Any]) -> list[TextSection]:
    """Model notes for the report: Table 1 check, the Figure 14 comparison, parameters."""
    t1 = summary["table1"]
    secs = [
        TextSection(
            "Table 1 check: specific power",
            f"Hover: {t1['hover_specific_power_W_per_kg']:.1f} W/kg at "
            f"{t1['hover_rotor_radps']:.1f} rad/s (the efficiency {t1['esc_efficiency']:.3f} is "
            f"calibrated to Table 1's {t1['table1_hover_W_per_kg']:g} W/kg). "
            f"Steady level flight at {t1['level_speed_mps']:g} m/s "
            f"(plant trim, alpha {t1['level_alpha_deg']:.1f} deg, "
            f"rotors {t1['level_rotor_radps']:.0f} rad/s): predicted "
            f"{t1['level_specific_power_W_per_kg']:.1f} W/kg, Table 1 measured "
            f"{t1['table1_level_W_per_kg']:g} W/kg.\n\n{t1['explanation']}",
        )
    ]
    if "comparison" in summary:
        other = next(k for k in summary["comparison"] if k != "rms_ratio")
        o = summary["comparison"][other]
        secs.append(
            TextSection(
                "Inner allocation: Algorithm 1 vs the hover solution (Figure 14)",
                f"Same gains, same seed. {summary['allocation']}: max speed "
                f"{summary['max_speed_mps']:.2f} m/s, RMS error "
                f"{summary['rms_position_error_m']:.3f} m; {other}: max speed "
                f"{o['max_speed_mps']:.2f} m/s, RMS error {o['rms_position_error_m']:.3f} m "
                f"({summary['comparison']['rms_ratio']:.1f}x).",
            )
        )
    rows = tuple(
        (name, value, unit, source)
        for name, value, unit, source in flight.airframe.describe()
        if name not in ("wing", "rotor")
    )
    secs.append(
        TextSection(
            f"Parameters of airframe '{flight.airframe.airframe_id}'",
            "Every value with its unit and source (Tables 1-3 of seed 000, or the documented "
            "estimate in sim/annular/params.py).",
            ("parameter", "value", "unit", "source"),
            rows,
        )
    )
    return secs
