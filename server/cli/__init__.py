"""The ``twin`` command line (``twin = "server.cli:main"``, also ``python -m server.cli``).

Sub-commands, one module each in this package (each prints a human summary; with ``--json``
the last line of stdout is one JSON object):

- ``twin fly MISSION --airframe A`` fly a mission, write the recording and the report
  (:mod:`server.cli.fly`, every airframe);
- ``twin trim --airframe A [--speed V]`` steady flight of the plant and its power
  (Table 1 check; :mod:`server.cli.trim`);
- ``twin margins --airframe A`` gain and phase margins of each control loop
  (:mod:`server.cli.margins`);
- ``twin upsets --airframe A --n N`` random-upset robustness campaign
  (:mod:`server.cli.upsets`);
- ``twin serve [--host H] [--port P] [--data-dir D]`` the real-time twin server
  (:mod:`server.cli.serve`);
- ``twin wind-check SCENARIO`` turbulence statistics against the analytic spectra
  (:mod:`server.cli.wind_check`);
- ``twin campaign MISSION --wind SCENARIO --seeds N`` Monte Carlo flights (local or Dask;
  :mod:`server.cli.campaign`; through a running ``twin pool`` when one answers);
- ``twin pool [--workers N] [--socket PATH] [--idle-exit-s S]`` warm campaign workers that
  outlive the command (a foreground daemon; :mod:`server.cli.pool`);
- ``twin envelope --airframe A [--json] [--out DIR]`` steady-wind and gust envelope
  (:mod:`server.cli.envelope`);
- ``twin diagnose RECORDING [--airframe A|FILE] [--heldout F ...] [--out D]`` model-mismatch
  diagnosis (``--proof``: the concealed-effect proof suite; :mod:`server.cli.diagnose`);
- ``twin farm MISSION [--airframe A]`` a farm inspected by a fleet: plan, fly every sortie,
  fleet report (:mod:`server.cli.farm`);
- ``twin airframe-from-log LOG [--out FILE]`` a starting multirotor airframe file from a log
  (:mod:`server.cli.airframe_from_log`).

Bad input (mission file, airframe, option values) is reported as one line naming the
field, the value and the reason, with exit code 2 and no traceback
(:mod:`server.cli.output`). Every command module has ``register(sub)``, which adds its
sub-parser and returns it, and ``command(args) -> int``; their top-level imports stay light
(the work is imported when a command runs), so ``twin --help`` and ``twin campaign``'s early
forkserver start do not wait for numba or the server.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from server.cli import (
    airframe_from_log,
    campaign,
    diagnose,
    envelope,
    farm,
    fly,
    margins,
    pool,
    serve,
    trim,
    upsets,
    wind_check,
)
from server.cli.output import TwinParser

COMMANDS = (
    fly, trim, margins, upsets, serve, wind_check, campaign, pool, envelope, diagnose,
    airframe_from_log, farm,
)  # fmt: skip
"""The command modules, in the order ``twin --help`` lists them."""


def build_parser() -> argparse.ArgumentParser:
    """The ``twin`` parser with every sub-command."""
    p = TwinParser(prog="twin", description="Tail-sitter VTOL digital twin")
    sub = p.add_subparsers(dest="command", required=True, parser_class=TwinParser)
    for module in COMMANDS:
        module.register(sub).set_defaults(func=module.command)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``twin`` with ``argv`` (default: the process's arguments); the exit code.

    The command gets the arguments themselves too (``args.argv``: ``twin campaign`` hands
    them to a running ``twin pool``)."""
    line = list(sys.argv[1:] if argv is None else argv)
    args = build_parser().parse_args(line)
    args.argv = line
    return int(args.func(args))
