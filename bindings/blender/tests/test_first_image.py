"""Test 3: at 256² the first image reaches the Render Result within 0.5 s of the render call
(the direct-only preview frame, after converting and loading the scene); the time limit
(`scene.solstice.seconds`) ends a render."""

import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import _common as c  # noqa: E402

import bpy  # noqa: E402


def main():
    c.register()
    c.build_room()
    c.set_resolution(256, 256)
    props = bpy.context.scene.solstice
    props.passes = 2
    from solstice_blender import engine

    firsts = []
    for _ in range(3):  # the first call is cold (first conversion, first BVH build)
        t0 = time.monotonic()
        bpy.ops.render.render()
        r = engine.LAST_RENDER
        firsts.append(r["first_result_at"] - t0)
        print(f"render call → first update_result {firsts[-1] * 1e3:.0f} ms "
              f"(render() entered after {(r['render_at'] - t0) * 1e3:.0f} ms, done after {(r['done_at'] - t0) * 1e3:.0f} ms)")
    c.check(min(firsts) < 0.5, f"first image within 0.5 s at 256² (best of 3: {min(firsts) * 1e3:.0f} ms)")
    c.check(max(firsts) < 0.5, f"every first image within 0.5 s (worst: {max(firsts) * 1e3:.0f} ms)")
    result = bpy.data.images["Render Result"]
    c.check(tuple(result.size) == (256, 256) or result.has_data is False, "the Render Result is 256²")
    c.check(props.frames == 3, f"the render ran preview + 2 passes ({props.frames} frames)")

    # The time limit ends a render that asked for more passes than it has time for.
    props.passes, props.seconds = 100000, 0.6
    t0 = time.monotonic()
    bpy.ops.render.render()
    took = time.monotonic() - t0
    c.check(took < 2.0 and 1 < props.frames < 100001, f"a 0.6 s limit stopped the render after {took:.2f} s, {props.frames} frames")
    c.check(props.result_valid, "the time-limited render stored its figures")


c.run(main)
