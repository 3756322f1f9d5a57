#!/bin/bash
# rtrace luminance references for tests/luminance.rs: each ray of rays.txt (window, desk, wall,
# ceiling and frame views in the sample office) fed REPEATS times to one rtrace without -I, so the
# repeats are independent estimates; writes ref_{sky}.txt with per ray the mean luminance (cd/m²)
# and its standard error over the repeats, and the command in the header.
# Usage: tests/data/luminance/make_reference.sh   (RADIANCE 6.0a on PATH, RAYPATH set to its lib)
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
OFFICE=$(cd "$HERE/../../../samples/office" && pwd)
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
REPEATS=8
OPTS="-h -ov -aa 0 -as 0 -ad 4096 -ab 8 -lw 1e-6"
for sky in clear overcast; do
    (cd "$OFFICE" && oconv -f materials.rad office.rad sky_$sky.rad) > "$TMP/$sky.oct"
    for _ in $(seq $REPEATS); do cat "$HERE/rays.txt"; done > "$TMP/in.txt"
    rtrace $OPTS "$TMP/$sky.oct" < "$TMP/in.txt" | rcalc -e '$1=179*(.265*$1+.670*$2+.065*$3)' > "$TMP/out.txt"
    n=$(wc -l < "$HERE/rays.txt")
    {
        echo "# $(rtrace -version)"
        echo "# (cd samples/office && oconv -f materials.rad office.rad sky_$sky.rad > office.oct)"
        echo "# rays.txt fed $REPEATS times: rtrace $OPTS office.oct | rcalc -e '\$1=179*(.265*\$1+.670*\$2+.065*\$3)'"
        echo "# per ray: mean cd/m2, standard error of the mean over the $REPEATS repeats"
        awk -v n="$n" -v r="$REPEATS" '{ i = (NR - 1) % n; s[i] += $1; q[i] += $1 * $1 }
            END { for (i = 0; i < n; i++) { m = s[i] / r; v = (q[i] / r - m * m) * r / (r - 1); if (v < 0) v = 0;
                  printf "%.6g %.3g\n", m, sqrt(v / r) } }' "$TMP/out.txt"
    } > "$HERE/ref_$sky.txt"
done
