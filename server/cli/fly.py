"""``twin fly MISSION --airframe A``: fly a mission, write its recording, report and summary.

One command for every airframe: the input is checked here the same way for all of them, and
:func:`fly_path` (the one place that looks at the airframe's name) picks how the airframe loads
its missions and flies them (:mod:`server.cli.fly_annular`, :mod:`server.cli.fly_delta`).
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from server.cli.fly_common import FlyRequest
from server.cli.options import (
    EVERY_AIRFRAME_HELP,
    add_controller_option,
    add_mission_options,
    add_wind_observer_option,
    checked_seed_and_wind,
)
from server.cli.output import bad_input, bad_mission, finish


@dataclass(frozen=True)
class FlyPath:
    """How ``twin fly`` flies one airframe."""

    load_mission: Callable[[str | Path], Any]
    """Reads and validates a mission file into the mission kinds the airframe flies."""
    run: Callable[[FlyRequest], dict[str, Any]]
    """Flies the request, writes recording, report and ``summary.json``; the summary."""


def fly_path(airframe: str) -> FlyPath:
    """The fly path of ``airframe`` (a name :func:`sim.flight.get_airframe` knows)."""
    if airframe == "delta":  # also flies the seed-001 Chapter 5 scenario kinds
        from missions.schema import load_any_mission
        from server.cli.fly_delta import run_fly_delta

        return FlyPath(load_any_mission, run_fly_delta)
    from missions.schema import load_mission
    from server.cli.fly_annular import run_fly_annular

    return FlyPath(load_mission, run_fly_annular)


def run_fly(request: FlyRequest) -> dict[str, Any]:
    """Fly ``request`` on its airframe's path; returns the summary (also in summary.json)."""
    return fly_path(request.airframe).run(request)


def register(sub: Any) -> argparse.ArgumentParser:
    """Add ``fly`` to the ``twin`` sub-parsers; its parser."""
    f = sub.add_parser("fly", help="fly a mission file and write recording + report")
    add_mission_options(f, EVERY_AIRFRAME_HELP)
    f.add_argument("--seed", type=int, default=0, help="seed of the noise and wind RNGs")
    f.add_argument("--wind", default=None, help="wind scenario name or file (default: calm)")
    f.add_argument("--out", default=None, help="output directory (default out/<mission>-...)")
    f.add_argument("--json", action="store_true", help="last stdout line is the JSON summary")
    f.add_argument("--no-noise", action="store_true", help="switch the aeroelastic noise (17) off")
    f.add_argument(
        "--feedback",
        default="on",
        choices=("on", "off"),
        help="delta wing: 'off' flies the flatness feedforward alone (seed 001 Ch. 4-5)",
    )
    add_wind_observer_option(f)
    add_controller_option(f)
    f.add_argument(
        "--compare-allocation",
        action="store_true",
        help="also fly the other inner allocation and compare (Figure 14)",
    )
    f.add_argument(
        "--estimator",
        default="truth",
        choices=("truth", "ekf"),
        help="fly on the true state or on the EKF estimate from simulated sensors (Sec. 3.1)",
    )
    return f


def command(args: argparse.Namespace) -> int:
    """Check the input (one line and exit 2 if bad), fly, print the summary."""
    from missions.compile import check_envelope
    from missions.errors import MissionError
    from sim.flight import AirframeError, check_allocation, check_controller, get_airframe

    try:
        envelope = get_airframe(args.airframe).envelope
        check_allocation(args.allocation)
        check_controller(args.controller, args.airframe)
        mission = fly_path(args.airframe).load_mission(args.mission)
        # a turbine inspection is planned here, so an unsafe plan is refused before flight
        check_envelope(mission, envelope)
    except MissionError as e:
        bad_mission(e, args.mission)
    except (AirframeError, ValueError) as e:
        bad_input(str(e))
    wind = checked_seed_and_wind(args.seed, args.wind)
    request = FlyRequest(
        mission_path=Path(args.mission),
        mission=mission,
        airframe=args.airframe,
        allocation=args.allocation,
        seed=args.seed,
        aeroelastic_noise=not args.no_noise,
        out_dir=Path(args.out) if args.out else None,
        compare_allocation=args.compare_allocation,
        quiet=args.json,
        wind=wind,
        estimator=args.estimator,
        feedback=args.feedback == "on",
        wind_observer=args.wind_observer == "on",
        controller=args.controller,
    )
    try:
        summary = run_fly(request)
    except MissionError as e:  # e.g. no feasible delta-wing feedforward for the mission
        bad_mission(e, args.mission)
    return finish(summary, args.json)
