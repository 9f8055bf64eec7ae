"""``twin fly``: fly a mission, write its recording, report and summary."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from rich.console import Console
from rich.table import Table

import sim
from missions.scenarios.schema import WindScenario
from missions.schema import (
    CircleMission,
    LineMission,
    ThesisScenario,
    TurbineInspectionMission,
    WaypointsMission,
)
from sim.annular.params import AnnularParams
from sim.annular.table1 import table1_check
from sim.flight import Flight, fly
from sim.recording import make_metadata, read_recording, write_recording
from sim.report.flight_report import write_flight_report
from sim.report.html import TextSection
from sim.sensors.scenario import fault_records

OTHER_ALLOCATION = {"algorithm1": "hover", "hover": "algorithm1"}


def default_out_dir(
    mission_name: str, airframe: str, allocation: str, seed: int, wind: WindScenario | None
) -> Path:
    """``out/<mission>-<airframe>-<allocation>-seed<N>[-wind-<scenario>]``: a flight in wind
    does not overwrite the calm one's report."""
    name = f"{mission_name}-{airframe}-{allocation}-seed{seed}"
    return Path("out") / (name if wind is None else f"{name}-wind-{wind.name}")


def write_flight_recording(flight: Flight, path: Path) -> Path:
    """Write ``flight`` in the native recording format (docs/recording-format.md)."""
    res = flight.result
    meta = make_metadata(
        airframe=flight.airframe.airframe_id,
        n_rotors=flight.airframe.n_rotors,
        software_version=sim.__version__,
        mission_name=flight.mission.name,
        mission_content=flight.mission.model_dump(mode="json"),
        wind_scenario=flight.options.wind.scenario if flight.options.wind else "calm",
        wind_seed=flight.seed if flight.options.wind else None,
        seed=flight.seed,
        allocation=flight.options.allocation,
        physics_rate_hz=flight.options.physics_rate_hz,
        control_rate_hz=flight.reference.rate_hz,
        record_rate_hz=flight.options.record_rate_hz,
        phase_names=dict(flight.reference.phase_names),
        extra={
            "aeroelastic_noise": flight.options.aeroelastic_noise,
            "crashed": res.crashed,
            "crash_reason": res.crash_reason,
            "estimator": flight.options.estimator,
            **({"wind": flight.wind_info} if flight.wind_info else {}),
            # a configured suite (scenario sensors block): switches and fault windows
            **(
                {"sensors": fault_records(flight.options.sensors)}
                if flight.options.sensors is not None and flight.options.estimator == "ekf"
                else {}
            ),
        },
    )
    return write_recording(path, meta, res.columns)


def run_fly(
    *,
    mission_path: Path,
    mission: LineMission
    | CircleMission
    | TurbineInspectionMission
    | WaypointsMission
    | ThesisScenario,
    airframe: str,
    allocation: str,
    seed: int,
    aeroelastic_noise: bool,
    out_dir: Path | None,
    compare_allocation: bool,
    quiet: bool,
    wind: WindScenario | None = None,
    estimator: str = "truth",
    feedback: bool = True,
    wind_observer: bool = True,
    controller: str = "twin",
) -> dict[str, Any]:
    """Fly, write ``recording.csv``, ``report.html`` and ``summary.json``; return the summary."""
    if airframe == "delta":
        from server.fly_delta import run_fly_delta

        return run_fly_delta(
            mission_path=mission_path, mission=mission, seed=seed, out_dir=out_dir,
            quiet=quiet, wind=wind, feedback=feedback, controller=controller,
        )  # fmt: skip
    console = Console(stderr=quiet)
    out = out_dir or default_out_dir(mission.name, airframe, allocation, seed, wind)
    out.mkdir(parents=True, exist_ok=True)
    flights = [
        fly(
            mission,
            airframe,
            allocation=allocation,
            seed=seed,
            aeroelastic_noise=aeroelastic_noise,
            wind=wind,
            estimator=estimator,
            wind_observer=wind_observer,
            controller=controller,
        )
    ]
    if compare_allocation:
        other = OTHER_ALLOCATION[allocation]
        flights.append(
            fly(
                mission,
                airframe,
                allocation=other,
                seed=seed,
                aeroelastic_noise=aeroelastic_noise,
                wind=wind,
                estimator=estimator,
                wind_observer=wind_observer,
                controller=controller,
            )
        )
    primary = flights[0]
    rec_paths = []
    for f in flights:
        name = "recording.csv" if f is primary else f"recording-{f.options.allocation}.csv"
        rec_paths.append(write_flight_recording(f, out / name))
    summary: dict[str, Any] = {
        "mission": mission.name,
        "mission_file": str(mission_path),
        "airframe": airframe,
        "allocation": allocation,
        "seed": seed,
        "wind": wind.name if wind is not None else "calm",
        "aeroelastic_noise": aeroelastic_noise,
        "estimator": estimator,
        "wind_observer": wind_observer,
        "controller": controller,
        **primary.metrics,
    }
    assert isinstance(primary.airframe, AnnularParams)  # delta: server.fly_delta
    t1 = table1_check(primary.airframe)
    summary["table1"] = t1
    turbine_figs: list[Any] = []
    turbine_secs: list[TextSection] = []
    if isinstance(mission, TurbineInspectionMission):  # hover-transit comparison, figures
        from server.turbine_fly import turbine_report

        turbine_figs, turbine_secs = turbine_report(
            primary, out, summary, write_flight_recording, wind=wind, estimator=estimator
        )
    if compare_allocation:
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
        f"{mission.name} — airframe {airframe}, allocation {allocation}, seed {seed}",
        sections=[*turbine_secs, *report_sections(primary, summary)],
        extra_figures=turbine_figs,
    )
    summary["recording"] = str(rec_paths[0])
    summary["report"] = str(report)
    (out / "summary.json").write_text(json.dumps(summary, indent=2, default=str) + "\n")
    _print_summary(console, summary)
    return summary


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


def _print_summary(console: Console, s: dict[str, Any]) -> None:
    tab = Table(title=f"{s['mission']} / {s['airframe']} / {s['allocation']}")
    tab.add_column("quantity")
    tab.add_column("value", justify="right")
    for k, v in s.items():
        if isinstance(v, dict) or k in ("mission", "airframe", "allocation"):
            continue
        tab.add_row(k, f"{v:.4g}" if isinstance(v, float) else str(v))
    console.print(tab)
    if "comparison" in s:
        for k, v in s["comparison"].items():
            console.print(f"comparison {k}: {v}")
    console.print(f"report: {s['report']}")
