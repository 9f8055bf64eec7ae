"""The ``twin`` package (``server/cli/``): the shared output contract, the one fly path per
airframe and the command table, checked in-process (no flight is flown)."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

from missions.errors import MissionError
from server.cli import COMMANDS, build_parser, main
from server.cli.fly import fly_path
from server.cli.output import EXIT_BAD_INPUT, bad_input, finish, print_json, tracked

ROOT = Path(__file__).resolve().parents[2]


def test_json_line_has_null_for_non_finite_and_lists_for_arrays(capsys) -> None:
    import numpy as np

    # GIVEN a result with NaN, infinity, a tuple, an array and a path
    print_json({"a": math.nan, "b": [1.0, -math.inf], "c": (2, 3), "d": np.arange(3),
                "e": Path("x/y.csv"), "f": {"g": math.inf}})  # fmt: skip
    # THEN stdout is one line of strict JSON (no NaN literal) with those values
    out = capsys.readouterr().out
    assert out.count("\n") == 1
    assert json.loads(out) == {"a": None, "b": [1.0, None], "c": [2, 3], "d": [0, 1, 2],
                               "e": "x/y.csv", "f": {"g": None}}  # fmt: skip
    assert "NaN" not in out and "Infinity" not in out


def test_finish_prints_json_only_when_asked(capsys) -> None:
    assert finish({"x": 1}, as_json=False) == 0
    assert capsys.readouterr().out == ""
    assert finish({"x": 1}, as_json=True) == 0
    assert json.loads(capsys.readouterr().out) == {"x": 1}


def test_bad_input_is_one_line_and_exit_2(capsys) -> None:
    with pytest.raises(SystemExit) as e:
        bad_input("field 'seed': value -1 must be >= 0")
    assert e.value.code == EXIT_BAD_INPUT == 2
    err = capsys.readouterr().err
    assert err == "error: field 'seed': value -1 must be >= 0\n"


def test_usage_error_is_one_line_and_exit_2(capsys) -> None:
    with pytest.raises(SystemExit) as e:
        main(["trim", "--speed", "fast"])
    assert e.value.code == 2
    lines = capsys.readouterr().err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("twin trim: error:") and "speed" in lines[0]


def test_tracked_yields_every_item_in_order() -> None:
    assert list(tracked("t", 4)(iter("abcd"))) == ["a", "b", "c", "d"]


def test_every_command_registered_once_in_help_order() -> None:
    sub = next(a for a in build_parser()._actions if a.dest == "command")
    names = list(sub.choices)  # type: ignore[union-attr]
    assert names == ["fly", "trim", "margins", "upsets", "serve", "wind-check", "campaign",
                     "pool", "envelope", "diagnose", "airframe-from-log", "farm"]  # fmt: skip
    assert len(COMMANDS) == len(names)
    for name in names:  # each sub-parser runs its own module's command
        takes_file = name in ("fly", "campaign", "wind-check", "airframe-from-log", "farm")
        args = build_parser().parse_args([name, *(["x"] if takes_file else [])])
        assert args.func.__module__ == f"server.cli.{name.replace('-', '_')}"


def test_delta_path_reads_thesis_scenarios_annular_path_refuses_them() -> None:
    # GIVEN a seed-001 Chapter 5 scenario file (kind hover_climb)
    scenario = ROOT / "missions/thesis/climb_4_to_8m.json"
    assert json.loads(scenario.read_text())["kind"] == "hover_climb"
    # THEN the delta wing's path reads it, and the annular wing's refuses it by its kind
    assert fly_path("delta").load_mission(scenario).kind == "hover_climb"
    with pytest.raises(MissionError, match="kind"):
        fly_path("white").load_mission(scenario)
    # and both read the line
    for af in ("white", "blue", "delta"):
        assert fly_path(af).load_mission(ROOT / "missions/line.json").kind == "line"


def test_module_form_runs_main() -> None:
    r = subprocess.run([sys.executable, "-m", "server.cli", "fly", "--help"], cwd=ROOT,
                       capture_output=True, text=True, timeout=60)  # fmt: skip
    assert r.returncode == 0, r.stderr
    for option in ("--airframe", "--feedback", "--wind-observer", "--compare-allocation"):
        assert option in r.stdout


def test_the_command_table_imports_no_numerics() -> None:
    # GIVEN a fresh interpreter; WHEN the twin package and its parser load (what `twin
    # --help` and every command pay before they run) THEN numba, scipy and the simulator
    # are not imported: they cost ~0.6 s of start-up (issue 22) and load when a command runs
    code = (
        "import sys, server.cli; server.cli.build_parser(); "
        "print(sorted(m for m in ('numba', 'scipy', 'sim') if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, cwd=ROOT)  # fmt: skip
    assert out.stdout.strip() == "[]"
