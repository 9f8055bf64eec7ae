"""The benchmarks start both ways their docstrings give (issue 21): ``python
benchmarks/X.py`` (from any directory) and ``python -m benchmarks.X`` (from the repo root).
``--help`` stops each before it flies anything; a ModuleNotFoundError would exit 1."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize(
    "name",
    [
        "closed_loop",
        "closed_loop_profile",
        "campaign",
        "realtime_server",
        "fleet_step",
        "farm_live",
        "delta_turbine_kaimal",
    ],
)
def test_benchmark_starts_as_a_script_and_as_a_module(name: str, tmp_path: Path) -> None:
    script = subprocess.run(
        [sys.executable, str(ROOT / "benchmarks" / f"{name}.py"), "--help"],
        cwd=tmp_path, capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert script.returncode == 0, script.stderr
    assert script.stdout.startswith("usage:")
    module = subprocess.run(
        [sys.executable, "-m", f"benchmarks.{name}", "--help"],
        cwd=ROOT, capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert module.returncode == 0, module.stderr
    assert module.stdout == script.stdout  # the same program either way
