"""Conversion details: collection instances are expanded with their own world matrices (and
moving the instancer is a transform edit of the instance), multi-material objects become one
mesh per material slot, and F12 renders them."""

import os
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import _common as c  # noqa: E402

import bpy  # noqa: E402


def main():
    c.register()
    objs = c.build_room()
    from solstice_blender import export, sync

    scene = bpy.context.scene
    # A second desk as an instance of the Furniture collection, 1.5 m further north.
    empty = bpy.data.objects.new("Desk copy", None)
    empty.instance_type = "COLLECTION"
    empty.instance_collection = bpy.data.collections["Furniture"]
    empty.location = (0.0, 1.5, 0.0)
    bpy.data.collections["Room"].objects.link(empty)
    # A box with two materials: top faces red plastic, the rest metal.
    mesh = c.box_mesh("Cabinet", (0.2, 4.0, 0.0), (0.8, 4.8, 1.2))
    red = c.principled("Red", (0.6, 0.1, 0.1))
    steel = c.principled("Steel", (0.7, 0.7, 0.7), roughness=0.3, metallic=1.0)
    cabinet = c.add_object("Cabinet", mesh, red, bpy.data.collections["Room"])
    mesh.materials.append(steel)
    for poly in mesh.polygons:
        poly.material_index = 0 if poly.normal.z > 0.5 else 1

    tmp = tempfile.mkdtemp(prefix="solstice-inst-")
    rad = os.path.join(tmp, "room.rad")
    triangles, warnings = export.write_rad(bpy.context.evaluated_depsgraph_get(), rad)
    text = open(rad).read()
    inst_lines = [line for line in text.splitlines() if " polygon Desk__instance_in_Desk_copy_." in line]
    c.check(len(inst_lines) == 12, f"the instanced desk is exported (12 triangles, got {len(inst_lines)})")
    ys = [float(v) for v in inst_lines[0].split()[7::3]] if inst_lines else []
    c.check(ys and min(ys) > 1.6 + 1.5 - 1e-6, f"with the instancer's offset (y {ys})")
    c.check("void metal Steel" in text and "void plastic Red" in text, "both materials of the cabinet are exported")
    c.check(sum(" polygon Cabinet" in line for line in text.splitlines()) == 12, "the cabinet's 12 triangles, split by slot")
    c.check(triangles == 124 + 12 + 12, f"{triangles} triangles in all")

    s = sync.SceneSync(for_render=False)
    s.update(bpy.context.evaluated_depsgraph_get(), set(), set())
    keys = [k for k in s.entries if len(k) == 3]
    c.check(len(keys) == 1 and keys[0][:2] == ("Desk copy", "Desk"), f"the sync has the instance ({keys})")
    c.check(len(s.entries[("Cabinet",)].meshes) == 2, "the sync has one mesh per material slot of the cabinet")
    calls = []
    bpy.app.handlers.depsgraph_update_post.append(lambda _s, dg: (calls.append(1), s.update(dg)))
    before = dict(s.counts)
    empty.location = (0.0, 1.0, 0.0)
    bpy.context.view_layer.update()
    delta = {k: s.counts[k] - before.get(k, 0) for k in s.counts if s.counts[k] != before.get(k, 0)}
    c.check(calls and delta == {"transform": 1}, f"moving the instancer is one transform edit ({delta})")
    s.close()

    c.set_resolution(64, 64)
    scene.solstice.passes = 1
    bpy.ops.render.render()
    c.check(scene.solstice.result_valid, "F12 renders the instances and the two-material cabinet")
    del objs, cabinet


c.run(main)
