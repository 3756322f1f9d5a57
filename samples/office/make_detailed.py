#!/usr/bin/env python3
"""Write office_detailed.obj: the sample office with finely tessellated
furniture, for ray-throughput benchmarks (stdlib only; generated on demand,
not committed).

Usage:  python3 make_detailed.py [--detail K] [output.obj]   (default: office_detailed.obj here)

--detail K multiplies every curved part's tessellation by K in both directions (about K² times
the triangles: K = 3 gives about 2 million, the scale benchmark's scene).

Adds to the base office of make_office.py (same materials, see office.mtl):
  - six office chairs (tessellated seat cushion, backrest, gas-lift column,
    five-star base, spherical casters),
  - six pendant lamps (tessellated spheres on thin cords),
  - suspended ceiling panels (0.6 m grid, bevelled edges),
  - an exterior brise-soleil of curved, venetian-like horizontal fins in front
    of the window.
Prints the triangle count (over 150k).
"""
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import make_office as mo  # noqa: E402

# Tessellation multiplier of every curved part (--detail).
DETAIL = 1


def _norm(v):
    l = math.sqrt(v[0] ** 2 + v[1] ** 2 + v[2] ** 2)
    return (v[0] / l, v[1] / l, v[2] / l)


def quad_tris(s, mat, name, a, b, c, d_, outward):
    """Two triangles a-b-c, a-c-d oriented so that their normal has positive dot with `outward`."""
    s.add(mat, name, [a, b, c], outward)
    s.add(mat, name, [a, c, d_], outward)


def sphere(s, mat, name, c, r, nu, nv):
    nu, nv = nu * DETAIL, nv * DETAIL
    def p(i, j):
        th = math.pi * j / nv
        ph = 2 * math.pi * i / nu
        return (c[0] + r * math.sin(th) * math.cos(ph), c[1] + r * math.sin(th) * math.sin(ph),
                c[2] + r * math.cos(th))
    for j in range(nv):
        for i in range(nu):
            a, b, cc, d_ = p(i, j), p(i + 1, j), p(i + 1, j + 1), p(i, j + 1)
            mid = [(a[k] + cc[k]) / 2 - c[k] for k in range(3)]
            if j == 0:
                s.add(mat, name, [a, cc, d_], mid)
            elif j == nv - 1:
                s.add(mat, name, [a, b, cc], mid)
            else:
                quad_tris(s, mat, name, a, b, cc, d_, mid)


def cylinder_z(s, mat, name, cx, cy, z0, z1, r, nseg, nrings=1, caps=True, r1=None):
    """Vertical cylinder (or cone frustum if r1 given), side split into `nrings` bands."""
    nseg, nrings = nseg * DETAIL, nrings * DETAIL
    r1 = r if r1 is None else r1
    for k in range(nrings):
        za, zb = z0 + (z1 - z0) * k / nrings, z0 + (z1 - z0) * (k + 1) / nrings
        ra, rb = r + (r1 - r) * k / nrings, r + (r1 - r) * (k + 1) / nrings
        for i in range(nseg):
            p0, p1 = 2 * math.pi * i / nseg, 2 * math.pi * (i + 1) / nseg
            a = (cx + ra * math.cos(p0), cy + ra * math.sin(p0), za)
            b = (cx + ra * math.cos(p1), cy + ra * math.sin(p1), za)
            c = (cx + rb * math.cos(p1), cy + rb * math.sin(p1), zb)
            d_ = (cx + rb * math.cos(p0), cy + rb * math.sin(p0), zb)
            pm = (p0 + p1) / 2
            quad_tris(s, mat, name, a, b, c, d_, (math.cos(pm), math.sin(pm), 0))
    if caps:
        for z, rr, sign in ((z0, r, -1), (z1, r1, 1)):
            for i in range(nseg):
                p0, p1 = 2 * math.pi * i / nseg, 2 * math.pi * (i + 1) / nseg
                s.add(mat, name, [(cx, cy, z), (cx + rr * math.cos(p0), cy + rr * math.sin(p0), z),
                                  (cx + rr * math.cos(p1), cy + rr * math.sin(p1), z)], (0, 0, sign))


