# RADIANCE 6.0a
# octree: (cd samples/office && oconv -f materials.rad office.rad sky_overcast.rad > office.oct)
# 2026-12-13T12:01:43Z, 2 cores; order: rev
rtrace -h -I -aa 0 -as 0 -ad 16384 -ab 8 -lw 1e-6 -n 2 office.oct < grid.pts | rcalc -e '$1=179*(.265*$1+.670*$2+.065*$3)'
