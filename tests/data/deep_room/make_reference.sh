#!/bin/bash
# Unbiased RADIANCE reference for the deep room (room.rad with samples/office/materials.rad and
# sky_clear.rad), the 38 sensors of grid.pts: Russian roulette to 12 bounces (-ab 12 -lr -12 -lw 1e-5,
# shared/design/validation.md), -aa 0 -as 0 -ad 32768; run twice (sensors forward and reversed: two
# independent estimates whose mean is the reference and whose difference gives its noise).
# Usage: tests/data/deep_room/make_reference.sh   (RADIANCE on PATH and RAYPATH set, e.g.
#   R=.venv/lib/python3.11/site-packages/pyradiance; export PATH=$R/bin:$PATH RAYPATH=.:$R/lib)
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
OFFICE=$(cd "$HERE/../../../samples/office" && pwd)
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
OPTS="-h -I -aa 0 -as 0 -ad 32768 -ab 12 -lr -12 -lw 1e-5 -n 2"
(cd "$OFFICE" && oconv -f materials.rad "$HERE/room.rad" sky_clear.rad) > "$TMP/room.oct"
: > "$HERE/timings.txt"
for order in fwd rev; do
    name=ref_clear; [ $order = rev ] && name=${name}_rev
    if [ $order = rev ]; then tac "$HERE/grid.pts"; else cat "$HERE/grid.pts"; fi > "$TMP/in.pts"
    { echo "# $(rtrace -version)"; echo "# octree: (cd samples/office && oconv -f materials.rad ../../tests/data/deep_room/room.rad sky_clear.rad > room.oct)";
      echo "# $(date -u +%Y-%m-%dT%H:%M:%SZ), $(nproc) cores; order: $order"
      echo "rtrace $OPTS room.oct < grid.pts | rcalc -e '\$1=179*(.265*\$1+.670*\$2+.065*\$3)'"; } > "$HERE/$name.cmd"
    t0=$(date +%s.%N)
    rtrace $OPTS "$TMP/room.oct" < "$TMP/in.pts" | rcalc -e '$1=179*(.265*$1+.670*$2+.065*$3)' > "$TMP/out.txt"
    if [ $order = rev ]; then tac "$TMP/out.txt"; else cat "$TMP/out.txt"; fi > "$HERE/$name.txt"
    echo "$name: $(echo "$(date +%s.%N) - $t0" | bc) s wall, load $(cut -d' ' -f1 /proc/loadavg)" >> "$HERE/timings.txt"
done
