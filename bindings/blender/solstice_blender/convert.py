"""Blender data → Solstice inputs: meshes in metres, RADIANCE materials, collection layers,
the camera's view and the sky's arguments. Conversions of units and parameters only; every
figure of light is computed by the library."""

import math
from dataclasses import dataclass

import bpy
import numpy as np

from ._lib import solstice

# Object types whose evaluated geometry `to_mesh()` gives.
GEOMETRY_TYPES = {"MESH", "CURVE", "SURFACE", "META", "FONT"}

DEFAULT_MATERIAL_NAME = "solstice_default"

# Objects with this custom property set are not part of the scene (the add-on's DA grids).
IGNORE_PROPERTY = "solstice_ignore"


# -- units and matrices --------------------------------------------------------------------


def unit_scale(scene) -> float:
    """Metres per Blender unit (Scene ▸ Units ▸ Unit Scale)."""
    return float(scene.unit_settings.scale_length) or 1.0


def matrix_metres(matrix_world, scale: float) -> tuple:
    """A world matrix (Blender units) as a row-major 4×4 tuple in metres: scale ∘ matrix."""
    rows = []
    for i in range(4):
        s = scale if i < 3 else 1.0
        rows.append(tuple(s * float(matrix_world[i][j]) for j in range(4)))
    return tuple(rows)


def apply_matrix(matrix: tuple, vertices: np.ndarray) -> np.ndarray:
    """Vertices (N×3) transformed by a row-major 4×4 matrix (affine)."""
    m = np.asarray(matrix, dtype=np.float64)
    return vertices @ m[:3, :3].T + m[:3, 3]


# -- names ---------------------------------------------------------------------------------


def rad_primitive_names(text: str) -> list:
    """Names of the primitives in RADIANCE text (``modifier type name`` + string/int/real
    argument lists), in order; comments and ``!command`` lines skipped."""
    tokens = []
    for line in text.splitlines():
        line = line.strip()
        if not line or line.startswith("#") or line.startswith("!"):
            continue
        tokens.extend(line.split())
    names, i = [], 0
    try:
        while i < len(tokens):
            names.append(tokens[i + 2])
            i += 3
            for _ in range(3):  # strings, integers, reals: a count then that many values
                n = int(float(tokens[i]))
                i += 1 + n
    except (IndexError, ValueError):
        pass  # the library reports malformed text when it is defined
    return names


# -- collections → layers ------------------------------------------------------------------


def visible_collections(view_layer, for_render: bool) -> set:
    """Names of the collections whose objects show: not excluded, and not hidden in the view
    layer (viewport) or disabled for renders (F12). Hiding a parent hides its children."""
    visible = set()

    def walk(lc, parent_visible):
        if lc.exclude:
            return
        c = lc.collection
        shown = parent_visible and not (c.hide_render if for_render else (lc.hide_viewport or c.hide_viewport))
        if shown:
            visible.add(c.name)
        for child in lc.children:
            walk(child, shown)

    root = view_layer.layer_collection
    visible.add(root.collection.name)
    for child in root.children:
        walk(child, True)
    return visible


def object_collection(obj, visible: set, scene) -> str:
    """The collection whose layer an object goes on: its first visible collection, else its
    first collection (the scene collection if it has none)."""
    names = [c.name for c in obj.users_collection]
    for n in names:
        if n in visible:
            return n
    return names[0] if names else scene.collection.name


# -- geometry ------------------------------------------------------------------------------


@dataclass
class Part:
    """The triangles of one object (or instance) that use one material slot."""

    slot: int
    material: object  # bpy.types.Material or None
    vertices: np.ndarray  # N×3 float64, object coordinates (Blender units)
    triangles: np.ndarray  # M×3 uint32


