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
        if isinstance(v, dict) or k in ("mission", "airframe", "allocation"):
            continue
        tab.add_row(k, f"{v:.4g}" if isinstance(v, float) else str(v))
    console.print(tab)
    if "comparison" in s:
        for k, v in s["comparison"].items():
            console.print(f"comparison {k}: {v}")
    console.print(f"report: {s['report']}")
