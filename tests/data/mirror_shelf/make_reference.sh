#!/bin/bash
# rtrace reference for the mirror light shelf (tests/mirror_shelf.rs): illuminance at sensors.pts
# in lux, 8 independent estimates per sensor (the list traced 8 times by one process, -u+; rtrace
# has no seed option). -dr 1: one mirror relay, the virtual sun of the shelf (the issue's
# `rtrace -dr 1 -ab 8 -aa 0`, with Russian roulette instead of -ab 8's truncation: reference.md,
# corrections). Also written: the same with -dr 0 (no virtual sources), to show what the mirror
# adds. Needs RADIANCE 6.0a on PATH, e.g.
#   P=/work/main/.venv/lib/python3.11/site-packages/pyradiance; export PATH=$P/bin:$PATH RAYPATH=.:$P/lib
set -euo pipefail
cd "$(dirname "$0")"
python3 make_scene.py
oconv shelf.rad sky.rad > /tmp/mirror_shelf.oct
N=$(grep -c . sensors.pts)
for dr in 1 0; do
  OPTS="-h -I -u+ -dr $dr -ab 12 -lr -12 -lw 1e-5 -aa 0 -ad 16384 -as 0 -dj 0.7 -ds 0.05"
  for run in 1 2 3 4 5 6 7 8; do cat sensors.pts; done \
    | rtrace $OPTS /tmp/mirror_shelf.oct | rcalc -e '$1=179*(.265*$1+.670*$2+.065*$3)' > /tmp/shelf_runs.txt
  {
    echo "# rtrace $OPTS (8 repeats; one line per sensor: the repeats' lux)"
    for i in $(seq 1 "$N"); do awk -v n="$N" -v i="$i" 'NR % n == i % n { printf "%s ", $1 } END { print "" }' /tmp/shelf_runs.txt; done
  } > "reference_dr$dr.txt"
done

# The shelf's mirror with an alternate material (wall_mat): rays not aimed at the sun's image see
# a diffuse shelf; the image still lights the ceiling.
sed 's/^void mirror shelf_mirror 0 0 3/void mirror shelf_mirror 1 wall_mat 0 3/' shelf.rad > /tmp/shelf_alt.rad
oconv /tmp/shelf_alt.rad sky.rad > /tmp/mirror_shelf_alt.oct
OPTS="-h -I -u+ -dr 1 -ab 12 -lr -12 -lw 1e-5 -aa 0 -ad 16384 -as 0 -dj 0.7 -ds 0.05"
for run in 1 2 3 4 5 6 7 8; do cat sensors.pts; done \
  | rtrace $OPTS /tmp/mirror_shelf_alt.oct | rcalc -e '$1=179*(.265*$1+.670*$2+.065*$3)' > /tmp/shelf_runs.txt
{
  echo "# shelf_mirror with alternate wall_mat; rtrace $OPTS (8 repeats; one line per sensor)"
  for i in $(seq 1 "$N"); do awk -v n="$N" -v i="$i" 'NR % n == i % n { printf "%s ", $1 } END { print "" }' /tmp/shelf_runs.txt; done
} > reference_alternate.txt
