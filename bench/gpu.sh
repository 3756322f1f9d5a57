#!/usr/bin/env bash
# The GPU engine against the CPU engine on one machine (issue 17), prepared to fit in 8 minutes
# on a machine with a GPU: builds, runs the GPU parity tests, then times `solstice sensors` on the
# sample office with 10,000 sensors (a 100 × 100 grid over the floor at 0.8 m, clear sky) on
# each engine, and writes bench/gpu_results.json and a BENCHMARKS.md-ready section naming the
# card and driver (bench/gpu_section.md; paste it under "10. GPU engine").
# Usage: bench/gpu.sh [RUNS]   (RUNS timed runs per engine, default 3; the median is reported)
# Not yet timed here: 512² session frames and daylight coefficients (later slices).
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:-3}
out=bench/gpu_results.json
section=bench/gpu_section.md
start=$(date +%s)

cargo build --release 2>&1 | tail -2
bin=target/release/solstice
info=$($bin gpu-info 2>/dev/null)
echo "$info"
card=$(echo "$info" | sed -n 's/^gpu: //p' | head -1)
if [ -z "$card" ] || echo "$card" | grep -q "no GPU adapter"; then
  echo "bench/gpu.sh: no GPU adapter; nothing to time" >&2
  exit 1
fi

# Parity first: numbers that disagree with the CPU engine are not worth timing.
SOLSTICE_REQUIRE_GPU=1 timeout 300 cargo test --release --test integration gpu:: -- --nocapture --test-threads=1 \
  2>&1 | grep -E "^test |gpu office|gpu uniform|test result" || { echo "bench/gpu.sh: GPU parity tests failed" >&2; exit 1; }

pts=$(mktemp)
trap 'rm -f "$pts"' EXIT
awk 'BEGIN { for (i = 0; i < 100; i++) for (j = 0; j < 100; j++)
  printf "%.4f %.4f 0.8 0 0 1\n", 0.3 + 3.0 * (i + 0.5) / 100, 0.3 + 7.6 * (j + 0.5) / 100 }' > "$pts"
scene="samples/office/materials.rad samples/office/office.rad samples/office/sky_clear.rad"

# One timed run: wall seconds and total samples (from --stats).
time_run() {
  local engine=$1 t0 t1 samples
  t0=$(date +%s.%N)
  samples=$($bin sensors --engine "$engine" --stats --seed 7 --target-error 0.03 --points "$pts" $scene 2>/dev/null \
    | awk '{ s += $3 } END { print s }')
  t1=$(date +%s.%N)
  echo "$(echo "$t1 - $t0" | bc -l) $samples"
}
median() { sort -n | awk '{ a[NR] = $1 } END { print a[int((NR + 1) / 2)] }'; }

declare -A wall samples
for engine in gpu cpu; do
  : > /tmp/gpu_bench_$engine
  for r in $(seq "$runs"); do
    if [ $(( $(date +%s) - start )) -gt 420 ]; then
      echo "bench/gpu.sh: 7 minutes spent, stopping $engine after $((r - 1)) runs" >&2
      break
    fi
    res=$(time_run "$engine")
    echo "$engine run $r: $res (s, samples)"
    echo "$res" >> /tmp/gpu_bench_$engine
  done
  wall[$engine]=$(awk '{ print $1 }' /tmp/gpu_bench_$engine | median)
  samples[$engine]=$(awk '{ print $2 }' /tmp/gpu_bench_$engine | median)
done
rate() { echo "${samples[$1]} / ${wall[$1]}" | bc -l; }
speedup=$(echo "$(rate gpu) / $(rate cpu)" | bc -l)
cores=$(nproc)
cat > "$out" <<JSON
{
  "card": "$card",
  "cpu_cores": $cores,
  "sensors": 10000,
  "scene": "samples/office, clear sky, target error 3 %, seed 7",
  "gpu": { "median_wall_s": ${wall[gpu]}, "samples": ${samples[gpu]}, "samples_per_s": $(rate gpu) },
  "cpu": { "median_wall_s": ${wall[cpu]}, "samples": ${samples[cpu]}, "samples_per_s": $(rate cpu) },
  "speedup_samples_per_s": $speedup
}
JSON
cat "$out"
cat > "$section" <<MD
### GPU engine on $card ($(date -u +%Y-%m-%d))

\`bench/gpu.sh $runs\`: \`solstice sensors --engine gpu|cpu --target-error 0.03 --seed 7\`, sample office, clear
sky, 10,000 sensors; median of $runs runs; CPU engine on the same machine's $cores cores.

| engine | wall (s) | samples | samples/s |
|---|---|---|---|
| GPU | ${wall[gpu]} | ${samples[gpu]} | $(printf %.0f "$(rate gpu)") |
| CPU | ${wall[cpu]} | ${samples[cpu]} | $(printf %.0f "$(rate cpu)") |

Speed-up (samples per second): $(printf %.1f "$speedup")×. Wall time includes loading and preparing the scene.
MD
cat "$section"
echo "bench/gpu.sh: done in $(( $(date +%s) - start )) s"
