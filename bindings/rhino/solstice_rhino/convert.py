"""Rhino geometry → the arrays Solstice's ABI takes (metres, triangles, layer ids, materials).

Runs on RhinoCommon objects (inside Rhino 8) and on rhino3dm objects (anywhere) alike: both
have the same API shape (`Mesh.Vertices`, `Mesh.Faces`, `Brep.Faces`, `ObjectAttributes`,
`Layer`, `Material`, `Transform.M00`…), so only Brep meshing and a few table look-ups branch.

Rules (what the README states):
- Meshes: vertices as given, quads split into two triangles (0 1 2, 0 2 3).
- Breps, Extrusions, Surfaces: in Rhino, `Mesh.CreateFromBrep` with
  `MeshingParameters(Options.brep_density)` (0.5 by default); outside Rhino the file's render
  meshes, else :mod:`solstice_rhino.tessellate` (planar faces exact, untrimmed curved faces
  8 × 8 cells per span). SubDs: `Mesh.CreateFromSubD` in Rhino only.
- Block instances: the definition's objects through the instance's `Xform` (nested blocks
  multiply), on the instance's layer; a part whose own layer is hidden is left out.
- Layers: Rhino layer index ``i`` → Solstice layer ``i + 1`` (0 stays for files loaded with
  `Scene.load`); a layer is visible when it and all its parents are.
- Materials: :mod:`solstice_rhino.materials` (user text ``radiance`` on the object or its layer,
  the render material, the display colour, else grey).
- Units: `ModelUnitSystem` → metres.
Bad geometry never stops a conversion: the object is left out with a message naming it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Dict, Iterable, List, Optional, Tuple

import solstice
from solstice import host

from . import tessellate
from .materials import Material, enum_name, material_of

try:  # inside Rhino 8
    import Rhino.Geometry as _RG  # type: ignore[import-not-found]
except ImportError:
    _RG = None


Matrix = List[List[float]]
_NO_ID = "00000000-0000-0000-0000-000000000000"
IDENTITY: Matrix = [[1.0 if r == c else 0.0 for c in range(4)] for r in range(4)]

# Metres per model unit (Rhino's UnitSystem names).
_METRES = {
    "Angstroms": 1e-10, "Nanometers": 1e-9, "Microns": 1e-6, "Millimeters": 1e-3,
    "Centimeters": 1e-2, "Decimeters": 0.1, "Meters": 1.0, "Dekameters": 10.0,
    "Hectometers": 100.0, "Kilometers": 1e3, "Megameters": 1e6, "Gigameters": 1e9,
    "Microinches": 2.54e-8, "Mils": 2.54e-5, "Inches": 0.0254, "Feet": 0.3048, "Yards": 0.9144,
    "Miles": 1609.344, "NauticalMiles": 1852.0, "PrinterPoints": 0.0254 / 72,
    "PrinterPicas": 0.0254 / 6, "AstronomicalUnits": 1.495978707e11,
}


@dataclass(frozen=True)
class Message:
    """A Grasshopper-style runtime message: ``level`` is "Warning" or "Error"."""

    level: str
    text: str

    def __str__(self) -> str:
        return self.text


@dataclass
class Options:
    """Meshing density: ``brep_density`` for RhinoCommon's `MeshingParameters(density)` (0–1,
    Rhino's render-mesh slider), ``curve_segments`` for rhino3dm (see :mod:`tessellate`)."""

    brep_density: float = 0.5
    curve_segments: int = tessellate.CURVE_SEGMENTS


@dataclass
class Part:
    """One Solstice mesh: world vertices in metres, triangles, layer and material."""

    key: str          # object id, or "id#k" for the k-th further part of a block instance
    object_id: str
    label: str        # for messages: the object's name and id
    layer_index: int  # Rhino layer index (Solstice layer = index + 1)
    material: Material
    vertices: List[Tuple[float, float, float]]
    triangles: List[Tuple[int, int, int]]

    @property
    def layer_id(self) -> int:
        return layer_id(self.layer_index)


