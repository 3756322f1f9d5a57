#!/bin/sh
# Regenerate the reference outputs of tests/glare.rs with the real evalglare 3.06
# (the binary shipped by pyradiance). The tests only read the *.out files; they never
# run evalglare. Run from this directory:
#
#   P=/path/to/site-packages/pyradiance PATH=$P/bin:$PATH RAYPATH=.:$P/lib sh make_reference.sh
#
# Pictures:
# - the synthetic ones are written by make_images.py (numpy):
#       python3 make_images.py
# - office.hdr is a RADIANCE rendering of samples/office (fisheye view, clear sky with
#   sun), made from the repository root with
#       oconv samples/office/materials.rad samples/office/office.rad \
#             samples/office/sky_clear.rad > /tmp/o.oct
#       rpict -vf samples/office/views/fisheye.vf -x 256 -y 256 -ab 1 -ad 256 \
#             -aa 0.2 -ps 2 /tmp/o.oct > tests/data/glare/office.hdr
#   (it is committed as the test input; re-rendering changes the references).
set -e
evalglare -v | grep -q "3.06" || { echo "need evalglare 3.06" >&2; exit 1; }
grep -v '^#' cases.tsv | while IFS='	' read -r id pic args; do
    [ -n "$id" ] || continue
    # shellcheck disable=SC2086  # the arguments are meant to split
    evalglare $args "$pic" > "$id.out"
done
