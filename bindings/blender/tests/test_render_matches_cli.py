"""Test 1: the room rendered through the engine (128², N passes, seed S) equals
`solstice render` of the add-on's own exported .rad with the same view, seed and passes:
Ev within 0.1 %, DGP within 0.001 (the same computation)."""

import json
import math
import os
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import _common as c  # noqa: E402

import bpy  # noqa: E402

PASSES, SEED = 16, 7


def main():
    c.register()
    c.build_room()
    c.set_resolution(128, 128)
    scene = bpy.context.scene
    props = scene.solstice
    props.passes, props.seed = PASSES, SEED
    bpy.ops.render.render()
    c.check(props.result_valid, "the render stored glare figures")
    c.check(props.frames == PASSES + 1, f"the render ran preview + {PASSES} passes ({props.frames} frames)")
    print(f"engine: Ev {props.ev:.2f} ± {props.ev_std_error:.2f} lx, DGP {props.dgp:.4f} ± {props.dgp_std_error:.4f}, UGR {props.ugr:.2f}")

    import solstice
    tmp = tempfile.mkdtemp(prefix="solstice blender ")
    rad = os.path.join(tmp, "room.rad")
    c.check(bpy.ops.solstice.export_scene(filepath=rad) == {"FINISHED"}, "export_scene finished")
    text = open(rad, encoding="utf-8").read()
    c.check("void glass Glazing" in text and "desk_top" in text, "export has the glass and the desk's own material")
    c.check("polygon" in text and "source sky" in text, "export has polygons and the sky's glows")
    compare_with_cli(scene, rad, tmp, "perspective", rel=1e-3)

    # The same for an equidistant fisheye (-vta): Cycles keeps its settings on camera.data.cycles
    # in Blender 3.x, on camera.data in 4.x.
    cam = scene.camera.data
    cam.type = "PANO"
    holder = cam if hasattr(cam, "panorama_type") else cam.cycles
    holder.panorama_type = "FISHEYE_EQUIDISTANT"
    holder.fisheye_fov = math.radians(180.0)
    scene.camera.rotation_euler = (math.radians(90), 0.0, math.radians(180))
    bpy.ops.render.render()
    c.check(props.result_valid, "the fisheye render stored glare figures")
    print(f"engine: Ev {props.ev:.2f} ± {props.ev_std_error:.2f} lx, DGP {props.dgp:.4f} ± {props.dgp_std_error:.4f}")
    rad2 = os.path.join(tmp, "room fisheye.rad")
    bpy.ops.solstice.export_scene(filepath=rad2)
    view = compare_with_cli(scene, rad2, tmp, "fisheye", rel=1e-3)
    v = solstice.View.from_string(view)
    c.check(v.kind == 2 and abs(v.vh - 180) < 1e-4 and abs(v.vv - 180) < 1e-4, f"the fisheye is -vta 180° ({view[:4]} -vh {v.vh:.4f})")


def compare_with_cli(scene, rad, tmp, what, rel):
    """`solstice render` of the exported file with the engine's view, seed and passes."""
    from solstice_blender import convert
    props = scene.solstice
    view = convert.camera_view(scene.camera, scene, (128, 128)).to_string()
    vf = os.path.join(tmp, f"{what}.vf")
    with open(vf, "w", encoding="utf-8") as f:
        f.write("rvu " + view + "\n")
    out = c.run_cli("render", rad, "-vf", vf, "-x", 128, "-y", 128, "--passes", PASSES, "--seed", SEED,
                    "-o", os.path.join(tmp, f"{what}.hdr"), "--metrics", "--json", "--quiet")
    m = json.loads(out)
    ev, dgp = float(m["ev"]), float(m["dgp"])
    print(f"cli:    Ev {ev:.2f} lx, DGP {dgp:.4f}, UGR {m.get('ugr')}")
    diff = f"{100 * (props.ev / ev - 1):+.3f} %"
    c.check(c.close(props.ev, ev, rel=rel), f"{what}: Ev {props.ev:.2f} equals the CLI's {ev:.2f} within {100 * rel:g} % ({diff})")
    c.check(abs(props.dgp - dgp) <= 1e-3, f"{what}: DGP {props.dgp:.4f} equals the CLI's {dgp:.4f} within 0.001")
    return view


c.run(main)
