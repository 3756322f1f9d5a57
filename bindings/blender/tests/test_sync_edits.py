"""Test 2: depsgraph updates become edits of the live Solstice scene, never a reload: an
object moved → one transform edit (scene version +1), a mesh edited → one replace, a
collection hidden → one layer toggle (its meshes kept), an object deleted/added → remove/add.
Driven like the viewport: a depsgraph_update_post handler hands each update to the
SceneSync, as view_update does; asserted through the session's info and the sync's counts."""

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import _common as c  # noqa: E402

import bpy  # noqa: E402


def main():
    c.register()
    objs = c.build_room()
    from solstice_blender import convert, sync
    import solstice

    scene = bpy.context.scene
    view_layer = bpy.context.view_layer
    s = sync.SceneSync(for_render=False)
    s.update(bpy.context.evaluated_depsgraph_get(), set(), set())
    view = convert.camera_view(scene.camera, scene, (64, 64))
    session = solstice.Session(s.scene, view, width=64, height=64, seed=3, max_frames=2)
    session.step(1.0)
    c.check(session.info.scene_version == s.scene.version, "the session renders the synced scene's version")
    meshes = dict((k, dict(e.meshes)) for k, e in s.entries.items())
    c.check(s.counts["add"] == len(s.entries) and s.mesh_count == 12, f"built: {s.mesh_count} meshes from {len(s.entries)} objects")

    calls = []

    def on_update(_scene, depsgraph):  # what view_update does with the viewport's depsgraph
        calls.append(1)
        s.update(depsgraph)

    bpy.app.handlers.depsgraph_update_post.append(on_update)

    def edit(change):
        before_counts, before_version = dict(s.counts), s.scene.version
        change()
        view_layer.update()
        session.step(1.0)
        delta = {k: s.counts[k] - before_counts.get(k, 0) for k in s.counts if s.counts[k] != before_counts.get(k, 0)}
        return delta, s.scene.version - before_version

    # Move the desk.
    delta, dv = edit(lambda: setattr(objs["desk"], "location", (0.3, 0.0, 0.0)))
    c.check(bool(calls), "the depsgraph handler ran (viewport-style updates)")
    c.check(delta == {"transform": 1}, f"moving the desk made one transform edit ({delta})")
    c.check(dv == 1, f"scene version +1 for the move (got +{dv})")
    info = session.info
    c.check(info.scene_version == s.scene.version, f"session info shows the new scene version {info.scene_version}")
    c.check(all(dict(s.entries[k].meshes) == m for k, m in meshes.items()), "no mesh was re-added (no reload)")
    desk_mesh = s.entries[("Desk",)].meshes[0]
    m = s.entries[("Desk",)].matrix
    c.check(abs(m[0][3] - 0.3) < 1e-6, f"the desk's transform carries the move in metres ({m[0][3]})")

    # Edit the desk's geometry (raise its top).
    def raise_top():
        mesh = objs["desk"].data
        for v in mesh.vertices:
            if v.co.z > 0.74:
                v.co.z = 0.8
        mesh.update()

    delta, dv = edit(raise_top)
    c.check(delta == {"replace": 1}, f"editing the desk's mesh made one replace ({delta})")
    c.check(s.entries[("Desk",)].meshes[0] == desk_mesh, "the desk keeps its mesh id")

    # Hide the Furniture collection (eye icon): one layer toggle, its mesh kept.
    lc = view_layer.layer_collection.children["Furniture"]
    delta, dv = edit(lambda: setattr(lc, "hide_viewport", True))
    c.check(delta == {"layer": 1}, f"hiding a collection toggled one layer ({delta})")
    c.check(dv == 1, f"scene version +1 for the layer toggle (got +{dv})")
    c.check(("Desk",) in s.entries, "the hidden collection's object is kept for when it shows again")
    delta, dv = edit(lambda: setattr(lc, "hide_viewport", False))
    c.check(delta == {"layer": 1}, f"showing it again toggled the layer back ({delta})")

    # Delete an object, add one.
    delta, _ = edit(lambda: bpy.data.objects.remove(bpy.data.objects["Wall north"]))
    c.check(delta == {"remove": 1}, f"deleting an object removed its mesh ({delta})")

    def add_box():
        c.add_object("Shelf", c.box_mesh("Shelf", (3.0, 4.0, 0.0), (3.8, 4.8, 1.8)),
                     bpy.data.materials["Wall"], bpy.data.collections["Furniture"])

    delta, _ = edit(add_box)
    c.check(delta == {"add": 1}, f"adding an object added one mesh ({delta})")
    session.step(1.0)
    c.check(session.info.scene_version == s.scene.version, "the session follows every edit")
    session.close()
    s.close()


c.run(main)
