# Sourced by tests/data/annual/make_reference.sh and bench/annual/back_reference.sh (with ROOT set
# to the repository): puts RADIANCE (pyradiance's binaries, or $SOLSTICE_RADIANCE) on PATH and
# writes, in the current folder, the daylight-coefficient octree both rcontrib runs use: the
# sample office plus a unit glow on a 360° source (skydome.rad; the ground is reinhart.cal's
# bin 0, Dz < 0) as office_dc.oct.
P="${SOLSTICE_RADIANCE:-$ROOT/.venv/lib/python3.11/site-packages/pyradiance}"
export PATH="$P/bin:$PATH" RAYPATH=".:$P/lib"
printf 'void glow skyglow\n0\n0\n4 1 1 1 0\n\nskyglow source skydome\n0\n0\n4 0 0 1 360\n' > skydome.rad
oconv -f "$ROOT/samples/office/materials.rad" "$ROOT/samples/office/office.rad" skydome.rad > office_dc.oct
