"""``twin fly --airframe delta``: the seed-001 delta wing, with the thesis's comparison of
feedforward only against feedforward + feedback (Figures 5.3-5.16)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from rich.console import Console

import sim
from missions.scenarios.schema import WindScenario
from server.fly_command import _print_summary, default_out_dir
from sim.delta.params import DeltaParams
from sim.delta.report import thesis_comparison_figure, transition_figure
from sim.flight import Flight, Mission, fly
from sim.recording import make_metadata, read_recording, write_recording
from sim.report.flight_report import BuiltFigure, write_flight_report
from sim.report.html import TextSection

RMS_KEYS = (
    "rms_position_error_m",
    "max_position_error_m",
    "rms_altitude_error_m",
    "rms_roll_error_deg",
    "rms_airspeed_error_mps",
    "crashed",
)

BODY_FRAME_NOTE = (
    "q_WB is the attitude of the thesis body frame turned z-up, FLU: x nose, y left wing, "
    "z out of the top of the wing (thesis B is FRD with I = NED; see docs/delta-model.md). "
    "In hover the nose (x) points up, so the tilt angle arccos(R_22) is ~90 deg."
)


def write_delta_recording(flight: Flight, path: Path) -> Path:
    """Native recording of a delta flight; metadata ``extra`` states the body frame."""
    res = flight.result
    meta = make_metadata(
        airframe="delta",
        n_rotors=2,
        software_version=sim.__version__,
        mission_name=flight.mission.name,
        mission_content=flight.mission.model_dump(mode="json"),
        wind_scenario=flight.options.wind.scenario if flight.options.wind else "calm",
        wind_seed=flight.seed if flight.options.wind else None,
        seed=flight.seed,
        allocation="flatness-svdpid" if flight.metrics.get("feedback", True) else "flatness-ff",
        physics_rate_hz=1000.0,
        control_rate_hz=flight.reference.rate_hz,
        record_rate_hz=flight.options.record_rate_hz,
        phase_names=dict(flight.reference.phase_names),
        extra={
            "crashed": res.crashed,
            "crash_reason": res.crash_reason,
            "feedback": bool(flight.metrics.get("feedback", True)),
            "body_frame": BODY_FRAME_NOTE,
            "elevon_order": "elevon_rad_0 left, elevon_rad_1 right; trailing edge down positive",
            "rotor_order": "rotor 0 left, rotor 1 right; rotor_radps = k_omega w (eq. 2.48)",
            **({"wind": flight.wind_info} if flight.wind_info else {}),
        },
    )
    return write_recording(path, meta, res.columns)


def _label(f: Flight) -> str:
    return "ff+fb" if f.metrics.get("feedback", True) else "ff only"


def run_fly_delta(
    *,
    mission_path: Path,
    mission: Mission,
    seed: int,
    out_dir: Path | None,
    quiet: bool,
    wind: WindScenario | None,
    feedback: bool,
    controller: str = "twin",
) -> dict[str, Any]:
    """Fly (and, with feedback on, also the feedforward alone), write recordings, report and
    summary; return the summary."""
    console = Console(stderr=quiet)
    alloc = "flatness-svdpid" if feedback else "flatness-ff"
    name = str(getattr(mission, "name", "mission"))
    out = out_dir or default_out_dir(name, "delta", alloc, seed, wind)
    out.mkdir(parents=True, exist_ok=True)
    c = controller
    flights = [fly(mission, "delta", seed=seed, wind=wind, feedback=feedback, controller=c)]
    if feedback:
        flights.append(
            fly(mission, "delta", seed=seed, wind=wind, feedback=False, controller=c)
        )
    primary = flights[0]
    paths = []
    for f in flights:
        fname = "recording.csv" if f is primary else "recording-ff-only.csv"
        paths.append(write_delta_recording(f, out / fname))
    summary: dict[str, Any] = {
        "mission": name,
        "mission_file": str(mission_path),
        "airframe": "delta",
        "allocation": alloc,
        "seed": seed,
        "wind": wind.name if wind is not None else "calm",
        "body_frame": "FLU (x nose, y left, z top), W = ENU",
        **primary.metrics,
    }
    if feedback:
        o = flights[1].metrics
        summary["comparison"] = {"feedforward_only": {k: o[k] for k in RMS_KEYS if k in o}}
    runs = [(_label(f), read_recording(p)) for f, p in zip(flights, paths, strict=True)]
    kind = str(getattr(mission, "kind", ""))
    extra = []
    if kind in ("hover_climb", "hover_roll", "level_speed_change"):
        extra.append(
            BuiltFigure(
                "thesis_comparison",
                "Feedforward only vs feedforward + feedback (cf. seed 001 Figs. 5.3-5.16): "
                "controlled variable with its reference (dashed), its error, and the attitude "
                "in vertical Euler angles (hover) or Euler angles (forward flight).",
                thesis_comparison_figure(runs, kind),
            )
        )
    if kind == "line":
        extra.append(
            BuiltFigure(
                "transition",
                "Transitions (hover -> forward flight -> hover): angle of attack and pitch of "
                "the nose, airspeed and altitude, elevon and propeller commands (feedforward "
                "dashed).",
                transition_figure(runs[0][1]),
            )
        )
    secs = sections(primary, summary)
    if kind == "turbine_inspection":  # hover-mode-transit comparison, inspection figures
        from server.turbine_fly import turbine_report

        t_figs, t_secs = turbine_report(
            primary, out, summary, write_delta_recording, wind=wind, estimator="truth"
        )
        extra.extend(t_figs)
        secs = [*t_secs, *secs]
    report = write_flight_report(
        out, runs, summary, f"{name} — airframe delta ({alloc}), seed {seed}",
        sections=secs, extra_figures=extra,
    )  # fmt: skip
    summary["recording"] = str(paths[0])
    summary["report"] = str(report)
    (out / "summary.json").write_text(json.dumps(summary, indent=2, default=str) + "\n")
    _print_summary(console, summary)
    return summary


def sections(flight: Flight, summary: dict[str, Any]) -> list[TextSection]:
    """Model notes, the feedforward-vs-feedback table and the parameter table."""
    secs = [TextSection("Frames", BODY_FRAME_NOTE)]
    if "comparison" in summary:
        ff = summary["comparison"]["feedforward_only"]
        rows = tuple(
            (k, f"{summary[k]:.4g}" if isinstance(summary[k], float) else str(summary[k]),
             f"{ff[k]:.4g}" if isinstance(ff[k], float) else str(ff[k]))
            for k in RMS_KEYS if k in ff and k in summary
        )  # fmt: skip
        secs.append(
            TextSection(
                "Feedforward only vs feedforward + feedback (seed 001 Figs. 5.3-5.16)",
                "Same plan flown twice: the flatness feedforward alone (Ch. 4) and with the "
                "SVD-decoupled PIDs (Sec. 5.1). The comparison figure shows both runs.",
                ("quantity", "ff + fb", "ff only"),
                rows,
            )
        )
    p = flight.airframe
    assert isinstance(p, DeltaParams)
    rows2 = tuple((name, value, unit, source) for name, value, unit, source in p.describe())
    secs.append(
        TextSection(
            "Parameters of airframe 'delta'",
            "Every value with its unit and source (seed 001 Table 2.1 / listing A.2, or the "
            "documented estimate in sim/delta/params.py).",
            ("parameter", "value", "unit", "source"),
            rows2,
        )
    )
    return secs
