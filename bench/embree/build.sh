#!/usr/bin/env bash
# Builds the Embree 3 baseline benchmark.
# Usage: bench/embree/build.sh [OUT]   (OUT defaults to bench/out/embree_bench)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo="$(cd "$here/../.." && pwd)"
OUT="${1:-${OUT:-$repo/bench/out/embree_bench}}"

# Embree 3.13 from Debian (libembree-dev pulls in libembree3-3 and TBB).
if [ ! -f /usr/include/embree3/rtcore.h ]; then
    echo "build.sh: installing libembree-dev" >&2
    SUDO=""
    [ "$(id -u)" -ne 0 ] && SUDO="sudo"
    $SUDO apt-get update
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y libembree-dev
fi

mkdir -p "$(dirname "$OUT")"
gcc -O3 -march=native -fopenmp -Wall -Wextra "$here/embree_bench.c" -lembree3 -o "$OUT"
echo "built $OUT" >&2
