"""The venv is the locked one: every distribution in ``requirements.lock`` is installed at
exactly the lock's version, and every dependency that ``pyproject.toml`` names (runtime and
every extra but ``bench``, see :data:`UNLOCKED_EXTRAS`) is in the lock at a version its
specifier allows.

``requirements.lock`` is written by ``scripts/lock.sh`` and installed by ``scripts/setup.sh``
(``pip install -c requirements.lock``); README "Locked dependencies".
"""

from __future__ import annotations

import tomllib
from importlib import metadata
from pathlib import Path

import pytest
from packaging.requirements import Requirement
from packaging.utils import canonicalize_name
from packaging.version import Version

ROOT = Path(__file__).resolve().parents[1]


def _lock() -> dict[str, str]:
    """Canonical name -> exact version of every ``name==version`` line of the lock."""
    pins: dict[str, str] = {}
    for n, raw in enumerate((ROOT / "requirements.lock").read_text().splitlines(), 1):
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        name, sep, version = line.partition("==")
        assert sep and version and " " not in version, f"line {n} is not 'name==version': {raw}"
        key = canonicalize_name(name)
        assert key not in pins, f"line {n}: {name} pinned twice"
        pins[key] = version
    return pins


UNLOCKED_EXTRAS = ("bench",)
"""Extras outside the lock: ``bench`` (RotorPy and torch, the benchmarks' peer, issue 22) is
not part of the test environment, and every locked distribution must be installed."""


def _declared() -> list[Requirement]:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    reqs = list(project["dependencies"])
    for name, extra in project.get("optional-dependencies", {}).items():
        if name not in UNLOCKED_EXTRAS:
            reqs += extra
    return [Requirement(r) for r in reqs]


def test_lock_is_well_formed_and_not_trivial() -> None:
    pins = _lock()
    # the direct dependencies alone are ~30; their closure is several times that
    assert len(pins) > len(_declared())
    assert canonicalize_name("tailsitter-twin") not in pins  # the project itself is not locked


@pytest.mark.parametrize("name", sorted(_lock()))
def test_installed_at_the_locked_version(name: str) -> None:
    want = _lock()[name]
    try:
        have = metadata.version(name)
    except metadata.PackageNotFoundError:
        pytest.fail(f"{name}=={want} is locked but not installed: rerun scripts/setup.sh test")
    assert Version(have) == Version(want), (
        f"{name} is installed at {have}, requirements.lock says {want}: rerun scripts/setup.sh test"
    )


@pytest.mark.parametrize("req", _declared(), ids=str)
def test_every_declared_dependency_is_locked_within_its_specifier(req: Requirement) -> None:
    pins = _lock()
    key = canonicalize_name(req.name)
    assert key in pins, f"{req} (pyproject.toml) is missing from requirements.lock: scripts/lock.sh"
    assert req.specifier.contains(pins[key], prereleases=True), (
        f"requirements.lock pins {req.name}=={pins[key]}, outside pyproject.toml's {req}"
    )