def layer_id(layer_index: int) -> int:
    """The Solstice layer of Rhino layer ``layer_index``."""
    return int(layer_index) + 1


def count(table: Any) -> int:
    """Entries in a table: rhino3dm tables have ``len``, RhinoCommon's ``Count``."""
    n = getattr(table, "Count", None)
    return int(n) if isinstance(n, int) else len(table)


def attr_id(attrs: Any) -> str:
    """An object's id from its attributes (rhino3dm ``Id``, RhinoCommon ``ObjectId``)."""
    oid = getattr(attrs, "ObjectId", None)
    return str(oid if oid is not None else attrs.Id)


def layer_on(layer: Any) -> bool:
    """A layer's own on/off flag (RhinoCommon ``IsVisible``, rhino3dm ``Visible``)."""
    v = getattr(layer, "IsVisible", None)
    return bool(v if v is not None else layer.Visible)


def unit_scale(unit: Any) -> Tuple[float, Optional[str]]:
    """Metres per model unit, and a message when the unit is not a length Rhino defines."""
    name = enum_name(unit)
    if name in _METRES:
        return _METRES[name], None
    return 1.0, f"model unit '{name}' has no length: read as metres"


def transform_matrix(xform: Any) -> Matrix:
    """A Rhino `Transform` as a 4×4 row-major list (translation in the last column)."""
    return [[float(getattr(xform, f"M{r}{c}")) for c in range(4)] for r in range(4)]


def matmul(a: Matrix, b: Matrix) -> Matrix:
    return [[sum(a[r][k] * b[k][c] for k in range(4)) for c in range(4)] for r in range(4)]


def scaled(m: Matrix, s: float) -> Matrix:
    """``m`` (model units) acting on metres: S · m · S⁻¹ (the translation scaled)."""
    out = [row[:] for row in m]
    for r in range(3):
        out[r][3] = m[r][3] * s
    return out


def mesh_arrays(mesh: Any) -> Tuple[List[Tuple[float, float, float]], List[Tuple[int, int, int]]]:
    """A Rhino mesh's vertices and triangles (quads split 0 1 2 / 0 2 3)."""
    vl = mesh.Vertices
    # Point3dAt: the double-precision vertices where the mesh has them (else the floats).
    at = vl.Point3dAt if hasattr(vl, "Point3dAt") else vl.__getitem__
    verts = []
    for i in range(count(vl)):
        p = at(i)
        verts.append((float(p.X), float(p.Y), float(p.Z)))
    tris = []
    for i in range(count(mesh.Faces)):
        f = mesh.Faces[i]
        a, b, c, d = (f if isinstance(f, tuple) else (f.A, f.B, f.C, f.D))
        tris.append((a, b, c))
        if d != c:
            tris.append((a, c, d))
    return verts, tris


# ------------------------------------------------------------------------------------------------
# The document: a rhino3dm File3dm or a RhinoDoc, seen through the few calls that differ.


