"""The numerical code in ``sim/`` is a function of state, inputs, parameters and ``dt``:
it imports no clock, socket or thread module and draws from no global random state (the
developers' guide; PX4 keeps its AttitudeControl library free of messaging and clock for
the same reason). A caller that wants a flight timed passes its own clock
(``FlightOptions.timer``)."""

from __future__ import annotations

import ast
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
FORBIDDEN_MODULES = {"time", "datetime", "socket", "threading", "asyncio", "random"}
GLOBAL_RNG = {"seed", "rand", "randn", "random", "normal", "uniform", "choice",
              "standard_normal", "randint", "shuffle", "permutation"}  # fmt: skip


def offences(source: str) -> list[tuple[int, str]]:
    """(line, what) of each forbidden import and each call of numpy's global RNG."""
    out = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            out += [(node.lineno, a.name) for a in node.names
                    if a.name.split(".")[0] in FORBIDDEN_MODULES]  # fmt: skip
        elif isinstance(node, ast.ImportFrom) and node.module:
            if node.module.split(".")[0] in FORBIDDEN_MODULES:
                out.append((node.lineno, node.module))
        elif (
            isinstance(node, ast.Call)
            and isinstance(node.func, ast.Attribute)
            and node.func.attr in GLOBAL_RNG
            and isinstance(node.func.value, ast.Attribute)
            and node.func.value.attr == "random"
        ):
            out.append((node.lineno, f"np.random.{node.func.attr}"))
    return out


def test_the_detector_finds_each_kind() -> None:
    src = (
        "import time\n"
        "from datetime import datetime\n"
        "import threading as th\n"
        "x = np.random.normal(0, 1)\n"
        "rng = np.random.default_rng(0)\n"  # a seeded generator is how sim/ draws
        "y = rng.normal(0, 1)\n"
        "import numpy\n"
    )
    assert [line for line, _ in offences(src)] == [1, 2, 3, 4]


def test_sim_reads_no_clock_opens_no_socket_and_draws_from_no_global_rng() -> None:
    bad = []
    for path in sorted((REPO / "sim").rglob("*.py")):
        for line, what in offences(path.read_text(encoding="utf-8")):
            bad.append(f"{path.relative_to(REPO).as_posix()}:{line} {what}")
    assert bad == [], "sim/ must stay pure: " + ", ".join(bad)
