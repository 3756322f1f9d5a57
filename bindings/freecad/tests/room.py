"""The test room: a 4 m × 5 m × 3 m office of Part boxes (mm), 200 mm walls, floor and
ceiling slabs, a 2 m × 1.5 m window opening in the south wall (y = 0, facing -y) with a 6 mm
glass pane."""

from __future__ import annotations

import FreeCAD as App

import SolsticeFC
from solstice import host

W, D, H, T = 4000.0, 5000.0, 3000.0, 200.0  # interior width (x), depth (y), height; wall thickness
SILL, HEAD, JAMB_L, JAMB_R = 900.0, 2400.0, 1000.0, 3000.0
PANE_T = 6.0

GLASS = host.glass("room_glass", (0.7, 0.7, 0.7))  # a 70 % visible-transmittance pane
FLOOR = host.plastic("room_floor", (0.2, 0.2, 0.2))


def box(doc, name, x0, y0, z0, x1, y1, z1):
    b = doc.addObject("Part::Box", name)
    b.Length, b.Width, b.Height = x1 - x0, y1 - y0, z1 - z0
    b.Placement = App.Placement(App.Vector(x0, y0, z0), App.Rotation())
    return b


def build(doc, glass_by_transparency: bool = False):
    """The room's objects by name; ``glass_by_transparency`` makes the pane glass through its
    view's Transparency (GUI only) instead of a ``SolsticeMaterial``."""
    o = {}
    o["Floor"] = box(doc, "Floor", 0, 0, -T, W, D, 0)  # interior only: sensors stay inside
    o["Ceiling"] = box(doc, "Ceiling", 0, 0, H, W, D, H + T)
    o["WallWest"] = box(doc, "WallWest", -T, -T, -T, 0, D + T, H + T)
    o["WallEast"] = box(doc, "WallEast", W, -T, -T, W + T, D + T, H + T)
    o["WallNorth"] = box(doc, "WallNorth", 0, D, -T, W, D + T, H + T)
    o["SouthBelow"] = box(doc, "SouthBelow", 0, -T, -T, W, 0, SILL)
    o["SouthAbove"] = box(doc, "SouthAbove", 0, -T, HEAD, W, 0, H + T)
    o["SouthLeft"] = box(doc, "SouthLeft", 0, -T, SILL, JAMB_L, 0, HEAD)
    o["SouthRight"] = box(doc, "SouthRight", JAMB_R, -T, SILL, W, 0, HEAD)
    o["Pane"] = box(doc, "Pane", JAMB_L, -T / 2 - PANE_T / 2, SILL, JAMB_R, -T / 2 + PANE_T / 2, HEAD)
    doc.recompute()
    SolsticeFC.set_material(o["Floor"], FLOOR)
    if glass_by_transparency:
        o["Pane"].ViewObject.ShapeColor = (1.0, 1.0, 1.0)
        o["Pane"].ViewObject.Transparency = 70
    else:
        SolsticeFC.set_material(o["Pane"], GLASS)
    return o


def floor_top(objects):
    """The floor slab's top face (z = 0): the sensor grid goes on it."""
    floor = objects["Floor"]
    for k, f in enumerate(floor.Shape.Faces, start=1):
        if abs(f.BoundBox.ZMin) < 1e-6 and abs(f.BoundBox.ZMax) < 1e-6:
            return (floor, f"Face{k}")
    raise AssertionError("no top face on the floor slab")