class Document:
    """What conversion reads from a model: units, layers, materials, block definitions."""

    def __init__(self, model: Any):
        self.model = model
        settings = getattr(model, "Settings", None)  # rhino3dm: File3dm.Settings
        unit = settings.ModelUnitSystem if settings is not None else model.ModelUnitSystem
        self.scale, note = unit_scale(unit)
        self.messages: List[Message] = [Message("Warning", note)] if note else []
        self._layer_index_by_id: Dict[str, int] = {}
        for i in range(count(model.Layers)):
            self._layer_index_by_id[str(model.Layers[i].Id)] = i

    # -- tables -------------------------------------------------------------------------------

    def layer(self, index: int) -> Any:
        return self.model.Layers[index] if 0 <= index < count(self.model.Layers) else None

    def parent_index(self, index: int) -> Optional[int]:
        layer = self.layer(index)
        if layer is None:
            return None
        pid = str(layer.ParentLayerId)
        if pid == _NO_ID:
            return None
        if pid not in self._layer_index_by_id:  # a layer added since: look again
            self._layer_index_by_id = {str(self.model.Layers[i].Id): i for i in range(count(self.model.Layers))}
        return self._layer_index_by_id.get(pid)

    def layer_chain(self, index: int) -> List[int]:
        """``index`` and its parents, nearest first."""
        chain, seen = [], set()
        i: Optional[int] = index
        while i is not None and i not in seen and self.layer(i) is not None:
            chain.append(i)
            seen.add(i)
            i = self.parent_index(i)
        return chain

    def layer_visible(self, index: int, own: Optional[Dict[int, bool]] = None) -> bool:
        """Whether the layer shows: it and every parent on (``own`` overrides layers' flags)."""
        for i in self.layer_chain(index):
            on = own[i] if own is not None and i in own else layer_on(self.layer(i))
            if not on:
                return False
        return True

    def layer_children(self, index: int) -> List[int]:
        """Layers below ``index`` (all depths)."""
        return [i for i in range(count(self.model.Layers)) if i != index and index in self.layer_chain(i)]

    def layer_path(self, index: int) -> str:
        layer = self.layer(index)
        if layer is None:
            return f"layer {index}"
        return str(getattr(layer, "FullPath", None) or layer.Name)

    def material(self, index: int) -> Any:
        mats = self.model.Materials
        return mats[index] if 0 <= index < count(mats) else None

    def block_objects(self, idef_id: Any) -> Optional[List[Any]]:
        """The objects (with ``.Geometry`` and ``.Attributes``) of a block definition."""
        table = self.model.InstanceDefinitions
        idef = table.FindId(idef_id) if hasattr(table, "FindId") else table.Find(idef_id, True)
        if idef is None:
            return None
        if hasattr(idef, "GetObjects"):  # RhinoCommon
            return list(idef.GetObjects())
        return [o for o in (self.model.Objects.FindId(i) for i in idef.GetObjectIds()) if o is not None]

    def objects(self) -> Iterable[Any]:
        """The model's own objects (not those inside block definitions)."""
        for obj in self.model.Objects:
            if not obj.Attributes.IsInstanceDefinitionObject:
                yield obj

    def find(self, object_id: str) -> Any:
        for obj in self.objects():
            if attr_id(obj.Attributes) == str(object_id):
                return obj
        return None


def object_label(attrs: Any) -> str:
    """How messages name an object: ``name (id)``, or the id alone."""
    name = attrs.Name or ""
    return f"{name} ({attr_id(attrs)})" if name else attr_id(attrs)


def object_visible(attrs: Any) -> bool:
    return bool(attrs.Visible) and enum_name(attrs.Mode) != "Hidden"


# ------------------------------------------------------------------------------------------------
# Geometry


def _mesh_brep(brep: Any, options: Options) -> Tuple[list, list, List[str]]:
    if _RG is not None:  # RhinoCommon's own mesher
        mp = _RG.MeshingParameters(options.brep_density)
        verts: list = []
        tris: list = []
        for m in _RG.Mesh.CreateFromBrep(brep, mp) or []:
            v, t = mesh_arrays(m)
            base = len(verts)
            verts.extend(v)
            tris.extend((a + base, b + base, c + base) for a, b, c in t)
        return verts, tris, []
    return tessellate.mesh_brep(brep, options.curve_segments)


def geometry_triangles(geom: Any, options: Options) -> Tuple[list, list, List[str]]:
    """``(vertices, triangles, problems)`` of one surface-like geometry in its own units;
    ``problems`` empty for a fully meshed one. Raises ``TypeError`` for non-surfaces."""
    kind = enum_name(geom.ObjectType)
    if kind == "Mesh":
        v, t = mesh_arrays(geom)
        return v, t, []
    if kind == "SubD":
        if _RG is not None:
            v, t = mesh_arrays(_RG.Mesh.CreateFromSubD(geom, 2))
            return v, t, []
        return [], [], ["a SubD: rhino3dm cannot mesh SubDs (convert it to a mesh in Rhino)"]
    if kind in ("Brep", "Extrusion", "Surface"):
        if kind == "Extrusion" and _RG is None:
            cached = geom.GetMesh(_mesh_type_any())
            if cached is not None and count(cached.Faces):
                v, t = mesh_arrays(cached)
                return v, t, []
        brep = geom if kind == "Brep" else _brep_of(geom)
        if brep is None:
            return [], [], [f"a {kind} with no Brep form"]
        if count(brep.Faces) == 0:
            return [], [], ["an empty Brep (no faces)"]
        return _mesh_brep(brep, options)
    raise TypeError(kind)


