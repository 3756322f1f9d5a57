#!/bin/bash
# rtrace references for the .cal patterns (tests/cal.rs). Irradiance in lux (rcalc's
# 179·(.265R + .670G + .065B)) at the sensors of each scene:
#  - ring_reference.txt: room.rad + ringsky.rad (a glow sky with ringlight.rad's brightfunc
#    expression, seen through a roof hole of a black room): 16 independent estimates per sensor
#    (the sensor list traced 16 times by one process, -u+), ambient only (a glow is no source).
#  - lamp_reference.txt: lamp.rad (a `light` with a 2-D brightdata distribution, lamp.dat and
#    lamp.cal, in a frame turned by -rz 90), direct only; the lamp cut into 20 x 20 tiles so
#    that source subdivision (-ds 0.01, -dj 0) is exact to well below 0.1 % (the whole lamp
#    gives the same values within 0.06 %).
# Needs RADIANCE 6.0a on PATH and its library (rayinit.cal) on RAYPATH, e.g.
#   P=/work/main/.venv/lib/python3.11/site-packages/pyradiance; export PATH=$P/bin:$PATH RAYPATH=.:$P/lib
set -euo pipefail
cd "$(dirname "$0")"
LUX='$1=179*(.265*$1+.670*$2+.065*$3)'

oconv room.rad ringsky.rad > /tmp/cal_ring.oct
RING="-h -I -u+ -ab 1 -aa 0 -ad 65536 -as 0 -lw 1e-7"
N=$(grep -c . ring_sensors.pts)
for run in $(seq 16); do cat ring_sensors.pts; done | rtrace $RING /tmp/cal_ring.oct | rcalc -e "$LUX" > /tmp/cal_ring_runs.txt
{
  echo "# rtrace $RING (16 repeats; one line per sensor: the repeats' lux)"
  for i in $(seq 1 "$N"); do awk -v n="$N" -v i="$i" 'NR % n == i % n { printf "%s ", $1 } END { print "" }' /tmp/cal_ring_runs.txt; done
} > ring_reference.txt

{
  sed -n '/^void brightdata/,/^3 100/p' lamp.rad
  for i in $(seq 0 19); do for j in $(seq 0 19); do
    awk -v i="$i" -v j="$j" 'BEGIN { x0 = 1.5 + i/20; y0 = 1.5 + j/20; x1 = x0 + 1/20; y1 = y0 + 1/20;
      printf "lamp_light polygon t%d_%d 0 0 12 %g %g 3 %g %g 3 %g %g 3 %g %g 3\n", i, j, x0, y0, x0, y1, x1, y1, x1, y0 }'
  done; done
} > /tmp/cal_lamp_tiles.rad
oconv /tmp/cal_lamp_tiles.rad > /tmp/cal_lamp.oct
LAMP="-h -I -ab 0 -dj 0 -ds 0.01 -dt 0 -dc 1"
{
  echo "# rtrace $LAMP, lamp.rad cut into 20 x 20 tiles (lux per sensor)"
  rtrace $LAMP /tmp/cal_lamp.oct < lamp_sensors.pts | rcalc -e "$LUX"
} > lamp_reference.txt
