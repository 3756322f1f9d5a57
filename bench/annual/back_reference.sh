#!/usr/bin/env bash
# More rcontrib runs for the back half of the sample office (grid.pts rows 81-160, y >= 4.3 m,
# where DA is most sensitive to noise), to sharpen the stored 12-run reference there:
#   bench/annual/back_reference.sh [RUNS]   (default 16; one rcontrib process each, -n 1)
# Same command as tests/data/annual/make_reference.sh on the same octree; outputs in
# bench/out/annual/ref_back/ (not committed). bench/annual/back_reference.py reduces them.
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/../.." && pwd)"
RUNS="${1:-16}"
OUT="$ROOT/bench/out/annual/ref_back"
mkdir -p "$OUT"
cd "$OUT"
. "$ROOT/tests/data/annual/dc_octree.sh"
sed -n '81,160p' "$ROOT/samples/office/grid.pts" > back.pts
CMD="rcontrib -h -I+ -ab 8 -ad 4096 -lw 1e-6 -n 1 -e MF:1 -f reinhart.cal -b rbin -bn Nrbins -m skyglow office_dc.oct"
for k in $(seq 1 "$RUNS"); do
  f="rc_back_r$k.txt"
  if [ -s "$f" ]; then continue; fi
  t0=$(date +%s)
  $CMD < back.pts > "$f.part"
  mv "$f.part" "$f"
  printf '%s\t%d s\tload %s\t%s\n' "$f" "$(( $(date +%s) - t0 ))" "$(cut -d' ' -f1-3 /proc/loadavg)" "$CMD < back.pts" >> runs.log
  sleep 1
done
