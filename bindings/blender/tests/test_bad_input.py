"""Test 6: bad input never crashes Blender nor claims a result: a mesh with a NaN vertex and
a mesh of only degenerate faces are skipped with warnings naming them (export, F12, live
sync); an unreadable EPW gives an error naming the file and writes nothing; a cancelled
annual run leaves no result claimed complete."""

import os
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import _common as c  # noqa: E402

import bpy  # noqa: E402


def add_bad_objects():
    room = bpy.data.collections["Room"]
    nan = bpy.data.meshes.new("NaN mesh")
    nan.from_pydata([(1, 1, 1), (2, 1, 1), (float("nan"), 2, 1)], [], [(0, 1, 2)])
    c.add_object("Bad NaN", nan, bpy.data.materials["Wall"], room)
    flat = bpy.data.meshes.new("Flat mesh")
    flat.from_pydata([(1, 1, 1), (2, 1, 1), (3, 1, 1), (1, 1, 1)], [], [(0, 1, 2), (1, 2, 3)])  # collinear
    c.add_object("Bad Degenerate", flat, None, room)


def call_op(op, **kw):
    """An operator's result; in background mode an operator that reports an error raises."""
    try:
        return op(**kw)
    except RuntimeError as e:
        print("operator error:", e)
        return {"CANCELLED"}


def main():
    c.register()
    objs = c.build_room()
    add_bad_objects()
    from solstice_blender import export, operators, sync

    scene = bpy.context.scene
    props = scene.solstice
    tmp = tempfile.mkdtemp(prefix="solstice-bad-")

    # Export: both skipped, each named; the rest written.
    dg = bpy.context.evaluated_depsgraph_get()
    rad = os.path.join(tmp, "room.rad")
    triangles, warnings = export.write_rad(dg, rad)
    print("export warnings:", warnings)
    c.check(any("Bad NaN" in w and "nan" in w.lower() for w in warnings), "the NaN mesh is skipped with a warning naming it")
    c.check(any("Bad Degenerate" in w for w in warnings), "the degenerate mesh is skipped with a warning naming it")
    c.check(triangles == 124, f"the good objects were written ({triangles} triangles)")
    c.check("Bad" not in open(rad).read().split("\n", 2)[2], "neither bad object is in the file")

    # Live sync: same warnings, nothing added for them.
    s = sync.SceneSync(for_render=False)
    s.update(dg, set(), set())
    c.check(any("Bad NaN" in w for w in s.warnings) and any("Bad Degenerate" in w for w in s.warnings),
            "the live sync names both bad objects")
    c.check(not s.entries[("Bad NaN",)].meshes and not s.entries[("Bad Degenerate",)].meshes,
            "the live sync added no mesh for them")
    s.close()

    # F12 still renders.
    c.set_resolution(64, 64)
    props.passes = 1
    bpy.ops.render.render()
    c.check(props.result_valid, "F12 renders the rest of the scene")

    # Unreadable EPW: an error naming the file, nothing written.
    bpy.context.view_layer.objects.active = objs["floor"]
    before = set(bpy.data.objects.keys())
    grid = os.path.join(tmp, "grid.pts")
    missing = os.path.join(tmp, "no such weather.epw")
    ok, message, _ = operators.run_daylight_autonomy(bpy.context, missing, points_path=grid)
    print("missing EPW:", message)
    c.check(not ok and "no such weather.epw" in message, "a missing EPW gives an error naming the file")
    junk = os.path.join(tmp, "junk.epw")
    with open(junk, "w") as f:
        f.write("this is not a weather file\n1,2,3\n")
    r = call_op(bpy.ops.solstice.daylight_autonomy, epw_path=junk, points_path=grid)
    ok, message, _ = operators.run_daylight_autonomy(bpy.context, junk, points_path=grid)
    print("junk EPW:", message)
    c.check(r == {"CANCELLED"} and not ok and "junk.epw" in message, "an unreadable EPW gives an error naming the file")
    c.check(not os.path.exists(grid) and set(bpy.data.objects.keys()) == before, "nothing was written or added")
    c.check(props.da_state == "NONE", f"no result claimed ({props.da_state})")
    props.epw_path = junk
    rad2 = os.path.join(tmp, "sky from junk.rad")
    r = call_op(bpy.ops.solstice.export_scene, filepath=rad2)
    c.check(r == {"CANCELLED"} and not os.path.exists(rad2), "export with an unreadable sky EPW writes nothing")
    leftovers = [n for n in os.listdir(tmp) if n.startswith(".solstice-")]
    c.check(not leftovers, f"no partial files left ({leftovers})")
    props.epw_path = ""

    # Cancel mid-run: no result claimed, no grid object, no grid file.
    seen = []

    def cancel_soon(fraction):
        seen.append(fraction)
        return len(seen) >= 2

    ok, message, _ = operators.run_daylight_autonomy(bpy.context, c.epw_path(), samples=64, points_path=grid,
                                                     progress=cancel_soon)
    print("cancel:", message, "after progress", seen)
    c.check(not ok and props.da_state == "CANCELLED", f"cancel leaves the state CANCELLED ({props.da_state})")
    c.check(seen and seen[-1] < 1.0, "cancelled before the end")
    c.check(bpy.data.objects.get("Solstice DA grid") is None and not os.path.exists(grid),
            "a cancelled run adds no grid object and writes no grid")
    ok, message, _ = operators.run_daylight_autonomy(bpy.context, c.epw_path(), samples=16)
    c.check(ok and props.da_state == "DONE", "Blender survives all of it: a later run completes")


c.run(main)
