"""Panels: render settings, glare results, the sky and daylight autonomy (Render
properties, as the sky is the engine's), and a camera's fisheye settings (Blender 3.x shows
them only for Cycles)."""

import bpy

from . import convert


class _SolsticePanel:
    bl_space_type = "PROPERTIES"
    bl_region_type = "WINDOW"
    COMPAT_ENGINES = {"SOLSTICE"}

    @classmethod
    def poll(cls, context):
        return context.engine in cls.COMPAT_ENGINES


class SOLSTICE_PT_render(_SolsticePanel, bpy.types.Panel):
    bl_label = "Solstice"
    bl_context = "render"

    def draw(self, context):
        props = context.scene.solstice
        layout = self.layout
        layout.use_property_split = True
        col = layout.column()
        col.prop(props, "passes")
        col.prop(props, "seconds")
        col.prop(props, "seed")
        col.prop(props, "display")
        row = col.row(align=True)
        row.prop(props, "falsecolor_min", text="False colour cd/m²")
        row.prop(props, "falsecolor_max", text="")
        col.prop(props, "falsecolor_log")


class SOLSTICE_PT_results(_SolsticePanel, bpy.types.Panel):
    bl_label = "Glare (last render)"
    bl_context = "render"
    bl_parent_id = "SOLSTICE_PT_render"

    def draw(self, context):
        props = context.scene.solstice
        col = self.layout.column(align=True)
        if not props.result_valid:
            col.label(text="No glare figures: render with F12", icon="INFO")
        else:
            col.label(text=f"DGP  {props.dgp:.3f} ± {props.dgp_std_error:.3f}")
            col.label(text=f"Ev   {props.ev:.0f} ± {props.ev_std_error:.0f} lx")
            col.label(text=f"UGR  {props.ugr:.1f}")
            col.label(text=f"{props.frames} frames (preview + passes)")
        if len(props.legend):
            col.separator()
            col.label(text="False colour (render pass 'Solstice False Colour'), cd/m²:")
            for entry in reversed(props.legend):
                row = col.row(align=True)
                row.prop(entry, "color", text="")
                row.label(text=f"{entry.value:.4g}")


class SOLSTICE_PT_sky(_SolsticePanel, bpy.types.Panel):
    bl_label = "Sky"
    bl_context = "render"
    bl_parent_id = "SOLSTICE_PT_render"

    def draw(self, context):
        props = context.scene.solstice
        layout = self.layout
        layout.use_property_split = True
        col = layout.column()
        col.prop(props, "epw_path")
        if props.epw_path:
            col.prop(props, "epw_hour")
        else:
            col.prop(props, "sky_kind")
            col.prop(props, "latitude")
            col.prop(props, "longitude")
            col.prop(props, "utc_offset")
            col.prop(props, "month")
            col.prop(props, "day")
            col.prop(props, "hour")
            if props.sky_kind == "PEREZ":
                col.prop(props, "dni")
                col.prop(props, "dhi")
        col.prop(props, "ground_reflectance")
        col.label(text=f"Units: 1 Blender unit = {convert.unit_scale(context.scene):g} m")


class SOLSTICE_PT_daylight(_SolsticePanel, bpy.types.Panel):
    bl_label = "Daylight Autonomy"
    bl_context = "render"
    bl_parent_id = "SOLSTICE_PT_render"

    def draw(self, context):
        props = context.scene.solstice
        col = self.layout.column()
        obj = context.active_object
        col.label(text=f"Floor: {obj.name if obj else '(select a mesh)'}")
        op = col.operator("solstice.daylight_autonomy")
        op.epw_path = props.epw_path
        col.operator("solstice.export_scene")
        box = col.box()
        if props.da_state == "DONE":
            box.label(text=f"sDA {props.sda:.1f} %   ASE {props.ase:.1f} %   mean DA {props.da_mean:.1f} %")
        elif props.da_state == "RUNNING":
            box.prop(props, "da_progress", text="Running (Esc cancels)", slider=True)
        else:
            box.label(text=props.da_message or "No result")


class SOLSTICE_PT_camera(bpy.types.Panel):
    bl_label = "Solstice View"
    bl_space_type = "PROPERTIES"
    bl_region_type = "WINDOW"
    bl_context = "data"

    @classmethod
    def poll(cls, context):
        return context.engine == "SOLSTICE" and context.camera is not None

    def draw(self, context):
        cam = context.camera
        col = self.layout.column()
        col.prop(cam, "type")
        holder = cam if hasattr(cam, "panorama_type") else getattr(cam, "cycles", None)
        if cam.type == "PANO":
            if holder is not None and hasattr(holder, "panorama_type"):
                col.prop(holder, "panorama_type")
                col.prop(holder, "fisheye_fov")
            else:
                col.label(text="Set custom property solstice_fisheye_fov (degrees)")
            col.label(text="Solstice renders Fisheye Equidistant as -vta")
        else:
            col.label(text="Perspective → -vtv, Orthographic → -vtl")


CLASSES = (SOLSTICE_PT_render, SOLSTICE_PT_results, SOLSTICE_PT_sky, SOLSTICE_PT_daylight, SOLSTICE_PT_camera)


def register():
    for cls in CLASSES:
        bpy.utils.register_class(cls)


def unregister():
    for cls in reversed(CLASSES):
        bpy.utils.unregister_class(cls)
