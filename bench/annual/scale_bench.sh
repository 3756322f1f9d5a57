#!/usr/bin/env bash
# Issue 5 scale benchmark: a 10,000-sensor annual run (100 × 100 grid over the sample office's
# floor at 0.8 m, facing up) with the default settings, streamed to metrics, timed whole with its
# peak memory (GNU time). Usage: bench/annual/scale_bench.sh [N_PER_SIDE] [extra solstice args]
set -euo pipefail
cd "$(dirname "$0")/../.."
n=${1:-100}; shift || true
out=bench/out/annual/scale
mkdir -p "$out"
awk -v n="$n" 'BEGIN { for (i = 0; i < n; i++) for (j = 0; j < n; j++)
  printf "%.4f %.4f 0.8 0 0 1\n", 0.3 + 3.0 * (i + 0.5) / n, 0.2 + 7.8 * (j + 0.5) / n }' > "$out/grid_${n}x${n}.pts"
echo "load before: $(cut -d' ' -f1-3 /proc/loadavg); $(nproc) cores"
/usr/bin/time -v ./target/release/solstice annual samples/office/materials.rad samples/office/office.rad \
  --points "$out/grid_${n}x${n}.pts" --weather samples/office/weather/USA_NC_Greensboro.723170_TMY3.epw \
  --out "$out/run_${n}x${n}" "$@" 2> "$out/time_${n}x${n}.log" > /dev/null
grep -E "Elapsed|Maximum resident|User time|System time" "$out/time_${n}x${n}.log"
head -c 400 "$out/run_${n}x${n}/metrics.json"; echo