def _brep_of(geom: Any) -> Any:
    if enum_name(geom.ObjectType) == "Extrusion":
        return geom.ToBrep(True)
    if _RG is not None:
        return _RG.Brep.TryConvertBrep(geom)
    import rhino3dm

    return rhino3dm.Brep.TryConvertBrep(geom)


def _mesh_type_any():
    import rhino3dm

    return rhino3dm.MeshType.Any


SURFACE_KINDS = ("Mesh", "Brep", "Extrusion", "Surface", "SubD")


def object_parts(
    doc: Document, obj: Any, options: Optional[Options] = None, *, check_layers: bool = True
) -> Tuple[List[Part], List[Message]]:
    """One object's parts (several for a block whose geometry differs in material) and the
    messages about it. Objects that are not surfaces (curves, points, text) give no part."""
    options = options or Options()
    attrs = obj.Attributes
    oid, label = attr_id(attrs), object_label(attrs)
    messages: List[Message] = []
    # (geometry, attributes, block instance attributes, transform in model units)
    pieces: List[Tuple[Any, Any, Any, Matrix]] = []

    def expand(geom: Any, a: Any, parent: Any, xf: Matrix, depth: int) -> None:
        kind = enum_name(geom.ObjectType)
        if kind == "InstanceReference":
            if depth > 32:
                messages.append(Message("Warning", f"object '{label}': blocks nested deeper than 32: left out"))
                return
            inner = doc.block_objects(geom.ParentIdefId)
            if inner is None:
                messages.append(Message("Warning", f"object '{label}': block definition {geom.ParentIdefId} not found: left out"))
                return
            m = matmul(xf, transform_matrix(geom.Xform))
            for o in inner:
                if check_layers and not doc.layer_visible(int(o.Attributes.LayerIndex)):
                    continue  # as in Rhino: block geometry on a hidden layer does not show
                expand(o.Geometry, o.Attributes, parent if parent is not None else a, m, depth + 1)
        elif kind in SURFACE_KINDS:
            pieces.append((geom, a, parent, xf))

    expand(obj.Geometry, attrs, None, IDENTITY, 0)
    layer_index = int(attrs.LayerIndex)
    groups: Dict[str, Part] = {}
    for geom, a, parent, xf in pieces:
        try:
            verts, tris, problems = geometry_triangles(geom, options)
        except TypeError:
            continue
        for p in problems:
            messages.append(Message("Warning", f"object '{label}': {p}: left out"))
        if not tris:
            continue
        world = host.transform_points(xf, verts, doc.scale)
        try:
            world, tris, notes = host.check_mesh(label, world, tris)
        except solstice.SolsticeError as e:
            messages.append(Message("Error", f"{e.message}: left out"))
            continue
        messages.extend(Message("Warning", n) for n in notes)
        if not tris:
            continue
        mat = material_of(doc, a, parent)
        part = groups.get(mat.text)
        if part is None:
            key = oid if not groups else f"{oid}#{len(groups)}"
            part = groups[mat.text] = Part(key, oid, label, layer_index, mat, [], [])
        base = len(part.vertices)
        part.vertices.extend(world)
        part.triangles.extend((i + base, j + base, k + base) for i, j, k in tris)
    if not pieces and enum_name(obj.Geometry.ObjectType) == "InstanceReference" and not messages:
        messages.append(Message("Warning", f"object '{label}': block instance with no surfaces: left out"))
    return list(groups.values()), messages


# ------------------------------------------------------------------------------------------------
# Into a scene


