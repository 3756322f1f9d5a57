"""Meshing Breps where RhinoCommon's mesher is not there (rhino3dm, outside Rhino).

rhino3dm has no `Mesh.CreateFromBrep`; it only reads the render meshes a file carries
(`BrepFace.GetMesh(MeshType.Any)`; Rhino saves them unless the file was saved "small", and a
file written by rhino3dm has none). For a face without one this module meshes:

- a planar face with one loop (its outer boundary): the loop as a polygon, triangulated exactly
  (ear clipping); straight edges give their two end points, curved edges `curve_segments`
  straight pieces each;
- a curved face whose boundary vertices all lie on its surface's domain corners (an untrimmed
  face, as `Brep.CreateFromSphere`/`CreateFromCylinder`/`CreateFromSurface` make): a grid of
  `curve_segments` × `curve_segments` quads per surface span, split into triangles;
- anything else (planar faces with holes, trimmed curved faces): not meshed; the caller gets a
  message naming the face and the object is computed without it.

Triangles face the way the Brep face does (its normal, reversed where
`OrientationIsReversed`). Coordinates are the Brep's own (model units, before transforms).
"""

from __future__ import annotations

import math
from typing import List, Sequence, Tuple

Vec3 = Tuple[float, float, float]

#: Straight pieces per curved edge and grid cells per surface span, where this module meshes.
CURVE_SEGMENTS = 8


def _count(table) -> int:
    n = getattr(table, "Count", None)
    return int(n) if isinstance(n, int) else len(table)


def _p(pt) -> Vec3:
    return (float(pt.X), float(pt.Y), float(pt.Z))


def _sub(a: Vec3, b: Vec3) -> Vec3:
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def _cross(a: Vec3, b: Vec3) -> Vec3:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _dot(a: Vec3, b: Vec3) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _dist(a: Vec3, b: Vec3) -> float:
    d = _sub(a, b)
    return math.sqrt(_dot(d, d))


def _face_normal(face) -> Vec3:
    u, v = face.Domain(0), face.Domain(1)
    n = _p(face.NormalAt(0.5 * (u.T0 + u.T1), 0.5 * (v.T0 + v.T1)))
    return (-n[0], -n[1], -n[2]) if face.OrientationIsReversed else n


def _loop_polygon(brep, loop, segments: int) -> List[Vec3]:
    """The loop's corner points in order (curved edges sampled), without repeating the start."""
    out: List[Vec3] = []
    for k in range(loop.TrimCount):
        trim = loop.Trims[k]
        start = _p(brep.Vertices[trim.StartVertexIndex].Location)
        end = _p(brep.Vertices[trim.EndVertexIndex].Location)
        edge = brep.Edges[trim.EdgeIndex]
        if edge.IsLinear():
            out.append(start)
            continue
        dom = edge.Domain
        pts = [_p(edge.PointAt(dom.T0 + (dom.T1 - dom.T0) * i / segments)) for i in range(segments + 1)]
        if _dist(pts[0], start) > _dist(pts[-1], start) or (start == end and trim.IsReversed):
            pts.reverse()
        out.extend(pts[:-1])  # the end point is the next trim's start
    # Drop repeated points (a singular trim has start == end).
    clean: List[Vec3] = []
    for p in out:
        if not clean or _dist(p, clean[-1]) > 0.0:
            clean.append(p)
    if len(clean) > 1 and clean[0] == clean[-1]:
        clean.pop()
    return clean


def _ear_clip(pts: Sequence[Vec3], normal: Vec3) -> List[Tuple[int, int, int]]:
    """Triangles of a simple planar polygon, counter-clockwise about ``normal``."""
    n = len(pts)
    # Newell's normal: the polygon's own winding.
    nw = [0.0, 0.0, 0.0]
    for i in range(n):
        a, b = pts[i], pts[(i + 1) % n]
        nw[0] += (a[1] - b[1]) * (a[2] + b[2])
        nw[1] += (a[2] - b[2]) * (a[0] + b[0])
        nw[2] += (a[0] - b[0]) * (a[1] + b[1])
    order = list(range(n))
    if _dot(tuple(nw), normal) < 0:  # type: ignore[arg-type]
        order.reverse()
    ref = tuple(nw) if _dot(tuple(nw), normal) >= 0 else tuple(-c for c in nw)  # type: ignore[misc]
    tris: List[Tuple[int, int, int]] = []
    guard = 0
    while len(order) > 3 and guard < 10 * n * n:
        guard += 1
        m = len(order)
        clipped = False
        for k in range(m):
            i, j, l = order[k - 1], order[k], order[(k + 1) % m]
            a, b, c = pts[i], pts[j], pts[l]
            if _dot(_cross(_sub(b, a), _sub(c, a)), ref) <= 0:  # type: ignore[arg-type]
                continue  # a reflex (or straight) corner is no ear
            inside = False
            for q in order:
                if q in (i, j, l):
                    continue
                p = pts[q]
                if (
                    _dot(_cross(_sub(b, a), _sub(p, a)), ref) >= 0  # type: ignore[arg-type]
                    and _dot(_cross(_sub(c, b), _sub(p, b)), ref) >= 0  # type: ignore[arg-type]
                    and _dot(_cross(_sub(a, c), _sub(p, c)), ref) >= 0  # type: ignore[arg-type]
                ):
                    inside = True
                    break
            if inside:
                continue
            tris.append((i, j, l))
            order.pop(k)
            clipped = True
            break
        if not clipped:
            break  # not a simple polygon: keep what was clipped, fan the rest
    for k in range(1, len(order) - 1):
        tris.append((order[0], order[k], order[k + 1]))
    return tris


