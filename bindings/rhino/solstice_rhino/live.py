"""Live glare: a Solstice scene and a background session kept in step with a Rhino document.

Each document event becomes ABI edits on the scene — never a reload — and the background
session restarts its accumulation from the new scene version by itself:

=========================  ====================================================================
event                      ABI calls
=========================  ====================================================================
``on_add(obj)``            ``sol_mesh_add`` per part (+ ``sol_material_define`` for new text)
``on_delete(id)``          ``sol_mesh_remove`` per part
``on_replace(obj)``        ``sol_mesh_replace`` per part (remove + add if its parts changed)
``on_transform(id, x)``    ``sol_mesh_set_transform`` per part (the transforms accumulate)
``on_layer_visibility``    ``sol_layer_set_visible`` per layer whose visibility changes (the
                           layer and sub-layers that follow it)
``on_material(id, text)``  ``sol_mesh_set_material`` per part (+ a definition for new text)
=========================  ====================================================================

An object is one part unless it is a block whose geometry has several materials. ``edits``
counts the calls that change geometry, layers or materials, ``loader.definitions`` the new
material definitions; the scene version grows by exactly their sum. Events are numbered in
``events``; a failing event leaves a message in ``messages`` and the scene as it was.
"""

from __future__ import annotations

import functools
import time
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional

import solstice

from . import convert, materials
from .convert import Document, Material, Message, Options, SceneLoader


def _affine_inverse(m: convert.Matrix) -> convert.Matrix:
    a = [row[:3] for row in m[:3]]
    det = (
        a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
        - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
        + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0])
    )
    if det == 0.0:
        raise solstice.InvalidArgumentError("transform is not invertible")
    inv = [[0.0] * 3 for _ in range(3)]
    for r in range(3):
        for c in range(3):
            rr, cc = [i for i in range(3) if i != c], [i for i in range(3) if i != r]
            minor = a[rr[0]][cc[0]] * a[rr[1]][cc[1]] - a[rr[0]][cc[1]] * a[rr[1]][cc[0]]
            inv[r][c] = (-1) ** (r + c) * minor / det
    t = [-sum(inv[r][k] * m[k][3] for k in range(3)) for r in range(3)]
    return [inv[0] + [t[0]], inv[1] + [t[1]], inv[2] + [t[2]], [0.0, 0.0, 0.0, 1.0]]


def _event(handler):
    """A document event: numbered; a refusal by the library (a singular transform, say) becomes
    a message and leaves the scene as it was, never an exception in Rhino's event handler."""

    @functools.wraps(handler)
    def run(self, *args, **kwargs):
        self.events += 1
        try:
            return handler(self, *args, **kwargs)
        except solstice.SolsticeError as e:
            self.messages.append(Message("Error", f"{handler.__name__}: {e.message}: not applied"))
            return None

    return run


@dataclass
class LiveResult:
    """The session's latest picture: ``rgba`` (height × width × 4, rows from the top),
    ``glare`` (:class:`solstice.Glare`: DGP, Ev, UGR with standard errors; None with
    ``error`` set when the library refused, e.g. a black frame 0), ``info`` and ``current``
    (the picture is of the scene's current version)."""

    rgba: Any
    glare: Optional[solstice.Glare]
    info: solstice.FrameInfo
    scene_version: int
    current: bool
    error: Optional[str] = None
    messages: List[Message] = field(default_factory=list)


