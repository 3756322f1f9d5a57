"""Operators: `solstice.export_scene` (the converted scene as one .rad file) and
`solstice.daylight_autonomy` (a sensor grid on the active object's faces, a year of daylight
from the library, a grid object coloured by DA)."""

import threading

import bpy
import numpy as np
from bpy.props import FloatProperty, IntProperty, StringProperty
from bpy_extras.io_utils import ExportHelper

from . import convert, export
from ._lib import solstice

GRID_OBJECT = "Solstice DA grid"
LEGEND_OBJECT = "Solstice DA legend"
RESULTS_COLLECTION = "Solstice results"
DA_ATTRIBUTE = "solstice_da"


# -- export ----------------------------------------------------------------------------------


def export_scene(context, filepath: str) -> tuple:
    """Write the scene as F12 renders it (render visibility) to ``filepath``; returns
    (triangles written, warnings)."""
    return export.write_rad(context.evaluated_depsgraph_get(), filepath, for_render=True)


class SOLSTICE_OT_export_scene(bpy.types.Operator, ExportHelper):
    """Export the scene (materials, geometry in metres, sky) as one RADIANCE .rad file"""

    bl_idname = "solstice.export_scene"
    bl_label = "Export Solstice Scene (.rad)"
    filename_ext = ".rad"
    filter_glob: StringProperty(default="*.rad", options={"HIDDEN"})

    def execute(self, context):
        path = bpy.path.abspath(self.filepath)
        try:
            triangles, warnings = export_scene(context, path)
        except (solstice().SolsticeError, OSError, ValueError) as e:
            self.report({"ERROR"}, f"Solstice export: {e}")
            return {"CANCELLED"}
        for w in warnings:
            self.report({"WARNING"}, f"Solstice: {w}")
        self.report({"INFO"}, f"Solstice: wrote {triangles} triangles to {path}")
        return {"FINISHED"}


# -- daylight autonomy -------------------------------------------------------------------------


class DaylightJob:
    """A daylight-autonomy run prepared on the main thread (Blender data read, grid made,
    weather read) whose `run` may go on another thread: it touches only library objects."""

    def __init__(self, context, epw_path, spacing, height, samples, seed):
        sol = solstice()
        obj = context.active_object
        if obj is None or obj.type not in convert.GEOMETRY_TYPES:
            raise ValueError("select the floor: the active object must be a mesh (its faces are the floor)")
        self.scene = context.scene
        self.scale = convert.unit_scale(self.scene)
        path = bpy.path.abspath(epw_path)
        self.weather = sol.Weather(path)  # an unreadable file fails here, before anything is made
        depsgraph = context.evaluated_depsgraph_get()
        floor = obj.evaluated_get(depsgraph)
        matrix = convert.matrix_metres(floor.matrix_world, self.scale)
        vertices, triangles = [], []
        for part in convert.mesh_parts(floor):
            triangles.append(part.triangles.astype(np.int64) + sum(len(v) for v in vertices))
            vertices.append(convert.apply_matrix(matrix, part.vertices))
        if not vertices:
            raise ValueError(f"{obj.name} has no faces to put sensors on")
        self.grid = sol.host.sensor_grid(np.concatenate(vertices).tolist(), np.concatenate(triangles).tolist(),
                                         spacing=spacing, height=height)
        # The exported scene itself, so that `solstice annual` of the export is the same run.
        # Its sky is not used: annual skies come from the weather file.
        self.sol_scene, self.warnings = export.load_scene(depsgraph, for_render=True)
        self.samples, self.seed = samples, seed
        self.floor_name = obj.name
        self.fraction = 0.0
        self.cancel = False
        self.result = None
        self.error = None

    def _progress(self, fraction):
        self.fraction = fraction
        return self.cancel

    def run(self, progress=None):
        """The annual calculation; stores `result` or `error` (CancelledError on cancel)."""
        def report(fraction):
            stop = self._progress(fraction)
            return bool(progress(fraction)) if progress is not None else stop
        try:
            self.result = self.sol_scene.annual(self.grid.points, self.weather, seed=self.seed,
                                                 samples=self.samples or None, progress=report)
        except Exception as e:  # noqa: BLE001 - handed to the main thread
            self.error = e

    def close(self):
        self.weather.close()
        self.sol_scene.close()


def finish_job(job, props, points_path="") -> str:
    """Results of a finished job into scene.solstice and a grid object; returns a message.
    Nothing is written or claimed unless the run completed."""
    sol = solstice()
    if job.error is not None or job.result is None:
        cancelled = isinstance(job.error, sol.CancelledError)
        props.da_state = "CANCELLED" if cancelled else "FAILED"
        props.da_message = "cancelled: no result" if cancelled else f"failed: {job.error}"
        return props.da_message
    r = job.result
    if points_path:
        sol.host.write_points(bpy.path.abspath(points_path), job.grid.points)
    props.sda, props.ase, props.da_mean = r.sda, r.ase, r.da_mean
    make_grid_object(job.scene, job.grid, list(r.da), job.scale, job.floor_name)
    props.da_state = "DONE"
    props.da_message = (f"{len(job.grid.points)} sensors on {job.floor_name}: sDA {r.sda:.1f} %, "
                        f"ASE {r.ase:.1f} %, mean DA {r.da_mean:.1f} %")
    return props.da_message


