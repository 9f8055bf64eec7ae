"""Print the environment of the second numerical configuration (issue 19, docs/recording-format.md
"Determinism"): a generic-x86-64 numba, numpy without its dispatched SIMD kernels, one BLAS
thread and a numba cache of its own.

Usage: ``eval "$(.venv/bin/python scripts/alt_numerics_env.py)"`` (shell ``export`` lines), or
``--json`` for a dict (tests/sim/test_determinism.py). Run with the project's venv python: the
numpy dispatch targets to switch off are those of the installed numpy on this machine.
"""

from __future__ import annotations

import json
import os
import shlex
import sys


def alt_numerics_env() -> dict[str, str]:
    """Environment variables (name -> value) of the second numerical configuration."""
    import numpy as np

    simd = np.show_config(mode="dicts")["SIMD Extensions"]  # the installed numpy's build
    dispatched = [*simd.get("found", []), *simd.get("not found", [])]
    base = os.environ.get("TWIN_JIT_CACHE_DIR") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache"),
        "tailsitter-twin",
    )
    return {
        # LLVM's generic x86-64 (SSE2 only: no AVX, no FMA) for every numba kernel
        "NUMBA_CPU_NAME": "generic",
        # every SIMD level numpy dispatches to above its build baseline (numpy 2.x groups
        # them: X86_V3 = AVX2/FMA3, X86_V4 and AVX512_* = AVX-512)
        "NPY_DISABLE_CPU_FEATURES": ",".join(dispatched),
        "OPENBLAS_NUM_THREADS": "1",
        "OMP_NUM_THREADS": "1",
        # its own numba cache (sim/_jit_cache.py keys it on the sim sources below this base)
        "TWIN_JIT_CACHE_DIR": base.rstrip("/") + "-generic-cpu",
    }


if __name__ == "__main__":
    env = alt_numerics_env()
    if "--json" in sys.argv[1:]:
        print(json.dumps(env))
    else:
        for k, v in env.items():
            print(f"export {k}={shlex.quote(v)}")
