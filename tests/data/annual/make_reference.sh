#!/usr/bin/env bash
# RADIANCE rcontrib reference daylight coefficients for the sample office (tests/annual_dc.rs).
#
#   tests/data/annual/make_reference.sh [RUNS] [AD]     (defaults: 12 runs, -ad 4096)
#
# Each run is an independent estimate (RADIANCE 6.0a seeds from the clock):
#   rcontrib -h -I+ -ab 8 -ad AD -lw 1e-6 -n 2 -e MF:1 -f reinhart.cal -b rbin -bn Nrbins \
#            -m skyglow office_dc.oct < samples/office/grid.pts
# on an octree of samples/office/materials.rad + office.rad + a unit glow on a 360° source
# (skydome.rad, written by dc_octree.sh: the ground is reinhart.cal's bin 0, Dz < 0). Raw runs go to
# bench/out/annual/ref_runs/ (not committed); combine_reference.py reduces them to the committed
# office_groups_ab8.txt and office_patches_ab8.txt.
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/../../.." && pwd)"
RUNS="${1:-12}"
AD="${2:-4096}"
OUT="$ROOT/bench/out/annual/ref_runs"
mkdir -p "$OUT"
cd "$OUT"
. "$ROOT/tests/data/annual/dc_octree.sh"
CMD="rcontrib -h -I+ -ab 8 -ad $AD -lw 1e-6 -n 2 -e MF:1 -f reinhart.cal -b rbin -bn Nrbins -m skyglow office_dc.oct"
for k in $(seq 1 "$RUNS"); do
  f="rc_ab8_ad${AD}_r$k.txt"
  if [ -s "$f" ]; then continue; fi
  t0=$(date +%s.%N)
  $CMD < "$ROOT/samples/office/grid.pts" > "$f.part"
  mv "$f.part" "$f"
  t1=$(date +%s.%N)
  printf '%s\t%.1f s\tload %s\t%s\t%s\n' "$f" "$(echo "$t1 - $t0" | bc)" "$(cut -d' ' -f1-3 /proc/loadavg)" \
    "$(date -u +%FT%TZ)" "$CMD < samples/office/grid.pts" >> runs.log
done
