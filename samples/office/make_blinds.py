#!/usr/bin/env python3
"""Writes blinds.rad: exterior horizontal blinds in front of the sample office's window.

20 slats, 8 cm deep, 0.5 mm thick faces, tilted 30 degrees (outer edge down), spaced 8 cm from
z = 0.94 m to 2.46 m, spanning the opening (x 0.3 to 3.3 m) 3 cm outside the facade (y = -0.23 m).
Each slat is one polygon (RADIANCE's plastic is two-sided, so it is opaque both ways).
Run: python3 make_blinds.py  (stdlib only). Load it after materials.rad and office.rad; the
tests and benchmarks put it on its own layer (the "exterior shading layer").
"""
import math

DEPTH, TILT, SPACING = 0.08, math.radians(30.0), 0.08
X0, X1, Y_FACADE = 0.3, 3.3, -0.23
Z_BOTTOM, Z_TOP = 0.94, 2.46

def polygon(name, pts):
    coords = "\n".join(f"  {x:.5f} {y:.5f} {z:.5f}" for x, y, z in pts)
    return f"blind_slat polygon {name}\n0\n0\n{3 * len(pts)}\n{coords}\n"

out = ["# Exterior horizontal blinds for the sample office (written by make_blinds.py)\n",
       "void plastic blind_slat\n0\n0\n5 0.6 0.6 0.6 0 0\n"]
n = int(round((Z_TOP - Z_BOTTOM) / SPACING)) + 1
for i in range(n):
    z = Z_BOTTOM + i * SPACING
    # inner edge at the facade, outer edge DEPTH further south and lower by the tilt
    yi, zi = Y_FACADE, z
    yo, zo = Y_FACADE - DEPTH * math.cos(TILT), z - DEPTH * math.sin(TILT)
    top = [(X0, yi, zi), (X0, yo, zo), (X1, yo, zo), (X1, yi, zi)]
    # wind it so that its normal points up
    ax = (top[1][0] - top[0][0], top[1][1] - top[0][1], top[1][2] - top[0][2])
    bx = (top[3][0] - top[0][0], top[3][1] - top[0][1], top[3][2] - top[0][2])
    nz = ax[0] * bx[1] - ax[1] * bx[0]
    if nz < 0:
        top = top[::-1]
    out.append(polygon(f"slat{i}.top", top))
open("blinds.rad", "w").write("\n".join(out))
print(f"wrote blinds.rad: {n} slats")