def mesh_parts(obj_eval) -> list:
    """An evaluated object's geometry (modifiers applied) split by material slot."""
    try:
        mesh = obj_eval.to_mesh()
    except RuntimeError:
        return []
    if mesh is None:
        return []
    try:
        mesh.calc_loop_triangles()
        nv, nt = len(mesh.vertices), len(mesh.loop_triangles)
        co = np.empty(nv * 3, dtype=np.float64)
        mesh.vertices.foreach_get("co", co)
        tris = np.empty(nt * 3, dtype=np.int64)
        mesh.loop_triangles.foreach_get("vertices", tris)
        slots = np.empty(nt, dtype=np.int64)
        mesh.loop_triangles.foreach_get("material_index", slots)
        co, tris = co.reshape(-1, 3), tris.reshape(-1, 3)
        materials = [s.material for s in obj_eval.material_slots]
        parts = []
        for slot in np.unique(slots):
            t = tris[slots == slot]
            used, inverse = np.unique(t, return_inverse=True)
            mat = materials[slot] if 0 <= slot < len(materials) else None
            parts.append(Part(int(slot), mat, co[used], inverse.reshape(-1, 3).astype(np.uint32)))
        return parts
    finally:
        obj_eval.to_mesh_clear()


@dataclass
class Instance:
    """One drawn object of the depsgraph: a plain object or an instance (particles,
    collection instances, geometry nodes), copied out of the iterator."""

    key: tuple
    name: str  # what warnings call it
    object_name: str  # the original object whose geometry this is
    obj: object  # evaluated object (valid while the depsgraph is)
    matrix_world: object  # mathutils.Matrix (copy)
    collection: str


def iter_instances(depsgraph, for_render: bool):
    """The depsgraph's visible geometry objects, instances expanded, with their layer
    collection."""
    scene = depsgraph.scene
    visible = visible_collections(depsgraph.view_layer, for_render)
    for inst in depsgraph.object_instances:
        obj = inst.object
        if obj.type not in GEOMETRY_TYPES:
            continue
        original = obj.original
        if original.get(IGNORE_PROPERTY):  # the add-on's own result displays (grids, legends)
            continue
        if inst.is_instance:
            parent = inst.parent.original
            key = (parent.name, original.name, tuple(inst.persistent_id))
            name = f"{original.name} (instance in {parent.name})"
            owner = parent
        else:
            key = (original.name,)
            name = original.name
            owner = original
        yield Instance(key, name, original.name, obj, inst.matrix_world.copy(),
                       object_collection(owner, visible, scene))


def checked(name: str, vertices, triangles, warnings: list):
    """(vertices, triangles) cleaned by ``solstice.host.check_mesh``, or None (with a warning
    naming the object) if the object is to be skipped."""
    sol = solstice()
    try:
        v, t, notes = sol.host.check_mesh(name, vertices, triangles)
    except sol.SolsticeError as e:
        warnings.append(f"{getattr(e, 'message', e)}: left out")  # the message names the object
        return None
    warnings.extend(notes)
    if len(t) == 0:
        if not notes:
            warnings.append(f"{name}: skipped: no triangles")
        return None
    return v, t


# -- materials -----------------------------------------------------------------------------


def _principled(material):
    if not material.use_nodes or material.node_tree is None:
        return None
    nodes = [n for n in material.node_tree.nodes if n.type == "BSDF_PRINCIPLED"]
    for n in nodes:  # prefer the one wired to the output
        if any(link.to_node.type == "OUTPUT_MATERIAL" for out in n.outputs for link in out.links):
            return n
    return nodes[0] if nodes else None


def _input(node, *names, default=0.0):
    for n in names:  # Blender 4 renamed some sockets
        socket = node.inputs.get(n)
        if socket is not None:
            return socket.default_value
    return default


