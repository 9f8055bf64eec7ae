"""The ``twin`` command line.

Sub-commands (each prints a human summary; with ``--json`` the last line of stdout is one
JSON object):

- ``twin fly MISSION --airframe A`` fly a mission, write the recording and the report;
- ``twin trim --airframe A [--speed V]`` steady flight of the plant and its power
  (Table 1 check);
- ``twin upsets --airframe A --n N`` random-upset robustness campaign;
- ``twin wind-check SCENARIO`` turbulence statistics against the analytic spectra;
- ``twin campaign MISSION --wind SCENARIO --seeds N`` Monte Carlo flights (local or Dask);
- ``twin serve [--host H] [--port P] [--data-dir D]`` the real-time twin server;
- ``twin airframe-from-log LOG [--out FILE]`` a starting multirotor airframe file from a log;
- ``twin diagnose RECORDING [--airframe A|FILE] [--heldout F ...] [--out D]`` model-mismatch
  diagnosis (``--proof``: the concealed-effect proof suite).

Bad input (mission file, airframe, option values) is reported as one line naming the
field, the value and the reason, with exit code 2 and no traceback.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any, NoReturn

EXIT_BAD_INPUT = 2


class _Parser(argparse.ArgumentParser):
    """argparse whose usage errors are one line and exit 2."""

    def error(self, message: str) -> NoReturn:
        print(f"twin {self.prog.split()[-1]}: error: {message}", file=sys.stderr)
        raise SystemExit(EXIT_BAD_INPUT)


def _bad_input(message: str) -> NoReturn:
    print(f"error: {message}", file=sys.stderr)
    raise SystemExit(EXIT_BAD_INPUT)


def _json_default(o: Any) -> Any:
    if hasattr(o, "tolist"):
        return o.tolist()
    if isinstance(o, Path):
        return str(o)
    raise TypeError(type(o).__name__)


def _print_json(obj: dict[str, Any]) -> None:
    def clean(v: Any) -> Any:
        if isinstance(v, float) and not math.isfinite(v):
            return None
        if isinstance(v, dict):
            return {k: clean(x) for k, x in v.items()}
        if isinstance(v, list | tuple):
            return [clean(x) for x in v]
        return v

    print(json.dumps(clean(obj), default=_json_default, sort_keys=False))


def _cmd_fly(args: argparse.Namespace) -> int:
    from missions.errors import MissionError
    from missions.schema import load_mission
    from server.fly_command import run_fly
    from sim.flight import AirframeError, check_allocation, check_controller, get_airframe

    try:
        get_airframe(args.airframe)
        check_allocation(args.allocation)
        check_controller(args.controller, args.airframe)
        if args.airframe == "delta":  # also flies the seed-001 Chapter 5 scenario kinds
            from missions.schema import load_any_mission

            mission = load_any_mission(args.mission)
        else:
            mission = load_mission(args.mission)
        from missions.compile import check_envelope
        from missions.schema import (
            CircleMission,
            LineMission,
            TurbineInspectionMission,
            WaypointsMission,
        )

        # a turbine inspection is planned here, so an unsafe plan is refused before flight
        kinds = LineMission | CircleMission | TurbineInspectionMission | WaypointsMission
        if isinstance(mission, kinds):
            check_envelope(mission, get_airframe(args.airframe).envelope)
    except MissionError as e:
        _bad_input(str(e.with_source(args.mission)) if e.source is None else str(e))
    except (AirframeError, ValueError) as e:
        _bad_input(str(e))
    if args.seed < 0:
        _bad_input(f"field 'seed': value {args.seed} must be >= 0")
    wind = None
    if args.wind is not None:
        from missions.scenarios import load_scenario

        try:
            wind = load_scenario(args.wind)
        except MissionError as e:
            _bad_input(str(e))
    try:
        summary = run_fly(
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
    except MissionError as e:  # e.g. no feasible delta-wing feedforward for the mission
        _bad_input(str(e.with_source(args.mission)) if e.source is None else str(e))
    if args.json:
        _print_json(summary)
    return 0


def add_controller_option(parser: argparse.ArgumentParser) -> None:
    """``--controller twin|paper|thesis`` (twin fly, twin campaign)."""
    parser.add_argument(
        "--controller",
        default="twin",
        choices=("twin", "paper", "thesis"),
        help="'twin': the default controller (docs/controller.md); the seeds' own: 'paper' "
        "(annular wing, Gill & D'Andrea), 'thesis' (delta wing, Pasquali)",
    )


def add_wind_observer_option(parser: argparse.ArgumentParser) -> None:
    """``--wind-observer on|off`` (twin fly, twin campaign)."""
    parser.add_argument(
        "--wind-observer",
        default="on",
        choices=("on", "off"),
        help="annular wing: estimate the wind for the allocation (sim.annular.wind_observer); "
        "'off' flies the paper's still-air allocation (Sec. 3.3)",
    )


def _cmd_margins(args: argparse.Namespace) -> int:
    from server.margins_command import run_margins
    from sim.flight import AirframeError

    try:
        out = run_margins(args.airframe, quiet=args.json)
    except (AirframeError, ValueError) as e:
        _bad_input(str(e))
    if args.json:
        _print_json(out)
    return 0


def _cmd_trim(args: argparse.Namespace) -> int:
    from server.trim_command import run_trim
    from sim.flight import AirframeError, get_airframe

    try:
        get_airframe(args.airframe)
    except AirframeError as e:
        _bad_input(str(e))
    if args.speed is not None and not (0.0 <= args.speed <= 40.0):
        _bad_input(f"field 'speed': value {args.speed} must be within [0, 40] m/s")
    try:
        out = run_trim(args.airframe, 0.0 if args.hover else args.speed, quiet=args.json)
    except ValueError as e:  # e.g. below the delta wing's stall speed
        _bad_input(str(e))
    if args.json:
        _print_json(out)
    return 0


def _cmd_upsets(args: argparse.Namespace) -> int:
    from server.upsets_command import run_upsets
    from sim.flight import AirframeError, get_airframe

    try:
        get_airframe(args.airframe)
    except AirframeError as e:
        _bad_input(str(e))
    if args.n < 1:
        _bad_input(f"field 'n': value {args.n} must be >= 1")
    try:
        out = run_upsets(args.airframe, args.n, args.seed, quiet=args.json)
    except ValueError as e:  # e.g. the delta wing has no upset campaign
        _bad_input(str(e))
    if args.json:
        _print_json(out)
    return 0


def _cmd_diagnose(args: argparse.Namespace) -> int:
    from server.diagnose_command import run_diagnose, run_proof_command
    from sim.recording import RecordingFormatError

    if args.proof:
        out = run_proof_command(quiet=args.json)
    else:
        if args.recording is None:
            _bad_input("field 'recording': missing (give a recording file or --proof)")
        from server.diagnose_command import parse_window, split_heldout

        try:
            held = [split_heldout(h)[0] for h in args.heldout]
            window = parse_window(args.window) if args.window else None
        except ValueError as e:
            _bad_input(str(e))
        for p, what in [(args.recording, "recording"), *((h, "heldout") for h in held)]:
            if not Path(p).exists():
                _bad_input(f"field {what!r}: value {str(p)!r} does not exist")
        try:
            out = run_diagnose(
                Path(args.recording), args.airframe, list(args.heldout),
                Path(args.out) if args.out else None, quiet=args.json, resim=not args.no_resim,
                window=window,
            )  # fmt: skip
        except (RecordingFormatError, ValueError) as e:
            _bad_input(str(e).splitlines()[0])
    if args.json:
        _print_json(
            {k: v for k, v in out.items() if k != "rows"}
            | ({"rows": out["rows"]} if "rows" in out else {})
        )
    return 0


def _cmd_airframe_from_log(args: argparse.Namespace) -> int:
    from server.airframe_from_log_command import run_airframe_from_log
    from sim.recording import RecordingFormatError

    if not Path(args.log).exists():
        _bad_input(f"field 'log': value {args.log!r} does not exist")
    try:
        out = run_airframe_from_log(Path(args.log), Path(args.out) if args.out else None,
                                    args.mass_kg, args.arm_m, quiet=args.json)  # fmt: skip
    except (RecordingFormatError, ValueError) as e:
        _bad_input(str(e).splitlines()[0])
    if args.json:
        _print_json(out)
    return 0


def _cmd_serve(args: argparse.Namespace) -> int:
    from pydantic import ValidationError

    from server.serve_command import run_serve
    from server.settings import SettingsError, load_settings
    from sim.flight import AirframeError, get_airframe

    try:
        settings = load_settings(
            host=args.host,
            port=args.port,
            data_dir=args.data_dir,
            default_mission_file=args.mission,
            default_airframe=args.airframe,
            mavlink_enabled=True if args.mavlink else None,
        )
        get_airframe(settings.default_airframe)
    except (SettingsError, AirframeError) as e:
        _bad_input(str(e))
    except ValidationError as e:
        err = e.errors()[0]
        _bad_input(f"field '{'.'.join(map(str, err['loc']))}': {err['msg']}")
    return run_serve(settings)


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="twin", description="Tail-sitter VTOL digital twin")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)

    f = sub.add_parser("fly", help="fly a mission file and write recording + report")
    f.add_argument("mission", help="mission file (.json or .yaml)")
    f.add_argument("--airframe", default="white", help="white | blue | delta")
    f.add_argument("--allocation", default="algorithm1", help="algorithm1 | hover (eq. 61)")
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
        "--estimator",
        default="truth",
        choices=("truth", "ekf"),
        help="fly on the true state or on the EKF estimate from simulated sensors (Sec. 3.1)",
    )
    f.add_argument(
        "--compare-allocation",
        action="store_true",
        help="also fly the other inner allocation and compare (Figure 14)",
    )
    f.set_defaults(func=_cmd_fly)

    t = sub.add_parser("trim", help="steady flight of the plant and its electrical power")
    t.add_argument("--airframe", default="white")
    g = t.add_mutually_exclusive_group()
    g.add_argument("--hover", action="store_true")
    g.add_argument("--speed", type=float, default=10.0, help="level-flight speed, m/s")
    t.add_argument("--json", action="store_true")
    t.set_defaults(func=_cmd_trim)

    mg = sub.add_parser("margins", help="gain and phase margins of each control loop")
    mg.add_argument("--airframe", default="white", help="white | blue")
    mg.add_argument("--json", action="store_true", help="print JSON")
    mg.set_defaults(func=_cmd_margins)

    u = sub.add_parser("upsets", help="random-upset recovery campaign at 30 m")
    u.add_argument("--airframe", default="white")
    u.add_argument("--n", type=int, default=1000)
    u.add_argument("--seed", type=int, default=0)
    u.add_argument("--json", action="store_true")
    u.set_defaults(func=_cmd_upsets)

    s = sub.add_parser("serve", help="serve the real-time twin (REST API, telemetry)")
    s.add_argument("--host", default=None, help="bind address (TWIN_HOST; default 127.0.0.1)")
    s.add_argument("--port", type=int, default=None, help="TCP port (TWIN_PORT; default 8000)")
    s.add_argument("--data-dir", default=None, help="data directory (TWIN_DATA_DIR; ./data)")
    s.add_argument("--mission", default=None, help="default mission file stored at start-up")
    s.add_argument("--airframe", default=None, help="default airframe (white | blue)")
    s.add_argument(
        "--mavlink",
        action="store_true",
        help="run the MAVLink 2 UDP endpoint (TWIN_MAVLINK_ENABLED; docs/mavlink.md)",
    )
    s.set_defaults(func=_cmd_serve)

    from server.campaign.command import add_campaign_parser
    from server.wind_check_command import add_wind_check_parser

    add_wind_check_parser(sub)
    add_campaign_parser(sub)

    dg = sub.add_parser("diagnose", help="locate, explain and model a recording's mismatch")
    dg.add_argument("recording", nargs="?", default=None, help=".csv | .ulg | .bin | .tlog")
    dg.add_argument("--airframe", default=None, help="white | blue | airframe file (default: "
                    "the recording's airframe)")  # fmt: skip
    dg.add_argument("--heldout", nargs="*", default=[], help="held-out recordings, each FILE "
                    "or FILE@T0:T1 (a window; the main file again works)")  # fmt: skip
    dg.add_argument("--window", default=None, help="fit only T0:T1 (s of the recording's t_s)")
    dg.add_argument("--out", default=None, help="output directory (default out/diagnose-<name>)")
    dg.add_argument("--json", action="store_true", help="last stdout line is the JSON result")
    dg.add_argument("--proof", action="store_true", help="run the concealed-effect proof suite")
    dg.add_argument("--no-resim", action="store_true", help="do not re-fly twin recordings")
    dg.set_defaults(func=_cmd_diagnose)

    af = sub.add_parser("airframe-from-log", help="write a kind: multirotor airframe file from "
                        "a PX4 .ulg or ArduPilot .bin log")  # fmt: skip
    af.add_argument("log", help=".ulg | .bin")
    af.add_argument("--out", default=None, help="airframe file (default <log stem>.airframe.yaml)")
    af.add_argument("--mass-kg", type=float, default=None, help="vehicle mass (default 1.5 kg, "
                    "an estimate; the thrust map scales with it)")  # fmt: skip
    af.add_argument("--arm-m", type=float, default=None, help="arm length for frame-table "
                    "geometry (default 0.225 m, an estimate)")  # fmt: skip
    af.add_argument("--json", action="store_true", help="last stdout line is the JSON result")
    af.set_defaults(func=_cmd_airframe_from_log)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    return int(args.func(args))


if __name__ == "__main__":
    raise SystemExit(main())
