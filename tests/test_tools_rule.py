"""The missing-tool rule (tests/tools.py) and the skip summary (tests/conftest.py), seen
from outside: an inner pytest run with a tool that does not exist."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from tests import tools

REPO = Path(__file__).resolve().parents[1]
INNER = """
from tests import tools
tools.TOOLS["no-such-tool"] = ("module", "no_such_module_for_issue_18", "nowhere")


def test_needs_the_tool():
    tools.require_tool("no-such-tool")


def test_needs_absent_data():
    tools.skip_absent_data("a log that is not here")
"""


def _inner(tmp_path: Path, ci: str) -> subprocess.CompletedProcess[str]:
    f = tmp_path / "test_inner.py"
    f.write_text(INNER)
    env = {"PATH": "/usr/bin:/bin", "CI": ci, "PYTHONPATH": str(REPO)}
    return subprocess.run(
        [sys.executable, "-m", "pytest", str(f), "-q", "-p", "tests.conftest",
         "--rootdir", str(tmp_path), "-o", "addopts="],
        capture_output=True, text=True, timeout=120, cwd=tmp_path, env=env,
    )  # fmt: skip


def test_under_ci_a_missing_tool_fails_with_one_line_naming_it(tmp_path: Path) -> None:
    r = _inner(tmp_path, "true")
    assert r.returncode == 1, r.stdout
    lines = [ln for ln in r.stdout.splitlines() if "CI=true: test tool 'no-such-tool'" in ln]
    assert lines, r.stdout  # the failure names the tool
    assert "1 failed" in r.stdout and "1 skipped" in r.stdout
    assert "0 skipped for missing tools, 1 skipped for absent data" in r.stdout


def test_outside_ci_a_missing_tool_is_a_counted_skip(tmp_path: Path) -> None:
    r = _inner(tmp_path, "")
    assert r.returncode == 0, r.stdout
    assert "1 skipped for missing tools, 1 skipped for absent data" in r.stdout
    assert "missing tool: no-such-tool" in r.stdout and "absent data: a log" in r.stdout


def test_present_tools_are_returned(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("CI", "true")
    assert tools.require_tool("pandas").__name__ == "pandas"  # the test extra has it
    assert tools.in_ci()
    monkeypatch.setenv("CI", "false")
    assert not tools.in_ci()