class MaterialTable:
    """RADIANCE text for Blender materials, with names unique within one conversion."""

    def __init__(self):
        self._by_material = {}  # Blender material name -> (rad name, text)
        self._names = {}  # rad name -> Blender material name

    def _unique(self, name: str, owner: str) -> str:
        base, k = name, 1
        while self._names.get(name, owner) != owner:
            k += 1
            name = f"{base}_{k}"
        self._names[name] = owner
        return name

    def get(self, material, object_name: str, warnings: list) -> tuple:
        """(RADIANCE name, RADIANCE text) of a material; the default grey plastic (with a
        warning naming the object) for a missing one."""
        host = solstice().host
        if material is None:
            warnings.append(f"{object_name}: no material: using grey plastic 0.5 ({DEFAULT_MATERIAL_NAME})")
            return DEFAULT_MATERIAL_NAME, host.DEFAULT_MATERIAL
        if material.name in self._by_material:
            return self._by_material[material.name]
        custom = material.get("radiance")
        if custom is not None:
            text = str(custom)
            names = rad_primitive_names(text)
            name = names[-1] if names else host.radiance_name(material.name)
            self._names[name] = material.name
        else:
            name = self._unique(host.radiance_name(material.name), material.name)
            text = principled_text(material, name, warnings)
        self._by_material[material.name] = (name, text)
        return name, text


def principled_text(material, name: str, warnings: list) -> str:
    """RADIANCE text for a material without a ``radiance`` property: its Principled BSDF (or
    its viewport colour). Base colour is scene-linear already. Rules (README): transmission ≥
    0.5 → glass with the base colour as the visible transmittance at normal incidence;
    metallic ≥ 0.5 → metal; else plastic with specularity 0.08 × Specular (Blender's 0.5 is
    4 % at normal incidence) and RADIANCE roughness = Blender roughness² (GGX α)."""
    host = solstice().host
    node = _principled(material)
    if node is None:
        return host.plastic(name, tuple(material.diffuse_color[:3]))
    base_socket = node.inputs.get("Base Color")
    if base_socket is not None and base_socket.is_linked:
        warnings.append(f"material {material.name}: Base Color is linked to nodes: using its default value")
    rgb = tuple(float(c) for c in _input(node, "Base Color", default=(0.8, 0.8, 0.8, 1.0))[:3])
    roughness = float(_input(node, "Roughness", default=0.5)) ** 2
    if float(_input(node, "Transmission Weight", "Transmission")) >= 0.5:
        return host.glass(name, rgb, warnings)
    if float(_input(node, "Metallic")) >= 0.5:
        return host.metal(name, rgb, specularity=0.9, roughness=roughness)
    specular = float(_input(node, "Specular IOR Level", "Specular", default=0.5))
    return host.plastic(name, rgb, specularity=min(max(0.08 * specular, 0.0), 1.0), roughness=roughness)


# -- sky -----------------------------------------------------------------------------------


def sky_kwargs(props) -> dict:
    """Keyword arguments of ``Scene.set_sky`` / ``solstice.sky_rad_text`` from
    ``scene.solstice``; with a weather file, that file's hour (raises the library's error
    naming the file if it cannot be read)."""
    sol = solstice()
    if props.epw_path:
        path = bpy.path.abspath(props.epw_path)
        with sol.Weather(path) as weather:
            kw = dict(weather.sky(props.epw_hour))
        kw["ground_reflectance"] = props.ground_reflectance
        return kw
    kw = dict(
        kind=props.sky_kind.lower(), latitude=props.latitude, longitude=props.longitude,
        utc_offset_hours=props.utc_offset, month=props.month, day=props.day, hour=props.hour,
        ground_reflectance=props.ground_reflectance,
    )
    if props.sky_kind == "PEREZ":
        kw.update(dni=props.dni, dhi=props.dhi)
    return kw


# -- views ---------------------------------------------------------------------------------


def _axes(matrix_metres_rows) -> tuple:
    """(vp, vd, vu) of a camera: Blender cameras look down local -Z with +Y up."""
    m = np.asarray(matrix_metres_rows, dtype=np.float64)
    vp = m[:3, 3]
    vd, vu = -m[:3, 2], m[:3, 1]
    return tuple(vp), tuple(vd / np.linalg.norm(vd)), tuple(vu / np.linalg.norm(vu))


