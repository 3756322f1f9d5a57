"""The converted scene as one RADIANCE .rad file (materials, meshes in world metres, sky).
Export writes it and F12 renders load it, so that an F12 render and `solstice render` of the
exported file are one computation (the library groups file polygons by material, which
`add_mesh` of the same triangles does not; the live viewport uses `sync.SceneSync`)."""

import os

import bpy

from . import convert
from ._lib import solstice


def write_rad(depsgraph, path: str, for_render: bool = True) -> tuple:
    """Write ``depsgraph``'s scene to ``path``; returns (triangles written, warnings naming
    objects). The sky is computed first, so that a bad weather file writes nothing, and
    RadWriter moves the file into place only when it is complete."""
    sol = solstice()
    scene = depsgraph.scene
    sky_text = sol.sky_rad_text(**convert.sky_kwargs(scene.solstice))
    scale = convert.unit_scale(scene)
    table, warnings = convert.MaterialTable(), []
    materials, meshes = {}, []
    for inst in convert.iter_instances(depsgraph, for_render):
        matrix = convert.matrix_metres(inst.matrix_world, scale)
        for part in convert.mesh_parts(inst.obj):
            label = inst.name if part.slot == 0 else f"{inst.name} [slot {part.slot}]"
            ok = convert.checked(label, convert.apply_matrix(matrix, part.vertices), part.triangles, warnings)
            if ok is None:
                continue
            name, text = table.get(part.material, inst.name, warnings)
            materials.setdefault(text, name)
            meshes.append((label, name, ok))
    with sol.host.RadWriter(path) as rad:
        rad.comment(f"Solstice scene exported from Blender {bpy.app.version_string}: "
                    f"{os.path.basename(bpy.data.filepath) or 'unsaved file'}, scene '{scene.name}'")
        rad.comment(f"metres (unit scale {scale} m per Blender unit)")
        for text in materials:
            rad.material(text)
        for label, material_name, (v, t) in meshes:
            rad.mesh(label, material_name, v, t)
        rad.sky(sky_text)
        triangles = rad.triangles
    return triangles, warnings


def load_scene(depsgraph, for_render: bool = True) -> tuple:
    """(a `solstice.Scene` of exactly what Export writes, warnings): written to a temporary
    .rad file and loaded, for F12 renders and daylight autonomy."""
    import tempfile

    with tempfile.TemporaryDirectory(prefix="solstice-") as tmp:
        path = os.path.join(tmp, "scene.rad")
        _triangles, warnings = write_rad(depsgraph, path, for_render)
        return solstice().Scene(path), warnings
