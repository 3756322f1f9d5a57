#!/bin/bash
# Single-bounce material references: writes scenes/*.rad and reference.json.
# Needs RADIANCE on PATH, e.g.
#   export P=.venv/lib/python3.11/site-packages/pyradiance
#   export PATH=$P/bin:$PATH RAYPATH=.:$P/lib
# Takes a few seconds.  All -ab 0 cases are exact (deterministic); the -I
# cases (-ab 1 -aa 0 -ad 4096 -lw 1e-5) are Monte Carlo and marked "noisy".
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
command -v rtrace >/dev/null || { echo "rtrace not on PATH" >&2; exit 1; }
exec python3 "$HERE/make_reference.py"
