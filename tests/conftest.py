"""Suite-wide hooks: under ``CI=true`` every optional test tool must be present, and the
end of every run lists its skips, split into missing tools and absent data.

The tools are checked per test by :func:`tests.tools.require_tool` (a missing one fails
that test with one line under ``CI=true``); this file adds the session-start line naming
every missing tool at once, and the summary that ``.ci/run`` prints last.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from typing import Any

import pytest

from tests.tools import ABSENT_DATA, MISSING_TOOL, TOOLS, find_tool, in_ci

_TEMP_DIRS_CREATED: list[str] = []


def pytest_configure(config: pytest.Config) -> None:
    # slow pure results (sim/memo.py: the delta's leg design) are shared by the tests of one
    # run and the processes they start, and computed afresh by every run
    if not os.environ.get("TWIN_MEMO_DIR"):
        path = tempfile.mkdtemp(prefix="twin-memo-")
        _TEMP_DIRS_CREATED.append(path)
        os.environ["TWIN_MEMO_DIR"] = path
    # a `twin pool` the developer keeps running must not fly the suite's campaigns: every
    # `twin campaign` of the tests looks for a pool where none is (tests/server/test_pool.py
    # starts its own, on sockets of its own)
    pool_dir = tempfile.mkdtemp(prefix="twin-no-pool-")
    _TEMP_DIRS_CREATED.append(pool_dir)
    os.environ["TWIN_POOL_SOCKET"] = os.path.join(pool_dir, "pool.sock")


def pytest_unconfigure(config: pytest.Config) -> None:
    for path in _TEMP_DIRS_CREATED:
        shutil.rmtree(path, ignore_errors=True)


def pytest_sessionstart(session: pytest.Session) -> None:
    if not in_ci():
        return
    missing = [n for n in TOOLS if find_tool(n) is None]
    if missing:
        # one line, naming them; the tests that need them then fail one by one
        print(f"\nCI=true: missing test tools: {', '.join(missing)}")


def _reason(report: Any) -> str:
    lr = report.longrepr
    if isinstance(lr, tuple) and len(lr) == 3:
        return str(lr[2]).removeprefix("Skipped: ")
    return str(lr)


def pytest_terminal_summary(terminalreporter: Any, exitstatus: int, config: pytest.Config) -> None:
    skipped = terminalreporter.stats.get("skipped", [])
    tools = [r for r in skipped if _reason(r).startswith(MISSING_TOOL)]
    data = [r for r in skipped if _reason(r).startswith(ABSENT_DATA)]
    other = [r for r in skipped if r not in tools and r not in data]
    tr = terminalreporter
    tr.section("skips")
    tr.write_line(
        f"{len(tools)} skipped for missing tools, {len(data)} skipped for absent data, "
        f"{len(other)} skipped for other reasons (CI={'true' if in_ci() else 'false'})"
    )
    for r in [*tools, *data, *other]:
        tr.write_line(f"  {r.nodeid}: {_reason(r)}")
