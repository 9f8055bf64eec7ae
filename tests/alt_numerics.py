"""The second numerical configuration of ``scripts/alt_numerics_env.py`` for tests that run a
subprocess in it (docs/recording-format.md "Determinism")."""

from __future__ import annotations

import runpy
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def alt_numerics_env() -> dict[str, str]:
    """The environment variables of the portable configuration (generic-CPU numba, numpy
    without dispatched SIMD, one BLAS thread, a numba cache of its own)."""
    ns = runpy.run_path(str(ROOT / "scripts" / "alt_numerics_env.py"))
    env: dict[str, str] = ns["alt_numerics_env"]()
    return env
