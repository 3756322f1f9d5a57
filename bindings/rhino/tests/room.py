"""The test model: a 4 × 5 × 3 m room with a south window, a glass pane on a sub-layer and a
block-instanced desk placed twice — written as a .3dm with rhino3dm (in any unit) and, from the
same numbers but without solstice_rhino, as the equivalent RADIANCE file.

Layers: 0 "Room" (user text: white plastic), 1 "Room::Glazing" (render material 80 %
transparent → glass), 2 "Furniture". The floor has user text of its own; the desk's top has a
render material (sRGB 150 100 60), its leg panel (an Extrusion) an object colour (sRGB 90 90 90).
"""

from __future__ import annotations

import math

import rhino3dm as r3
import solstice
from solstice import host

ROOM_TEXT = "void plastic room_white 0 0 5 0.6 0.6 0.6 0 0"
FLOOR_TEXT = "void plastic floor_grey 0 0 5 0.3 0.3 0.3 0 0"
GLASS_TRANSPARENCY = 0.8
WOOD_SRGB = (150, 100, 60)
LEG_SRGB = (90, 90, 90)
SKY = dict(kind="perez", latitude=42.36, longitude=-71.06, utc_offset_hours=-5, month=3, day=21,
           hour=12, dni=700, dhi=120)
# Sensors (metres): x y z dx dy dz.
POINTS = [
    (1.0, 1.0, 0.8, 0, 0, 1),
    (3.0, 1.2, 0.8, 0, 0, 1),
    (1.1, 2.8, 0.8, 0, 0, 1),   # above the first desk
    (3.0, 4.0, 0.8, 0, 0, 1),
]

# Quads (metres), counter-clockwise seen from inside the room.
FLOOR = [[(0, 0, 0), (0, 5, 0), (4, 5, 0), (4, 0, 0)]]
CEILING = [[(0, 0, 3), (4, 0, 3), (4, 5, 3), (0, 5, 3)]]
WALLS = [
    [(0, 5, 0), (0, 5, 3), (4, 5, 3), (4, 5, 0)],      # north
    [(0, 0, 0), (0, 0, 3), (0, 5, 3), (0, 5, 0)],      # west
    [(4, 0, 0), (4, 5, 0), (4, 5, 3), (4, 0, 3)],      # east
    # south wall around the window opening x 1–3, z 0.9–2.4
    [(0, 0, 0), (4, 0, 0), (4, 0, 0.9), (0, 0, 0.9)],
    [(0, 0, 2.4), (4, 0, 2.4), (4, 0, 3), (0, 0, 3)],
    [(0, 0, 0.9), (1, 0, 0.9), (1, 0, 2.4), (0, 0, 2.4)],
    [(3, 0, 0.9), (4, 0, 0.9), (4, 0, 2.4), (3, 0, 2.4)],
]
PANE = [[(1, 0, 0.9), (3, 0, 0.9), (3, 0, 2.4), (1, 0, 2.4)]]
# The desk in its block's own frame: a top (Brep box) and a leg panel (Extrusion box).
DESK_TOP = ((0.0, 0.0, 0.70), (1.2, 0.6, 0.74))
DESK_LEG = ((0.55, 0.0, 0.0), (0.65, 0.6, 0.70))
# The two placements: (rotation about z in degrees, translation in metres).
DESKS = [(0.0, (0.5, 2.5, 0.0)), (90.0, (3.5, 2.0, 0.0))]


def placement(rot_deg: float, move) -> list:
    """The desk instance's transform (metres) as a 4×4 row-major list."""
    c, s = math.cos(math.radians(rot_deg)), math.sin(math.radians(rot_deg))
    return [[c, -s, 0, move[0]], [s, c, 0, move[1]], [0, 0, 1, move[2]], [0, 0, 0, 1]]


def apply(m, p):
    return tuple(sum(m[r][k] * p[k] for k in range(3)) + m[r][3] for r in range(3))


def box_quads(lo, hi):
    """A box's six faces as outward quads."""
    (x0, y0, z0), (x1, y1, z1) = lo, hi
    return [
        [(x0, y0, z0), (x0, y1, z0), (x1, y1, z0), (x1, y0, z0)],
        [(x0, y0, z1), (x1, y0, z1), (x1, y1, z1), (x0, y1, z1)],
        [(x0, y0, z0), (x1, y0, z0), (x1, y0, z1), (x0, y0, z1)],
        [(x0, y1, z0), (x0, y1, z1), (x1, y1, z1), (x1, y1, z0)],
        [(x0, y0, z0), (x0, y0, z1), (x0, y1, z1), (x0, y1, z0)],
        [(x1, y0, z0), (x1, y1, z0), (x1, y1, z1), (x1, y0, z1)],
    ]


def quads_to_mesh_arrays(quads):
    verts, tris = [], []
    for q in quads:
        b = len(verts)
        verts.extend(q)
        tris += [(b, b + 1, b + 2), (b, b + 2, b + 3)]
    return verts, tris


# ------------------------------------------------------------------------------------------------
# rhino3dm


def _mesh(quads, k: float) -> r3.Mesh:
    m = r3.Mesh()
    m.Vertices.UseDoublePrecisionVertices = True  # as Rhino 8 keeps them
    for q in quads:
        b = len(m.Vertices)
        for p in q:
            m.Vertices.AddPoint3d(p[0] * k, p[1] * k, p[2] * k)
        m.Faces.AddFace(b, b + 1, b + 2, b + 3)
    return m


def _box(lo, hi, k: float) -> r3.Box:
    return r3.Box(r3.BoundingBox(r3.Point3d(*(c * k for c in lo)), r3.Point3d(*(c * k for c in hi))))


