"""Shared set-up of the Blender tests: the add-on registered from the source folder, a small
room built with bpy, and pass/fail bookkeeping ending in the process's exit code.

Each test is run as ``blender -b --factory-startup --python TEST`` with the `solstice`
package on PYTHONPATH (run_tests.sh); SOLSTICE_CLI names the command-line program."""

import math
import os
import subprocess
import sys
import traceback

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))  # bindings/blender: the add-on's source folder

import bpy  # noqa: E402

import solstice_blender  # noqa: E402

_failures = []
_checks = [0]


def register():
    solstice_blender.register()
    bpy.context.scene.render.engine = "SOLSTICE"


def check(condition, what):
    _checks[0] += 1
    print(("ok   " if condition else "FAIL ") + what, flush=True)
    if not condition:
        _failures.append(what)


def close(a, b, rel=0.0, abs_=0.0):
    return abs(a - b) <= max(abs_, rel * max(abs(a), abs(b)))


def run(main):
    """Run ``main()``; exit 0 if every check passed, else 1 (exceptions count as failures)."""
    try:
        main()
    except Exception:  # noqa: BLE001 - reported as a failure
        traceback.print_exc()
        _failures.append("exception")
    name = os.path.basename(sys.argv[-1]) if sys.argv else "test"
    print(f"{name}: {_checks[0] - len(_failures)} of {_checks[0]} checks passed", flush=True)
    sys.stdout.flush()
    os._exit(1 if _failures else 0)  # Blender's own exit would print and may keep going


def epw_path():
    """The sample office's weather file (Greensboro TMY3) in the repository."""
    return os.path.normpath(os.path.join(HERE, os.pardir, os.pardir, os.pardir, "samples", "office", "weather",
                                         "USA_NC_Greensboro.723170_TMY3.epw"))


def cli():
    path = os.environ.get("SOLSTICE_CLI")
    if not path or not os.path.exists(path):
        raise RuntimeError("SOLSTICE_CLI must name the solstice command-line program")
    return path


def run_cli(*args):
    r = subprocess.run([cli(), *map(str, args)], capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"solstice {' '.join(map(str, args))} failed: {r.stderr.strip()}")
    return r.stdout


# -- the room ----------------------------------------------------------------------------------


def clear_scene():
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj)
    for coll in list(bpy.data.collections):
        bpy.data.collections.remove(coll)
    for datablocks in (bpy.data.meshes, bpy.data.materials, bpy.data.cameras):
        for block in list(datablocks):
            datablocks.remove(block)


def collection(name):
    coll = bpy.data.collections.get(name) or bpy.data.collections.new(name)
    if coll.name not in bpy.context.scene.collection.children:
        bpy.context.scene.collection.children.link(coll)
    return coll


def principled(name, rgb, roughness=0.5, metallic=0.0, transmission=0.0):
    mat = bpy.data.materials.new(name)
    mat.use_nodes = True
    bsdf = next(n for n in mat.node_tree.nodes if n.type == "BSDF_PRINCIPLED")
    bsdf.inputs["Base Color"].default_value = (*rgb, 1.0)
    bsdf.inputs["Roughness"].default_value = roughness
    bsdf.inputs["Metallic"].default_value = metallic
    socket = bsdf.inputs.get("Transmission Weight") or bsdf.inputs.get("Transmission")
    socket.default_value = transmission
    return mat


def box_mesh(name, lo, hi):
    (x0, y0, z0), (x1, y1, z1) = lo, hi
    verts = [(x0, y0, z0), (x1, y0, z0), (x1, y1, z0), (x0, y1, z0),
             (x0, y0, z1), (x1, y0, z1), (x1, y1, z1), (x0, y1, z1)]
    faces = [(0, 3, 2, 1), (4, 5, 6, 7), (0, 1, 5, 4), (1, 2, 6, 5), (2, 3, 7, 6), (3, 0, 4, 7)]
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata(verts, [], faces)
    mesh.update()
    return mesh


def add_object(name, mesh, material, coll, location=(0, 0, 0)):
    obj = bpy.data.objects.new(name, mesh)
    if material is not None:
        mesh.materials.append(material)
    obj.location = location
    coll.objects.link(obj)
    return obj


