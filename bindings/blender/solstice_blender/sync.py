"""Blender depsgraph → one live `solstice.Scene`, kept in step by edits (never a reload):
an object moved → `set_transform`, geometry edited → `replace_mesh`, a collection hidden →
`set_layer_visible`, objects added/deleted → `add_mesh`/`remove_mesh`, material changed →
`set_material`, sky settings changed → `set_sky`."""

from collections import Counter
from dataclasses import dataclass, field

import bpy

from . import convert
from ._lib import solstice


@dataclass
class _Entry:
    """What one Blender object/instance became in the Solstice scene."""

    name: str
    object_name: str
    layer: int
    matrix: tuple
    meshes: dict = field(default_factory=dict)  # material slot -> Solstice mesh id
    materials: dict = field(default_factory=dict)  # material slot -> Solstice material id


class SceneSync:
    """The mapping Blender object → Solstice mesh ids of one scene, and the edits that keep
    the Solstice scene equal to the depsgraph. ``counts`` tallies the edits made (tests and
    the status line read it); ``warnings`` collects messages naming objects."""

    def __init__(self, for_render: bool):
        self.for_render = for_render
        self.scene = solstice().Scene()
        self.entries = {}  # instance key -> _Entry
        self.layers = {}  # collection name -> layer id (0: the scene collection)
        self.layer_visible = {}  # layer id -> bool as last sent
        self.material_ids = {}  # RADIANCE text -> material id
        self.materials = convert.MaterialTable()
        self.scale = None
        self.sky = None
        self.counts = Counter()
        self.warnings = []

    def close(self):
        self.scene.close()

    # -- pieces ----------------------------------------------------------------------------

    def _layer(self, collection: str, scene) -> int:
        if collection not in self.layers:
            ids = self.layers.values()
            self.layers[collection] = 0 if collection == scene.collection.name else max(ids, default=0) + 1
        return self.layers[collection]

    def _material(self, material, object_name) -> int:
        _name, text = self.materials.get(material, object_name, self.warnings)
        if text not in self.material_ids:
            self.material_ids[text] = self.scene.define_material(text)
        return self.material_ids[text]

    def _add(self, inst, scene) -> _Entry:
        entry = _Entry(inst.name, inst.object_name, self._layer(inst.collection, scene),
                       convert.matrix_metres(inst.matrix_world, self.scale))
        self._set_geometry(entry, inst)
        self.counts["add"] += 1
        return entry

    def _set_geometry(self, entry: _Entry, inst) -> None:
        """Add, replace or remove the entry's per-slot meshes to match the object's geometry."""
        parts = {}
        for part in convert.mesh_parts(inst.obj):
            label = inst.name if len(parts) == 0 and part.slot == 0 else f"{inst.name} [slot {part.slot}]"
            ok = convert.checked(label, part.vertices, part.triangles, self.warnings)
            if ok is not None:
                parts[part.slot] = (part, ok)
        for slot in list(entry.meshes):
            if slot not in parts:
                self.scene.remove_mesh(entry.meshes.pop(slot))
                entry.materials.pop(slot, None)
        for slot, (part, (v, t)) in parts.items():
            mat = self._material(part.material, inst.name)
            if slot in entry.meshes:
                self.scene.replace_mesh(entry.meshes[slot], v, t)
                if entry.materials[slot] != mat:
                    self.scene.set_material(entry.meshes[slot], mat)
            else:
                mesh = self.scene.add_mesh(v, t, mat, layer=entry.layer)
                self.scene.set_transform(mesh, entry.matrix)
                entry.meshes[slot] = mesh
            entry.materials[slot] = mat

    def _remove(self, key) -> None:
        entry = self.entries.pop(key)
        for mesh in entry.meshes.values():
            self.scene.remove_mesh(mesh)
        self.counts["remove"] += 1

    def _set_transform(self, entry: _Entry, matrix: tuple) -> None:
        entry.matrix = matrix
        for mesh in entry.meshes.values():
            self.scene.set_transform(mesh, matrix)
        self.counts["transform"] += 1

    # -- the sync --------------------------------------------------------------------------

    def update(self, depsgraph, geometry_changed=None, material_changed=None, sky=True) -> None:
        """Bring the Solstice scene level with ``depsgraph``. Which objects' geometry and which
        materials changed come from ``depsgraph.updates`` (valid in ``view_update`` and
        depsgraph handlers) unless given; moves, layers and additions/removals are found by
        comparison, so the first call builds the scene."""
        scene = depsgraph.scene
        if geometry_changed is None or material_changed is None:
            geo, mats = changed_ids(depsgraph)
            geometry_changed = geo if geometry_changed is None else geometry_changed
            material_changed = mats if material_changed is None else material_changed
        scale = convert.unit_scale(scene)
        rescaled = self.scale is not None and scale != self.scale
        self.scale = scale

        visible = convert.visible_collections(depsgraph.view_layer, self.for_render)
        for collection, layer in self.layers.items():
            shown = collection in visible
            if self.layer_visible.get(layer, True) != shown:
                self.scene.set_layer_visible(layer, shown)
                self.layer_visible[layer] = shown
                self.counts["layer"] += 1

        seen = set()
        for inst in convert.iter_instances(depsgraph, self.for_render):
            seen.add(inst.key)
            entry = self.entries.get(inst.key)
            layer = self._layer(inst.collection, scene)
            if entry is not None and entry.layer != layer:  # moved to another collection
                self._remove(inst.key)
                entry = None
            if entry is None:
                self.entries[inst.key] = self._add(inst, scene)
                continue
            if inst.object_name in geometry_changed:
                self._set_geometry(entry, inst)
                self.counts["replace"] += 1
            elif material_changed and any(
                s.material is not None and s.material.original.name in material_changed
                for s in inst.obj.material_slots
            ):
                self.materials = convert.MaterialTable()  # re-read the changed material
                self._set_geometry(entry, inst)
                self.counts["material"] += 1
            matrix = convert.matrix_metres(inst.matrix_world, scale)
            if rescaled or matrix != entry.matrix:
                self._set_transform(entry, matrix)

        for key in [k for k in self.entries if k not in seen]:
            entry = self.entries[key]
            hidden = not self.layer_visible.get(entry.layer, True)
            if hidden and entry.object_name in bpy.data.objects:
                continue  # on a hidden layer: kept for when the collection shows again
            self._remove(key)

        if sky:
            self.update_sky(scene)

    def update_sky(self, scene) -> None:
        kw = convert.sky_kwargs(scene.solstice)
        if kw != self.sky:
            self.scene.set_sky(**kw)
            self.sky = kw
            self.counts["sky"] += 1

    @property
    def mesh_count(self) -> int:
        return sum(len(e.meshes) for e in self.entries.values())


def changed_ids(depsgraph) -> tuple:
    """(names of objects whose geometry changed, names of materials that changed) from a
    depsgraph's pending updates."""
    geometry, materials = set(), set()
    mesh_users = None
    for update in depsgraph.updates:
        idb = update.id
        if isinstance(idb, bpy.types.Object):
            if update.is_updated_geometry:
                geometry.add(idb.original.name)
        elif isinstance(idb, bpy.types.Material):
            materials.add(idb.original.name)
        elif isinstance(idb, bpy.types.ID) and update.is_updated_geometry and hasattr(idb, "original"):
            if mesh_users is None:  # object data edited: the objects using it
                mesh_users = {}
                for obj in bpy.data.objects:
                    if obj.data is not None:
                        mesh_users.setdefault(obj.data.name, set()).add(obj.name)
            geometry |= mesh_users.get(idb.original.name, set())
    return geometry, materials
