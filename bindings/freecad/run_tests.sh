#!/usr/bin/env bash
# The FreeCAD workbench's tests in the real host: freecadcmd (macro API) and, under xvfb-run,
# the GUI (commands, task panels, results display, screenshot).
#
#   bindings/freecad/run_tests.sh SITE_DIR
#
# SITE_DIR: a folder where the `solstice` package is installed (pip install --target SITE_DIR
# ...whl); it goes on FreeCAD's Python path through PYTHONPATH. The workbench is installed the way
# a user installs it: linked into a fresh $HOME/.local/share/FreeCAD/Mod/. SOLSTICE_CLI names the
# `solstice` binary (default: the checkout's target/release/solstice). SOLSTICE_FC_DOCS=1 copies
# the GUI test's screenshots into bindings/freecad/docs/; SOLSTICE_FC_ONLY=WORD runs only the tests
# whose name holds WORD. Prints `freecad: N passed, M failed` and exits non-zero on a failure.
set -u
if [ $# -lt 1 ]; then
    echo "usage: $0 SITE_DIR" >&2
    exit 2
fi
SITE_DIR=$(cd "$1" && pwd) || { echo "freecad: SITE_DIR $1 does not exist" >&2; exit 2; }
HERE=$(cd "$(dirname "$0")" && pwd)
REPO=$(cd "$HERE/../.." && pwd)
export SOLSTICE_CLI=${SOLSTICE_CLI:-$REPO/target/release/solstice}
export SOLSTICE_FC_EPW=${SOLSTICE_FC_EPW:-$REPO/samples/office/weather/USA_NC_Greensboro.723170_TMY3.epw}

WORK=$(mktemp -d "${TMPDIR:-/tmp}/solstice-freecad.XXXXXX")
trap 'rm -rf "$WORK"' EXIT
mkdir -p "$WORK/tmp"
export TMPDIR=$WORK/tmp  # FreeCAD's start-page thumbnails and the tests' folders go away with it
export HOME=$WORK/home  # a clean FreeCAD user config, with only this workbench added
MOD=$HOME/.local/share/FreeCAD/Mod
mkdir -p "$MOD"
ln -s "$HERE/Solstice" "$MOD/Solstice"
# FreeCAD's GUI clears PYTHONPATH at start: SITE_DIR goes on the path through a .pth file in
# the (fresh) user site-packages of the system Python that FreeCAD embeds.
USER_SITE=$(HOME=$HOME /usr/bin/python3 -c 'import site; print(site.getusersitepackages())')
mkdir -p "$USER_SITE"
echo "$SITE_DIR" >"$USER_SITE/solstice-site.pth"
export SOLSTICE_FC_SITE=$SITE_DIR
export SOLSTICE_FC_RESULTS=$WORK/results.jsonl
: >"$SOLSTICE_FC_RESULTS"
# FreeCAD's start page runs Qt WebEngine, whose sandbox refuses to start as root.
export QTWEBENGINE_CHROMIUM_FLAGS="--no-sandbox"

start=$(date +%s)
crashed=0

run_suite() {  # name, limit (s), command...
    local name=$1 limit=$2
    shift 2
    export SOLSTICE_FC_OUT=$WORK/out-$name
    mkdir -p "$SOLSTICE_FC_OUT"
    local before
    before=$(wc -l <"$SOLSTICE_FC_RESULTS")
    timeout "$limit" "$@" >"$WORK/$name.log" 2>&1
    local rc=$?
    # Report from the results file (FreeCAD prints banners and progress on the same streams).
    tail -n +"$((before + 1))" "$SOLSTICE_FC_RESULTS" | /usr/bin/python3 -c '
import json, sys
for line in sys.stdin:
    r = json.loads(line)
    print(("PASS" if r["ok"] else "FAIL"), r["name"], "(%.1f s)" % r["seconds"])
    for n in r["notes"]:
        print("    " + n)
    if r["detail"]:
        print("    " + r["detail"].rstrip().replace("\n", "\n    "))'
    local after
    after=$(wc -l <"$SOLSTICE_FC_RESULTS")
    # A crash or hang: a non-zero exit without a failed test to explain it, or no results at all.
    if { [ $rc -ne 0 ] && ! tail -n +"$((before + 1))" "$SOLSTICE_FC_RESULTS" | grep -q '"ok": false'; } ||
        { [ "$after" -eq "$before" ] && [ -z "${SOLSTICE_FC_ONLY:-}" ]; }; then
        echo "FAIL $name: exited with status $rc before reporting its results; last lines:"
        tail -20 "$WORK/$name.log" | sed 's/^/    /'
        crashed=$((crashed + 1))
    fi
}

if ! command -v freecadcmd >/dev/null; then
    echo "FAIL freecadcmd not found (apt-get install freecad)"
    crashed=$((crashed + 1))
else
    run_suite freecadcmd 100 freecadcmd "$HERE/tests/test_api.py"
fi
if ! command -v freecad >/dev/null || ! command -v xvfb-run >/dev/null; then
    echo "FAIL freecad or xvfb-run not found (apt-get install freecad xvfb xauth)"
    crashed=$((crashed + 1))
else
    run_suite gui 70 xvfb-run -a -s "-screen 0 1280x1024x24" freecad "$HERE/tests/test_gui.py"
    if [ "${SOLSTICE_FC_DOCS:-0}" = 1 ]; then
        for f in da_grid.png glare_view.png; do
            [ -f "$WORK/out-gui/$f" ] && cp "$WORK/out-gui/$f" "$HERE/docs/$f" && echo "  updated docs/$f"
        done
    fi
fi

passed=$(grep -c '"ok": true' "$SOLSTICE_FC_RESULTS")
failed=$(($(grep -c '"ok": false' "$SOLSTICE_FC_RESULTS") + crashed))
echo "freecad: $passed passed, $failed failed ($(($(date +%s) - start)) s)"
[ "$failed" -eq 0 ] && [ "$passed" -gt 0 ]