def run_daylight_autonomy(context, epw_path, spacing=0.5, height=0.8, samples=0, seed=1,
                          points_path="", progress=None) -> tuple:
    """The whole calculation on this thread (scripts, background mode): returns (ok, message,
    warnings). ``progress(fraction)`` returning True cancels."""
    props = context.scene.solstice
    try:
        job = DaylightJob(context, epw_path, spacing, height, samples, seed)
    except (solstice().SolsticeError, OSError, ValueError) as e:
        return False, f"Solstice daylight autonomy: {e}", []
    props.da_state, props.da_message = "RUNNING", "running"
    try:
        job.run(progress)
        message = finish_job(job, props, points_path)
    finally:
        job.close()
    return props.da_state == "DONE", message, job.warnings


def _legend_entries():
    return solstice().host.legend_entries(0.0, 100.0, 6)


def _results_collection(scene):
    coll = bpy.data.collections.get(RESULTS_COLLECTION)
    if coll is None:
        coll = bpy.data.collections.new(RESULTS_COLLECTION)
    if coll.name not in scene.collection.children:
        scene.collection.children.link(coll)
    return coll


def _replace_object(name, mesh, collection):
    old = bpy.data.objects.get(name)
    if old is not None:
        old_mesh = old.data
        bpy.data.objects.remove(old)
        if old_mesh is not None and old_mesh.users == 0:
            bpy.data.meshes.remove(old_mesh)
    obj = bpy.data.objects.new(name, mesh)
    obj[convert.IGNORE_PROPERTY] = True  # a result display, not part of the scene
    collection.objects.link(obj)
    return obj


def _colour_mesh(name, vertices, faces, colours):
    """A mesh of quads with a per-face colour (linear RGBA) in the `solstice_da` attribute."""
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata([tuple(v) for v in vertices], [], [tuple(f) for f in faces])
    mesh.update()
    attr = mesh.color_attributes.new(DA_ATTRIBUTE, "FLOAT_COLOR", "CORNER")
    loop_colours = np.repeat(np.asarray(colours, dtype=np.float32), 4, axis=0)  # 4 corners per quad
    attr.data.foreach_set("color", loop_colours.ravel())
    try:
        mesh.color_attributes.active_color = attr
    except AttributeError:
        pass
    return mesh


def _linear(rgb):
    return tuple(solstice().host.srgb_to_linear(rgb)) + (1.0,)


def _da_material():
    """A material showing the `solstice_da` attribute (Material Preview / EEVEE / Cycles)."""
    mat = bpy.data.materials.get("Solstice DA")
    if mat is None:
        mat = bpy.data.materials.new("Solstice DA")
        mat.use_nodes = True
        nodes, links = mat.node_tree.nodes, mat.node_tree.links
        nodes.clear()
        attr = nodes.new("ShaderNodeAttribute")
        attr.attribute_name = DA_ATTRIBUTE
        emit = nodes.new("ShaderNodeEmission")
        out = nodes.new("ShaderNodeOutputMaterial")
        links.new(attr.outputs["Color"], emit.inputs["Color"])
        links.new(emit.outputs["Emission"], out.inputs["Surface"])
    return mat


def make_grid_object(scene, grid, da, scale, floor_name):
    """The grid (one quad per sensor, coloured by DA on 0–100 % with the library's palette)
    and a legend of coloured quads with value labels, in the 'Solstice results' collection."""
    host = solstice().host
    coll = _results_collection(scene)
    verts = np.asarray(grid.cell_vertices, dtype=np.float64) / scale  # metres → Blender units
    colours = [_linear(host.colour_scale(v, 0.0, 100.0)) for v in da]
    mesh = _colour_mesh(GRID_OBJECT, verts, grid.cell_faces, colours)
    mesh.materials.append(_da_material())
    obj = _replace_object(GRID_OBJECT, mesh, coll)
    obj["solstice_floor"] = floor_name
    obj["solstice_da"] = [float(v) for v in da]

    # Legend: a column of quads beside the grid, each labelled with its DA value.
    for old in [o for o in coll.objects if o.name.startswith(LEGEND_OBJECT + " label")]:
        bpy.data.objects.remove(old)
    entries = _legend_entries()
    size = grid.spacing / scale
    x0 = verts[:, 0].max() + 2 * size
    y0 = verts[:, 1].min()
    z = verts[:, 2].mean()
    lv, lf = [], []
    for k, _entry in enumerate(entries):
        y = y0 + k * size
        b = len(lv)
        lv += [(x0, y, z), (x0 + size, y, z), (x0 + size, y + size, z), (x0, y + size, z)]
        lf.append((b, b + 1, b + 2, b + 3))
    lmesh = _colour_mesh(LEGEND_OBJECT, lv, lf, [_linear(rgb) for _v, rgb in entries])
    lmesh.materials.append(_da_material())
    legend = _replace_object(LEGEND_OBJECT, lmesh, coll)
    for k, (value, _rgb) in enumerate(entries):
        curve = bpy.data.curves.new(f"{LEGEND_OBJECT} label {k}", "FONT")
        curve.body = f"{value:.0f} % DA"
        curve.size = 0.6 * size
        label = bpy.data.objects.new(f"{LEGEND_OBJECT} label {k}", curve)
        label[convert.IGNORE_PROPERTY] = True
        label.location = (x0 + 1.3 * size, y0 + (k + 0.2) * size, z)
        coll.objects.link(label)
    return obj, legend


