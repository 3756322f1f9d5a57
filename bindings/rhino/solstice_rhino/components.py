"""What the Grasshopper components compute, as plain functions (tested outside Rhino).

The components (``grasshopper/*.py``) only read their inputs, call these, hand the long work to
an :class:`~solstice_rhino.runner.AsyncRunner` and write outputs. Scenes travel between
components as :class:`SceneData` (converted triangles and material texts, not a live library
scene), so that each downstream component builds its own scene on its own worker.

Grasshopper geometry is in the document's units: ``unit_scale`` (metres per unit) converts
geometry, sensor points and camera positions.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple

import solstice
from solstice import host

from . import convert
from .convert import Material, Message, Options, Part, SceneLoader


def _at(values: Optional[Sequence[Any]], i: int, default: Any) -> Any:
    """Grasshopper's longest-list rule: item ``i``, else the last item, else ``default``."""
    if not values:
        return default
    return values[i] if i < len(values) else values[-1]


@dataclass
class SceneData:
    """Converted geometry for a scene: ``parts`` (metres), ``layers`` (name → Solstice layer
    id) and the messages of the conversion. ``key`` changes exactly when the content does."""

    parts: List[Part]
    layers: Dict[str, int]
    messages: List[Message] = field(default_factory=list)
    key: str = ""

    def build(self, sky: Optional[dict] = None) -> Tuple[solstice.Scene, List[Message]]:
        """A new library scene of these parts (and ``sky``: :meth:`Scene.set_sky` fields)."""
        scene = solstice.Scene()
        loader = SceneLoader(scene)
        for part in self.parts:
            loader.add(part)
        if sky:
            kw = dict(sky)
            scene.set_sky(kw.pop("kind", "perez"), **kw)
        return scene, loader.messages


def _digest(*items: Any) -> str:
    h = hashlib.sha1()
    for item in items:
        h.update(repr(item).encode("utf-8"))
    return h.hexdigest()


def scene_data(
    geometries: Sequence[Any],
    layers: Optional[Sequence[str]] = None,
    materials: Optional[Sequence[str]] = None,
    unit_scale: float = 1.0,
    names: Optional[Sequence[str]] = None,
    options: Optional[Options] = None,
) -> SceneData:
    """*Solstice Scene*: meshes/Breps (RhinoCommon or rhino3dm geometry), a layer name and a
    RADIANCE material text (or material name) per item (longest-list matching; none → layer
    "default", grey plastic). Items that fail are left out with a message naming them."""
    options = options or Options()
    layer_ids: Dict[str, int] = {}
    parts: List[Part] = []
    messages: List[Message] = []
    for i, geom in enumerate(geometries):
        label = f"{_at(names, i, '')} (item {i})" if _at(names, i, "") else f"item {i}"
        if geom is None:
            messages.append(Message("Warning", f"'{label}' is empty: left out"))
            continue
        try:
            verts, tris, problems = convert.geometry_triangles(geom, options)
        except TypeError as e:
            messages.append(Message("Warning", f"'{label}': a {e} is not a surface: left out"))
            continue
        messages.extend(Message("Warning", f"'{label}': {p}: left out") for p in problems)
        if not tris:
            continue
        try:
            verts, tris, notes = host.check_mesh(label, [tuple(unit_scale * c for c in v) for v in verts], tris)
        except solstice.SolsticeError as e:
            messages.append(Message("Error", f"{e.message}: left out"))
            continue
        messages.extend(Message("Warning", n) for n in notes)
        if not tris:
            continue
        layer = str(_at(layers, i, "default"))
        lid = layer_ids.setdefault(layer, len(layer_ids) + 1)
        text = str(_at(materials, i, "") or "").strip() or host.DEFAULT_MATERIAL
        part = Part(f"item {i}", f"item {i}", label, lid - 1, Material(text, "the material input"), verts, tris)
        parts.append(part)
    key = _digest([(p.layer_index, p.material.text, p.vertices, p.triangles) for p in parts])
    # Material texts are checked here, once, so that the message appears on this component.
    probe, msgs = SceneData(parts, layer_ids, [], key).build()
    probe.close()
    return SceneData(parts, layer_ids, messages + msgs, key)


def sky_fields(
    epw: Optional[str] = None,
    epw_hour: Optional[int] = None,
    *,
    kind: str = "perez",
    **fields: Any,
) -> dict:
    """*Sky*: an EPW file and hour (1–8760; the file's site and time), or explicit fields
    (``latitude``, ``longitude`` east, ``utc_offset_hours``, ``month``, ``day``, ``hour``,
    ``dni``, ``dhi``…; unset ones keep the library's defaults). Returns ``set_sky`` fields."""
    if epw:
        with solstice.Weather(epw) as weather:
            return weather.sky(int(epw_hour if epw_hour is not None else 12))
    out = {"kind": kind}
    out.update({k: v for k, v in fields.items() if v is not None})
    solstice.sky_rad_text(**out)  # the library checks the fields now, not on a worker later
    return out


