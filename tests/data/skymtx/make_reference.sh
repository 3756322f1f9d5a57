#!/bin/sh
# Regenerates the gendaymtx references in this directory with RADIANCE 6.0a (pyradiance 1.3.1):
#   sh tests/data/skymtx/make_reference.sh        (from the repository root)
# Needs the virtual environment test.sh installs (.venv with pyradiance).
set -eu
cd "$(dirname "$0")"
P=$(ls -d ../../../.venv/lib/python3*/site-packages/pyradiance | head -1)
export PATH="$P/bin:$PATH" RAYPATH=".:$P/lib"
EPW=../../../samples/office/weather/USA_NC_Greensboro.723170_TMY3.epw

gendaymtx -m 1 sample.wea > sample_m1.mtx 2>/dev/null
gendaymtx -m 1 -O1 -s -r 30 -g 0.1 0.2 0.3 -c 1 1 1 sample.wea > sample_m1_solar_sky.mtx 2>/dev/null
gendaymtx -m 1 -d sample.wea > sample_m1_sun.mtx 2>/dev/null

# Selected columns (0-based time steps) of full-year EPW matrices: one line per patch (ground
# first), the columns' "r g b" triples side by side.
columns() { # output, columns, gendaymtx options...
  out=$1; cols=$2; shift 2
  {
    echo "# gendaymtx $* USA_NC_Greensboro.723170_TMY3.epw, columns $cols"
    gendaymtx "$@" "$EPW" 2>/dev/null | awk -v cols="$cols" '
      BEGIN { n = split(cols, c, " "); for (i = 1; i <= n; i++) want[c[i]] = 1 }
      !body { if ($0 == "") body = 1; next }
      $0 == "" { print line; line = ""; t = 0; next }
      { if (t in want) line = line (line == "" ? "" : "  ") $0; t++ }'
  } > "$out"
}
columns epw_m1_solar_columns.txt "179 1908 4117 4696 6090 8508" -m 1 -O1
columns epw_m4_column.txt "1908" -m 4
