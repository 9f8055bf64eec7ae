"""What every airframe's ``twin fly`` path shares: the request, the output directory, the
printed summary table and ``summary.json``."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from rich.console import Console

    from missions.scenarios.schema import WindScenario
    from sim.flight import Flight, Mission


@dataclass(frozen=True)
class FlyRequest:
    """One ``twin fly`` invocation, after its input was checked.

    Each airframe's path reads the options that apply to it (the delta wing ignores the
    annular wing's allocation, noise, estimator and wind-observer switches; the annular wing
    ignores ``feedback``).
    """

    mission_path: Path
    mission: Mission
    airframe: str
    allocation: str = "algorithm1"
    seed: int = 0
    aeroelastic_noise: bool = True
    out_dir: Path | None = None
    compare_allocation: bool = False
    quiet: bool = False
    wind: WindScenario | None = None
    estimator: str = "truth"
    feedback: bool = True
    wind_observer: bool = True
    controller: str = "twin"


def default_out_dir(
    mission_name: str, airframe: str, allocation: str, seed: int, wind: WindScenario | None
) -> Path:
    """``out/<mission>-<airframe>-<allocation>-seed<N>[-wind-<scenario>]``: a flight in wind
    does not overwrite the calm one's report."""
    name = f"{mission_name}-{airframe}-{allocation}-seed{seed}"
    return Path("out") / (name if wind is None else f"{name}-wind-{wind.name}")


def write_fly_recording(
    flight: Flight,
    path: Path,
    *,
    airframe: str,
    n_rotors: int,
    allocation: str,
    physics_rate_hz: float,
    extra: dict[str, Any],
) -> Path:
    """Write ``flight`` in the native recording format (docs/recording-format.md).

    The metadata that every airframe records (mission, wind, seed, rates, phases, the crash
    verdict) comes from ``flight``; the airframe's own keys come in ``extra``.
    """
    import sim
    from sim.recording import make_metadata, write_recording

    res = flight.result
    opts = flight.options
    meta = make_metadata(
        airframe=airframe,
        n_rotors=n_rotors,
        software_version=sim.__version__,
        mission_name=flight.mission.name,
        mission_content=flight.mission.model_dump(mode="json"),
        wind_scenario=opts.wind.scenario if opts.wind else "calm",
        wind_seed=flight.seed if opts.wind else None,
        seed=flight.seed,
        allocation=allocation,
        physics_rate_hz=physics_rate_hz,
        control_rate_hz=flight.reference.rate_hz,
        record_rate_hz=opts.record_rate_hz,
        phase_names=dict(flight.reference.phase_names),
        extra={
            "crashed": res.crashed,
            "crash_reason": res.crash_reason,
            **extra,
            **({"wind": flight.wind_info} if flight.wind_info else {}),
        },
    )
    return write_recording(path, meta, res.columns)


def crash_verdict(airframe: str, flight: Flight) -> dict[str, Any]:
    """The wind-envelope verdict of ``flight``, the keys ``twin campaign --json`` gives each
    crashed run (docs/envelope.md, :func:`sim.envelope.verdict.classify`): ``envelope_verdict``
    (``inside_envelope``: the controller's crash; ``outside_envelope``: the air exceeded the
    envelope within 5 s before it), when and by what, the actuator limit saturated most in
    the last 2 s, the peak wind and gust (m/s) with their times (s). A flight that did not
    crash: ``envelope_verdict`` None and nothing else."""
    from server.campaign.worker import envelope_verdict

    return envelope_verdict(airframe, flight)


def crash_line(s: dict[str, Any]) -> str | None:
    """One line on why a flight crashed, from the keys of :func:`crash_verdict`; None if
    it did not crash (or the summary has no verdict)."""
    v = s.get("envelope_verdict")
    if not s.get("crashed") or v is None:
        return None
    why = "the air exceeded the envelope" if v == "outside_envelope" else "a controller failure"
    at = s.get("envelope_exceeded_at_s")
    exceeded = f" at {at:.2f} s ({s.get('envelope_exceeded_by')})" if at is not None else ""
    nan = float("nan")
    return (
        f"crash at {s.get('crash_t_s', nan):.2f} s in phase {s.get('crash_phase')}: "
        f"{v} ({why}{exceeded}); saturated most in the last 2 s: {s.get('saturated_limit')} "
        f"{100.0 * float(s.get('saturated_fraction') or 0.0):.0f} %; peak wind "
        f"{s.get('peak_wind_mps', nan):.2f} m/s at {s.get('peak_wind_t_s', nan):.2f} s"
    )


def finish_fly(
    console: Console, out: Path, summary: dict[str, Any], recording: Path, report: Path
) -> dict[str, Any]:
    """Add the recording and report paths to ``summary``, write ``out/summary.json`` and
    print the summary table; returns ``summary``."""
    summary["recording"] = str(recording)
    summary["report"] = str(report)
    (out / "summary.json").write_text(json.dumps(summary, indent=2, default=str) + "\n")
    print_fly_summary(console, summary)
    return summary


def print_fly_summary(console: Console, s: dict[str, Any]) -> None:
    """The summary as a table of its scalar entries, the comparison and the report path."""
    from rich.table import Table

    tab = Table(title=f"{s['mission']} / {s['airframe']} / {s['allocation']}")
    tab.add_column("quantity")
    tab.add_column("value", justify="right")
    for k, v in s.items():
        if isinstance(v, dict | list) or k in ("mission", "airframe", "allocation"):
            continue
        tab.add_row(k, f"{v:.4g}" if isinstance(v, float) else str(v))
    console.print(tab)
    if "comparison" in s:
        for k, v in s["comparison"].items():
            console.print(f"comparison {k}: {v}")
    for note in s.get("plan_notes", []):
        console.print(f"plan: {note}", markup=False, highlight=False)
    line = crash_line(s)
    if line is not None:
        console.print(line, markup=False, highlight=False)
    console.print(f"report: {s['report']}")
