"""Test tools the suite needs, and the one rule for a missing one.

:func:`require_tool` is used instead of ``pytest.importorskip``: under ``CI=true`` a missing
tool fails the test with one line naming it and how to install it (a broken install must
not pass as a skip); elsewhere (a developer's partial install) the test is skipped with a
reason starting :data:`MISSING_TOOL`, and the end-of-run summary (tests/conftest.py) counts
those skips apart from the skips for absent data (:func:`skip_absent_data`).
"""

from __future__ import annotations

import importlib
import os
import shutil
import sys
from pathlib import Path
from typing import Any, Final

import pytest

MISSING_TOOL: Final = "missing tool"
"""Prefix of the skip reason of a missing tool (counted by the summary)."""
ABSENT_DATA: Final = "absent data"
"""Prefix of the skip reason of data that is legitimately absent (counted by the summary)."""

TOOLS: Final[dict[str, tuple[str, str, str]]] = {
    # name: (kind, what to look for, how to install)
    "mavsdk": ("module", "mavsdk", "the test extra: scripts/setup.sh test"),
    "MAVProxy": ("venv-script", "mavproxy.py", "the test extra: scripts/setup.sh test"),
    "pandas": ("module", "pandas", "the test extra: scripts/setup.sh test"),
    "distributed": ("module", "distributed", "the test extra: scripts/setup.sh test"),
    "schemathesis": ("venv-script", "st", "the test extra: scripts/setup.sh test"),
    "playwright": ("module", "playwright.sync_api", "the test extra: scripts/setup.sh test"),
    "chromium": ("executable", "chromium", "apt-get install -y chromium (.ci/run does)"),
}
"""Every optional test tool, by the name the failure line uses."""


def in_ci() -> bool:
    """Whether the run is a CI run (``CI=true``, as GitHub Actions and .ci/run set it)."""
    return os.environ.get("CI", "").strip().lower() in ("true", "1", "yes")


def find_tool(name: str) -> Any | None:
    """The imported module (or the path of the program) of tool ``name``; ``None`` if absent."""
    kind, what, _ = TOOLS[name]
    if kind == "module":
        try:
            return importlib.import_module(what)
        except ImportError:
            return None
    if kind == "venv-script":
        exe = Path(sys.executable).with_name(what)
        return exe if exe.exists() else None
    found = shutil.which(what)
    return Path(found) if found else None


def require_tool(name: str) -> Any:
    """Tool ``name`` (module or program path), or fail (``CI=true``) / skip (elsewhere).

    Raises
    ------
    pytest.fail.Exception
        Under ``CI=true`` when the tool is missing: one line naming it.
    pytest.skip.Exception
        Elsewhere when it is missing (reason ``"missing tool: <name> ..."``).
    """
    tool = find_tool(name)
    if tool is not None:
        return tool
    how = TOOLS[name][2]
    if in_ci():
        pytest.fail(f"CI=true: test tool '{name}' is missing (install: {how})", pytrace=False)
    pytest.skip(f"{MISSING_TOOL}: {name} (install: {how})")


def skip_absent_data(what: str) -> None:
    """Skip because data that a checkout may legitimately lack is absent (counted)."""
    pytest.skip(f"{ABSENT_DATA}: {what}")