def rounded_cushion(s, mat, name, cx, cy, z0, z1, r, nseg, nrings):
    """Seat cushion: a cylinder whose top edge is rounded (quarter torus) and top disc is tessellated."""
    nseg, nrings = nseg * DETAIL, nrings * DETAIL
    e = (z1 - z0) * 0.5
    cylinder_z(s, mat, name, cx, cy, z0, z1 - e, r, nseg, 2, caps=False)
    # bottom disc
    for i in range(nseg):
        p0, p1 = 2 * math.pi * i / nseg, 2 * math.pi * (i + 1) / nseg
        s.add(mat, name, [(cx, cy, z0), (cx + r * math.cos(p0), cy + r * math.sin(p0), z0),
                          (cx + r * math.cos(p1), cy + r * math.sin(p1), z0)], (0, 0, -1))
    # rounded rim: rings from angle 0 (side) to 90 deg (top)
    rings = []
    for k in range(nrings + 1):
        a = 0.5 * math.pi * k / nrings
        rings.append((r - e + e * math.cos(a), z1 - e + e * math.sin(a)))
    # top disc rings inward
    for k in range(1, nrings + 1):
        rings.append(((r - e) * (1 - k / nrings), z1))
    for k in range(len(rings) - 1):
        (ra, za), (rb, zb) = rings[k], rings[k + 1]
        for i in range(nseg):
            p0, p1 = 2 * math.pi * i / nseg, 2 * math.pi * (i + 1) / nseg
            a = (cx + ra * math.cos(p0), cy + ra * math.sin(p0), za)
            b = (cx + ra * math.cos(p1), cy + ra * math.sin(p1), za)
            c = (cx + rb * math.cos(p1), cy + rb * math.sin(p1), zb)
            d_ = (cx + rb * math.cos(p0), cy + rb * math.sin(p0), zb)
            pm = (p0 + p1) / 2
            ang = 0.5 * math.pi * min(k + 0.5, nrings) / nrings
            out = (math.cos(pm) * math.cos(ang), math.sin(pm) * math.cos(ang), math.sin(ang))
            if rb < 1e-9:
                s.add(mat, name, [a, b, c], (0, 0, 1))
            else:
                quad_tris(s, mat, name, a, b, c, d_, out)


def curved_panel(s, mat, name, cx, cy, z0, z1, width, radius, facing, nu, nv, thick=0.03):
    """Chair backrest: a cylindrical shell segment (both faces + rim), concave towards `facing` (+1/-1 in y)."""
    nu, nv = nu * DETAIL, nv * DETAIL
    half = width / 2 / radius  # half angle
    for side, off in ((1, 0.0), (-1, thick)):
        rr = radius + off
        for j in range(nv):
            za, zb = z0 + (z1 - z0) * j / nv, z0 + (z1 - z0) * (j + 1) / nv
            for i in range(nu):
                t0, t1 = -half + 2 * half * i / nu, -half + 2 * half * (i + 1) / nu

                def P(t, z):
                    return (cx + rr * math.sin(t), cy - facing * (rr * math.cos(t) - radius), z)
                a, b, c, d_ = P(t0, za), P(t1, za), P(t1, zb), P(t0, zb)
                tm = (t0 + t1) / 2
                inward = (-math.sin(tm), facing * math.cos(tm), 0)
                n = inward if side == 1 else (-inward[0], -inward[1], 0)
                quad_tris(s, mat, name, a, b, c, d_, n)
    # top and bottom rims
    for z, sign in ((z0, -1), (z1, 1)):
        for i in range(nu):
            t0, t1 = -half + 2 * half * i / nu, -half + 2 * half * (i + 1) / nu
            pts = []
            for t, rr in ((t0, radius), (t1, radius), (t1, radius + thick), (t0, radius + thick)):
                pts.append((cx + rr * math.sin(t), cy - facing * (rr * math.cos(t) - radius), z))
            quad_tris(s, mat, name, pts[0], pts[1], pts[2], pts[3], (0, 0, sign))


