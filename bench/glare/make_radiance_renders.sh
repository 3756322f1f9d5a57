#!/bin/sh
# RADIANCE reference renders of the sample office for the glare checks: 512x512 angular
# fisheyes without the irradiance cache (-aa 0), pixel-centre rays from vwrays, traced by
# rtrace on all cores. Writes bench/out/glare/{clear_fisheye,overcast_fisheye,clear_sunlit}.hdr.
#   AD=256 sh bench/glare/make_radiance_renders.sh      (about 5 min per image on 2 cores)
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
render clear_fisheye clear fisheye
render overcast_fisheye overcast fisheye
render clear_sunlit clear sunlit
ls -l $OUT/*.hdr
