#!/bin/sh
# Vertical eye illuminance (Ev, lux) at the sample office's glare views, by RADIANCE 6.0a
# rtrace -I without the irradiance cache, for tests/render.rs. Writes ev_reference.txt:
# "name sky view Ev" per line. About a minute on 2 cores.
set -e
cd "$(dirname "$0")/../../.."
P=${P:-.venv/lib/python3.11/site-packages/pyradiance}
export PATH="$P/bin:$PATH" RAYPATH=".:$P/lib"
S=samples/office
T=$(mktemp -d)
oconv $S/materials.rad $S/office.rad $S/sky_clear.rad > $T/clear.oct
oconv $S/materials.rad $S/office.rad $S/sky_overcast.rad > $T/overcast.oct
OPTS="-I -h -aa 0 -ad 16384 -as 0 -ab 8 -lw 1e-6"
out=tests/data/render/ev_reference.txt
echo "# rtrace $OPTS at each view's -vp facing its -vd (normalised); RADIANCE 6.0a" > $out
for case in "clear_fisheye clear fisheye" "overcast_fisheye overcast fisheye" "clear_sunlit clear sunlit"; do
    set -- $case
    pt=$(python3 - "$S/views/$3.vf" <<'PY'
import sys, math
t = open(sys.argv[1]).read().split()
vp = t[t.index('-vp')+1:t.index('-vp')+4]; vd = [float(x) for x in t[t.index('-vd')+1:t.index('-vd')+4]]
n = math.sqrt(sum(x*x for x in vd))
print(' '.join(vp + ['%.9f' % (x/n) for x in vd]))
PY
)
    ev=$(echo "$pt" | rtrace $OPTS -n 2 $T/$2.oct | rcalc -e '$1=179*(.265*$1+.670*$2+.065*$3)')
    echo "$1 $2 $3 $ev" >> $out
done
cat $out
rm -r $T
