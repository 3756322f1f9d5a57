#!/usr/bin/env python3
"""Regenerate the RADIANCE reference data used by tests/sky.rs.

Runs the RADIANCE 6.0a binaries that pyradiance installs (gensky, gendaylit,
oconv, rtrace) and writes tests/data/sky/reference.txt.  The tests never run
RADIANCE; they only read that file.

Usage (from the crate root):
    python3 tests/data/sky/make_reference.py

For every case the file holds the exact command, gensky/gendaylit's stdout, and
the sky brightness function evaluated by rtrace at fixed directions.  The
evaluation scene is the program output followed by

    skyfunc glow sky_glow 0 0 4 1 1 1 0
    sky_glow source sky 0 0 4 0 0 1 180
    sky_glow source ground 0 0 4 0 0 -1 180

and each value is the red channel of `rtrace -h -ov -ab 0` for a ray from the
origin in that direction (directions within 2 degrees of the sun are skipped so
the solar disc never answers instead of the sky).
"""

import math
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", "..", ".."))
PYRAD = os.path.join(ROOT, ".venv/lib/python3.11/site-packages/pyradiance")
ENV = dict(os.environ)
ENV["PATH"] = os.path.join(PYRAD, "bin") + os.pathsep + ENV.get("PATH", "")
ENV["RAYPATH"] = "." + os.pathsep + os.path.join(PYRAD, "lib")