def render_size(scene) -> tuple:
    r = scene.render
    return (max(1, int(r.resolution_x * r.resolution_percentage / 100)),
            max(1, int(r.resolution_y * r.resolution_percentage / 100)))


def panorama(cam_data):
    """(panorama type, fisheye fov in radians) from wherever this Blender keeps them: on the
    camera itself (4.x) or Cycles' camera settings (3.x); a custom property
    ``solstice_fisheye_fov`` (degrees) stands in when Cycles is off."""
    for holder in (cam_data, getattr(cam_data, "cycles", None)):
        if holder is not None and hasattr(holder, "panorama_type"):
            return holder.panorama_type, float(holder.fisheye_fov)
    if "solstice_fisheye_fov" in cam_data:
        return "FISHEYE_EQUIDISTANT", math.radians(float(cam_data["solstice_fisheye_fov"]))
    return None, None


def camera_view(camera_obj, scene, size=None):
    """The RADIANCE view of a Blender camera at the render resolution: perspective → -vtv
    (field of view from lens, sensor fit and aspect; shift → -vs/-vl), orthographic → -vtl,
    equidistant fisheye → -vta."""
    sol = solstice()
    data = camera_obj.data
    w, h = size or render_size(scene)
    r = scene.render
    aspect = (w * r.pixel_aspect_x) / (h * r.pixel_aspect_y)
    vp, vd, vu = _axes(matrix_metres(camera_obj.matrix_world, unit_scale(scene)))
    if data.type == "PANO":
        kind, fov = panorama(data)
        if kind != "FISHEYE_EQUIDISTANT":
            raise ValueError(f"camera {camera_obj.name}: panorama type {kind} is not supported "
                             "(use Fisheye Equidistant)")
        deg = math.degrees(fov)
        return sol.View("angular", vp=vp, vd=vd, vu=vu, vh=deg, vv=deg)
    fit = data.sensor_fit
    if fit == "AUTO":
        fit = "HORIZONTAL" if aspect >= 1.0 else "VERTICAL"
        sensor = data.sensor_width
    else:
        sensor = data.sensor_width if fit == "HORIZONTAL" else data.sensor_height
    longest = max(w, h)
    vs, vl = data.shift_x * longest / w, data.shift_y * longest / h
    if data.type == "ORTHO":
        span = data.ortho_scale * unit_scale(scene)
        vh, vv = (span, span / aspect) if fit == "HORIZONTAL" else (span * aspect, span)
        return sol.View("parallel", vp=vp, vd=vd, vu=vu, vh=vh, vv=vv, vs=vs, vl=vl)
    half = math.atan(sensor / (2.0 * data.lens))
    if fit == "HORIZONTAL":
        th, tv = math.tan(half), math.tan(half) / aspect
    else:
        th, tv = math.tan(half) * aspect, math.tan(half)
    return sol.View("perspective", vp=vp, vd=vd, vu=vu, vh=math.degrees(2 * math.atan(th)),
                    vv=math.degrees(2 * math.atan(tv)), vs=vs, vl=vl)


def viewport_view(region_data, scale: float):
    """The RADIANCE view of a 3D viewport from its view and projection matrices."""
    sol = solstice()
    inv = region_data.view_matrix.inverted()
    vp, vd, vu = _axes(matrix_metres(inv, scale))
    p = region_data.window_matrix
    if region_data.is_perspective:
        # P[0][0] = 1/tan(fov_x/2), P[1][1] = 1/tan(fov_y/2); P[0][2], P[1][2] = shifts.
        vh = math.degrees(2 * math.atan(1.0 / p[0][0]))
        vv = math.degrees(2 * math.atan(1.0 / p[1][1]))
        return sol.View("perspective", vp=vp, vd=vd, vu=vu, vh=vh, vv=vv,
                        vs=float(p[0][2]) / 2.0, vl=float(p[1][2]) / 2.0)
    return sol.View("parallel", vp=vp, vd=vd, vu=vu, vh=2.0 / p[0][0] * scale, vv=2.0 / p[1][1] * scale)
