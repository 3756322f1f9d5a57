"""The `SOLSTICE` render engine: F12 renders through a progressive session (Render Result
updated frame by frame, progress bar, Esc honoured) and the viewport's Rendered mode shows a
live session with a DGP/Ev overlay, kept in step with edits by `sync.SceneSync`."""

import time

import bpy
import numpy as np

from . import convert, export, sync
from ._lib import solstice

FALSECOLOR_PASS = "Solstice False Colour"

# The last F12 render: timings (time.monotonic() values) and its RGBA8 images, for tests and
# scripts (e.g. the README's picture).
LAST_RENDER = {}
# What the live viewport did: draws, session restarts and view changes, the last overlay.
VIEWPORT_STATS = {"draws": 0, "sessions": 0, "view_changes": 0, "frames": 0, "overlay": ""}


def session_options(props, final: bool = False) -> dict:
    """The session's options. A final (F12) render traces paths as `solstice render` does, so
    that it equals the command line's render of the exported scene pixel for pixel; the viewport
    keeps the session's faster paths."""
    return dict(
        seed=props.seed, max_frames=props.passes + 1, falsecolor_min=props.falsecolor_min,
        falsecolor_max=max(props.falsecolor_max, props.falsecolor_min * 1.0001),
        falsecolor_log=props.falsecolor_log, render_paths=final,
    )


def legend(props, steps: int = 6) -> list:
    """[(cd/m², rgb display colour)] of the false-colour scale: the library's palette
    (``host.legend_entries`` on 0–1) at the scale's values, log-spaced when it is
    logarithmic."""
    lo, hi = props.falsecolor_min, max(props.falsecolor_max, props.falsecolor_min * 1.0001)
    out = []
    for x, rgb in solstice().host.legend_entries(0.0, 1.0, steps):
        value = lo * (hi / lo) ** x if props.falsecolor_log else lo + (hi - lo) * x
        out.append((value, rgb))
    return out


def _rgba_to_pass(rgba8: np.ndarray) -> np.ndarray:
    """A display-referred RGBA8 image (rows from the top) as a scene-linear float pass (rows
    from the bottom), so that Blender's Standard view transform shows it as drawn."""
    x = rgba8[::-1].reshape(-1, 4).astype(np.float32) / 255.0
    rgb = x[:, :3]
    x[:, :3] = np.where(rgb <= 0.04045, rgb / 12.92, ((rgb + 0.055) / 1.055) ** 2.4)
    return x


def _radiance_to_pass(radiance: np.ndarray) -> np.ndarray:
    """The session's radiance (W/sr/m², rows from the top) as Blender's Combined pass."""
    h, w, _ = radiance.shape
    out = np.ones((h * w, 4), dtype=np.float32)
    out[:, :3] = radiance[::-1].reshape(-1, 3)
    return out


def _original_scene(scene):
    return bpy.data.scenes.get(scene.name) or scene


