"""GUI paths (under xvfb-run, with --enable-event-simulate): F12 as Blender's render job
(INVOKE, the engine on the job thread) stores its glare figures; the daylight-autonomy
operator's modal run (annual on a worker thread, progress, Esc) gives the same sDA/ASE as the
synchronous run, and Esc mid-run cancels it with no result claimed."""

import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import _common as c  # noqa: E402

import bpy  # noqa: E402


def view3d():
    for window in bpy.context.window_manager.windows:
        for area in window.screen.areas:
            if area.type == "VIEW_3D":
                region = next(r for r in area.regions if r.type == "WINDOW")
                return window, area, region
    raise RuntimeError("no 3D view")


def main():
    bpy.context.preferences.view.show_splash = False
    c.register()
    objs = c.build_room()
    c.set_resolution(128, 128)
    scene = bpy.context.scene
    props = scene.solstice
    props.passes, props.seed = 8, 2
    bpy.context.view_layer.objects.active = objs["floor"]
    from solstice_blender import engine, operators

    ok, message, _ = operators.run_daylight_autonomy(bpy.context, c.epw_path(), samples=32, seed=4)
    c.check(ok, f"synchronous run: {message}")
    reference = (props.sda, props.ase, props.da_mean)
    props.da_state = "NONE"
    state = {"phase": "start"}

    def override():
        window, area, region = view3d()
        return bpy.context.temp_override(window=window, area=area, region=region)

    def tick():
        phase, now = state["phase"], time.monotonic()
        if phase == "start":
            engine.LAST_RENDER.clear()
            props.result_valid = False
            with override():
                r = bpy.ops.render.render("INVOKE_DEFAULT")
            c.check("RUNNING_MODAL" in r or "FINISHED" in r, f"F12 started as a render job ({r})")
            state.update(phase="render", t0=now)
        elif phase == "render":
            if "done_at" in engine.LAST_RENDER and not bpy.app.is_job_running("RENDER"):
                c.check(props.result_valid and props.frames == 9,
                        f"the job's render stored DGP {props.dgp:.3f} ± {props.dgp_std_error:.3f} ({props.frames} frames)")
                with override():
                    r = bpy.ops.solstice.daylight_autonomy("INVOKE_DEFAULT", epw_path=c.epw_path(), samples=32, seed=4)
                c.check(r == {"RUNNING_MODAL"}, f"daylight autonomy runs modal ({r})")
                state.update(phase="annual", t0=now)
            elif now - state["t0"] > 60:
                c.check(False, "the F12 job finished within 60 s")
                return finish()
        elif phase == "annual":
            if props.da_state != "RUNNING":
                got = (props.sda, props.ase, props.da_mean)
                c.check(props.da_state == "DONE" and got == reference,
                        f"the modal run equals the synchronous one ({got} vs {reference})")
                with override():
                    r = bpy.ops.solstice.daylight_autonomy("INVOKE_DEFAULT", epw_path=c.epw_path(), samples=16384, seed=4)
                state.update(phase="cancel", t0=now, escaped=False)
            elif now - state["t0"] > 60:
                c.check(False, "the modal run finished within 60 s")
                return finish()
        elif phase == "cancel":
            if not state["escaped"] and now - state["t0"] > 0.7:
                window = view3d()[0]
                c.check(props.da_state == "RUNNING", f"the long run is running at {props.da_progress:.0%}")
                window.event_simulate(type="ESC", value="PRESS")
                window.event_simulate(type="ESC", value="RELEASE")
                state["escaped"] = True
            elif state["escaped"] and props.da_state != "RUNNING":
                c.check(props.da_state == "CANCELLED", f"Esc cancelled the run ({props.da_state}: {props.da_message})")
                return finish()
            elif now - state["t0"] > 60:
                c.check(False, "Esc ended the run within 60 s")
                return finish()
        return 0.2

    def finish():
        c.run(lambda: None)
        return None

    bpy.app.timers.register(tick, first_interval=1.0)


try:
    main()
except Exception:  # noqa: BLE001
    import traceback
    traceback.print_exc()
    c._failures.append("exception")
    c.run(lambda: None)
