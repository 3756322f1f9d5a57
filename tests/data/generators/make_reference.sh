#!/bin/sh
# Regenerates the *.ref.rad references of tests/generators.rs with RADIANCE 6.0a's own genbox,
# genprism and xform (from pyradiance; ./test.sh installs it). Each line of cases.txt is
# "NAME<TAB>COMMAND"; the command runs in this folder and its output is stored as NAME.ref.rad.
# An `xform -c` case is piped through `xform -e` so that its commands are expanded as in a scene.
# room_xformed.ref.rad is room.rad transformed as tests/generators.rs's sensor test does.
#   SOLSTICE_RADIANCE=/path/to/site-packages/pyradiance sh make_reference.sh
set -eu
here=$(cd "$(dirname "$0")" && pwd)
rad=${SOLSTICE_RADIANCE:-$here/../../../.venv/lib/python3.11/site-packages/pyradiance}
PATH="$rad/bin:$PATH"
RAYPATH=".:$rad/lib"
export PATH RAYPATH
cd "$here"
tab=$(printf '\t')
grep -v '^#' cases.txt | while IFS="$tab" read -r name cmd; do
    [ -n "$name" ] || continue
    case "$cmd" in
        "xform -c "*) sh -c "$cmd" | xform -e > "$name.ref.rad" ;;
        *) sh -c "$cmd" > "$name.ref.rad" ;;
    esac
done
xform -rz 30 -t 1 2 0 -mx room.rad > room_xformed.ref.rad
