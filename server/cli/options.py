"""Options and checks that several ``twin`` commands share."""

from __future__ import annotations

import argparse
from typing import Any

from server.cli.output import bad_input

EVERY_AIRFRAME_HELP = "white | blue | delta"
"""Help text of an ``--airframe`` that takes every registered airframe (a literal: the
registry's import costs the command line ~0.4 s; tests/server/test_cli_airframe_help.py
checks it against :func:`sim.airframes.registry.airframe_names`)."""


def add_mission_options(parser: argparse.ArgumentParser, airframes: str) -> None:
    """The mission file, ``--airframe`` (help ``airframes``) and ``--allocation`` (twin fly,
    twin campaign)."""
    parser.add_argument("mission", help="mission file (.json or .yaml)")
    parser.add_argument("--airframe", default="white", help=airframes)
    parser.add_argument("--allocation", default="algorithm1", help="algorithm1 | hover (eq. 61)")


def add_wind_observer_option(parser: argparse.ArgumentParser) -> None:
    """``--wind-observer on|off`` (twin fly, twin campaign)."""
    parser.add_argument(
        "--wind-observer",
        default="on",
        choices=("on", "off"),
        help="annular wing: estimate the wind for the allocation (sim.annular.wind_observer); "
        "'off' flies the paper's still-air allocation (Sec. 3.3)",
    )


def add_controller_option(parser: argparse.ArgumentParser) -> None:
    """``--controller twin|paper|thesis`` (twin fly, twin campaign)."""
    parser.add_argument(
        "--controller",
        default="twin",
        choices=("twin", "paper", "thesis"),
        help="'twin': the default controller (docs/controller.md); the seeds' own: 'paper' "
        "(annular wing, Gill & D'Andrea), 'thesis' (delta wing, Pasquali)",
    )


def checked_airframe(name: str) -> Any:
    """The parameters of airframe ``name``; an unknown name is bad input (exit 2)."""
    from sim.flight import AirframeError, get_airframe

    try:
        return get_airframe(name)
    except AirframeError as e:
        bad_input(str(e))


def checked_seed_and_wind(seed: int, wind: str | None) -> Any:
    """The wind scenario named ``wind`` (None: none) after checking ``seed`` >= 0; a
    negative seed or an unknown or invalid scenario is bad input (exit 2)."""
    from missions.errors import MissionError
    from missions.scenarios import load_scenario

    if seed < 0:
        bad_input(f"field 'seed': value {seed} must be >= 0")
    if wind is None:
        return None
    try:
        return load_scenario(wind)
    except MissionError as e:
        bad_input(str(e))
