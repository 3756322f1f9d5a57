#!/bin/bash
# rtrace references for the rooms of RADIANCE's mirror.rif and glass.rif (tests/radiance_rooms.rs):
# illuminance at mirror_sensors.pts and glass_sensors.pts in lux, 8 independent estimates per sensor (the list traced 8 times by
# one process, -u+). Russian roulette instead of a bounce limit (reference.md, corrections); -dr 1
# for the mirror's virtual sun (-dr 0 also written, to show what the mirror adds). Needs RADIANCE
# 6.0a on PATH, e.g.
#   P=/work/main/.venv/lib/python3.11/site-packages/pyradiance; export PATH=$P/bin:$PATH RAYPATH=.:$P/lib
set -euo pipefail
cd "$(dirname "$0")"
reference() { # octree, options, output, scene files, sensors
  N=$(grep -c . "$5")
  for run in 1 2 3 4 5 6 7 8; do cat "$5"; done \
    | rtrace $2 "$1" | rcalc -e '$1=179*(.265*$1+.670*$2+.065*$3)' > /tmp/rooms_runs.txt
  {
    echo "# rtrace $2 on $4 (8 repeats; one line per sensor: the repeats' lux)"
    for i in $(seq 1 "$N"); do awk -v n="$N" -v i="$i" 'NR % n == i % n { printf "%s ", $1 } END { print "" }' /tmp/rooms_runs.txt; done
  } > "$3"
}
OPTS="-h -I -u+ -ab 12 -lr -12 -lw 1e-5 -aa 0 -ad 4096 -as 0"
oconv room.rad mirror_end.rad > /tmp/mirror_room.oct
reference /tmp/mirror_room.oct "$OPTS -dr 1" mirror_dr1.txt "room.rad mirror_end.rad" mirror_sensors.pts
reference /tmp/mirror_room.oct "$OPTS -dr 0" mirror_dr0.txt "room.rad mirror_end.rad" mirror_sensors.pts
oconv room.rad glass_end.rad > /tmp/glass_room.oct
reference /tmp/glass_room.oct "$OPTS" glass.txt "room.rad glass_end.rad" glass_sensors.pts
