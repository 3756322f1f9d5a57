# RADIANCE 6.0a
# octree: (cd tests/data/honeybee && oconv -f sky_clear.rad model/scene/shades.mat model/scene/shades.rad model/scene/envelope.mat model/scene/envelope.rad model/aperture/aperture.mat model/aperture/aperture.rad model/aperture_group/EastPane..black.rad > scene.oct)
# 2026-12-20T20:19:54Z, 2 cores; order: fwd
rtrace -h -I -aa 0 -as 0 -ad 16384 -ab 8 -lw 1e-6 -n 2 scene.oct < model/grid/Office.pts | rcalc -e '$1=179*(.265*$1+.670*$2+.065*$3)'
# 29.317717770 s wall, load 4.62
