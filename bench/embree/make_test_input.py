#!/usr/bin/env python3
"""Writes embree_bench inputs from an OBJ file (Python 3 stdlib only).

    make_test_input.py SCENE.obj MESH.tri RAYS.bin [-n N] [--seed S]
                       [--box x0 y0 z0 x1 y1 z1]

MESH.tri: u32 n_triangles, then n_triangles x 9 f32 (x0 y0 z0 x1 y1 z1 x2 y2 z2).
RAYS.bin: u32 n_rays, then n_rays x 6 f32 (ox oy oz dx dy dz), |d| = 1.
All little-endian. Only `v` and `f` records of the OBJ are used (faces are
fan-triangulated; `a`, `a/b`, `a//c`, `a/b/c` and negative indices accepted);
everything else (vn, vt, usemtl, o, g, s, ...) is ignored.

Ray origins are uniform in the box (default: the OBJ's bounding box scaled by
0.9 about its centre, i.e. each extent shrunk by 10%); directions are uniform
on the unit sphere. The same seed always gives the same rays.
"""
import argparse
import math
import random
import struct
import sys
from array import array


def fail(msg):
    sys.exit(f"make_test_input.py: error: {msg}")


def read_obj(path):
    """Returns (vertices as list of (x,y,z), triangles as flat array('f'))."""
    verts = []
    tris = array("f")
    try:
        f = open(path, "r", encoding="utf-8", errors="replace")
    except OSError as e:
        fail(f"cannot open OBJ file '{path}': {e.strerror}")
    with f:
        for lineno, line in enumerate(f, 1):
            parts = line.split()
            if not parts:
                continue
            if parts[0] == "v":
                try:
                    verts.append((float(parts[1]), float(parts[2]), float(parts[3])))
                except (IndexError, ValueError):
                    fail(f"{path}:{lineno}: bad vertex line: {line.strip()!r}")
            elif parts[0] == "f":
                idx = []
                for tok in parts[1:]:
                    try:
                        i = int(tok.split("/")[0])
                    except ValueError:
                        fail(f"{path}:{lineno}: bad face index {tok!r}")
                    # OBJ indices are 1-based; negative ones count back from
                    # the last vertex defined so far.
                    j = i - 1 if i > 0 else len(verts) + i
                    if i == 0 or not 0 <= j < len(verts):
                        fail(f"{path}:{lineno}: face index {i} out of range "
                             f"({len(verts)} vertices defined so far)")
                    idx.append(j)
                if len(idx) < 3:
                    fail(f"{path}:{lineno}: face with fewer than 3 vertices")
                a = verts[idx[0]]
                for k in range(1, len(idx) - 1):
                    tris.extend(a)
                    tris.extend(verts[idx[k]])
                    tris.extend(verts[idx[k + 1]])
    if not tris:
        fail(f"OBJ file '{path}' contains no faces")
    return verts, tris


def write_records(path, count, floats):
    if sys.byteorder != "little":
        floats.byteswap()
    try:
        with open(path, "wb") as out:
            out.write(struct.pack("<I", count))
            floats.tofile(out)
    except OSError as e:
        fail(f"cannot write '{path}': {e.strerror}")


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("obj", help="input OBJ file")
    p.add_argument("mesh", help="output MESH.tri")
    p.add_argument("rays", help="output RAYS.bin")
    p.add_argument("-n", "--n-rays", dest="n_rays", type=int, default=1_000_000,
                   help="number of rays (default 1000000)")
    p.add_argument("--seed", type=int, default=1, help="random seed (default 1)")
    p.add_argument("--box", type=float, nargs=6, metavar=("X0", "Y0", "Z0", "X1", "Y1", "Z1"),
                   help="ray-origin box (default: OBJ bounding box shrunk by 10%%)")
    a = p.parse_args()
    if a.n_rays < 1 or a.n_rays > 0xFFFFFFFF:
        fail("--n-rays must be in 1..2^32-1")

    verts, tris = read_obj(a.obj)
    n_tri = len(tris) // 9
    write_records(a.mesh, n_tri, tris)

    if a.box:
        lo, hi = a.box[:3], a.box[3:]
        if any(l > h for l, h in zip(lo, hi)):
            fail("--box needs x0<=x1, y0<=y1, z0<=z1")
    else:
        blo = [min(v[k] for v in verts) for k in range(3)]
        bhi = [max(v[k] for v in verts) for k in range(3)]
        c = [(l + h) / 2 for l, h in zip(blo, bhi)]
        half = [0.9 * (h - l) / 2 for l, h in zip(blo, bhi)]
        lo = [ci - hi_ for ci, hi_ in zip(c, half)]
        hi = [ci + hi_ for ci, hi_ in zip(c, half)]

    rng = random.Random(a.seed)
    u = rng.random
    rays = array("f", bytes(4 * 6 * a.n_rays))
    ex, ey, ez = hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]
    two_pi = 2.0 * math.pi
    for i in range(a.n_rays):
        z = 2.0 * u() - 1.0                 # uniform on the sphere:
        phi = two_pi * u()                  # z uniform in [-1,1], phi in [0,2pi)
        r = math.sqrt(max(0.0, 1.0 - z * z))
        b = 6 * i
        rays[b] = lo[0] + ex * u()
        rays[b + 1] = lo[1] + ey * u()
        rays[b + 2] = lo[2] + ez * u()
        rays[b + 3] = r * math.cos(phi)
        rays[b + 4] = r * math.sin(phi)
        rays[b + 5] = z
    write_records(a.rays, a.n_rays, rays)
    print(f"{a.mesh}: {n_tri} triangles; {a.rays}: {a.n_rays} rays, origins in "
          f"[{lo[0]:g},{hi[0]:g}]x[{lo[1]:g},{hi[1]:g}]x[{lo[2]:g},{hi[2]:g}], seed {a.seed}",
          file=sys.stderr)


if __name__ == "__main__":
    main()
