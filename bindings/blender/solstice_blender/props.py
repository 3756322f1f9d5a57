"""`scene.solstice`: sky, render limits and the results the library computed."""

import bpy
from bpy.props import (
    BoolProperty,
    CollectionProperty,
    EnumProperty,
    FloatProperty,
    FloatVectorProperty,
    IntProperty,
    StringProperty,
)

SKY_KINDS = [
    ("PEREZ", "Perez (DNI/DHI)", "Perez all-weather sky from direct normal and diffuse horizontal irradiance (gendaylit)"),
    ("CIE_CLEAR_SUN", "CIE clear with sun", "CIE clear sky with sun (gensky +s)"),
    ("CIE_INTERMEDIATE_SUN", "CIE intermediate with sun", "CIE intermediate sky with sun (gensky +i)"),
    ("CIE_OVERCAST", "CIE overcast", "CIE overcast sky (gensky -c)"),
    ("UNIFORM", "Uniform", "Uniform sky (gensky -u)"),
]

DISPLAY_MODES = [
    ("TONEMAP", "Tone-mapped", "The session's tone-mapped image"),
    ("FALSECOLOR", "False colour", "Luminance in false colour (legend in the render panel)"),
]

DA_STATES = [
    ("NONE", "None", "No daylight autonomy computed"),
    ("RUNNING", "Running", "A calculation is running; the figures shown are not its result"),
    ("DONE", "Done", "The figures are the last complete calculation"),
    ("CANCELLED", "Cancelled", "The last calculation was cancelled; no result"),
    ("FAILED", "Failed", "The last calculation failed; no result"),
]


class SolsticeLegendEntry(bpy.types.PropertyGroup):
    """One legend step: a value and the library's false colour for it."""

    value: FloatProperty(name="Value")
    color: FloatVectorProperty(name="Colour", subtype="COLOR", size=3, min=0.0, max=1.0)


class SolsticeSceneProps(bpy.types.PropertyGroup):
    # -- sky -------------------------------------------------------------------------------
    sky_kind: EnumProperty(name="Sky", items=SKY_KINDS, default="PEREZ")
    latitude: FloatProperty(name="Latitude", default=42.36, min=-90, max=90, description="Degrees north")
    longitude: FloatProperty(name="Longitude", default=-71.06, min=-180, max=180, description="Degrees east")
    utc_offset: FloatProperty(name="UTC offset", default=-5.0, min=-14, max=14, description="Time zone, hours east of UTC")
    month: IntProperty(name="Month", default=3, min=1, max=12)
    day: IntProperty(name="Day", default=21, min=1, max=31)
    hour: FloatProperty(name="Hour", default=10.0, min=0.0, max=24.0, description="Local standard time")
    dni: FloatProperty(name="DNI", default=800.0, min=0.0, description="Direct normal irradiance, W/m²")
    dhi: FloatProperty(name="DHI", default=100.0, min=0.0, description="Diffuse horizontal irradiance, W/m²")
    ground_reflectance: FloatProperty(name="Ground reflectance", default=0.2, min=0.0, max=1.0)
    epw_path: StringProperty(
        name="Weather file", subtype="FILE_PATH",
        description="EPW file: when set, the sky is this file's Perez sky at Weather hour (site and time from the file)",
    )
    epw_hour: IntProperty(name="Weather hour", default=2000, min=1, max=8760, description="Hour of the year, 1–8760")

    # -- render ----------------------------------------------------------------------------
    passes: IntProperty(name="Passes", default=16, min=1, description="Path-tracing passes after the direct-only preview frame")
    seconds: FloatProperty(name="Time limit", default=0.0, min=0.0, unit="TIME_ABSOLUTE", description="Stop after this many seconds (0: no limit)")
    seed: IntProperty(name="Seed", default=1, min=0)
    display: EnumProperty(name="Viewport display", items=DISPLAY_MODES, default="TONEMAP")
    falsecolor_min: FloatProperty(name="False colour min", default=10.0, min=1e-6, description="cd/m²")
    falsecolor_max: FloatProperty(name="False colour max", default=10000.0, min=1e-6, description="cd/m²")
    falsecolor_log: BoolProperty(name="Logarithmic", default=True)

    # -- render results (copied from the library) ------------------------------------------
    ev: FloatProperty(name="Ev", description="Vertical illuminance at the eye, lux")
    ev_std_error: FloatProperty(name="Ev standard error")
    dgp: FloatProperty(name="DGP", description="Daylight glare probability")
    dgp_std_error: FloatProperty(name="DGP standard error")
    ugr: FloatProperty(name="UGR", description="Unified glare rating")
    frames: IntProperty(name="Frames", description="Frames in the last render (preview + passes)")
    result_valid: BoolProperty(name="Glare figures valid", default=False)
    legend: CollectionProperty(type=SolsticeLegendEntry)

    # -- daylight autonomy (copied from the library) ---------------------------------------
    sda: FloatProperty(name="sDA", description="Spatial daylight autonomy, % of sensors")
    ase: FloatProperty(name="ASE", description="Annual sunlight exposure, % of sensors")
    da_mean: FloatProperty(name="Mean DA", description="Mean daylight autonomy, % of occupied hours")
    da_state: EnumProperty(name="Daylight autonomy", items=DA_STATES, default="NONE")
    da_message: StringProperty(name="Message")
    da_progress: FloatProperty(name="Progress", min=0.0, max=1.0, subtype="FACTOR")


CLASSES = (SolsticeLegendEntry, SolsticeSceneProps)


def register():
    for cls in CLASSES:
        bpy.utils.register_class(cls)
    bpy.types.Scene.solstice = bpy.props.PointerProperty(type=SolsticeSceneProps)


def unregister():
    del bpy.types.Scene.solstice
    for cls in reversed(CLASSES):
        bpy.utils.unregister_class(cls)
