# RADIANCE 6.0a
# octree: (cd samples/office && oconv -f materials.rad office.rad sky_overcast.rad > office.oct)
# sensors: samples/office/grid.pts (160 lines)
# 2026-12-13T10:55:55Z on vm, 2 cores
rtrace -h -I -ab 5 -ad 2048 -as 512 -aa 0.1 -ar 256 -lw 1e-4 office.oct < grid.pts | rcalc -e '$1=179*(.265*$1+.670*$2+.065*$3)'
