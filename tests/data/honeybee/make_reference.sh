#!/bin/bash
# RADIANCE reference illuminance for the Honeybee shoebox (make_model.py) under sky_clear.rad.
# The octree holds the files Honeybee's recipes give oconv (octree_from_folder.txt, the output of
# `honeybee-radiance octree from-folder model --dry-run`), with the sky first as its --add-before
# puts it. The sensors are the folder's grid, model/grid/Office.pts.
# Usage: tests/data/honeybee/make_reference.sh   (RADIANCE 6.0a on PATH: see tests/data/office)
# Writes ref_clear.txt (grid order) and ref_clear_rev.txt (the sensors fed in reverse order, an
# independent estimate, put back in grid order), each with a .cmd sidecar.
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
cd "$HERE"
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
OPTS="-h -I -aa 0 -as 0 -ad 16384 -ab 8 -lw 1e-6 -n 2"
FILES=$(sed 's/^oconv -f -r 32768 //' octree_from_folder.txt)
oconv -f sky_clear.rad $FILES > "$TMP/scene.oct"
for order in fwd rev; do
    name=ref_clear; [ $order = rev ] && name=${name}_rev
    if [ $order = rev ]; then tac model/grid/Office.pts; else cat model/grid/Office.pts; fi > "$TMP/in.pts"
    { echo "# $(rtrace -version)"; echo "# octree: (cd tests/data/honeybee && oconv -f sky_clear.rad $FILES > scene.oct)";
      echo "# $(date -u +%Y-%m-%dT%H:%M:%SZ), $(nproc) cores; order: $order"
      echo "rtrace $OPTS scene.oct < model/grid/Office.pts | rcalc -e '\$1=179*(.265*\$1+.670*\$2+.065*\$3)'"; } > "$name.cmd"
    t0=$(date +%s.%N)
    rtrace $OPTS "$TMP/scene.oct" < "$TMP/in.pts" | rcalc -e '$1=179*(.265*$1+.670*$2+.065*$3)' > "$TMP/out.txt"
    if [ $order = rev ]; then tac "$TMP/out.txt"; else cat "$TMP/out.txt"; fi > "$name.txt"
    echo "# $(echo "$(date +%s.%N) - $t0" | bc) s wall, load $(cut -d' ' -f1 /proc/loadavg)" >> "$name.cmd"
done
