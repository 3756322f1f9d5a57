"""A FreeCAD document as Solstice sees it: the visible Part and Mesh objects as triangles in
metres with a RADIANCE material each. Both the scene file (:func:`SolsticeFC.export_scene`)
and the in-memory scene of a calculation are built from one :class:`CollectedScene`, so that
they hold the same numbers.

Rules (README "Materials" and "Geometry"):

* objects: visible ``Part::Feature``-derived objects with faces and ``Mesh::Feature`` objects;
  hidden ones, objects inside a hidden ``App::Part``, Arch Spaces and this workbench's own
  results (property ``SolsticeRole``) are left out;
* placement: Part shapes are tessellated in global coordinates (the shape's placement, and
  that of enclosing ``App::Part`` containers); mesh points come with the mesh's placement;
* units: FreeCAD's millimetres × 0.001 = metres;
* tessellation: ``Shape.tessellate(tolerance)``, linear deflection ``tolerance`` mm
  (default :data:`TESSELLATION_TOLERANCE_MM`); planar faces are exact at any tolerance;
* material: property ``SolsticeMaterial`` (RADIANCE text) wins; else the view's
  ``ShapeColor`` (sRGB) → plastic of that linear reflectance, or with ``Transparency`` ≥ 50 →
  glass of transmittance colour × transparency; without a view (``freecadcmd``) grey plastic
  0.5 (``solstice.host.DEFAULT_MATERIAL``) with a warning.
"""

from __future__ import annotations

import os
import tempfile
from dataclasses import dataclass, field
from typing import Callable, Dict, List, Optional

import FreeCAD as App
import solstice
from solstice import host

from . import radtext

MM_TO_M = 0.001
#: Linear deflection (mm) for tessellating curved faces: 1 mm keeps a 0.5 m cylinder's facets
#: within 0.2 % of its area and sensor positions well inside a grid cell.
TESSELLATION_TOLERANCE_MM = 1.0
#: ``ViewObject.Transparency`` (%) from which an object is glass.
GLASS_TRANSPARENCY = 50
MATERIAL_PROPERTY = "SolsticeMaterial"
ROLE_PROPERTY = "SolsticeRole"


@dataclass
class SceneMesh:
    name: str  # the object's internal name (ASCII), used in the scene file
    label: str  # the name the user sees, used in messages
    material: str
    vertices: list  # metres, world coordinates
    triangles: list


@dataclass
class CollectedScene:
    materials: Dict[str, str] = field(default_factory=dict)  # name -> RADIANCE text, in order
    meshes: List[SceneMesh] = field(default_factory=list)
    warnings: List[str] = field(default_factory=list)
    skipped: List[str] = field(default_factory=list)  # labels of objects left out with a warning

    @property
    def triangle_count(self) -> int:
        return sum(len(m.triangles) for m in self.meshes)


def console_warning(text: str) -> None:
    App.Console.PrintWarning(f"Solstice: {text}\n")


def describe(obj) -> str:
    """'Label (Name)' as messages name an object."""
    return obj.Label if obj.Label == obj.Name else f"{obj.Label} ({obj.Name})"


# ------------------------------------------------------------------------------------------------
# Which objects


def _is_visible(obj) -> bool:
    if not getattr(obj, "Visibility", True):
        return False
    return not any(p.isDerivedFrom("App::Part") and not p.Visibility for p in obj.InListRecursive)


def exported_objects(doc) -> list:
    """The document's objects that become scene geometry, in document order."""
    out = []
    for obj in doc.Objects:
        if hasattr(obj, ROLE_PROPERTY):
            continue  # a results grid or legend of this workbench
        is_part = obj.isDerivedFrom("Part::Feature")
        if not (is_part or obj.isDerivedFrom("Mesh::Feature")) or not _is_visible(obj):
            continue
        if getattr(getattr(obj, "Proxy", None), "Type", "") == "Space":
            continue  # an Arch Space is the room's air, not a surface
        if is_part and (obj.Shape.isNull() or not obj.Shape.Faces):
            continue  # sketches, wires, points: nothing to see
        out.append(obj)
    return out


# ------------------------------------------------------------------------------------------------
# Geometry


def _container_placement(obj):
    """The placement of the containers around ``obj`` (identity for a top-level object)."""
    try:
        return obj.getGlobalPlacement().multiply(obj.Placement.inverse())
    except Exception:  # objects without a Placement property
        return App.Placement()


def global_shape(obj):
    """``obj.Shape`` in global coordinates (mm)."""
    shape = obj.Shape.copy()
    outer = _container_placement(obj)
    if not outer.isIdentity():
        shape.Placement = outer.multiply(shape.Placement)
    return shape


def _to_metres(points) -> list:
    return [(p.x * MM_TO_M, p.y * MM_TO_M, p.z * MM_TO_M) for p in points]


def object_triangles(obj, tolerance: float = TESSELLATION_TOLERANCE_MM):
    """(vertices in metres, triangles) of an object, world coordinates."""
    if obj.isDerivedFrom("Mesh::Feature"):
        points, facets = obj.Mesh.Topology  # the mesh's placement is applied
        outer = _container_placement(obj)
        if not outer.isIdentity():
            points = [outer.multVec(p) for p in points]
        return _to_metres(points), [tuple(f) for f in facets]
    points, facets = global_shape(obj).tessellate(tolerance)
    return _to_metres(points), [tuple(f) for f in facets]


# ------------------------------------------------------------------------------------------------
# Materials


