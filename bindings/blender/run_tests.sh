#!/usr/bin/env bash
# Blender tests of the Solstice add-on: bindings/blender/run_tests.sh SITE_DIR
#
# SITE_DIR is a folder where the `solstice` package is installed (pip install --target DIR
# wheel); it goes on PYTHONPATH and the package must find its library without SOLSTICE_LIB.
# Each tests/test_*.py runs as `blender -b --factory-startup --python TEST`; each
# tests/gui_test_*.py runs in Blender's GUI under `xvfb-run` with --enable-event-simulate (Esc
# is simulated), or is skipped, and said so, without xvfb-run. SOLSTICE_CLI names the
# command-line program (default: the checkout's target/release/solstice);
# SOLSTICE_BLENDER_PICTURES where the GUI test writes render.png and viewport.png (default: a
# temporary folder). Ends with one line `blender: N passed, M failed`; exits 1 on a failure.
set -u
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
SITE_DIR="${1:?usage: run_tests.sh SITE_DIR (where the solstice package is installed)}"
SITE_DIR="$(cd "$SITE_DIR" && pwd)"
BLENDER="${BLENDER:-blender}"
export SOLSTICE_CLI="${SOLSTICE_CLI:-$HERE/../../target/release/solstice}"
export PYTHONPATH="$SITE_DIR"
unset SOLSTICE_LIB
TIMEOUT="${SOLSTICE_BLENDER_TEST_TIMEOUT:-150}"
# Everything the tests and Blender write to temporary folders goes under one folder, removed at
# the end (Blender's own blender_* session folders included: it follows TMPDIR).
WORK="$(mktemp -d "${TMPDIR:-/tmp}/solstice-blender.XXXXXX")"
trap 'rm -rf "$WORK"' EXIT
export TMPDIR="$WORK"

passed=0 failed=0 skipped=0
failures=()
start_all=$SECONDS
run_one() {  # name, command...
    local name="$1"; shift
    local log t0=$SECONDS
    log="$(mktemp)"
    if (cd "$(mktemp -d)" && timeout "$TIMEOUT" "$@") >"$log" 2>&1; then
        passed=$((passed + 1))
        echo "PASS $name ($((SECONDS - t0)) s)"
    else
        failed=$((failed + 1))
        failures+=("$name")
        echo "FAIL $name ($((SECONDS - t0)) s):"
        grep -v '^Fra:' "$log" | tail -40 | sed 's/^/    /'
    fi
    grep -E '^(ok|FAIL) ' "$log" | sed 's/^/    /'
    rm -f "$log"
}

for test in "$HERE"/tests/test_*.py; do
    run_one "$(basename "$test")" "$BLENDER" -b --factory-startup --python "$test"
done
for test in "$HERE"/tests/gui_test_*.py; do
    if command -v xvfb-run >/dev/null 2>&1; then
        run_one "$(basename "$test") (xvfb-run)" xvfb-run -a -s "-screen 0 1280x800x24" \
            "$BLENDER" --factory-startup --enable-event-simulate --python "$test"
    else
        skipped=$((skipped + 1))
        echo "SKIP $(basename "$test"): xvfb-run is not installed (apt-get install -y xvfb xauth)"
    fi
done
[ "$skipped" -gt 0 ] && echo "($skipped GUI test(s) skipped)"
echo "(all Blender tests: $((SECONDS - start_all)) s)"
echo "blender: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
