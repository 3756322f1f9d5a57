# RADIANCE 6.0a
# octree: (cd samples/office && oconv -f materials.rad office.rad blinds.rad sky_clear.rad > blinds.oct)
# 2026-12-20T23:47:20Z, 2 cores; order: fwd
rtrace -h -I -aa 0 -as 0 -ad 16384 -ab 8 -lw 1e-6 -n 2 blinds.oct < grid.pts | rcalc -e '$1=179*(.265*$1+.670*$2+.065*$3)'