class SOLSTICE_OT_daylight_autonomy(bpy.types.Operator):
    """Daylight autonomy on a sensor grid over the active object's faces (the floor): sDA,
    ASE and mean DA from a year of weather, and a grid object coloured by DA"""

    bl_idname = "solstice.daylight_autonomy"
    bl_label = "Daylight Autonomy"
    bl_options = {"REGISTER"}

    epw_path: StringProperty(name="Weather file", subtype="FILE_PATH", description="EPW weather file")
    spacing: FloatProperty(name="Spacing", default=0.5, min=0.01, unit="LENGTH", description="Grid spacing, metres")
    height: FloatProperty(name="Height", default=0.8, unit="LENGTH", description="Sensor height above the floor, metres")
    samples: IntProperty(name="Samples", default=0, min=0, description="Daylight-coefficient samples per sensor (0: library default)")
    seed: IntProperty(name="Seed", default=1, min=0)
    points_path: StringProperty(name="Write grid", subtype="FILE_PATH", description="Also write the sensor points here (optional)")

    _job = None
    _thread = None
    _timer = None

    @classmethod
    def poll(cls, context):
        return context.active_object is not None

    def _path(self, context):
        return self.epw_path or context.scene.solstice.epw_path

    def execute(self, context):
        ok, message, warnings = run_daylight_autonomy(context, self._path(context), self.spacing, self.height,
                                                      self.samples, self.seed, self.points_path)
        for w in warnings:
            self.report({"WARNING"}, f"Solstice: {w}")
        self.report({"INFO"} if ok else {"ERROR"}, f"Solstice: {message}")
        return {"FINISHED"} if ok else {"CANCELLED"}

    def invoke(self, context, event):
        if bpy.app.background:
            return self.execute(context)
        props = context.scene.solstice
        try:
            self._job = DaylightJob(context, self._path(context), self.spacing, self.height, self.samples, self.seed)
        except (solstice().SolsticeError, OSError, ValueError) as e:
            self.report({"ERROR"}, f"Solstice daylight autonomy: {e}")
            return {"CANCELLED"}
        for w in self._job.warnings:
            self.report({"WARNING"}, f"Solstice: {w}")
        props.da_state, props.da_message, props.da_progress = "RUNNING", "running (Esc cancels)", 0.0
        self._thread = threading.Thread(target=self._job.run, name="solstice-annual", daemon=True)
        self._thread.start()
        wm = context.window_manager
        wm.progress_begin(0, 100)
        self._timer = wm.event_timer_add(0.2, window=context.window)
        wm.modal_handler_add(self)
        return {"RUNNING_MODAL"}

    def modal(self, context, event):
        props = context.scene.solstice
        if event.type == "ESC":
            self._job.cancel = True  # seen at the library's next progress call
            props.da_message = "cancelling…"
        if event.type != "TIMER":
            return {"RUNNING_MODAL"}
        props.da_progress = self._job.fraction
        context.window_manager.progress_update(int(100 * self._job.fraction))
        for area in context.screen.areas:
            area.tag_redraw()
        if self._thread.is_alive():
            return {"RUNNING_MODAL"}
        wm = context.window_manager
        wm.event_timer_remove(self._timer)
        wm.progress_end()
        try:
            message = finish_job(self._job, props, self.points_path)
        finally:
            self._job.close()
        ok = props.da_state == "DONE"
        self.report({"INFO"} if ok else {"WARNING"}, f"Solstice: {message}")
        return {"FINISHED"} if ok else {"CANCELLED"}


def menu_export(self, context):
    self.layout.operator(SOLSTICE_OT_export_scene.bl_idname, text="Solstice Scene (.rad)")


CLASSES = (SOLSTICE_OT_export_scene, SOLSTICE_OT_daylight_autonomy)


def register():
    for cls in CLASSES:
        bpy.utils.register_class(cls)
    bpy.types.TOPBAR_MT_file_export.append(menu_export)


def unregister():
    bpy.types.TOPBAR_MT_file_export.remove(menu_export)
    for cls in reversed(CLASSES):
        bpy.utils.unregister_class(cls)