def sensor_rays(points: Sequence[Any], normals: Optional[Sequence[Any]] = None, unit_scale: float = 1.0) -> List[tuple]:
    """Sensor rows ``x y z dx dy dz`` in metres from points (Point3d or triples) and normals
    (longest list; none → straight up)."""
    rows = []
    for i, p in enumerate(points):
        n = _at(normals, i, (0.0, 0.0, 1.0))
        pt = (p.X, p.Y, p.Z) if hasattr(p, "X") else tuple(p)
        nv = (n.X, n.Y, n.Z) if hasattr(n, "X") else tuple(n)
        rows.append(tuple(unit_scale * float(c) for c in pt) + tuple(float(c) for c in nv))
    return rows


def sensors_work(data: SceneData, sky: dict, rays: List[tuple], seed: int = 1, chunk: Optional[int] = None,
                 **options: Any) -> Callable[[Any], solstice.Sensors]:
    """*Sensors*: work for the runner. By default one library call, so that the numbers are
    those of ``solstice sensors --seed`` on the same scene (each sensor's random sequence
    follows its place in the call); a changed input then drops the result when the call ends.
    ``chunk``: sensors per call instead, cancellable between calls (numbers differ from one
    call's beyond the first chunk). Returns ``Sensors(lux, std_error)`` as lists."""

    def work(token: Any) -> solstice.Sensors:
        scene, _ = data.build(sky)
        step = chunk or max(len(rays), 1)
        try:
            lux: List[float] = []
            err: List[float] = []
            for start in range(0, len(rays), step):
                if token.progress(start / max(len(rays), 1), f"{start}/{len(rays)} sensors"):
                    raise solstice.CancelledError("sensors cancelled: an input changed")
                r = scene.sensors(rays[start:start + step], seed=seed, **options)
                lux.extend(float(x) for x in r.lux)
                err.extend(float(x) for x in r.std_error)
            return solstice.Sensors(lux, err)
        finally:
            scene.close()

    return work


def annual_work(data: SceneData, rays: List[tuple], epw: str, *, samples: int = 256, seed: int = 1,
                **options: Any) -> Callable[[Any], solstice.AnnualResult]:
    """*Annual*: work for the runner; the progress callback returns the token's cancel flag."""

    def work(token: Any) -> solstice.AnnualResult:
        scene, _ = data.build()
        try:
            with solstice.Weather(epw) as weather:
                return scene.annual(rays, weather, samples=samples, seed=seed, progress=token.progress, **options)
        finally:
            scene.close()

    return work


def view_from_camera(location: Any, direction: Any, up: Any = (0, 0, 1), kind: str = "a",
                     vh: float = 180.0, vv: float = 180.0, unit_scale: float = 1.0) -> solstice.View:
    """A RADIANCE view from a camera (Point3d/Vector3d or triples; ``kind`` a RADIANCE letter:
    ``a`` fisheye as glare needs, ``v`` perspective)."""
    t = lambda v: (float(v.X), float(v.Y), float(v.Z)) if hasattr(v, "X") else tuple(float(c) for c in v)  # noqa: E731
    vp = tuple(unit_scale * c for c in t(location))
    return solstice.View(kind=kind, vp=vp, vd=t(direction), vu=t(up), vh=float(vh), vv=float(vv))


@dataclass
class GlareSnapshot:
    """What *Live Glare* shows: figures with standard errors, the picture and its state."""

    glare: Optional[solstice.Glare]
    rgba: Any
    frames: int
    converged: bool
    error: Optional[str]


def live_work(data: SceneData, sky: dict, view: solstice.View, *, width: int = 128, height: int = 128,
              seed: int = 1, max_frames: Optional[int] = 64, interval_s: float = 0.5,
              mode: str = "falsecolor") -> Callable[[Any], GlareSnapshot]:
    """*Live Glare*: a background session refining; every ``interval_s`` a snapshot is
    published (the component then shows it); ends when refinement stops (``max_frames``) or the
    token is cancelled (a changed input: the runner starts a new session)."""

    def snapshot(session: solstice.Session) -> GlareSnapshot:
        info = session.info
        glare, error = None, None
        try:
            glare = session.glare()
        except solstice.SolsticeError as e:
            error = e.message
        return GlareSnapshot(glare, session.read_rgba8(mode), info.frames_total, info.converged, error)

    def work(token: Any) -> GlareSnapshot:
        scene, _ = data.build(sky)
        session = solstice.Session(scene, view, width=width, height=height, seed=seed, max_frames=max_frames)
        try:
            session.start()
            while True:
                cancelled = token.wait(interval_s)
                if cancelled:
                    raise solstice.CancelledError("live glare cancelled: an input changed")
                snap = snapshot(session)
                if snap.converged:
                    return snap
                token.progress(snap.frames / float(max_frames or 1000), f"frame {snap.frames}")
                token.publish(snap)
        finally:
            session.close()
            scene.close()

    return work
