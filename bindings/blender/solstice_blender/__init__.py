"""Solstice for Blender: a render engine with glare figures (DGP, Ev, UGR), live viewport
glare, RADIANCE export and daylight autonomy. Thin: every number comes from the Solstice
library through the `solstice` Python package, which must be importable from Blender's
Python (see README.md)."""

bl_info = {
    "name": "Solstice",
    "author": "Solstice developers",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "Render Properties ▸ Render Engine ▸ Solstice; File ▸ Export ▸ Solstice Scene",
    "description": "Daylight and glare renders (DGP, Ev, UGR), RADIANCE export, daylight autonomy",
    "category": "Render",
}

if "bpy" in locals():  # "Reload Scripts" re-imports the submodules
    import importlib

    for _m in (props, convert, sync, engine, operators, ui):  # noqa: F821
        importlib.reload(_m)

import bpy  # noqa: E402,F401

from . import convert, engine, operators, props, sync, ui  # noqa: E402,F401

_MODULES = (props, engine, operators, ui)


def register():
    for m in _MODULES:
        m.register()


def unregister():
    for m in reversed(_MODULES):
        m.unregister()
