"""Which code a process would fly: a cheap fingerprint of the twin's sources and of the
Python environment, compared by ``twin campaign`` with a running ``twin pool``'s.

The twin is installed editable, so a pool started before a source edit would keep flying
the old code. The pool computes its :func:`source_identity` when it starts (before it
imports the twin); a client computes its own at its start and refuses a pool whose identity
differs (:func:`identity_mismatch`). The identity holds the directory the packages come
from, the interpreter's prefix and version, the modification time of its site-packages
directories (an install or upgrade changes their entries) and SHA-256 over the relative
path and bytes of every ``.py`` file of the ``sim``, ``missions`` and ``server`` packages
(about 270 files, 2.5 MB: ~5 ms). Data files (missions, wind scenarios) are not in it:
the pool reads them afresh for every campaign, from the client's directory.

Stdlib only: the ``twin campaign`` client imports this before anything heavy.
"""

from __future__ import annotations

import hashlib
import importlib.util
import os
import site
import sys
from collections.abc import Iterable

PACKAGES = ("sim", "missions", "server")
"""The packages whose sources a campaign flies (the CLI, the runner, the workers, the twin)."""


def package_dirs(packages: Iterable[str] = PACKAGES) -> list[str]:
    """The directory of each of ``packages``, found without importing them."""
    out = []
    for name in packages:
        spec = importlib.util.find_spec(name)
        locations = spec.submodule_search_locations if spec is not None else None
        if not locations:
            raise ModuleNotFoundError(f"package {name!r} not found")
        out.append(os.path.realpath(next(iter(locations))))
    return out


def sources_hash(dirs: Iterable[str]) -> str:
    """16 hex digits of SHA-256 over the path (relative to each directory's parent) and
    the bytes of every ``.py`` file below ``dirs``, in sorted order (``__pycache__``
    skipped)."""
    h = hashlib.sha256()
    for top in dirs:
        base = os.path.dirname(top)
        for dirpath, dirnames, filenames in os.walk(top):
            dirnames[:] = sorted(d for d in dirnames if d != "__pycache__")
            for name in sorted(filenames):
                if not name.endswith(".py"):
                    continue
                path = os.path.join(dirpath, name)
                h.update(os.path.relpath(path, base).encode() + b"\0")
                with open(path, "rb") as f:
                    h.update(f.read())
                h.update(b"\0")
    return h.hexdigest()[:16]


def _site_mtimes() -> str:
    stamps = []
    for d in sorted(set(site.getsitepackages())):
        try:
            stamps.append(f"{d}@{os.stat(d).st_mtime_ns}")
        except OSError:
            continue
    return ";".join(stamps)


def source_identity() -> dict[str, str]:
    """This process's identity: ``root`` (the directory of the ``server`` package's
    parent), ``python`` (prefix and version), ``site`` (site-packages modification times)
    and ``sources`` (:func:`sources_hash` of :data:`PACKAGES`)."""
    dirs = package_dirs()
    return {
        "root": os.path.dirname(dirs[PACKAGES.index("server")]),
        "python": f"{sys.prefix} {sys.version.split()[0]}",
        "site": _site_mtimes(),
        "sources": sources_hash(dirs),
    }


MISMATCH_REASONS = {
    "root": "it flies another checkout ({theirs})",
    "python": "it runs another Python environment ({theirs})",
    "site": "packages were installed or upgraded in the environment since it started",
    "sources": "a source file of sim, missions or server changed since it started",
}


def identity_mismatch(mine: dict[str, str], theirs: dict[str, str]) -> str | None:
    """Why a pool of identity ``theirs`` must not fly this process's campaign (one
    phrase), or None when the identities are equal."""
    for key, reason in MISMATCH_REASONS.items():
        if mine.get(key) != theirs.get(key):
            return reason.format(theirs=theirs.get(key))
    return None
