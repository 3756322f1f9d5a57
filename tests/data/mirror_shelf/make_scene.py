#!/usr/bin/env python3
"""Writes shelf.rad: a side-lit room (4 x 6 x 3 m, window wall at y = 6) with an exterior light shelf
whose top is a mirror (issue 18: sunlight reflected onto the ceiling through the direct calculation).
Polygon windings are checked here: every face's normal points into the room (or up, for the mirror)."""

def sub(a, b): return [a[i] - b[i] for i in range(3)]
def cross(a, b): return [a[1]*b[2]-a[2]*b[1], a[2]*b[0]-a[0]*b[2], a[0]*b[1]-a[1]*b[0]]
def dot(a, b): return sum(a[i]*b[i] for i in range(3))

out = ["# Made by make_scene.py (side-lit room, exterior mirror light shelf).",
       "void plastic wall_mat 0 0 5 .6 .6 .6 0 0",
       "void plastic floor_mat 0 0 5 .25 .25 .25 0 0",
       "void plastic ceiling_mat 0 0 5 .8 .8 .8 0 0",
       "void glass glass_mat 0 0 3 .96 .96 .96",
       "void mirror shelf_mirror 0 0 3 .9 .9 .9",
       "void plastic shelf_under 0 0 5 .5 .5 .5 0 0"]

def poly(mod, name, pts, want):
    n = cross(sub(pts[1], pts[0]), sub(pts[2], pts[0]))
    if dot(n, want) < 0:
        pts = pts[::-1]
    out.append(f"{mod} polygon {name} 0 0 {3*len(pts)}  " + "  ".join(" ".join(f"{c:g}" for c in p) for p in pts))

X, Y, Z = 4.0, 6.0, 3.0
wx0, wx1, wz0, wz1 = 0.5, 3.5, 1.0, 2.6     # window opening
poly("floor_mat", "floor", [[0,0,0],[X,0,0],[X,Y,0],[0,Y,0]], [0,0,1])
poly("ceiling_mat", "ceiling", [[0,0,Z],[X,0,Z],[X,Y,Z],[0,Y,Z]], [0,0,-1])
poly("wall_mat", "back", [[0,0,0],[X,0,0],[X,0,Z],[0,0,Z]], [0,1,0])
poly("wall_mat", "left", [[0,0,0],[0,Y,0],[0,Y,Z],[0,0,Z]], [1,0,0])
poly("wall_mat", "right", [[X,0,0],[X,Y,0],[X,Y,Z],[X,0,Z]], [-1,0,0])
poly("wall_mat", "front_below", [[0,Y,0],[X,Y,0],[X,Y,wz0],[0,Y,wz0]], [0,-1,0])
poly("wall_mat", "front_above", [[0,Y,wz1],[X,Y,wz1],[X,Y,Z],[0,Y,Z]], [0,-1,0])
poly("wall_mat", "front_left", [[0,Y,wz0],[wx0,Y,wz0],[wx0,Y,wz1],[0,Y,wz1]], [0,-1,0])
poly("wall_mat", "front_right", [[wx1,Y,wz0],[X,Y,wz0],[X,Y,wz1],[wx1,Y,wz1]], [0,-1,0])
poly("glass_mat", "pane", [[wx0,Y,wz0],[wx1,Y,wz0],[wx1,Y,wz1],[wx0,Y,wz1]], [0,-1,0])
# exterior shelf at z = 1.8, 1 m deep: mirror on top, plastic underneath
poly("shelf_mirror", "shelf_top", [[wx0,Y+0.01,1.8],[wx1,Y+0.01,1.8],[wx1,Y+1,1.8],[wx0,Y+1,1.8]], [0,0,1])
poly("shelf_under", "shelf_bottom", [[wx0,Y+0.01,1.78],[wx1,Y+0.01,1.78],[wx1,Y+1,1.78],[wx0,Y+1,1.78]], [0,0,-1])
open("shelf.rad", "w").write("\n".join(out) + "\n")
