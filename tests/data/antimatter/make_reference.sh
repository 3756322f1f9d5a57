#!/bin/bash
# rtrace reference for the antimatter window (tests/antimatter.rs): illuminance at sensors.pts in
# lux (rcalc's 179·(.265R + .670G + .065B)), 8 independent estimates per sensor. rtrace has no
# seed option and each process repeats one random sequence, so the 8 estimates are the sensor
# list traced 8 times in a row by one process (-u+: each repeat draws new numbers).
# Needs RADIANCE 6.0a on PATH, e.g.
#   P=/work/main/.venv/lib/python3.11/site-packages/pyradiance; export PATH=$P/bin:$PATH RAYPATH=.:$P/lib
# Unbiased settings (reference.md, corrections): no irradiance cache, Russian roulette, -as 0;
# -dj 0.7 so the sun is a disc as Solstice samples it (no sensor lies in a penumbra anyway).
set -euo pipefail
cd "$(dirname "$0")"
oconv window.rad sky.rad > /tmp/antimatter_window.oct
OPTS="-h -I -u+ -ab 12 -lr -12 -lw 1e-5 -aa 0 -ad 16384 -as 0 -dj 0.7 -ds 0.05"
N=$(grep -c . sensors.pts)
for run in 1 2 3 4 5 6 7 8; do cat sensors.pts; done \
  | rtrace $OPTS /tmp/antimatter_window.oct | rcalc -e '$1=179*(.265*$1+.670*$2+.065*$3)' > /tmp/am_runs.txt
{
  echo "# rtrace $OPTS (8 repeats; one line per sensor: the repeats' lux)"
  for i in $(seq 1 "$N"); do awk -v n="$N" -v i="$i" 'NR % n == i % n { printf "%s ", $1 } END { print "" }' /tmp/am_runs.txt; done
} > reference.txt

# One ray aimed at the sunlit sill (a cut face), -ab 0: radiance (W/sr/m²) with the eraser's
# first modifier wall_mat, and with `void` first (no cut faces).
sed 's/antimatter wall_eraser 1 wall_mat/antimatter wall_eraser 2 void wall_mat/' window.rad > /tmp/antimatter_void.rad
oconv /tmp/antimatter_void.rad sky.rad > /tmp/antimatter_void.oct
{
  echo "# rtrace -h -ab 0 -ov, ray 2 4.5 1.7 0 1 -1: window.rad, then with 'void' first (red channel)"
  echo "2 4.5 1.7 0 1 -1" | rtrace -h -ab 0 -ov /tmp/antimatter_window.oct | cut -f1
  echo "2 4.5 1.7 0 1 -1" | rtrace -h -ab 0 -ov /tmp/antimatter_void.oct | cut -f1
} > sill_ray.txt
