# RADIANCE 6.0a
# octree: (cd samples/office && oconv -f materials.rad office.rad blinds.rad sky_clear.rad > blinds.oct)
# 2026-12-21T00:22:51Z, 2 cores; order: rev
rtrace -h -I -aa 0 -as 0 -ad 32768 -ab 12 -lr -12 -lw 1e-5 -n 2 blinds.oct < grid.pts | rcalc -e '$1=179*(.265*$1+.670*$2+.065*$3)'
