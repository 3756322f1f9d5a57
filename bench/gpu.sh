#!/usr/bin/env bash
# The GPU engine against the CPU engine on one machine (issue 17), prepared to fit in 8 minutes
# on a machine with a GPU: builds, runs the GPU parity tests, then times `solstice sensors` on the
# sample office with 10,000 sensors (a 100 × 100 grid over the floor at 0.8 m, clear sky) on
# each engine, and writes bench/gpu_results.json and a BENCHMARKS.md-ready section naming the
# card and driver (bench/gpu_section.md; paste it under "10. GPU engine"). Then a 512² render of
# the office's fisheye (clear sky, 33 passes) on each engine: set-up to the first pass, and the
# time per pass over passes 2–33 (from `render --save-passes 1,33`'s checkpoint times).
# Usage: bench/gpu.sh [RUNS]   (RUNS timed runs per engine, default 3; the median is reported)
# Then 512² session frames of the office's fisheye on each engine (`solstice bench session --size
# 512`: frame times, and edit → next-frame times for a layer toggle and a transform).
# Then daylight coefficients (MF 1, the 10,000 sensors, 512 paths each) on each engine, through
# the annual_dc bench driver: the GPU's steady state after a one-sensor warm-up run that compiles
# the kernel (timed apart).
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
SOLSTICE_REQUIRE_GPU=1 timeout 300 cargo test --release --test integration -- gpu:: gpu_patterns:: gpu_display:: --nocapture \
  --test-threads=1 2>&1 | grep -E "^test |gpu office|gpu uniform|gpu pattern interpreter|gpu display|test result" || { echo "bench/gpu.sh: GPU parity tests failed" >&2; exit 1; }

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
    if [ $(( $(date +%s) - start )) -gt 300 ]; then
      echo "bench/gpu.sh: 5 minutes spent, stopping $engine after $((r - 1)) runs" >&2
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

# 512² renders: one run per engine (about a minute left of the 8 for both: a 512² CPU pass takes
# about 0.2 s on 16 cores, so 33 passes are ~7 s; the GPU's should be far less).
rdir=$(mktemp -d)
trap 'rm -f "$pts"; rm -rf "$rdir"' EXIT
declare -A first per_pass
for engine in gpu cpu; do
  lines=$(cd samples/office && timeout 120 "../../$bin" render --engine "$engine" --seed 7 --passes 33 \
    --save-passes 1,33 --quiet materials.rad office.rad sky_clear.rad -vf views/fisheye.vf -x 512 -y 512 \
    -o "$rdir/$engine.hdr" 2>/dev/null) || { echo "bench/gpu.sh: the $engine render failed" >&2; exit 1; }
  t1=$(echo "$lines" | awk '$1 == "checkpoint" && $2 == 1 { print $3 }')
  t33=$(echo "$lines" | awk '$1 == "checkpoint" && $2 == 33 { print $3 }')
  first[$engine]=$t1
  per_pass[$engine]=$(echo "($t33 - $t1) / 32 * 1000" | bc -l)
  echo "render 512² $engine: first pass at $t1 s, $(printf %.2f "${per_pass[$engine]}") ms per pass after it"
done
# 512² session frames: one run per engine, 16 frames after frame 0, then 5 layer toggles and 5
# transforms, each followed by the next frame (a CPU frame is ~0.2 s on 16 cores: ~10 s in all).
declare -A sframe stoggle smove sfirst sdisplay sglare
for engine in gpu cpu; do
  line=$(timeout 90 $bin bench session --engine "$engine" --size 512 --views fisheye --frames 16 2>/dev/null | tail -1) \
    || { echo "bench/gpu.sh: the $engine session failed" >&2; exit 1; }
  echo "session 512² $engine: $line"
  field() { echo "$line" | sed -n "s/.*\"$1\":\([0-9.]*\).*/\1/p"; }
  sfirst[$engine]=$(field first_frame0_ms)
  sframe[$engine]=$(field frame_ms_median)
  stoggle[$engine]=$(field toggle_to_frame0_ms_median)
  smove[$engine]=$(field transform_to_frame0_ms_median)
  sdisplay[$engine]=$(field display_rgba8_ms)
  sglare[$engine]=$(field glare_ms_median)
  if [ "$engine" = gpu ] && ! echo "$line" | grep -q '"engine":"gpu"'; then
    echo "bench/gpu.sh: the GPU session did not render on the GPU: $line" >&2; exit 1
  fi