def _hex(rgb) -> str:
    return "".join(f"{round(255 * max(0.0, min(1.0, c))):02x}" for c in rgb)


def material_of(obj):
    """(name, RADIANCE text, warning or None) of an object's material, by the rules above."""
    text = getattr(obj, MATERIAL_PROPERTY, "") or ""
    if text.strip():
        try:
            name = radtext.material_name(text)
            safe = host.radiance_name(name)
            if safe != name:  # the scene file writes modifier names in this form
                return safe, radtext.rename_last(text, safe).strip(), (
                    f"material name '{name}' of {describe(obj)} written as '{safe}'")
            return name, text.strip(), None
        except radtext.RadSyntaxError as e:
            fallback = f"{MATERIAL_PROPERTY} of {describe(obj)} is not RADIANCE material text ({e})"
    else:
        fallback = None
    vo = getattr(obj, "ViewObject", None)
    if vo is None or not hasattr(vo, "ShapeColor"):
        why = fallback or (
            f"{describe(obj)} has no view (freecadcmd) and no {MATERIAL_PROPERTY}"
        )
        return host.DEFAULT_MATERIAL_NAME, host.DEFAULT_MATERIAL, f"{why}: grey plastic 0.5 used"
    colour = tuple(vo.ShapeColor[:3])
    linear = host.srgb_to_linear(colour)
    transparency = int(getattr(vo, "Transparency", 0))
    if transparency >= GLASS_TRANSPARENCY:
        name = f"fc_glass_{_hex(colour)}_t{transparency}"
        lowered = []  # a white pane transmits more than glass can: lowered, with a warning
        text = host.glass(name, [c * transparency / 100.0 for c in linear], lowered)
        if lowered:
            notes = [f"{describe(obj)}: {w}" for w in lowered] + ([f"{fallback}: its colour is used"] if fallback else [])
            return name, text, "; ".join(notes)
    else:
        name = f"fc_plastic_{_hex(colour)}"
        text = host.plastic(name, linear)
    return name, text, fallback and f"{fallback}: its colour is used"


# ------------------------------------------------------------------------------------------------
# The whole document


def collect(doc, tolerance: float = TESSELLATION_TOLERANCE_MM, warn: Optional[Callable[[str], None]] = None) -> CollectedScene:
    """The document's scene. Objects that cannot be used (NaN coordinates, only degenerate
    triangles) are skipped with a warning naming them, passed to ``warn`` (default: the
    FreeCAD console) and kept in ``warnings``."""
    warn = warn or console_warning
    scene = CollectedScene()
    texts_by_name: Dict[str, str] = {}  # material name -> its text
    assigned: Dict[tuple, str] = {}  # (name, text) of an object's material -> the name it got

    def note(text: str) -> None:
        scene.warnings.append(text)
        warn(text)

    for obj in exported_objects(doc):
        who = describe(obj)
        try:
            vertices, triangles = object_triangles(obj, tolerance)
            vertices, triangles, notes = host.check_mesh(who, vertices, triangles)
        except solstice.InvalidArgumentError as e:
            note(f"{e.message}: {who} left out")
            scene.skipped.append(obj.Label)
            continue
        for text in notes:
            note(text)
        if not triangles:
            scene.skipped.append(obj.Label)
            continue
        name, text, warning = material_of(obj)
        if warning:
            note(warning)
        key = (name, text)
        if key not in assigned:
            final = name
            if name in texts_by_name:  # taken by a different text: renamed, not merged
                n = 2
                while f"{name}_{n}" in texts_by_name:
                    n += 1
                final = f"{name}_{n}"
                note(f"material '{name}' of {who} differs from an earlier one of that name: renamed '{final}'")
                text = radtext.rename_last(text, final)
            texts_by_name[final] = text
            assigned[key] = final
        name = assigned[key]
        scene.materials.setdefault(name, texts_by_name[name])
        scene.meshes.append(SceneMesh(obj.Name, obj.Label, name, vertices, triangles))
    return scene


def build_scene(collected: CollectedScene, sky_text: Optional[str] = None) -> "solstice.Scene":
    """A library scene holding exactly what :func:`write_rad` writes (with the sky, if given;
    a sky set later with ``Scene.set_sky`` replaces it). It is loaded from that
    very file: the library samples a scene read from a file and one built mesh by mesh with
    different random streams, and only the file gives the numbers ``solstice annual`` and
    ``solstice render`` give on the exported scene."""
    scene = solstice.Scene()
    try:
        with tempfile.TemporaryDirectory(prefix="solstice-fc-") as folder:
            path = os.path.join(folder, "scene.rad")
            write_rad(collected, path, sky_text)
            scene.load(path)
    except BaseException:
        scene.close()
        raise
    return scene


def write_rad(collected: CollectedScene, path, sky_text: Optional[str] = None, title: str = "") -> None:
    """The scene file: materials, meshes (RADIANCE polygons in metres) and the sky, if any."""
    with host.RadWriter(path) as rad:
        rad.comment(f"Solstice scene exported from FreeCAD {'.'.join(App.Version()[:3])}: {title}")
        rad.comment(f"units: metres (FreeCAD mm x {MM_TO_M}); {len(collected.meshes)} objects, "
                    f"{collected.triangle_count} triangles")
        for text in collected.materials.values():
            rad.material(text)
        for mesh in collected.meshes:
            rad.comment(f"{mesh.label} ({mesh.name})")
            rad.mesh(mesh.name, mesh.material, mesh.vertices, mesh.triangles)
        if sky_text:
            rad.sky(sky_text)
