#!/bin/bash
# RADIANCE reference illuminance for the sample office (samples/office).
#
# Usage:  tests/data/office/make_reference.sh [std|ref|noise|repeat|all] ["clear overcast"]
#         (defaults: all, both skies; `all` = std + ref + noise)
#   std    medium "rtrace standard" runs, single process, timed  -> std_{clear,overcast}.txt, timings.txt
#   ref    high-quality reference, no irradiance cache           -> ref_{clear,overcast}.txt
#   noise  the same high-quality run with the sensors in reverse order, an
#          independent estimate (RADIANCE's -aa 0 sampling sequence is keyed to
#          the ray index), giving per-sensor noise      -> ref_{clear,overcast}_rev.txt
#   repeat REPEAT (default 4) more runs of the `ref` command -> runs/ref_{sky}_r<k>.txt, then
#          ref_{sky}_mean.txt = "mean stderr n" per sensor over ref, ref_rev and the
#          repeats (combine_runs.py).  RADIANCE 6.0a seeds its sampling from the
#          clock, so repeated runs are independent estimates.
# Needs RADIANCE on PATH, e.g.
#   export P=.venv/lib/python3.11/site-packages/pyradiance
#   export PATH=$P/bin:$PATH RAYPATH=.:$P/lib
# Outputs are one illuminance value (lux) per line, in grid.pts order; each
# has a sidecar <name>.cmd with the exact command line and RADIANCE version.
# Outputs are written to <name>.part and renamed when complete.
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
ROOT=$(cd "$HERE/../../.." && pwd)
OFFICE=$ROOT/samples/office
WHAT=${1:-all}
SKIES=${2:-clear overcast}
command -v rtrace >/dev/null || { echo "rtrace not on PATH" >&2; exit 1; }
VERSION=$(rtrace -version)
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT

cd "$OFFICE"
for sky in clear overcast; do
    oconv -f materials.rad office.rad sky_$sky.rad > "$TMP/$sky.oct"
done
cp grid.pts "$TMP/grid.pts"
tac grid.pts > "$TMP/grid_rev.pts"
cd "$TMP"

LUX="rcalc -e '\$1=179*(.265*\$1+.670*\$2+.065*\$3)'"
STD_OPTS="-h -I -ab 5 -ad 2048 -as 512 -aa 0.1 -ar 256 -lw 1e-4"
REF_OPTS="-h -I -aa 0 -ad 16384 -ab 8 -lw 1e-6 -n 2"

sidecar() {  # name command
    { echo "# $VERSION"; echo "# octree: (cd samples/office && oconv -f materials.rad office.rad sky_$3.rad > office.oct)";
      echo "# sensors: samples/office/grid.pts ($(wc -l < grid.pts) lines)"; echo "# $(date -u +%Y-%m-%dT%H:%M:%SZ) on $(uname -n), $(nproc) cores";
      echo "$2"; } > "$HERE/$1.cmd"
}

run() {  # name sky opts input [post]
    local name=$1 sky=$2 opts=$3 input=$4 post=${5:-cat}
    local cmd="rtrace $opts office.oct < $input | $LUX"
    [ "$post" != cat ] && cmd="$cmd | $post"
    sidecar "$name" "$cmd" "$sky"
    local t0 t1
    t0=$(date +%s.%N)
    rtrace $opts $sky.oct < $input | rcalc -e '$1=179*(.265*$1+.670*$2+.065*$3)' | $post > "$HERE/$name.txt.part"
    t1=$(date +%s.%N)
    mv "$HERE/$name.txt.part" "$HERE/$name.txt"
    local wall
    wall=$(echo "$t1 - $t0" | bc -l)
    printf '%-22s %8.2f s  rtrace %s  (%s sensors, %s; load avg at end %s)\n' "$name" "$wall" "$opts" \
        "$(wc -l < $input)" "$VERSION" "$(cut -d' ' -f1-3 /proc/loadavg)" >> "$HERE/timings.txt"
    echo "$name done in $wall s" >&2
}

case $WHAT in
    std|all)
        for sky in $SKIES; do run std_$sky $sky "$STD_OPTS" grid.pts; done ;;&
    ref|all)
        for sky in $SKIES; do run ref_$sky $sky "$REF_OPTS" grid.pts; done ;;&
    noise|all)
        for sky in $SKIES; do run ref_${sky}_rev $sky "$REF_OPTS" grid_rev.pts tac; done ;;
    repeat)
        mkdir -p "$HERE/runs"
        for sky in $SKIES; do
            for k in $(seq 1 ${REPEAT:-4}); do run runs/ref_${sky}_r$k $sky "$REF_OPTS" grid.pts; done
            python3 "$HERE/combine_runs.py" "$HERE/ref_${sky}_mean.txt" "$HERE/ref_$sky.txt" \
                "$HERE/ref_${sky}_rev.txt" "$HERE"/runs/ref_${sky}_r*.txt
        done ;;
    std|ref|noise|all) ;;
    *) echo "unknown mode $WHAT" >&2; exit 2 ;;
esac