done
# Daylight coefficients: one run per engine (a CPU run is ~10 s on 16 cores).
declare -A dcs dcwarm
dcdir=$(mktemp -d)
trap 'rm -f "$pts"; rm -rf "$rdir" "$dcdir"' EXIT
for engine in gpu cpu; do
  SOLSTICE_DC_OUT="$dcdir/$engine.txt" SOLSTICE_DC_POINTS="$pts" SOLSTICE_DC_SAMPLES=512 SOLSTICE_DC_SEED=7 \
    SOLSTICE_DC_ENGINE=$engine timeout 240 cargo test --release --test integration annual_dc::dc_bench_driver \
    -- --ignored --nocapture >/dev/null 2>&1 || { echo "bench/gpu.sh: the $engine daylight coefficients failed" >&2; exit 1; }
  head=$(head -1 "$dcdir/$engine.txt")
  dcfield() { echo "$head" | awk -v k="$1" '{ for (i = 1; i < NF; i++) if ($i == k) print $(i + 1) }'; }
  dcs[$engine]=$(dcfield dc_s)
  dcwarm[$engine]=$(dcfield warmup_s)
  echo "daylight coefficients $engine: ${dcs[$engine]} s (warm-up ${dcwarm[$engine]} s)"
done
dc_speedup=$(echo "${dcs[cpu]} / ${dcs[gpu]}" | bc -l)
session_speedup=$(echo "${sframe[cpu]} / ${sframe[gpu]}" | bc -l)
render_speedup=$(echo "${per_pass[cpu]} / ${per_pass[gpu]}" | bc -l)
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
  "speedup_samples_per_s": $speedup,
  "render_512": {
    "scene": "samples/office, views/fisheye.vf, clear sky, 512x512, 33 passes, seed 7",
    "gpu": { "first_pass_s": ${first[gpu]}, "ms_per_pass": ${per_pass[gpu]} },
    "cpu": { "first_pass_s": ${first[cpu]}, "ms_per_pass": ${per_pass[cpu]} },
    "speedup_per_pass": $render_speedup
  },
  "session_512": {
    "scene": "samples/office, views/fisheye.vf, clear sky, 512x512, seed 1, 16 frames (bench session)",
    "gpu": { "frame0_ms": ${sfirst[gpu]}, "frame_ms_median": ${sframe[gpu]}, "display_rgba8_ms": ${sdisplay[gpu]}, "glare_ms_median": ${sglare[gpu]}, "toggle_to_frame_ms": ${stoggle[gpu]}, "transform_to_frame_ms": ${smove[gpu]} },
    "cpu": { "frame0_ms": ${sfirst[cpu]}, "frame_ms_median": ${sframe[cpu]}, "display_rgba8_ms": ${sdisplay[cpu]}, "glare_ms_median": ${sglare[cpu]}, "toggle_to_frame_ms": ${stoggle[cpu]}, "transform_to_frame_ms": ${smove[cpu]} },
    "speedup_per_frame": $session_speedup
  },
  "daylight_coefficients": {
    "scene": "samples/office, the 10,000 sensors, MF 1 (146 patches), 512 paths per sensor, seed 7",
    "gpu": { "dc_s": ${dcs[gpu]}, "warmup_s": ${dcwarm[gpu]} },
    "cpu": { "dc_s": ${dcs[cpu]} },
    "speedup": $dc_speedup
  }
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

\`solstice render --engine gpu|cpu --passes 33 --save-passes 1,33\`, views/fisheye.vf, clear sky, 512²,
one run each; per pass: (time to pass 33 − time to pass 1) / 32.

| engine | set-up + first pass (s) | per pass (ms) |
|---|---|---|
| GPU | ${first[gpu]} | $(printf %.2f "${per_pass[gpu]}") |
| CPU | ${first[cpu]} | $(printf %.2f "${per_pass[cpu]}") |

Render speed-up per pass: $(printf %.1f "$render_speedup")×.

\`solstice bench session --engine gpu|cpu --size 512 --views fisheye --frames 16\`, clear sky, one run each
(frame 0 includes the GPU's shader compile and scene upload; edits: median of 5, to the next frame;
display: \`rgba8\` with the display filter, median of 5 calls, on the GPU made on the device; glare:
\`glare()\` after each frame, median).

| engine | frame 0 (ms) | frame, median (ms) | display (ms) | glare (ms) | layer toggle → frame (ms) | transform → frame (ms) |
|---|---|---|---|---|---|---|
| GPU | ${sfirst[gpu]} | ${sframe[gpu]} | ${sdisplay[gpu]} | ${sglare[gpu]} | ${stoggle[gpu]} | ${smove[gpu]} |
| CPU | ${sfirst[cpu]} | ${sframe[cpu]} | ${sdisplay[cpu]} | ${sglare[cpu]} | ${stoggle[cpu]} | ${smove[cpu]} |

Session speed-up per frame: $(printf %.1f "$session_speedup")×.

Daylight coefficients (\`annual_dc::dc_bench_driver\`, \`SOLSTICE_DC_ENGINE=gpu|cpu\`): the 10,000 sensors,
MF 1, 512 paths each, seed 7, one run each; the GPU's time after a one-sensor warm-up run (kernel
compile and upload: ${dcwarm[gpu]} s), the scene upload included.

| engine | coefficients (s) |
|---|---|
| GPU | ${dcs[gpu]} |
| CPU | ${dcs[cpu]} |

Daylight-coefficient speed-up: $(printf %.1f "$dc_speedup")×.
MD
cat "$section"
echo "bench/gpu.sh: done in $(( $(date +%s) - start )) s"