def chair(s, k, cx, cy, facing):
    nm = "chair%d" % k
    # five-star base: five arms (boxes rotated -> use thin prisms as triangles), casters
    for i in range(5):
        a = 2 * math.pi * i / 5 + 0.3
        ex, ey = cx + 0.30 * math.cos(a), cy + 0.30 * math.sin(a)
        px, py = -math.sin(a) * 0.02, math.cos(a) * 0.02
        z0, z1 = 0.06, 0.1
        bl = [(cx + px, cy + py), (ex + px, ey + py), (ex - px, ey - py), (cx - px, cy - py)]
        top = [(x, y, z1) for x, y in bl]
        bot = [(x, y, z0) for x, y in bl]
        quad_tris(s, "desk_leg", nm + "_base", *top, (0, 0, 1))
        quad_tris(s, "desk_leg", nm + "_base", *bot, (0, 0, -1))
        for j in range(4):
            a0, a1 = bl[j], bl[(j + 1) % 4]
            mid = ((a0[0] + a1[0]) / 2 - sum(p[0] for p in bl) / 4,
                   (a0[1] + a1[1]) / 2 - sum(p[1] for p in bl) / 4, 0)
            quad_tris(s, "desk_leg", nm + "_base", (a0[0], a0[1], z0), (a1[0], a1[1], z0),
                      (a1[0], a1[1], z1), (a0[0], a0[1], z1), mid)
        sphere(s, "window_frame", nm + "_caster", (ex, ey, 0.03), 0.0299, 24, 12)
    cylinder_z(s, "desk_leg", nm + "_column", cx, cy, 0.1, 0.42, 0.025, 48, 8)
    rounded_cushion(s, "desk", nm + "_seat", cx, cy, 0.42, 0.5, 0.24, 96, 12)
    # backrest posts and curved backrest
    by = cy + facing * 0.25
    cylinder_z(s, "desk_leg", nm + "_post", cx, by, 0.5, 0.62, 0.015, 24, 4)
    curved_panel(s, "desk", nm + "_back", cx, by, 0.62, 1.05, 0.46, 0.4, -facing, 48, 24)


def pendant(s, k, cx, cy):
    nm = "lamp%d" % k
    zc, r = 2.2, 0.18
    sphere(s, "ceiling", nm + "_globe", (cx, cy, zc), r, 96, 48)
    cylinder_z(s, "window_frame", nm + "_cord", cx, cy, zc + r - 0.005, mo.H - 1e-3, 0.004, 12, 1, caps=False)
    cylinder_z(s, "desk_leg", nm + "_canopy", cx, cy, mo.H - 0.03, mo.H - 2e-3, 0.06, 48, 2, caps=True, r1=0.05)


def ceiling_panels(s):
    """0.6 m grid of bevelled panels 2 cm below the ceiling (their backs face the ceiling, never coplanar)."""
    n_x, n_y = 6, 13
    px, py = mo.W / n_x, mo.D / n_y
    zt, zb, bev = mo.H - 0.01, mo.H - 0.03, 0.012
    for i in range(n_x):
        for j in range(n_y):
            x0, x1, y0, y1 = i * px + 0.005, (i + 1) * px - 0.005, j * py + 0.005, (j + 1) * py - 0.005
            nm = "panel"
            # face (downward), bevels, back
            inner = [(x0 + bev, y0 + bev), (x1 - bev, y0 + bev), (x1 - bev, y1 - bev), (x0 + bev, y1 - bev)]
            outer = [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]
            quad_tris(s, "ceiling", nm, *[(x, y, zb) for x, y in inner], (0, 0, -1))
            quad_tris(s, "ceiling", nm, *[(x, y, zt) for x, y in outer], (0, 0, 1))
            for e in range(4):
                a, b = outer[e], outer[(e + 1) % 4]
                c, d_ = inner[(e + 1) % 4], inner[e]
                mid = ((a[0] + b[0]) / 2 - (x0 + x1) / 2, (a[1] + b[1]) / 2 - (y0 + y1) / 2, -0.5)
                quad_tris(s, "ceiling", nm, (a[0], a[1], zt), (b[0], b[1], zt), (c[0], c[1], zb),
                          (d_[0], d_[1], zb), mid)


