#!/bin/bash
# Unbiased RADIANCE reference for the sample office with its exterior blinds (samples/office/blinds.rad)
# under the clear sky, the 160 sensors of grid.pts. Russian roulette to 12 bounces (-lr -12 -ab 12
# -lw 1e-5, as shared/design/validation.md asks: light between the slats takes many bounces, and
# -ab 8 with -lw 1e-6 read 1.2 % lower), -aa 0 -as 0 -ad 32768; run twice (sensors forward and
# reversed: two independent estimates whose mean is the reference and whose difference gives its noise).
# Usage: tests/data/office/make_reference_blinds.sh   (RADIANCE on PATH and RAYPATH set, see make_reference.sh)
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
OFFICE=$(cd "$HERE/../../../samples/office" && pwd)
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
OPTS="-h -I -aa 0 -as 0 -ad 32768 -ab 12 -lr -12 -lw 1e-5 -n 2"
(cd "$OFFICE" && oconv -f materials.rad office.rad blinds.rad sky_clear.rad) > "$TMP/blinds.oct"
for order in fwd rev; do
    name=ref_as0_blinds_clear; [ $order = rev ] && name=${name}_rev
    if [ $order = rev ]; then tac "$OFFICE/grid.pts"; else cat "$OFFICE/grid.pts"; fi > "$TMP/in.pts"
    { echo "# $(rtrace -version)"; echo "# octree: (cd samples/office && oconv -f materials.rad office.rad blinds.rad sky_clear.rad > blinds.oct)";
      echo "# $(date -u +%Y-%m-%dT%H:%M:%SZ), $(nproc) cores; order: $order"
      echo "rtrace $OPTS blinds.oct < grid.pts | rcalc -e '\$1=179*(.265*\$1+.670*\$2+.065*\$3)'"; } > "$HERE/$name.cmd"
    t0=$(date +%s.%N)
    rtrace $OPTS "$TMP/blinds.oct" < "$TMP/in.pts" | rcalc -e '$1=179*(.265*$1+.670*$2+.065*$3)' > "$TMP/out.txt"
    if [ $order = rev ]; then tac "$TMP/out.txt"; else cat "$TMP/out.txt"; fi > "$HERE/$name.txt"
    echo "$name: $(echo "$(date +%s.%N) - $t0" | bc) s wall, load $(cut -d' ' -f1 /proc/loadavg)" >> "$HERE/timings.txt"
done
