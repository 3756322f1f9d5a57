"""Test 7 (GUI, under xvfb-run): the README's picture and the live viewport.

1. F12 at 256² through the engine; the library's tone-mapped and false-colour images, the
   legend and the DGP/Ev figures composed with `gpu` + `blf` into render.png (written to
   $SOLSTICE_BLENDER_PICTURES, default a temporary folder).
2. A 3D view switched to Rendered shading with the Solstice engine: view_draw draws the
   session's image with the `gpu` module and overlays DGP/Ev; the image refines (frames grow
   while the session runs on the library's thread); leaving the camera view and orbiting
   reaches view_draw as a view change (set_view, not a new scene). A screenshot of the
   window is saved as viewport.png.
Run as: xvfb-run -a blender --factory-startup --python gui_test_viewport_picture.py"""

import os
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import _common as c  # noqa: E402

import bpy  # noqa: E402
from mathutils import Euler, Matrix  # noqa: E402

OUT = os.environ.get("SOLSTICE_BLENDER_PICTURES") or tempfile.mkdtemp(prefix="solstice-pictures-")


def compose_picture(path):
    """Tone-mapped | false colour + legend, with the figures above, drawn offscreen."""
    import gpu
    from solstice_blender import engine

    props = bpy.context.scene.solstice
    tone, false = engine.LAST_RENDER["tonemap"], engine.LAST_RENDER["falsecolor"]
    h, w, _ = tone.shape
    legend_w, top = 120, 34
    W, H = 2 * w + legend_w + 12, h + top
    off = gpu.types.GPUOffScreen(W, H)
    with off.bind():
        fb = gpu.state.active_framebuffer_get()
        fb.clear(color=(0.12, 0.12, 0.12, 1.0))
        with gpu.matrix.push_pop(), gpu.matrix.push_pop_projection():
            gpu.matrix.load_matrix(Matrix.Identity(4))
            ortho = Matrix(((2 / W, 0, 0, -1), (0, 2 / H, 0, -1), (0, 0, 1, 0), (0, 0, 0, 1)))
            gpu.matrix.load_projection_matrix(ortho)
            engine.draw_image(tone, w, h, (0, 0), srgb_target=False)
            engine.draw_image(false, w, h, (w + 4, 0), srgb_target=False)
            entries = list(props.legend)
            step = h // max(len(entries), 1)
            import numpy as np
            for k, e in enumerate(entries):
                sw = np.empty((1, 1, 4), dtype=np.uint8)
                sw[0, 0, :3] = [round(255 * x) for x in e.color]
                sw[0, 0, 3] = 255
                engine.draw_image(sw, 18, step - 4, (2 * w + 10, k * step + 2), srgb_target=False)
            text = (f"DGP {props.dgp:.3f} ± {props.dgp_std_error:.3f}   Ev {props.ev:.0f} ± "
                    f"{props.ev_std_error:.0f} lx   UGR {props.ugr:.1f}   ({props.frames} frames, Solstice in Blender)")
            engine.draw_overlay(text, H + 26, x=8, size=13)
            for k, e in enumerate(entries):
                engine.draw_overlay(f"{e.value:.0f} cd/m²", (k * step + 2 + step // 2 - 4) + 48, x=2 * w + 32, size=11)
        buf = fb.read_color(0, 0, W, H, 4, 0, "UBYTE")
    off.free()
    import numpy as np
    pixels = np.asarray(buf.to_list(), dtype=np.float32).reshape(-1) / 255.0
    img = bpy.data.images.new("Solstice picture", W, H, alpha=False)
    img.pixels.foreach_set(pixels)
    img.filepath_raw = path
    img.file_format = "PNG"
    img.save()
    return W, H


def view3d():
    for window in bpy.context.window_manager.windows:
        for area in window.screen.areas:
            if area.type == "VIEW_3D":
                return window, area
    raise RuntimeError("no 3D view")


def main():
    bpy.context.preferences.view.show_splash = False
    c.register()
    c.build_room()
    c.set_resolution(256, 256)
    props = bpy.context.scene.solstice
    props.passes, props.seed = 16, 3
    bpy.ops.render.render()
    c.check(props.result_valid, f"F12 gave DGP {props.dgp:.3f} ± {props.dgp_std_error:.3f}")
    path = os.path.join(OUT, "render.png")
    size = compose_picture(path)
    c.check(os.path.getsize(path) > 10000, f"wrote {path} ({size[0]}×{size[1]})")

    window, area = view3d()
    space = area.spaces.active
    space.shading.type = "RENDERED"
    space.region_3d.view_perspective = "CAMERA"
    space.overlay.show_overlays = False
    props.passes = 64  # keep refining while the test watches
    from solstice_blender import engine
    stats = engine.VIEWPORT_STATS
    state = {"phase": "refine", "t0": time.monotonic(), "frames": []}

    def tick():
        t = time.monotonic() - state["t0"]
        if state["phase"] == "refine":
            state["frames"].append(stats["frames"])
            if stats["draws"] >= 3 and stats["frames"] >= 4 and "DGP" in stats["overlay"]:
                c.check(True, f"view_draw drew {stats['draws']} times, frame {stats['frames']}, overlay '{stats['overlay']}'")
                growing = [f for f in state["frames"] if f > 0]
                c.check(len(set(growing)) >= 2, f"the image refined between draws (frames seen {sorted(set(growing))})")
                state.update(phase="orbit", sessions=stats["sessions"], views=stats["view_changes"], t0=time.monotonic())
                rv3d = space.region_3d
                rv3d.view_perspective = "PERSP"
                rv3d.view_rotation = Euler((1.3, 0.0, 2.6)).to_quaternion()
                area.tag_redraw()
            elif t > 60:
                c.check(False, f"viewport refined (draws {stats['draws']}, frames {stats['frames']}, overlay '{stats['overlay']}')")
                return finish()
            return 0.5
        if state["phase"] == "orbit":
            if stats["view_changes"] > state["views"] and stats["draws"] > 0:
                c.check(stats["sessions"] == state["sessions"],
                        f"orbiting changed the view of the same session ({stats['view_changes'] - state['views']} set_view calls)")
                state.update(phase="shot", t0=time.monotonic())
                space.region_3d.view_perspective = "CAMERA"
                area.tag_redraw()
                return 4.0  # let the camera view refine for the screenshot
            if t > 30:
                c.check(False, "orbiting reached view_draw as a view change")
                return finish()
            return 0.5
        full, shot = os.path.join(OUT, "viewport_full.png"), os.path.join(OUT, "viewport.png")
        with bpy.context.temp_override(window=window, area=area):
            bpy.ops.screen.screenshot(filepath=full)
        img = bpy.data.images.load(full)
        img.scale(img.size[0] // 2, img.size[1] // 2)  # half size keeps the README light
        img.filepath_raw, img.file_format = shot, "PNG"
        img.save()
        os.remove(full)
        c.check(os.path.exists(shot), f"viewport screenshot {shot} ({stats['overlay']})")
        return finish()

    def finish():
        c.run(lambda: None)  # exits with the checks' verdict
        return None

    bpy.app.timers.register(tick, first_interval=1.0)


try:
    main()
except Exception:  # noqa: BLE001
    import traceback
    traceback.print_exc()
    c._failures.append("exception")
    c.run(lambda: None)
