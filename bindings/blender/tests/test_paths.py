"""Test 5: paths with spaces and non-ASCII characters: the room saved as
`Prüfraum 1/office.blend` and reopened (settings kept), its sky from an EPW under such a
folder, exported and analysed there; the unit scale is applied (a room drawn in centimetres
exports the same metres)."""

import os
import shutil
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import _common as c  # noqa: E402

import bpy  # noqa: E402


def main():
    c.register()
    root = tempfile.mkdtemp(prefix="solstice ")
    folder = os.path.join(root, "Prüfraum 1")
    os.makedirs(os.path.join(folder, "Wetter Daten"))
    epw = os.path.join(folder, "Wetter Daten", "Greensboro Wetter ä.epw")
    shutil.copy(c.epw_path(), epw)

    objs = c.build_room()
    props = bpy.context.scene.solstice
    props.epw_path, props.epw_hour = epw, 2000
    blend = os.path.join(folder, "office.blend")
    bpy.ops.wm.save_as_mainfile(filepath=blend)
    bpy.ops.wm.open_mainfile(filepath=blend)
    props = bpy.context.scene.solstice
    c.check(bpy.data.filepath == blend, f"reopened {bpy.data.filepath}")
    c.check(props.epw_path == epw and props.epw_hour == 2000, "the Solstice settings were saved with the file")

    rad = os.path.join(folder, "Büro Szene.rad")
    c.check(bpy.ops.solstice.export_scene(filepath=rad) == {"FINISHED"}, "export under the non-ASCII folder")
    text = open(rad, encoding="utf-8").read()
    import solstice
    with solstice.Weather(epw) as w:
        kw = w.sky(2000)
    kw["ground_reflectance"] = props.ground_reflectance
    c.check(solstice.sky_rad_text(**kw).strip() in text, "the exported sky is the EPW's hour 2000")
    with solstice.Scene(rad) as s:
        c.check(s.version > 0, "the exported file loads in the library")

    bpy.context.view_layer.objects.active = bpy.data.objects["Floor"]
    grid = os.path.join(folder, "Sensoren Gitter.pts")
    r = bpy.ops.solstice.daylight_autonomy(epw_path=epw, samples=16, seed=2, points_path=grid)
    c.check(r == {"FINISHED"} and props.da_state == "DONE", f"daylight autonomy with the EPW there ({props.da_message})")
    c.check(os.path.exists(grid), "the grid was written under the non-ASCII folder")

    bpy.context.scene.render.resolution_x = bpy.context.scene.render.resolution_y = 64
    bpy.context.scene.render.resolution_percentage = 100
    props.passes = 1
    bpy.ops.render.render()
    c.check(props.result_valid, "F12 renders with the EPW sky")

    # Unit scale: the room drawn in centimetres (scale 0.01) exports the same metres.
    def floor_line(path):
        return next(line for line in open(path, encoding="utf-8") if " polygon Floor.0 " in line)

    c.build_room(scale_length=1.0)
    bpy.context.scene.solstice.epw_path = ""
    m_path, cm_path = os.path.join(folder, "m.rad"), os.path.join(folder, "cm.rad")
    bpy.ops.solstice.export_scene(filepath=m_path)
    c.build_room(scale_length=0.01)
    c.check(abs(bpy.data.objects["Desk"].data.vertices[6].co.z - 75.0) < 1e-3, "the room is drawn in centimetres")
    bpy.ops.solstice.export_scene(filepath=cm_path)
    a = [float(x) for x in floor_line(m_path).split()[6:]]
    b = [float(x) for x in floor_line(cm_path).split()[6:]]
    c.check(max(abs(x - y) for x, y in zip(a, b)) < 1e-5, f"centimetres exported as metres ({b[:3]} vs {a[:3]})")
    del objs


c.run(main)
