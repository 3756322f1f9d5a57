"""SolsticeFC: Solstice daylight and glare for FreeCAD macros (and the workbench's commands).

    import SolsticeFC
    SolsticeFC.export_scene(App.ActiveDocument, "/tmp/room.rad")
    r = SolsticeFC.daylight_autonomy(App.ActiveDocument, [(floor, "Face6")], "/path/site.epw")
    print(r.sda, r.ase, r.da_mean, r.udi)

A thin layer: geometry and materials go to the ``solstice`` package (installed into FreeCAD's
Python, see README), which computes everything.
"""

try:
    import solstice  # noqa: F401
except ImportError as e:  # say where the package must be, not only that it is missing
    raise ImportError(
        "SolsticeFC needs the 'solstice' Python package in FreeCAD's Python "
        "(see the workbench README: /usr/bin/python3 -m pip install --user --break-system-packages "
        "./bindings/python): " + str(e)
    ) from e

from .api import DaylightResult, GlareResult, daylight_autonomy, export_scene, fisheye_view, glare_view  # noqa: E402
from .scene import (  # noqa: E402
    GLASS_TRANSPARENCY,
    MATERIAL_PROPERTY,
    MM_TO_M,
    TESSELLATION_TOLERANCE_MM,
    build_scene,
    collect,
)

__all__ = [
    "DaylightResult",
    "GLASS_TRANSPARENCY",
    "GlareResult",
    "MATERIAL_PROPERTY",
    "MM_TO_M",
    "TESSELLATION_TOLERANCE_MM",
    "build_scene",
    "collect",
    "daylight_autonomy",
    "export_scene",
    "fisheye_view",
    "glare_view",
    "set_material",
]


def set_material(obj, rad_text: str) -> None:
    """Give ``obj`` a ``SolsticeMaterial`` (RADIANCE text, e.g. ``solstice.host.glass(...)``),
    adding the property if needed."""
    if not hasattr(obj, MATERIAL_PROPERTY):
        obj.addProperty("App::PropertyString", MATERIAL_PROPERTY, "Solstice",
                        "RADIANCE material text used by Solstice (wins over the colour)")
    setattr(obj, MATERIAL_PROPERTY, rad_text)
