"""The ``--airframe`` help of the commands that fly every airframe names every registered one.

GIVEN the registry (sim.airframes.registry) and the ``twin`` parsers
WHEN a user reads ``twin fly|campaign|envelope|serve --help``
THEN the airframe choices listed are exactly the registered names (a new airframe package
that forgets the help text, or a stale "white | blue", fails here).
"""

from __future__ import annotations

import argparse

import pytest

from server.cli import build_parser
from server.cli.options import EVERY_AIRFRAME_HELP
from sim.airframes.registry import airframe_names


def test_constant_lists_the_registry() -> None:
    assert sorted(EVERY_AIRFRAME_HELP.split(" | ")) == airframe_names()


def _sub(name: str) -> argparse.ArgumentParser:
    parser = build_parser()
    for action in parser._actions:  # argparse has no public accessor
        if isinstance(action, argparse._SubParsersAction):
            return action.choices[name]
    raise AssertionError("no sub-commands")


@pytest.mark.parametrize("command", ["fly", "campaign", "envelope", "serve"])
def test_help_names_every_airframe(command: str) -> None:
    helps = [a.help or "" for a in _sub(command)._actions if "--airframe" in a.option_strings]
    assert len(helps) == 1
    for name in airframe_names():
        assert name in helps[0], (command, helps[0])
