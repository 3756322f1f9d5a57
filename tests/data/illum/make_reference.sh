#!/bin/bash
# References for the illum tests (tests/illum.rs, issue 18). Needs RADIANCE 6.0a on PATH, e.g.
#   R=/work/main/.venv/lib/python3.11/site-packages/pyradiance; export PATH=$R/bin:$PATH RAYPATH=.:$R/lib
# For each sky (sky_sun.rad: CIE clear + sun; sky_overcast.rad: CIE overcast):
#  1. mkillum turns the window pane (window.rad) into an illum with glass_mat as its alternate:
#     illum_<sky>.rad with `d=0` (a uniform, diffuse source: no distribution, no .cal), and
#     illum_<sky>_dist.rad + illum_<sky>_dist.dat with mkillum's default distribution (brightdata
#     with illum.cal, for the test that needs helper cal's patterns). mkillum's rays leave the sun
#     out (they see `light` sources black); the sun reaches the room through the alternate glass.
#  2. rtrace -I at sensors.pts on room.rad + illum_<sky>.rad + sky (reference_<sky>.txt), and
#     on illum_<sky>_dist.rad instead (reference_<sky>_dist.txt): lux (rcalc's
#     179·(.265R + .670G + .065B)), 16 estimates per sensor. rtrace has no seed option and each
#     process repeats one random sequence, so the 16 estimates are the sensor list traced 16
#     times in a row by one process (-u+: each repeat draws new numbers).
#     Unbiased settings (reference.md): no irradiance cache (-aa 0), Russian roulette (-lr -12
#     -lw 1e-5), -as 0, -dt 0 (every source sample traced); -dj 0.7 so the sun is a disc as
#     Solstice samples it, -ds 0.05 so the illum's subdivision is fine.
#  3. rtrace -ov view rays (view_rays.txt) that look at the window from inside: the sky and ground
#     seen through the glass (the illum's alternate), radiance in W/sr/m² (RGB), 16 repeats.
set -euo pipefail
cd "$(dirname "$0")"
W=$(mktemp -d)
# The octrees stay here under fixed names: mkillum writes the octree's name into its output.
trap 'rm -rf "$W" orig.oct ill.oct' EXIT
MKOPTS="-ab 1 -ad 1024 -aa 0 -lw 1e-4"
OPTS="-h -u+ -ab 12 -lr -12 -lw 1e-5 -aa 0 -ad 8192 -as 0 -dt 0 -dj 0.7 -ds 0.05"
N=$(grep -c . sensors.pts)
NV=$(grep -c . view_rays.txt)
for sky in sun overcast; do
  oconv room.rad window.rad sky_$sky.rad > orig.oct
  { echo "#@mkillum m=illum_$sky d=0 s=65536 c=a"; cat window.rad; } \
    | mkillum $MKOPTS orig.oct > illum_$sky.rad
  { echo "#@mkillum m=illumd_$sky f=illum_${sky}_dist c=a"; cat window.rad; } \
    | mkillum $MKOPTS orig.oct > illum_${sky}_dist.rad
  for variant in "" _dist; do
    oconv room.rad illum_$sky$variant.rad sky_$sky.rad > ill.oct
    for run in $(seq 16); do cat sensors.pts; done \
      | rtrace -I $OPTS ill.oct | rcalc -e '$1=179*(.265*$1+.670*$2+.065*$3)' > "$W/runs.txt"
    {
      echo "# rtrace -I $OPTS on room.rad illum_$sky$variant.rad sky_$sky.rad (16 repeats; one line per sensor: the repeats' lux)"
      for i in $(seq 1 "$N"); do awk -v n="$N" -v i="$i" 'NR % n == i % n { printf "%s ", $1 } END { print "" }' "$W/runs.txt"; done
    } > reference_$sky$variant.txt
  done
  oconv room.rad illum_$sky.rad sky_$sky.rad > ill.oct
  for run in $(seq 16); do cat view_rays.txt; done \
    | rtrace -ov $OPTS ill.oct | rcalc -e '$1=(.265*$1+.670*$2+.065*$3)' > "$W/vruns.txt"
  {
    echo "# rtrace -ov $OPTS on room.rad illum_$sky.rad sky_$sky.rad, rays view_rays.txt (16 repeats; one line per ray: .265R+.670G+.065B in W/sr/m²)"
    for i in $(seq 1 "$NV"); do awk -v n="$NV" -v i="$i" 'NR % n == i % n { printf "%s ", $1 } END { print "" }' "$W/vruns.txt"; done
  } > view_$sky.txt
done