# (name, command line).  Dates, latitudes (north, south, high), times, and
# every sky type / input form the Rust port supports.
CASES = [
    # gensky: clear, with and without sun
    ("gs_clear_boston", "gensky 3 21 10 +s -a 42.36 -o 71.06 -m 75"),
    ("gs_clear_nosun", "gensky 6 21 14:30 -s -a 42.36 -o 71.06 -m 75"),
    ("gs_clear_default_site", "gensky 7 4 16"),
    ("gs_clear_turbid", "gensky 8 15 9.5 +s -t 5.5 -a 37.8 -o 122.4 -m 120"),
    ("gs_clear_sydney", "gensky 1 15 11 +s -a -33.87 -o -151.21 -m -150"),
    ("gs_clear_tromso", "gensky 6 21 23 +s -a 69.65 -o -18.96 -m -15"),
    ("gs_clear_tz_edt", "gensky 9 1 10:30EDT +s -a 40.7 -o 74.0"),
    ("gs_clear_tz_cet", "gensky 4 10 8CET -a 48.1 -o -11.6 -m 0"),
    ("gs_clear_solar_time", "gensky 5 5 +13 +s -a 30 -o 90 -m 90"),
    ("gs_clear_zenith_clamp", "gensky 6 21 12 +s -a 23.4 -o 0 -m 0"),
    ("gs_clear_low_sun", "gensky 12 21 8.3 +s -a 51.5 -o 0.1 -m 0"),
    ("gs_clear_year", "gensky 3 21 10 +s -a 42.36 -o 71.06 -m 75 -y 2024"),
    ("gs_clear_year_south", "gensky 11 2 15 +s -a -23.5 -o 46.6 -m 45 -y 1999"),
    ("gs_clear_ang", "gensky -ang 35 -40 +s"),
    ("gs_clear_ang_ground", "gensky -ang 60 120 +s -g 0.35"),
    ("gs_clear_night", "gensky 3 21 22 +s -a 42.36 -o 71.06 -m 75"),
    # gensky: intermediate
    ("gs_inter_sun", "gensky 3 21 10 +i -a 42.36 -o 71.06 -m 75"),
    ("gs_inter_nosun", "gensky 10 3 15 -i -a 52.5 -o -13.4 -m -15"),
    ("gs_inter_south", "gensky 7 1 9 +i -a -37.8 -o -144.9 -m -150"),
    # gensky: overcast and uniform
    ("gs_overcast", "gensky 3 21 10 -c -a 42.36 -o 71.06 -m 75"),
    ("gs_overcast_ground", "gensky 12 1 12 -c -g 0.1 -a 60 -o -25 -m -30"),
    ("gs_uniform", "gensky 6 1 15 -u -a 42.36 -o 71.06 -m 75"),
    # gensky: explicit brightness forms
    ("gs_B_overcast", "gensky 3 21 10 -c -B 120 -a 42.36 -o 71.06 -m 75"),
    ("gs_B_clear", "gensky 3 21 10 +s -B 80 -a 42.36 -o 71.06 -m 75"),
    ("gs_b_inter", "gensky 3 21 10 +i -b 25 -a 42.36 -o 71.06 -m 75"),
    ("gs_R_clear", "gensky 3 21 10 +s -R 600 -a 42.36 -o 71.06 -m 75"),
    ("gs_r_clear", "gensky 3 21 10 +s -r 5e6 -B 90 -a 42.36 -o 71.06 -m 75"),
    ("gs_r_zero", "gensky 3 21 10 +s -r 0 -a 42.36 -o 71.06 -m 75"),
    ("gs_R_uniform", "gensky 6 21 12 -u -B 100 -R 500"),
    # gendaylit: -W, -G, -L, -E, -P
    ("gd_W_boston", "gendaylit 3 21 10 -a 42.36 -o 71.06 -m 75 -W 800 100"),
    ("gd_W_overcastlike", "gendaylit 3 21 13 -a 42.36 -o 71.06 -m 75 -W 0 250"),
    ("gd_W_thin", "gendaylit 3 21 13 -a 42.36 -o 71.06 -m 75 -W 40 300"),
    ("gd_W_clear_noon", "gendaylit 6 21 12 -a 40 -o 105 -m 105 -W 900 80"),
    ("gd_W_nosun", "gendaylit 6 21 12 -a 40 -o 105 -m 105 -W 900 80 -s"),
    ("gd_W_O1", "gendaylit 9 10 15 -a 35 -o 120 -m 120 -W 500 150 -O 1"),
    ("gd_W_O2", "gendaylit 9 10 15 -a 35 -o 120 -m 120 -W 500 150 -O 2"),
    ("gd_W_sydney", "gendaylit 1 10 16 -a -33.87 -o -151.21 -m -150 -W 650 140"),
    ("gd_W_tromso", "gendaylit 6 21 22 -a 69.65 -o -18.96 -m -15 -W 300 60"),
    ("gd_W_lowsun", "gendaylit 12 21 9 -a 51.5 -o 0.1 -m 0 -W 200 40"),
    ("gd_W_dew", "gendaylit 4 20 11 -a 45 -o 75 -m 75 -W 700 120 -d 18"),
    ("gd_W_year", "gendaylit 3 21 10 -a 42.36 -o 71.06 -m 75 -W 800 100 -y 2023"),
    ("gd_W_ground", "gendaylit 5 5 14 -a 45 -o 0 -m 0 -W 600 120 -g 0.3"),
    ("gd_W_interval", "gendaylit 3 21 6.1 -a 42.36 -o 71.06 -m 75 -W 50 30 -i 60"),
    ("gd_W_bin1", "gendaylit 3 21 11 -a 42.36 -o 71.06 -m 75 -W 5 200"),
    ("gd_G", "gendaylit 8 1 13 -a 48 -o -11 -m -15 -G 450 130"),
    ("gd_L", "gendaylit 8 1 13 -a 48 -o -11 -m -15 -L 70000 18000"),
    ("gd_L_overcastlike", "gendaylit 11 11 11 -a 48 -o -11 -m -15 -L 0 25000"),
    ("gd_E", "gendaylit 8 1 13 -a 48 -o -11 -m -15 -E 600"),
    ("gd_P_clear", "gendaylit 6 1 10 -a 38 -o 9 -m 0 -P 6.5 0.15"),
    ("gd_P_overcast", "gendaylit 6 1 10 -a 38 -o 9 -m 0 -P 1.0 0.3"),
    ("gd_P_inter", "gendaylit 6 1 10 -a 38 -o 9 -m 0 -P 2.2 0.25"),
    ("gd_ang_W", "gendaylit -ang 30 20 -W 500 120"),
    ("gd_ang_P", "gendaylit -ang 55 -90 -P 4 0.2"),
    # gendaylit error skies
    ("gd_night", "gendaylit 3 21 2 -a 42.36 -o 71.06 -m 75 -W 800 100"),
    ("gd_zero", "gendaylit 3 21 12 -a 42.36 -o 71.06 -m 75 -W 0 0"),
    ("gd_toobright", "gendaylit 3 21 12 -a 42.36 -o 71.06 -m 75 -W 1500 100"),
    ("gd_high_delta_lowsun", "gendaylit -ang 3 0 -P 1.2 0.6"),
    ("gd_bpositive", "gendaylit -ang 80 0 -P 3.5 0.05"),
    ("gd_bpositive_clear", "gendaylit 12 21 15 -a 40 -o 105 -m 105 -P 8 0.5"),
    ("gd_zero_direct_efficacy", "gendaylit -ang 2 30 -W 3 60"),
    ("gd_polar_night", "gendaylit 12 21 12 -a 78 -o -15 -m -15 -W 0 10"),
    ("gd_solar_time_year", "gendaylit 10 5 +14.5 -a 41.9 -o -12.5 -m -15 -y 2010 -W 400 200"),
    ("gs_solar_time_year", "gensky 10 5 +14.5 -a 41.9 -o -12.5 -m -15 -y 2010 +i"),
]