class SceneLoader:
    """Adds parts to a :class:`solstice.Scene`, defining each distinct material text once;
    counts its ABI calls (``definitions``, ``meshes``) and collects messages."""

    def __init__(self, scene: solstice.Scene):
        self.scene = scene
        self._materials: Dict[str, int] = {}
        self._default: Optional[int] = None
        self.definitions = 0
        self.meshes = 0
        self.messages: List[Message] = []

    def default_material(self) -> int:
        if self._default is None:
            self._default = self.material_id(Material(host.DEFAULT_MATERIAL, "default grey"), "")
        return self._default

    def define(self, material: Material) -> int:
        """The scene's id of ``material`` (defined on first use); raises
        :class:`solstice.SolsticeError` for text the library refuses or an unknown name."""
        if material.text not in self._materials:
            if material.is_name:
                mid = self.scene.find_material(material.text)
            else:
                mid = self.scene.define_material(material.text)
                self.definitions += 1
            self._materials[material.text] = mid
        return self._materials[material.text]

    def material_id(self, material: Material, label: str) -> int:
        """The scene's id of ``material``; on bad text the default grey, with a message."""
        try:
            return self.define(material)
        except solstice.SolsticeError as e:
            self.messages.append(Message(
                "Warning",
                f"object '{label}': material from {material.source} is not usable ({e.message}): computed with the default grey",
            ))
            return self.default_material()

    def add(self, part: Part) -> Optional[int]:
        """Add ``part``; returns its mesh id (None, with a message, if the library refused it)."""
        mid = self.material_id(part.material, part.label)
        try:
            mesh = self.scene.add_mesh(part.vertices, part.triangles, mid, layer=part.layer_id)
        except solstice.SolsticeError as e:
            self.messages.append(Message("Error", f"object '{part.label}': {e.message}: left out"))
            return None
        self.meshes += 1
        return mesh


def load_document(
    doc: Document,
    scene: solstice.Scene,
    *,
    options: Optional[Options] = None,
    include_hidden_layers: bool = False,
    loader: Optional[SceneLoader] = None,
    messages: Optional[List[Message]] = None,
) -> Dict[str, int]:
    """Load a document's visible objects into ``scene``; returns part key → mesh id. With
    ``include_hidden_layers`` the objects of hidden layers are loaded too and their layers
    hidden in the scene (so that showing them later is one edit)."""
    loader = loader or SceneLoader(scene)
    out: Dict[str, int] = {}
    notes = list(doc.messages)
    hidden_layers = set()
    for obj in doc.objects():
        attrs = obj.Attributes
        if not object_visible(attrs):
            continue
        li = int(attrs.LayerIndex)
        if not doc.layer_visible(li):
            if not include_hidden_layers:
                continue
            hidden_layers.add(li)
        parts, msgs = object_parts(doc, obj, options)
        notes.extend(msgs)
        for part in parts:
            mesh = loader.add(part)
            if mesh is not None:
                out[part.key] = mesh
    for li in sorted(hidden_layers):
        scene.set_layer_visible(layer_id(li), False)
    notes.extend(loader.messages)
    loader.messages.clear()
    if messages is not None:
        messages.extend(notes)
    return out


def read_3dm(path: Any) -> Any:
    import os

    import rhino3dm

    model = rhino3dm.File3dm.Read(os.fspath(path))
    if model is None:
        raise solstice.SolsticeIOError(f"{os.fspath(path)}: not a readable .3dm file")
    return model


def load_3dm(path: Any, scene: solstice.Scene, *, options: Optional[Options] = None,
             messages: Optional[List[Message]] = None) -> Dict[str, int]:
    """Load a ``.3dm`` file's visible objects into ``scene`` (model units → metres); returns
    object id (str) → mesh id. A block instance whose parts have different materials gives
    several meshes: the first under the object id, the others under ``"id#1"``, ``"id#2"``….
    Objects left out and materials replaced are reported in ``messages``."""
    return load_document(Document(read_3dm(path)), scene, options=options, messages=messages)
