"""No module uses another module's underscore (private) name.

The rule (working rules, DESIGN.md section 2): ``from x import _name`` and ``x._name`` on an
imported module ``x`` are refused in the product packages (sim/, server/, web/, missions/);
a shared helper gets a public name in one module instead. Dunder names (``__version__``) are
public. The checker is tested on small sources whose verdicts are written out by hand, then run
on every ``.py`` file of the product packages and on the one test file the rule was broken in.
"""

from __future__ import annotations

import ast
from collections.abc import Callable
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("sim", "server", "web", "missions")
# tests/ may reach into internals; this one file was fixed anyway (issue 21)
EXTRA_FILES = ("tests/sim/delta/test_hover_wind_feedforward.py",)


def _private(name: str) -> bool:
    return name.startswith("_") and not (name.startswith("__") and name.endswith("__"))


def _dotted(node: ast.expr) -> str | None:
    """``a.b.c`` for a chain of Name/Attribute nodes, else None."""
    parts: list[str] = []
    while isinstance(node, ast.Attribute):
        parts.append(node.attr)
        node = node.value
    if not isinstance(node, ast.Name):
        return None
    parts.append(node.id)
    return ".".join(reversed(parts))


def private_uses(source: str, is_module: Callable[[str], bool]) -> list[str]:
    """Every use of another module's underscore name in ``source``, as ``"line: text"``.

    ``is_module(dotted)`` says whether ``from A import b`` binds a module (``A.b``); names
    bound by ``import A`` / ``import A as b`` are modules by construction.
    """
    tree = ast.parse(source)
    modules: set[str] = set()  # local names bound to modules
    found: list[str] = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                modules.add(a.asname or a.name.split(".")[0])
        elif isinstance(node, ast.ImportFrom) and node.module != "__future__":
            for a in node.names:
                if _private(a.name):
                    found.append(f"{node.lineno}: from {node.module or '.'} import {a.name}")
                elif node.module and is_module(f"{node.module}.{a.name}"):
                    modules.add(a.asname or a.name)
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute) and _private(node.attr):
            base = _dotted(node.value)
            if base is not None and base.split(".")[0] in modules:
                found.append(f"{node.lineno}: {base}.{node.attr}")
    return sorted(found, key=lambda s: int(s.split(":")[0]))


def _repo_module(dotted: str) -> bool:
    p = ROOT.joinpath(*dotted.split("."))
    return p.with_suffix(".py").is_file() or (p / "__init__.py").is_file()


@pytest.mark.parametrize(
    ("source", "expected"),
    [
        ("from sim.x import _helper\n", ["1: from sim.x import _helper"]),
        ("from sim.x import helper as _h\n", []),  # a private alias of a public name
        ("from sim.x import __version__\n", []),
        ("import sim.x\nsim.x._helper()\n", ["2: sim.x._helper"]),
        ("import numpy as np\ny = np._NoValue\n", ["2: np._NoValue"]),
        ("class A:\n    _n = 1\nA._n\n", []),  # a class's own attribute
        ("def f(self):\n    return self._x\n", []),
        ("from sim import flight\nflight._fly()\n", ["2: flight._fly"]),
        ("from sim.flight import Flight\nFlight._x\n", []),  # not a module: a class
    ],
)
def test_checker_verdicts(source: str, expected: list[str]) -> None:
    assert private_uses(source, lambda d: d == "sim.flight") == expected


def _files() -> list[Path]:
    out = [p for pkg in PACKAGES for p in sorted((ROOT / pkg).rglob("*.py"))]
    return out + [ROOT / f for f in EXTRA_FILES]


def test_no_private_name_used_across_modules() -> None:
    bad = [
        f"{p.relative_to(ROOT)}:{use}"
        for p in _files()
        for use in private_uses(p.read_text(), _repo_module)
    ]
    assert bad == []