def _attrs(layer: int, name: str, text: str = None) -> r3.ObjectAttributes:
    a = r3.ObjectAttributes()
    a.LayerIndex = layer
    a.Name = name
    if text:
        a.SetUserString("radiance", text)
    return a


def build_model(unit: str = "Meters") -> tuple:
    """``(File3dm, ids)``: the room in ``unit`` (a rhino3dm UnitSystem name); ``ids`` maps
    floor/ceiling/walls/pane/desk0/desk1 to object ids (str)."""
    k = 1.0 / {"Meters": 1.0, "Millimeters": 0.001, "Feet": 0.3048}[unit]
    model = r3.File3dm()
    model.Settings.ModelUnitSystem = getattr(r3.UnitSystem, unit)

    glass = r3.Material()
    glass.Name = "clear glass"
    glass.Transparency = GLASS_TRANSPARENCY
    glass_index = model.Materials.Add(glass)
    wood = r3.Material()
    wood.Name = "wood"
    wood.DiffuseColor = WOOD_SRGB + (255,)
    wood_index = model.Materials.Add(wood)

    room = r3.Layer()
    room.Name = "Room"
    room.SetUserString("radiance", ROOM_TEXT)
    model.Layers.Add(room)
    glazing = r3.Layer()
    glazing.Name = "Glazing"
    glazing.ParentLayerId = model.Layers[0].Id
    glazing.RenderMaterialIndex = glass_index
    model.Layers.Add(glazing)
    furniture = r3.Layer()
    furniture.Name = "Furniture"
    model.Layers.Add(furniture)

    ids = {}
    ids["floor"] = str(model.Objects.AddMesh(_mesh(FLOOR, k), _attrs(0, "floor", FLOOR_TEXT)))
    ids["ceiling"] = str(model.Objects.AddMesh(_mesh(CEILING, k), _attrs(0, "ceiling")))
    ids["walls"] = str(model.Objects.AddMesh(_mesh(WALLS, k), _attrs(0, "walls")))
    ids["pane"] = str(model.Objects.AddMesh(_mesh(PANE, k), _attrs(1, "pane")))

    top = r3.Brep.CreateFromBox(_box(*DESK_TOP, k))
    top_attrs = _attrs(2, "desk top")
    top_attrs.MaterialSource = r3.ObjectMaterialSource.MaterialFromObject
    top_attrs.MaterialIndex = wood_index
    leg = r3.Extrusion.CreateBoxExtrusion(_box(*DESK_LEG, k), True)
    leg_attrs = _attrs(2, "desk leg")
    leg_attrs.ColorSource = r3.ObjectColorSource.ColorFromObject
    leg_attrs.ObjectColor = LEG_SRGB + (255,)
    idef = model.InstanceDefinitions.Add("desk", "", "", "", r3.Point3d(0, 0, 0), (top, leg), (top_attrs, leg_attrs))
    idef_id = model.InstanceDefinitions[idef].Id
    for n, (rot, move) in enumerate(DESKS):
        xf = r3.Transform.Multiply(
            r3.Transform.Translation(move[0] * k, move[1] * k, move[2] * k),
            r3.Transform.Rotation(math.radians(rot), r3.Vector3d(0, 0, 1), r3.Point3d(0, 0, 0)),
        )
        ref = r3.InstanceReference(idef_id, xf)
        ids[f"desk{n}"] = str(model.Objects.AddInstanceObject(ref, _attrs(2, f"desk {n}")))
    return model, ids


def add_mesh_object(model: r3.File3dm, quads, layer: int, name: str, text: str = None, unit_k: float = 1.0) -> str:
    return str(model.Objects.AddMesh(_mesh(quads, unit_k), _attrs(layer, name, text)))


def write_3dm(path, unit: str = "Meters") -> dict:
    model, ids = build_model(unit)
    assert model.Write(str(path), 8), f"rhino3dm could not write {path}"
    return ids


# ------------------------------------------------------------------------------------------------
# The same room as RADIANCE text, by hand


def expected_materials() -> dict:
    """What the conversion rules give each object (written here from the rules themselves)."""
    wood = host.srgb_to_linear(tuple(c / 255 for c in WOOD_SRGB))
    leg = host.srgb_to_linear(tuple(c / 255 for c in LEG_SRGB))
    t = GLASS_TRANSPARENCY
    return {
        "floor": FLOOR_TEXT,
        "room": ROOM_TEXT,
        "pane": host.glass("pane_glass", (t, t, t)),
        "top": host.plastic("desk_wood", wood),
        "leg": host.plastic("desk_leg", leg),
    }


def write_rad(path) -> int:
    """The room as a RADIANCE file (sky included); returns its triangle count."""
    mats = expected_materials()
    name = lambda text: text.split()[2]  # noqa: E731
    with host.RadWriter(path) as rad:
        rad.comment("the test room, by hand")
        for text in mats.values():
            rad.material(text)
        for label, quads, mat in (("floor", FLOOR, "floor"), ("ceiling", CEILING, "room"),
                                  ("walls", WALLS, "room"), ("pane", PANE, "pane")):
            v, t = quads_to_mesh_arrays(quads)
            rad.mesh(label, name(mats[mat]), v, t)
        for n, (rot, move) in enumerate(DESKS):
            m = placement(rot, move)
            for label, box, mat in (("top", DESK_TOP, "top"), ("leg", DESK_LEG, "leg")):
                v, t = quads_to_mesh_arrays(box_quads(*box))
                rad.mesh(f"desk{n}_{label}", name(mats[mat]), [apply(m, p) for p in v], t)
        rad.sky(solstice.sky_rad_text(**SKY))
        return rad.triangles
