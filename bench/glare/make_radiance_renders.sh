#!/bin/sh
# RADIANCE reference renders of the sample office for the glare checks: 512x512 angular
# fisheyes without the irradiance cache (-aa 0), pixel-centre rays from vwrays, traced by
# rtrace on all cores. Writes bench/out/glare/{clear_fisheye,overcast_fisheye,clear_sunlit}.hdr.
#   AD=256 sh bench/glare/make_radiance_renders.sh   (10 to 30 min per image on 2 cores)
#   RPICT=1 sh ...   rpict with the irradiance cache instead (-ab 5 -ad 1024 -aa 0.15), 1 min each
#   CASES="clear_sunlit:clear:sunlit" AD=128 sh ...   (one case)
set -e
cd "$(dirname "$0")/../.."
P=$(python3 -c 'import pyradiance,os;print(os.path.dirname(pyradiance.__file__))' 2>/dev/null || echo .venv/lib/python3.11/site-packages/pyradiance)
[ -d "$P/bin" ] || P=.venv/lib/python3.11/site-packages/pyradiance
export PATH="$P/bin:$PATH" RAYPATH=".:$P/lib"
AD=${AD:-256}
N=${N:-$(nproc)}
RES=${RES:-512}
OUT=bench/out/glare
mkdir -p $OUT
S=samples/office
oconv $S/materials.rad $S/office.rad $S/sky_clear.rad > $OUT/clear.oct
oconv $S/materials.rad $S/office.rad $S/sky_overcast.rad > $OUT/overcast.oct
render() { # name octree view
    vf=$S/views/$3.vf
    view=$(sed 's/^rvu //' $vf)
    opts="-aa 0 -ad $AD -as 0 -ab 6 -lw 1e-4"
    vwrays -ff -vf $vf -x $RES -y $RES \
        | rtrace -n $N -ff $opts $OUT/$2.oct \
        | pvalue -r -df -y $RES +x $RES \
        | getinfo -a "VIEW= $view" "rtrace $opts (vwrays -ff -vf $vf -x $RES -y $RES)" > $OUT/$1.hdr
}
# rpict with its irradiance cache, as users render (for checking metrics on RADIANCE files):
# bench/out/glare/rpict_<name>.hdr
rpict_render() { # name octree view
    rpict -vf $S/views/$3.vf -x $RES -y $RES -ab 5 -ad 1024 -as 512 -aa 0.15 -ar 256 -lw 1e-4 $OUT/$2.oct > $OUT/rpict_$1.hdr
}
CASES=${CASES:-"clear_fisheye:clear:fisheye overcast_fisheye:overcast:fisheye clear_sunlit:clear:sunlit"}
for c in $CASES; do
    if [ -n "$RPICT" ]; then rpict_render $(echo $c | tr ':' ' '); else render $(echo $c | tr ':' ' '); fi
done
ls -l $OUT/*.hdr
