"""The floor faces a daylight calculation puts its sensors on, from whatever a macro or the
selection gives (README "Floor faces"):

* ``(object, "Face3")`` or ``(object, ["Face1", "Face2"])`` — faces of an object by name;
* a ``Gui.Selection.getSelectionEx()`` entry — its selected faces (all upward faces if the
  whole object is selected);
* a ``Part.Face`` or ``Part.Shape`` — taken as is, in global coordinates (mm);
* a Part object — its upward-facing faces (normal z > 0.5), e.g. the top of a floor slab;
* a Mesh object — all its facets.
"""

from __future__ import annotations

import Part

from .scene import MM_TO_M, TESSELLATION_TOLERANCE_MM, describe, global_shape, object_triangles

UPWARD_NZ = 0.5


def _face_normal(face):
    u, v = face.Surface.parameter(face.CenterOfMass)
    return face.normalAt(u, v)


def _upward_faces(shape):
    return [f for f in shape.Faces if _face_normal(f).z > UPWARD_NZ]


def _named_faces(obj, names):
    shape = global_shape(obj)
    faces = []
    for name in names:
        if not name.startswith("Face"):
            raise ValueError(f"{describe(obj)}.{name} is not a face: select floor faces")
        try:
            faces.append(shape.getElement(name))
        except Exception:
            raise ValueError(f"{describe(obj)} has no {name}") from None
    return faces


def _resolve(item):
    """(description, [Part.Face ...] or None, mesh triangles or None) of one ``faces`` item."""
    if isinstance(item, Part.Face):
        return "a face", [item], None
    if isinstance(item, Part.Shape):
        return "a shape", list(item.Faces), None
    if hasattr(item, "Object") and hasattr(item, "SubElementNames"):  # a selection entry
        obj, names = item.Object, [n for n in item.SubElementNames if n]
        item = (obj, names) if names else obj
    if isinstance(item, (tuple, list)) and len(item) == 2 and hasattr(item[0], "TypeId"):
        obj, names = item
        names = [names] if isinstance(names, str) else list(names)
        return describe(obj), _named_faces(obj, names), None
    if hasattr(item, "isDerivedFrom"):
        if item.isDerivedFrom("Mesh::Feature"):
            return describe(item), None, object_triangles(item)
        if item.isDerivedFrom("Part::Feature"):
            faces = _upward_faces(global_shape(item))
            if not faces:
                raise ValueError(f"{describe(item)} has no upward-facing face to put sensors on")
            return describe(item), faces, None
    raise TypeError(f"faces: {item!r} is not a face, a (object, face name) pair, a selection entry or a Part/Mesh object")


def floor_triangles(faces, tolerance: float = TESSELLATION_TOLERANCE_MM):
    """(vertices in metres, triangles, descriptions) of all the floor faces together."""
    if not faces:
        raise ValueError("no floor faces given: select the faces to put sensors on")
    if not isinstance(faces, (list, tuple)) or (len(faces) == 2 and isinstance(faces[1], str)):
        faces = [faces]
    vertices, triangles, names = [], [], []
    for item in faces:
        what, shapes, mesh = _resolve(item)
        names.append(what)
        parts = [mesh] if mesh else []
        for face in shapes or []:
            points, facets = face.tessellate(tolerance)
            parts.append(([(p.x * MM_TO_M, p.y * MM_TO_M, p.z * MM_TO_M) for p in points], facets))
        for pts, tris in parts:
            base = len(vertices)
            vertices.extend(pts)
            triangles.extend((base + a, base + b, base + c) for a, b, c in tris)
    return vertices, triangles, names
