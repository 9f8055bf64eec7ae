"""``twin fly --airframe delta``: the seed-001 delta wing, with the thesis's comparison of
feedforward only against feedforward + feedback (Figures 5.3-5.16)."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any, cast

from server.cli.fly_common import (
    FlyRequest,
    crash_verdict,
    default_out_dir,
    finish_fly,
    write_fly_recording,
)
from server.cli.fly_turbine import TurbineVehicle, turbine_report
from server.cli.output import human_console
from sim.delta.params import DeltaParams
from sim.delta.report import thesis_comparison_figure, transition_figure
from sim.delta.turbine import DELTA_CAMERA
from sim.flight import Flight, fly
from sim.recording import read_recording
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
    feedback = bool(flight.metrics.get("feedback", True))
    return write_fly_recording(
        flight,
        path,
        airframe="delta",
        n_rotors=2,
        allocation="flatness-svdpid" if feedback else "flatness-ff",
        physics_rate_hz=1000.0,
        extra={
            "feedback": feedback,
            "body_frame": BODY_FRAME_NOTE,
            "elevon_order": "elevon_rad_0 left, elevon_rad_1 right; trailing edge down positive",
            "rotor_order": "rotor 0 left, rotor 1 right; rotor_radps = k_omega w (eq. 2.48)",
        },
    )


def turbine_vehicle(airframe: DeltaParams) -> TurbineVehicle:
    """Bounding radius and camera of the delta wing for the inspection figures."""
    return TurbineVehicle(
        0.5 * airframe.span_m,
        DELTA_CAMERA,
        "pan-tilt gimbal at the nose (in wind it pans, the wing stays edge-on)",
    )


def _label(f: Flight) -> str:
    return "ff+fb" if f.metrics.get("feedback", True) else "ff only"


def run_fly_delta(r: FlyRequest) -> dict[str, Any]:
    """Fly (and, with feedback on, also the feedforward alone), write recordings, report and
    summary; return the summary."""
    console = human_console(r.quiet)
    mission, seed, wind = r.mission, r.seed, r.wind
    alloc = "flatness-svdpid" if r.feedback else "flatness-ff"
    name = str(getattr(mission, "name", "mission"))
    out = r.out_dir or default_out_dir(name, "delta", alloc, seed, wind)
    out.mkdir(parents=True, exist_ok=True)
    c = r.controller
    flights = [fly(mission, "delta", seed=seed, wind=wind, feedback=r.feedback, controller=c,
                   timer=time.perf_counter)]  # fmt: skip
    if r.feedback:
        flights.append(fly(mission, "delta", seed=seed, wind=wind, feedback=False, controller=c,
                           timer=time.perf_counter))  # fmt: skip
    primary = flights[0]
    paths = []
    for f in flights:
        fname = "recording.csv" if f is primary else "recording-ff-only.csv"
        paths.append(write_delta_recording(f, out / fname))
    summary: dict[str, Any] = {
        "mission": name,
        "mission_file": str(r.mission_path),
        "airframe": "delta",
        "allocation": alloc,
        "seed": seed,
        "wind": wind.name if wind is not None else "calm",
        "body_frame": "FLU (x nose, y left, z top), W = ENU",
        **primary.metrics,
        **crash_verdict("delta", primary),
        **({"plan_notes": list(primary.notes)} if primary.notes else {}),
    }
    if r.feedback:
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
    params = cast(DeltaParams, primary.airframe)  # what sim.flight.fly flies for "delta"
    secs = sections(params, summary)
    if kind == "turbine_inspection":  # hover-mode-transit comparison, inspection figures
        t_figs, t_secs = turbine_report(
            primary, out, summary, write_delta_recording, turbine_vehicle(params),
            wind=wind, estimator="truth",
        )  # fmt: skip
        extra.extend(t_figs)
        secs = [*t_secs, *secs]
    report = write_flight_report(
        out, runs, summary, f"{name} — airframe delta ({alloc}), seed {seed}",
        sections=secs, extra_figures=extra,
    )  # fmt: skip
    return finish_fly(console, out, summary, paths[0], report)


def sections(p: DeltaParams, summary: dict[str, Any]) -> list[TextSection]:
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
