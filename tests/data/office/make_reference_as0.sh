#!/bin/bash
# The issue's high-quality reference command with RADIANCE's ambient super-sampling off (-as 0).
# With -aa 0, rtrace 6.0a's default -as 512 reads low at the back of the office (measured: 2-4 %
# at -ad 16384, ~27 % at -ad 2048 -ab 8), so the unbiased reference is `-as 0`.
# Usage: tests/data/office/make_reference_as0.sh   (RADIANCE on PATH, see make_reference.sh)
# Writes ref_as0_{sky}.txt (grid.pts order) and ref_as0_{sky}_rev.txt (sensors fed in reverse
# order, an independent estimate), each with a .cmd sidecar.
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
OFFICE=$(cd "$HERE/../../../samples/office" && pwd)
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
OPTS="-h -I -aa 0 -as 0 -ad 16384 -ab 8 -lw 1e-6 -n 2"
for sky in clear overcast; do
    (cd "$OFFICE" && oconv -f materials.rad office.rad sky_$sky.rad) > "$TMP/$sky.oct"
    for order in fwd rev; do
        name=ref_as0_$sky; [ $order = rev ] && name=${name}_rev
        if [ $order = rev ]; then tac "$OFFICE/grid.pts"; else cat "$OFFICE/grid.pts"; fi > "$TMP/in.pts"
        { echo "# $(rtrace -version)"; echo "# octree: (cd samples/office && oconv -f materials.rad office.rad sky_$sky.rad > office.oct)";
          echo "# $(date -u +%Y-%m-%dT%H:%M:%SZ), $(nproc) cores; order: $order"
          echo "rtrace $OPTS office.oct < grid.pts | rcalc -e '\$1=179*(.265*\$1+.670*\$2+.065*\$3)'"; } > "$HERE/$name.cmd"
        t0=$(date +%s.%N)
        rtrace $OPTS "$TMP/$sky.oct" < "$TMP/in.pts" | rcalc -e '$1=179*(.265*$1+.670*$2+.065*$3)' > "$TMP/out.txt"
        if [ $order = rev ]; then tac "$TMP/out.txt"; else cat "$TMP/out.txt"; fi > "$HERE/$name.txt"
        echo "$name: $(echo "$(date +%s.%N) - $t0" | bc) s wall, load $(cut -d' ' -f1 /proc/loadavg)" >> "$HERE/timings.txt"
    done
done
