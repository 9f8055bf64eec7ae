#!/usr/bin/env bash
# Refresh requirements.lock: the exact version of every distribution that an unconstrained
# install of the project with its test extras (`.[test]`) pulls in, transitively.
# Usage: scripts/lock.sh   (then review `git diff requirements.lock`, run scripts/test.sh, commit)
# It builds a throw-away venv, so the project's .venv is untouched; scripts/setup.sh installs
# with `-c requirements.lock` and reinstalls when the lock changes.
set -euo pipefail
cd "$(dirname "$0")/.."
PY="${PYTHON:-python3.11}"
command -v "$PY" >/dev/null 2>&1 || PY=python3
"$PY" -c 'import sys; sys.exit(sys.version_info[:2] != (3, 11))' || {
  echo "error: Python 3.11 is required (set PYTHON=...)" >&2; exit 2; }
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
"$PY" -m venv "$tmp/venv"
"$tmp/venv/bin/python" -m pip install -q --upgrade pip
"$tmp/venv/bin/python" -m pip install -q -e ".[test]"
{
  echo "# requirements.lock: pip constraints for scripts/setup.sh (pip install -c requirements.lock)."
  echo "# Made by scripts/lock.sh: a fresh Python $("$tmp/venv/bin/python" -c 'import platform; print(platform.python_version())') venv, an unconstrained"
  echo "# 'pip install -e .[test]' of pyproject.toml, then 'pip freeze --exclude-editable'"
  echo "# (pip $("$tmp/venv/bin/python" -m pip --version | cut -d' ' -f2), $(date -u +%Y-%m-%d), $(uname -m)). Do not edit by hand: rerun scripts/lock.sh."
  "$tmp/venv/bin/python" -m pip freeze --exclude-editable | LC_ALL=C sort -f
} > requirements.lock.new
mv requirements.lock.new requirements.lock
echo "wrote requirements.lock ($(grep -vc '^#' requirements.lock) distributions)"