def directions():
    """Fixed probe directions: a zenith/azimuth grid plus horizon, near-horizon
    (0 < Dz < 0.01, where the formulas switch branch) and ground rays."""
    out = [(0.0, 0.0, 1.0)]
    for alt in (80, 60, 45, 30, 15, 5, 1, 0.3, 0.0, -0.3, -5, -45):
        for az in range(0, 360, 45):
            a, z = math.radians(alt), math.radians(az + 10)
            out.append((math.cos(a) * math.sin(z), math.cos(a) * math.cos(z), math.sin(a)))
    out.append((0.0, 0.0, -1.0))
    return out


def run(cmd, stdin=None, cwd=None):
    res = subprocess.run(cmd, input=stdin, capture_output=True, text=True,
                         env=ENV, cwd=cwd, shell=isinstance(cmd, str))
    if res.returncode != 0:
        raise RuntimeError(f"{cmd!r} failed: {res.stderr}")
    return res.stdout


def sun_dir(text):
    lines = text.splitlines()
    for i, l in enumerate(lines):
        if l.startswith("solar source sun"):
            v = [float(x) for x in lines[i + 3].split()[1:4]]
            return v
    return None


def evaluate(text, tmp):
    scene = os.path.join(tmp, "sky.rad")
    with open(scene, "w") as f:
        f.write(text)
        f.write("\nskyfunc glow sky_glow 0 0 4 1 1 1 0\n")
        f.write("sky_glow source sky 0 0 4 0 0 1 180\n")
        f.write("sky_glow source ground 0 0 4 0 0 -1 180\n")
    octree = os.path.join(tmp, "sky.oct")
    with open(octree, "wb") as f:
        f.write(subprocess.run(["oconv", scene], capture_output=True, env=ENV,
                               check=True).stdout)
    sun = sun_dir(text)
    dirs = []
    for d in directions():
        if sun is not None:
            c = sum(a * b for a, b in zip(d, sun))
            if c > math.cos(math.radians(2.0)):
                continue
        dirs.append(d)
    rays = "".join(f"0 0 0 {d[0]:.9f} {d[1]:.9f} {d[2]:.9f}\n" for d in dirs)
    out = run(["rtrace", "-h", "-ov", "-ab", "0", octree], stdin=rays)
    vals = [float(l.split()[0]) for l in out.splitlines() if l.strip()]
    assert len(vals) == len(dirs), (len(vals), len(dirs))
    return list(zip(dirs, vals))


def main():
    dest = os.path.join(HERE, "reference.txt")
    with tempfile.TemporaryDirectory() as tmp, open(dest, "w") as out:
        out.write("# RADIANCE 6.0a reference data for solstice::sky; "
                  "generated by tests/data/sky/make_reference.py\n")
        for name, cmd in CASES:
            text = run(cmd, cwd=tmp)
            out.write(f"=== {name}\n")
            out.write(f"command: {cmd}\n")
            out.write("--- output\n")
            out.write(text)
            if not text.endswith("\n"):
                out.write("\n")
            out.write("--- eval (rtrace -h -ov -ab 0: Dx Dy Dz value)\n")
            for d, v in evaluate(text, tmp):
                out.write(f"{d[0]:.9f} {d[1]:.9f} {d[2]:.9f} {v:.6e}\n")
            out.write("=== end\n")
    print(f"wrote {dest}", file=sys.stderr)


if __name__ == "__main__":
    main()
