#!/usr/bin/env bash
# The Rhino/Grasshopper layer's tests (bindings/rhino/tests), outside Rhino, with rhino3dm.
#
#   bindings/rhino/run_tests.sh SITE_DIR
#
# SITE_DIR: a folder where the `solstice` package is installed (pip install --target SITE_DIR
# ...whl); it and bindings/rhino go on PYTHONPATH. Uses the repository's .venv (created if
# missing) and installs pytest, numpy and rhino3dm into it when they are missing. SOLSTICE_CLI
# names the `solstice` binary (default: the checkout's target/release/solstice). Prints
# `rhino: N passed, M failed` and exits non-zero on any failure.
set -u
if [ $# -lt 1 ]; then
    echo "usage: $0 SITE_DIR" >&2
    exit 2
fi
SITE_DIR=$(cd "$1" && pwd) || { echo "rhino: SITE_DIR $1 does not exist" >&2; echo "rhino: 0 passed, 1 failed"; exit 2; }
HERE=$(cd "$(dirname "$0")" && pwd)
REPO=$(cd "$HERE/../.." && pwd)
export SOLSTICE_CLI=${SOLSTICE_CLI:-$REPO/target/release/solstice}
start=$(date +%s)

venv="$REPO/.venv"
[ -x "$venv/bin/python" ] || python3 -m venv "$venv"
if ! "$venv/bin/python" -c 'import pytest, numpy, rhino3dm' >/dev/null 2>&1; then
    "$venv/bin/pip" install --quiet pytest numpy rhino3dm \
        || { echo "rhino: could not install pytest, numpy, rhino3dm into $venv"; echo "rhino: 0 passed, 1 failed"; exit 1; }
fi

export PYTHONPATH="$SITE_DIR:$HERE${PYTHONPATH:+:$PYTHONPATH}"
export PYTHONDONTWRITEBYTECODE=1  # nothing written into the source tree
log=$(mktemp)
trap 'rm -f "$log"' EXIT
cd "$HERE"
"$venv/bin/python" -c 'import solstice, rhino3dm; print("rhino: solstice", solstice.version(), "from", solstice.library_path(), "| rhino3dm", rhino3dm.__version__)'
# pytest's lines indented: test.sh counts lines that start with "N passed", and ours is the one.
timeout 110 "$venv/bin/python" -m pytest -p no:cacheprovider -q -rfE "${@:2}" tests 2>&1 | tee "$log" | sed 's/^/  /'
rc=${PIPESTATUS[0]}

summary=$(tail -1 "$log")
count() { awk -v pat="$1" '{ for (i = 1; i < NF; i++) if ($(i + 1) ~ pat) s += $i } END { print s + 0 }' <<<"$summary"; }
passed=$(count '^passed')
failed=$(count '^(failed|errors?),?$')
if [ "$rc" -ne 0 ] && [ "$failed" -eq 0 ]; then
    failed=1  # pytest stopped (timeout, crash) before its summary
    echo "rhino: pytest exited with status $rc"
fi
echo "rhino: $passed passed, $failed failed ($(($(date +%s) - start)) s)"
[ "$failed" -eq 0 ] && [ "$passed" -gt 0 ]
