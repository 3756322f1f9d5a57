# RADIANCE 6.0a
# octree: (cd samples/office && oconv -f materials.rad ../../tests/data/deep_room/room.rad sky_clear.rad > room.oct)
# 2026-12-21T02:21:20Z, 2 cores; order: rev
rtrace -h -I -aa 0 -as 0 -ad 32768 -ab 12 -lr -12 -lw 1e-5 -n 2 room.oct < grid.pts | rcalc -e '$1=179*(.265*$1+.670*$2+.065*$3)'