def fins(s):
    """Curved horizontal fins (brise-soleil) in front of the window, on two side brackets."""
    nslat, depth, chord_sag, nlen, nacross = 12, 0.16, 0.02, 120 * DETAIL, 16 * DETAIL
    x0, x1 = mo.WIN_X0 - 0.15, mo.WIN_X1 + 0.15
    ymid = -mo.T - 0.35
    for k in range(nslat):
        zc = mo.WIN_Z0 + 0.05 + (mo.WIN_Z1 + 0.3 - mo.WIN_Z0) * k / (nslat - 1)
        tilt = math.radians(20)
        prof = []
        for j in range(nacross + 1):
            u = -0.5 + j / nacross
            yy, zz = u * depth, chord_sag * (1 - (2 * u) ** 2)
            prof.append((ymid + yy * math.cos(tilt) - zz * math.sin(tilt),
                         zc + yy * math.sin(tilt) + zz * math.cos(tilt)))
        for side in (1, -1):
            off = 0.0 if side == 1 else -0.004
            for i in range(nlen):
                xa, xb = x0 + (x1 - x0) * i / nlen, x0 + (x1 - x0) * (i + 1) / nlen
                for j in range(nacross):
                    (ya, za), (yb, zb) = prof[j], prof[j + 1]
                    n = (0, -(zb - za) * side, (yb - ya) * side)
                    za2, zb2 = za + off, zb + off
                    quad_tris(s, "window_frame", "fin", (xa, ya, za2), (xb, ya, za2), (xb, yb, zb2),
                              (xa, yb, zb2), n)
    # brackets
    for bx in (x0 - 0.03, x1):
        s.box("window_frame", "fin_bracket", bx, bx + 0.03, ymid - 0.1, -mo.T, mo.WIN_Z0, mo.WIN_Z1 + 0.4,
              skip=("y+",))


def build_detailed():
    s = mo.build_office()
    for k, (mat, dx0, dx1, dy0, dy1) in enumerate(mo.DESKS):
        cx = (dx0 + dx1) / 2
        chair(s, 2 * k + 1, cx - 0.4, dy1 + 0.45, +1)
        chair(s, 2 * k + 2, cx + 0.4, dy1 + 0.45, +1)
    for k, (x, y) in enumerate([(1.2, 2.0), (2.4, 2.0), (1.2, 4.6), (2.4, 4.6), (1.2, 7.0), (2.4, 7.0)]):
        pendant(s, k + 1, x, y)
    ceiling_panels(s)
    fins(s)
    return s


def main():
    global DETAIL
    args = sys.argv[1:]
    if args[:1] == ["--detail"]:
        if len(args) < 2 or not args[1].isdigit() or int(args[1]) < 1:
            sys.exit("make_detailed.py: --detail needs a whole number >= 1")
        DETAIL, args = int(args[1]), args[2:]
    out = args[0] if args else os.path.join(mo.HERE, "office_detailed.obj")
    s = build_detailed()
    with open(out, "w", newline="\n") as f:
        f.write(s.obj_text("# Solstice detailed sample office (generated by make_detailed.py, not committed)",
                           "office.mtl"))
    n = s.ntriangles()
    print("%s: %d triangles" % (out, n))
    return n


if __name__ == "__main__":
    main()