def build_room(scale_length=1.0):
    """A 4 × 5 × 3 m room (walls 0.2 m thick) with a 2 × 1.3 m south window of glass (Tvis
    0.88), a desk with a RADIANCE-text material, a camera looking at the window and a Perez
    sky (Boston, 21 March 10:00). Returns dict of the objects. Coordinates are metres / unit
    scale, so that the room is the same size in metres whatever the scale."""
    clear_scene()
    scene = bpy.context.scene
    scene.unit_settings.scale_length = scale_length
    k = 1.0 / scale_length
    room, furniture = collection("Room"), collection("Furniture")
    wall = principled("Wall", (0.5, 0.5, 0.5))
    floor_m = principled("Floor", (0.2, 0.2, 0.2))
    ceiling_m = principled("Ceiling", (0.8, 0.8, 0.8))
    glass = principled("Glazing", (0.88, 0.88, 0.88), roughness=0.0, transmission=1.0)
    desk_m = bpy.data.materials.new("Desk")
    desk_m["radiance"] = "void plastic desk_top\n0\n0\n5 0.4 0.35 0.3 0.02 0.05\n"

    def box(name, lo, hi, mat, coll=room):
        return add_object(name, box_mesh(name, [k * c for c in lo], [k * c for c in hi]), mat, coll)

    objs = {}
    floor = bpy.data.meshes.new("Floor")  # one upward face: the daylight grid's floor
    floor.from_pydata([(0, 0, 0), (k * 4.0, 0, 0), (k * 4.0, k * 5.0, 0), (0, k * 5.0, 0)], [], [(0, 1, 2, 3)])
    objs["floor"] = add_object("Floor", floor, floor_m, room)
    box("Slab", (-0.2, -0.2, -0.3), (4.2, 5.2, -0.05), floor_m)
    objs["ceiling"] = box("Ceiling", (-0.2, -0.2, 3.0), (4.2, 5.2, 3.2), ceiling_m)
    box("Wall west", (-0.2, -0.2,-0.05), (0.0, 5.2, 3.0), wall)
    box("Wall east", (4.0, -0.2,-0.05), (4.2, 5.2, 3.0), wall)
    box("Wall north", (0.0, 5.0,-0.05), (4.0, 5.2, 3.0), wall)
    box("Wall south sill", (0.0, -0.2,-0.05), (4.0, 0.0, 0.9), wall)
    box("Wall south head", (0.0, -0.2, 2.2), (4.0, 0.0, 3.0), wall)
    box("Wall south left", (0.0, -0.2, 0.9), (1.0, 0.0, 2.2), wall)
    box("Wall south right", (3.0, -0.2, 0.9), (4.0, 0.0, 2.2), wall)
    pane = bpy.data.meshes.new("Window")
    pane.from_pydata([(k * 1.0, k * -0.1, k * 0.9), (k * 3.0, k * -0.1, k * 0.9),
                      (k * 3.0, k * -0.1, k * 2.2), (k * 1.0, k * -0.1, k * 2.2)], [], [(0, 1, 2, 3)])
    objs["window"] = add_object("Window", pane, glass, room)
    objs["desk"] = box("Desk", (1.4, 1.6, 0.72), (2.6, 2.4, 0.75), desk_m, furniture)

    cam_data = bpy.data.cameras.new("Camera")
    cam_data.lens = 20.0
    cam = bpy.data.objects.new("Camera", cam_data)
    cam.location = (k * 2.0, k * 4.6, k * 1.4)
    cam.rotation_euler = (math.radians(82), 0.0, math.radians(180))  # looking south, slightly down
    scene.collection.objects.link(cam)
    scene.camera = cam
    objs["camera"] = cam

    p = scene.solstice
    p.sky_kind = "PEREZ"
    p.latitude, p.longitude, p.utc_offset = 42.36, -71.06, -5.0
    p.month, p.day, p.hour, p.dni, p.dhi = 3, 21, 10.0, 800.0, 100.0
    return objs


def set_resolution(w, h):
    r = bpy.context.scene.render
    r.resolution_x, r.resolution_y, r.resolution_percentage = w, h, 100
    r.pixel_aspect_x = r.pixel_aspect_y = 1.0