class SolsticeRenderEngine(bpy.types.RenderEngine):
    bl_idname = "SOLSTICE"
    bl_label = "Solstice"
    bl_use_preview = False
    bl_use_eevee_viewport = True  # Material Preview mode draws with EEVEE

    def __init__(self):
        self.sync = None  # viewport SceneSync
        self.session = None  # viewport Session
        self.view_key = None
        self.overlay = ""
        self.overlay_time = 0.0
        self.draw_state = _DrawState()
        self.first_result_s = None  # F12: seconds from render() to the first update_result

    def __del__(self):
        state = getattr(self, "draw_state", None)
        if state is not None:
            state.alive = False
        for name in ("session", "sync"):
            obj = getattr(self, name, None)
            if obj is not None:
                try:
                    obj.close()
                except Exception:  # noqa: BLE001 - shutting down
                    pass

    # -- F12 -------------------------------------------------------------------------------

    def update_render_passes(self, scene=None, renderlayer=None):
        self.register_pass(scene, renderlayer, "Combined", 4, "RGBA", "COLOR")
        self.register_pass(scene, renderlayer, FALSECOLOR_PASS, 4, "RGBA", "COLOR")

    def render(self, depsgraph):
        t0 = time.monotonic()
        LAST_RENDER.clear()
        LAST_RENDER["render_at"] = t0
        scene = depsgraph.scene
        props = scene.solstice
        if self.is_preview or scene.camera is None:
            if scene.camera is None:
                self.report({"ERROR"}, "Solstice: the scene has no camera")
            return
        width, height = convert.render_size(scene)
        original = _original_scene(scene)
        original.solstice.result_valid = False
        try:
            sol_scene, warnings = export.load_scene(depsgraph, for_render=True)
        except (solstice().SolsticeError, OSError, ValueError) as e:
            self.report({"ERROR"}, f"Solstice: {e}")
            return
        for message in warnings:
            self.report({"WARNING"}, f"Solstice: {message}")
        try:
            view = convert.camera_view(scene.camera, scene, (width, height))
            session = solstice().Session(sol_scene, view, width=width, height=height,
                                         **session_options(props, final=True))
        except (solstice().SolsticeError, ValueError) as e:
            self.report({"ERROR"}, f"Solstice: {e}")
            sol_scene.close()
            return
        with session:
            self._progressive(session, props, width, height, t0)
            self._store_results(session, original)
        LAST_RENDER["done_at"] = time.monotonic()
        sol_scene.close()

    def _progressive(self, session, props, width, height, t0):
        sw, sh = session.size
        if (sw, sh) != (width, height):
            self.report({"WARNING"}, f"Solstice: picture is {sw}×{sh} (square pixels), result {width}×{height}")
        self.add_pass(FALSECOLOR_PASS, 4, "RGBA")
        result = self.begin_result(0, 0, sw, sh)
        layer = result.layers[0]
        total = props.passes + 1
        budget_ms = 1.0  # the first step renders the preview frame alone, for a quick first image
        try:
            while True:
                info = session.step(budget_ms)
                layer.passes["Combined"].rect = _radiance_to_pass(session.read_radiance())
                self.update_result(result)
                if self.first_result_s is None:
                    LAST_RENDER["first_result_at"] = time.monotonic()
                    self.first_result_s = LAST_RENDER["first_result_at"] - t0
                elapsed = time.monotonic() - t0
                fraction = info.frames_total / total
                if props.seconds > 0:
                    fraction = max(fraction, elapsed / props.seconds)
                self.update_progress(min(fraction, 1.0))
                self.update_stats("Solstice", f"frame {info.frames_total} of {total}")
                if info.converged or info.frames_total >= total or self.test_break():
                    break
                if props.seconds > 0 and elapsed >= props.seconds:
                    break
                budget_ms = 200.0
            falsecolor = session.read_rgba8("falsecolor")
            layer.passes[FALSECOLOR_PASS].rect = _rgba_to_pass(falsecolor)
            LAST_RENDER["falsecolor"], LAST_RENDER["tonemap"] = falsecolor, session.read_rgba8("tonemap")
        finally:
            self.end_result(result)

    def _store_results(self, session, original):
        """Glare figures (from the library) into scene.solstice, shown in the render panel."""
        props = original.solstice
        props.frames = session.info.frames_total
        props.legend.clear()
        for value, rgb in legend(props):
            entry = props.legend.add()
            entry.value, entry.color = value, rgb
        try:
            g = session.glare()
        except solstice().SolsticeError as e:
            self.report({"WARNING"}, f"Solstice: no glare figures: {e.message}")
            return
        props.ev, props.ev_std_error = g.ev, g.ev_std_error
        props.dgp, props.dgp_std_error = g.dgp, g.dgp_std_error
        props.ugr = g.ugr
        props.result_valid = True
        self.report({"INFO"}, f"Solstice: DGP {g.dgp:.3f} ± {g.dgp_std_error:.3f}, "
                              f"Ev {g.ev:.0f} ± {g.ev_std_error:.0f} lx, UGR {g.ugr:.1f}")

    # -- viewport --------------------------------------------------------------------------

    def view_update(self, context, depsgraph):
        try:
            if self.sync is None:
                self.sync = sync.SceneSync(for_render=False)
                self.sync.update(depsgraph, set(), set())
            else:
                self.sync.update(depsgraph)
        except (solstice().SolsticeError, OSError, ValueError) as e:
            self.report({"ERROR"}, f"Solstice: {e}")
            return
        for message in self.sync.warnings:
            self.report({"WARNING"}, f"Solstice: {message}")
        self.sync.warnings.clear()
        self.overlay_time = 0.0  # edits restart the image: refresh the figures soon
        self.draw_state.start(self)

    def view_draw(self, context, depsgraph):
        if self.sync is None:
            return
        region, rv3d = context.region, context.region_data
        props = depsgraph.scene.solstice
        scale = convert.unit_scale(depsgraph.scene)
        view = convert.viewport_view(rv3d, scale)
        # Half resolution keeps the live image interactive on a laptop's cores.
        width, height = max(1, region.width // 2), max(1, region.height // 2)
        key = (width, height, tuple(sorted(session_options(props).items())))
        try:
            if self.session is None or self.view_key is None or self.view_key[0] != key:
                if self.session is not None:
                    self.session.close()
                self.session = solstice().Session(self.sync.scene, view, width=width, height=height,
                                                  **session_options(props))
                self.session.start()
                self.view_key = (key, view)
                VIEWPORT_STATS["sessions"] += 1
            elif self.view_key[1] != view:  # view-camera moves reach only view_draw
                self.session.set_view(view)
                self.view_key = (key, view)
                VIEWPORT_STATS["view_changes"] += 1
        except (solstice().SolsticeError, ValueError) as e:
            self.report({"ERROR"}, f"Solstice: {e}")
            return
        mode = "falsecolor" if props.display == "FALSECOLOR" else "tonemap"
        info = self.session.info
        if info.frames_total == 0:  # a new view has no image until its frame 0 is done
            draw_overlay("Solstice: rendering…", region.height)
            self.draw_state.refining = True
            self.draw_state.start(self)
            return
        draw_image(self.session.read_rgba8(mode), region.width, region.height)
        now = time.monotonic()
        if now - self.overlay_time > 0.5:
            self.overlay = self._overlay_text(info)
            self.overlay_time = now
        # Right of the toolbar, which overlaps the view's region.
        tools = next((r.width for r in context.area.regions if r.type == "TOOLS"), 0)
        draw_overlay(self.overlay, region.height, x=tools + 12)
        VIEWPORT_STATS.update(draws=VIEWPORT_STATS["draws"] + 1, frames=info.frames_total, overlay=self.overlay)
        self.draw_state.refining = not (info.converged or info.frames_total >= props.passes + 1)
        self.draw_state.start(self)

    def _overlay_text(self, info):
        try:
            g = self.session.glare()
        except solstice().SolsticeError:
            return f"Solstice  frame {info.frames_total}  (no glare figures yet)"
        return (f"DGP {g.dgp:.3f} ± {g.dgp_std_error:.3f}   Ev {g.ev:.0f} ± {g.ev_std_error:.0f} lx   "
                f"frame {info.frames_total}")


class _DrawState:
    """A timer that asks the viewport to redraw while the session refines (the session runs
    on the library's thread; only a redraw shows its progress)."""

    def __init__(self):
        self.alive = True
        self.refining = True
        self.running = False

    def start(self, engine):
        if self.running or bpy.app.background:
            return
        self.running = True

        def tick():
            if not self.alive or not self.refining:
                self.running = False
                return None
            try:
                engine.tag_redraw()
            except ReferenceError:  # the engine was freed
                self.running = False
                return None
            return 0.25

        bpy.app.timers.register(tick, first_interval=0.25)


def draw_image(rgba8: np.ndarray, width: int, height: int, position=(0, 0), srgb_target=True) -> None:
    """Draw an RGBA8 display image (rows from the top) at ``position``, ``width × height``
    region pixels, with the `gpu` module. The viewport's colour buffer is sRGB-encoded (it
    encodes what shaders write), so with ``srgb_target`` the image goes up as linear floats
    and the buffer's encoding gives back the library's own display values."""
    import gpu
    from gpu_extras.presets import draw_texture_2d

    h, w, _ = rgba8.shape
    data = np.ascontiguousarray(rgba8[::-1], dtype=np.float32) / 255.0
    if srgb_target:
        rgb = data[..., :3]
        data[..., :3] = np.where(rgb <= 0.04045, rgb / 12.92, ((rgb + 0.055) / 1.055) ** 2.4)
    data = data.ravel()
    texture = gpu.types.GPUTexture((w, h), format="RGBA16F", data=gpu.types.Buffer("FLOAT", data.size, data))
    gpu.state.blend_set("ALPHA_PREMULT")
    draw_texture_2d(texture, position, width, height)
    gpu.state.blend_set("NONE")


def draw_overlay(text: str, region_height: int, x: int = 12, size: int = 14) -> None:
    """White text with a shadow near the region's top left (`blf`)."""
    import blf

    font = 0
    try:
        blf.size(font, size)  # Blender 4
    except TypeError:
        blf.size(font, size, 72)  # Blender 3
    blf.color(font, 1.0, 1.0, 1.0, 1.0)
    blf.enable(font, blf.SHADOW)
    blf.shadow(font, 3, 0.0, 0.0, 0.0, 0.8)
    blf.position(font, x, region_height - 48, 0)
    blf.draw(font, text)
    blf.disable(font, blf.SHADOW)


def compat_panels():
    """Blender's own panels that also suit this engine (as its template does)."""
    exclude = {"VIEWLAYER_PT_filter", "VIEWLAYER_PT_layer_passes"}
    for panel in bpy.types.Panel.__subclasses__():
        engines = getattr(panel, "COMPAT_ENGINES", None)
        if engines is None or panel.__name__ in exclude:
            continue
        if "BLENDER_RENDER" in engines or panel.__name__.startswith("EEVEE_MATERIAL_PT_"):
            yield panel


def register():
    bpy.utils.register_class(SolsticeRenderEngine)
    for panel in compat_panels():
        panel.COMPAT_ENGINES.add("SOLSTICE")


def unregister():
    for panel in compat_panels():
        panel.COMPAT_ENGINES.discard("SOLSTICE")
    bpy.utils.unregister_class(SolsticeRenderEngine)
