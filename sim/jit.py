"""The one compilation policy of the twin's numba kernels.

Every compiled function of ``sim`` is declared with :func:`kernel` instead of
``numba.njit``, so the options below hold for all of them:

- ``cache=True``: compiled code is kept on disk (:mod:`sim._jit_cache` names the directory).
- ``error_model="numpy"``: a float division by zero gives inf or NaN, as in numpy, instead
  of raising ``ZeroDivisionError``. numba's default ("python") tests every divisor and
  turns every call between kernels into a possible raise: in the closed loop that was
  ~25 % of a control period (docs/performance.md, "Reference counting and division
  checks"). No result of a flight changes, because no flight divides by zero (the test
  suite and the flown recordings are bit-identical under both models); a division by zero
  that ever happened would make the state non-finite, which ``run_segment`` reports as a
  crash (``CRASH_NONFINITE``) instead of an exception.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numba as nb

KERNEL_OPTIONS: dict[str, Any] = {"cache": True, "error_model": "numpy"}
"""numba options of every kernel (see module docstring)."""


def kernel(fn: Callable[..., Any] | None = None, /, **options: Any) -> Any:
    """``numba.njit`` with :data:`KERNEL_OPTIONS`; extra options (``inline``, ``nogil``)
    are added to them. Use as ``@kernel`` or ``@kernel(nogil=True)``."""
    opts = {**KERNEL_OPTIONS, **options}
    if fn is None:
        return nb.njit(**opts)
    return nb.njit(**opts)(fn)
