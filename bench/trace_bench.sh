#!/usr/bin/env bash
# Closest-hit throughput: Solstice against Embree 3 on the same triangles and the same rays, in one
# run, alternating, REPEATS times each (medians inside each program over 5 passes).
# Usage: bench/trace_bench.sh [REPEATS]     (needs python3, gcc; installs libembree-dev if missing)
set -euo pipefail
cd "$(dirname "$0")/.."
REPEATS=${1:-3}
mkdir -p bench/out
bench/embree/build.sh >/dev/null
cargo build --release --bin solstice >/dev/null 2>&1
[ -f samples/office/office_detailed.obj ] || python3 samples/office/make_detailed.py >/dev/null
for scene in office:samples/office/office.obj detailed:samples/office/office_detailed.obj; do
  name=${scene%%:*}; obj=${scene#*:}
  [ -f bench/out/$name.tri ] || python3 bench/embree/make_test_input.py "$obj" bench/out/$name.tri bench/out/${name}_rays.bin --box 0.1 0.1 0.1 3.5 8.1 2.8 >/dev/null
  for i in $(seq "$REPEATS"); do
    echo "{\"scene\":\"$name\",\"load\":\"$(cut -d' ' -f1 /proc/loadavg)\",\"solstice\":$(./target/release/solstice bench trace bench/out/$name.tri bench/out/${name}_rays.bin --repeats 5),\"embree\":$(bench/out/embree_bench bench/out/$name.tri bench/out/${name}_rays.bin 5 2>/dev/null)}"
  done
done | tee bench/out/trace_bench.jsonl | python3 bench/trace_summary.py