class LiveGlare:
    """Owns a :class:`solstice.Scene` built from ``model`` (a rhino3dm ``File3dm`` or a
    ``RhinoDoc``) and a :class:`solstice.Session` of ``view``. ``sky``: keyword arguments of
    :meth:`solstice.Scene.set_sky` (``kind`` included), or a path of a RADIANCE sky file.
    Session options (``width``, ``height``, ``seed``, ``max_frames``…) pass to the session."""

    def __init__(self, model: Any, view: Any, *, sky: Any = None, options: Optional[Options] = None,
                 **session_options: Any):
        self.doc = Document(model)
        self.options = options or Options()
        self.scene = solstice.Scene()
        self.loader = SceneLoader(self.scene)
        self.messages: List[Message] = []
        self.meshes: Dict[str, List[int]] = {}       # object id → its parts' mesh ids
        self._mesh_layer: Dict[int, int] = {}         # mesh id → Solstice layer
        self.materials: Dict[str, List[str]] = {}    # object id → its parts' material texts
        self.transforms: Dict[str, convert.Matrix] = {}  # object id → accumulated (metres)
        self.events = 0
        self.edits = 0
        self.edit_log: List[tuple] = []               # (event number, ABI call, object or layer)
        if isinstance(sky, dict):
            kw = dict(sky)
            self.scene.set_sky(kw.pop("kind", "perez"), **kw)
        elif sky is not None:
            self.scene.load(sky)
        for obj in self.doc.objects():
            if convert.object_visible(obj.Attributes):
                self._add_parts(obj, count=False)
        self._layer_on = {i: convert.layer_on(self.doc.layer(i)) for i in range(convert.count(self.doc.model.Layers))}
        self._layer_shown: Dict[int, bool] = {}
        for i in self._layer_on:
            shown = self.doc.layer_visible(i, self._layer_on)
            self._layer_shown[i] = shown
            if not shown:
                self.scene.set_layer_visible(convert.layer_id(i), False)
        self.messages = list(self.doc.messages) + self.messages
        self.session = solstice.Session(self.scene, view, **session_options)

    # -- bookkeeping --------------------------------------------------------------------------

    def _edit(self, call: str, what: Any) -> None:
        self.edits += 1
        self.edit_log.append((self.events, call, what))

    def _note(self, msgs: List[Message]) -> None:
        self.messages.extend(msgs)
        self.messages.extend(self.loader.messages)
        self.loader.messages.clear()

    def _add_parts(self, obj: Any, count: bool = True) -> List[int]:
        parts, msgs = convert.object_parts(self.doc, obj, self.options, check_layers=True)
        ids, texts = [], []
        for part in parts:
            mesh = self.loader.add(part)
            if mesh is not None:
                ids.append(mesh)
                self._mesh_layer[mesh] = part.layer_id
                texts.append(part.material.text)
                if count:
                    self._edit("sol_mesh_add", part.key)
        self._note(msgs)
        if ids:
            oid = convert.attr_id(obj.Attributes)
            self.meshes[oid], self.materials[oid] = ids, texts
            self.transforms[oid] = [row[:] for row in convert.IDENTITY]
        return ids

    # -- document events ----------------------------------------------------------------------

    @_event
    def on_add(self, obj: Any) -> List[int]:
        """An object was added (or undeleted); returns its mesh ids."""
        oid = convert.attr_id(obj.Attributes)
        if oid in self.meshes:
            self._replace(obj)
            return self.meshes.get(oid, [])
        if not convert.object_visible(obj.Attributes):
            return []
        return self._add_parts(obj)

    @_event
    def on_delete(self, object_id: Any) -> None:
        oid = str(object_id)
        for mesh in self.meshes.pop(oid, []):
            self.scene.remove_mesh(mesh)
            self._edit("sol_mesh_remove", oid)
        self.materials.pop(oid, None)
        self.transforms.pop(oid, None)

    @_event
    def on_replace(self, obj: Any) -> None:
        """An object's geometry changed (its id stays)."""
        self._replace(obj)

    def _replace(self, obj: Any) -> None:
        oid = convert.attr_id(obj.Attributes)
        parts, msgs = convert.object_parts(self.doc, obj, self.options)
        old = self.meshes.get(oid, [])
        same_layer = all(self._mesh_layer.get(m) == p.layer_id for m, p in zip(old, parts))
        if old and same_layer and [p.material.text for p in parts] == self.materials.get(oid):
            inv = _affine_inverse(self.transforms[oid])
            for mesh, part in zip(old, parts):
                local = solstice.host.transform_points(inv, part.vertices)
                try:
                    self.scene.replace_mesh(mesh, local, part.triangles)
                    self._edit("sol_mesh_replace", oid)
                except solstice.SolsticeError as e:
                    msgs.append(Message("Error", f"object '{part.label}': {e.message}: kept as it was"))
            self._note(msgs)
            return
        self._note(msgs)
        for mesh in self.meshes.pop(oid, []):
            self.scene.remove_mesh(mesh)
            self._edit("sol_mesh_remove", oid)
        if convert.object_visible(obj.Attributes):
            self._add_parts(obj)

    @_event
    def on_transform(self, object_id: Any, xform: Any) -> None:
        """A transform (a Rhino ``Transform`` in model units, or a 4×4 row-major list) was
        applied to an object: it multiplies the object's accumulated transform."""
        oid = str(object_id)
        if oid not in self.meshes:
            return
        m = xform if isinstance(xform, (list, tuple)) else convert.transform_matrix(xform)
        total = convert.matmul(convert.scaled([list(map(float, r)) for r in m], self.doc.scale), self.transforms[oid])
        for mesh in self.meshes[oid]:
            self.scene.set_transform(mesh, total)
            self._edit("sol_mesh_set_transform", oid)
        self.transforms[oid] = total

    @_event
    def on_layer_visibility(self, layer_index: int, visible: bool) -> None:
        """A layer was shown or hidden; its sub-layers follow (a hidden parent hides them)."""
        self._layer_on[int(layer_index)] = bool(visible)
        for i in [int(layer_index)] + self.doc.layer_children(int(layer_index)):
            shown = self.doc.layer_visible(i, self._layer_on)
            if shown != self._layer_shown.get(i, True):
                self.scene.set_layer_visible(convert.layer_id(i), shown)
                self._layer_shown[i] = shown
                self._edit("sol_layer_set_visible", self.doc.layer_path(i))

    @_event
    def on_material(self, object_id: Any, rad_text: str) -> None:
        """An object's RADIANCE material changed (user text ``radiance``): ``rad_text`` is the
        material's text or the name of a material in the scene."""
        oid = str(object_id)
        if oid not in self.meshes:
            return
        try:
            mid = self.loader.define(Material(rad_text.strip(), "material event"))
        except solstice.SolsticeError as e:
            self.messages.append(Message("Warning", f"object '{oid}': material text not usable ({e.message}): kept its material"))
            return
        for mesh in self.meshes[oid]:
            self.scene.set_material(mesh, mid)
            self._edit("sol_mesh_set_material", oid)
        self.materials[oid] = [rad_text.strip()] * len(self.meshes[oid])

    # -- the session --------------------------------------------------------------------------

    def start(self) -> None:
        """Render in the background (a library thread) until :meth:`stop`."""
        self.session.start()
        self._running = True

    def stop(self) -> None:
        self.session.stop()
        self._running = False

    _running = False

    def wait(self, frames: int, timeout_s: float = 60.0) -> solstice.FrameInfo:
        """Until the picture of the current scene has ``frames`` frames (or refinement
        stopped, or ``timeout_s`` passed): waits for the background session, or renders on
        this thread when none runs. Returns the picture's info."""
        end = time.monotonic() + timeout_s
        while True:
            info = self.session.info
            if info.scene_version == self.scene.version and (info.frames_total >= frames or info.converged):
                return info
            if time.monotonic() > end:
                return info
            if self._running:
                time.sleep(0.02)
            else:
                self.session.step(100.0)

    def latest(self, mode: str = "falsecolor") -> LiveResult:
        """The current picture (``mode`` "falsecolor" or "tonemap") and its glare figures."""
        info = self.session.info
        rgba = self.session.read_rgba8(mode)
        glare, error = None, None
        try:
            glare = self.session.glare()
        except solstice.SolsticeError as e:
            error = e.message
        version = self.scene.version
        return LiveResult(rgba, glare, info, version, info.scene_version == version, error, list(self.messages))

    def close(self) -> None:
        self.session.close()
        self.scene.close()

    def __enter__(self) -> "LiveGlare":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