def _grid(face, segments: int) -> Tuple[List[Vec3], List[Tuple[int, int, int]]]:
    nu = max(1, face.SpanCount(0)) * segments
    nv = max(1, face.SpanCount(1)) * segments
    du, dv = face.Domain(0), face.Domain(1)
    verts = []
    for j in range(nv + 1):
        v = dv.T0 + (dv.T1 - dv.T0) * j / nv
        for i in range(nu + 1):
            u = du.T0 + (du.T1 - du.T0) * i / nu
            verts.append(_p(face.PointAt(u, v)))
    tris = []
    flip = bool(face.OrientationIsReversed)
    for j in range(nv):
        for i in range(nu):
            a = j * (nu + 1) + i
            b, c, d = a + 1, a + nu + 2, a + nu + 1
            for t in ((a, b, c), (a, c, d)):
                if len({verts[t[0]], verts[t[1]], verts[t[2]]}) < 3:
                    continue  # at a pole (a singular side) the cell is a triangle
                tris.append((t[0], t[2], t[1]) if flip else t)
    return verts, tris


def _untrimmed(brep, face) -> bool:
    du, dv = face.Domain(0), face.Domain(1)
    corners = [_p(face.PointAt(u, v)) for u in (du.T0, du.T1) for v in (dv.T0, dv.T1)]
    size = max(_dist(corners[0], c) for c in corners) or 1.0
    for li in range(_count(face.Loops)):
        loop = face.Loops[li]
        for k in range(loop.TrimCount):
            p = _p(brep.Vertices[loop.Trims[k].StartVertexIndex].Location)
            if min(_dist(p, c) for c in corners) > 1e-6 * size:
                return False
    return _count(face.Loops) == 1


def mesh_brep(brep, segments: int = CURVE_SEGMENTS) -> Tuple[List[Vec3], List[Tuple[int, int, int]], List[str]]:
    """``(vertices, triangles, problems)`` of a Brep: each face's render mesh where the file has
    one, else this module's meshing; ``problems`` names the faces left out."""
    verts: List[Vec3] = []
    tris: List[Tuple[int, int, int]] = []
    problems: List[str] = []
    mesh_any = _mesh_type_any()
    for fi in range(_count(brep.Faces)):
        face = brep.Faces[fi]
        cached = face.GetMesh(mesh_any) if mesh_any is not None else None
        if cached is not None and _count(cached.Faces) > 0:
            from .convert import mesh_arrays  # shared with Mesh objects

            fv, ft = mesh_arrays(cached)
        elif face.IsPlanar() and _count(face.Loops) == 1:
            fv = _loop_polygon(brep, face.OuterLoop, segments)
            if len(fv) < 3:
                problems.append(f"face {fi} has a boundary of {len(fv)} points")
                continue
            ft = _ear_clip(fv, _face_normal(face))
        elif not face.IsPlanar() and _untrimmed(brep, face):
            fv, ft = _grid(face, segments)
        else:
            why = "holes" if face.IsPlanar() else "a trimmed curved surface"
            problems.append(f"face {fi} has {why} and no render mesh (rhino3dm cannot mesh it; save the file from Rhino with render meshes)")
            continue
        base = len(verts)
        verts.extend(fv)
        tris.extend((a + base, b + base, c + base) for a, b, c in ft)
    return verts, tris, problems


def _mesh_type_any():
    try:
        import rhino3dm

        return rhino3dm.MeshType.Any
    except ImportError:  # pragma: no cover - in Rhino, RhinoCommon meshes Breps itself
        return None
