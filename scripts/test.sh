#!/usr/bin/env bash
# Quick start 2: set up and run every check: lint (ruff), types (mypy) and the test suite;
# then, when no test paths are given, the numerical tests (tests/sim, tests/missions) a second
# time under a second numerical configuration (scripts/alt_numerics_env.py: generic-CPU numba,
# numpy without SIMD dispatch; docs/recording-format.md "Determinism"). TWIN_ALT_NUMERICS=0
# skips that second pass. The tests run on min(cores, 4) pytest-xdist workers, one test module
# per worker at a time (--dist loadfile); TWIN_TEST_WORKERS=1 runs them in one process.
set -euo pipefail
cd "$(dirname "$0")/.."
# The browser-console tests (tests/web) drive Debian's chromium with playwright.
if ! command -v chromium >/dev/null 2>&1; then
  if [ "$(id -u)" = "0" ] && command -v apt-get >/dev/null 2>&1; then
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null
  else
    echo "note: chromium is not installed (apt-get install chromium, as root)" >&2
  fi
fi
scripts/setup.sh test
.venv/bin/ruff check .
.venv/bin/mypy sim missions server web
workers="${TWIN_TEST_WORKERS:-$(n=$(nproc 2>/dev/null || echo 1); echo $((n < 4 ? n : 4)))}"
xdist=()
[ "$workers" -gt 1 ] && xdist=(-n "$workers" --dist loadfile)
.venv/bin/python -m pytest "${xdist[@]}" "$@"
paths=0
for a in "$@"; do [ -e "${a%%::*}" ] && paths=1; done
if [ "$paths" = 0 ] && [ "${TWIN_ALT_NUMERICS:-1}" != 0 ]; then
  echo "second pass: tests/sim tests/missions under scripts/alt_numerics_env.py"
  (eval "$(.venv/bin/python scripts/alt_numerics_env.py)" && .venv/bin/python -m pytest "${xdist[@]}" "$@" tests/sim tests/missions)
fi