class RhinoEventOrder:
    """Rhino's event order, turned into :class:`LiveGlare`'s events (one each).

    Rhino replaces an object by firing ``ReplaceRhinoObject``, then ``DeleteRhinoObject`` (the
    old object) and ``AddRhinoObject`` (the new one), all with the same id; a transform fires
    ``BeforeTransformObjects`` (with the transform) and then such a replace. So a transform
    becomes one ``on_transform`` and the replace after it nothing, a replace one ``on_replace``
    and the delete and add after it nothing. A transform that copies (``ObjectsWillBeCopied``)
    is left to the add events of the copies."""

    def __init__(self, live: LiveGlare):
        self.live = live
        self._transformed: set = set()
        self._swallow: Dict[str, set] = {}

    def before_transform(self, object_ids: List[Any], xform: Any, copies: bool = False) -> None:
        if copies:
            return
        for oid in map(str, object_ids):
            self.live.on_transform(oid, xform)
            self._transformed.add(oid)

    def replace(self, new_obj: Any) -> None:
        oid = convert.attr_id(new_obj.Attributes)
        self._swallow[oid] = {"delete", "add"}
        if oid in self._transformed:
            self._transformed.discard(oid)
            return
        self.live.on_replace(new_obj)

    def delete(self, object_id: Any) -> None:
        oid = str(object_id)
        if "delete" in self._swallow.get(oid, ()):
            self._swallow[oid].discard("delete")
            return
        self.live.on_delete(oid)

    def add(self, obj: Any) -> None:
        oid = convert.attr_id(obj.Attributes)
        if "add" in self._swallow.get(oid, ()):
            del self._swallow[oid]
            return
        self.live.on_add(obj)

    def attributes(self, obj: Any, old_attrs: Any, new_attrs: Any) -> None:
        """Object properties changed: user text ``radiance``, visibility or layer."""
        oid = convert.attr_id(new_attrs)
        old_vis, new_vis = convert.object_visible(old_attrs), convert.object_visible(new_attrs)
        if old_vis and not new_vis:
            self.live.on_delete(oid)
        elif new_vis and not old_vis:
            self.live.on_add(obj)
        elif int(old_attrs.LayerIndex) != int(new_attrs.LayerIndex):
            self.live.on_replace(obj)  # another Solstice layer: its parts are added anew
        elif (old_attrs.GetUserString(materials.USER_TEXT_KEY) or "") != (new_attrs.GetUserString(materials.USER_TEXT_KEY) or ""):
            material = convert.material_of(self.live.doc, new_attrs)
            self.live.on_material(oid, material.text)
