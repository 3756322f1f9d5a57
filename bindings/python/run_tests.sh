#!/usr/bin/env bash
# Runs the Python binding's tests (bindings/python/tests) against a built libsolstice.
# Usage: bindings/python/run_tests.sh [LIBRARY]   (default: target/release/libsolstice.so)
# Uses the repository's .venv (created if missing), installs pytest and numpy into it when they
# are missing, and imports the package from the source tree (PYTHONPATH, no install step, so
# nothing is written into the tree but __pycache__).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
lib="${1:-$root/target/release/libsolstice.so}"
case "$lib" in /*) ;; *) lib="$PWD/$lib" ;; esac
if [ ! -f "$lib" ]; then
  echo "run_tests.sh: $lib not found (cargo build --release --lib first)" >&2
  exit 2
fi

venv="$root/.venv"
if [ ! -x "$venv/bin/python" ]; then
  python3 -m venv "$venv"
fi
if ! "$venv/bin/python" -c 'import pytest, numpy' >/dev/null 2>&1; then
  "$venv/bin/pip" install --quiet pytest numpy
fi

cd "$here"
export SOLSTICE_LIB="$lib"
export PYTHONPATH="$here${PYTHONPATH:+:$PYTHONPATH}"
# -p no:cacheprovider: no .pytest_cache in the source tree.
exec "$venv/bin/python" -m pytest -p no:cacheprovider -q "${@:2}" tests
