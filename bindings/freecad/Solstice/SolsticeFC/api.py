"""The macro API: :func:`export_scene`, :func:`daylight_autonomy` and :func:`glare_view`.
Every number comes from the library through the ``solstice`` package; this module only turns a
FreeCAD document into the library's inputs."""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from typing import Any, Callable, List, Optional

import FreeCAD as App
import solstice
from solstice import host

from . import scene as fcscene
from .floor import floor_triangles
from .scene import TESSELLATION_TOLERANCE_MM


def _sky_text(sky: Optional[dict]) -> Optional[str]:
    if not sky:
        return None
    kw = dict(sky)
    return solstice.sky_rad_text(kw.pop("kind", "perez"), **kw)


def export_scene(doc, path, sky: Optional[dict] = None, *, tolerance: float = TESSELLATION_TOLERANCE_MM,
                 warn: Optional[Callable[[str], None]] = None) -> fcscene.CollectedScene:
    """Write ``doc``'s visible Part and Mesh objects as one RADIANCE scene file (metres) that
    ``solstice`` and RADIANCE read. ``sky``: None (no sky) or keyword arguments of
    ``solstice.Scene.set_sky`` (``kind`` included, e.g. ``solstice.Weather(epw).sky(hour)``).
    The file is written whole or not at all. Returns what was written (materials, meshes,
    warnings)."""
    collected = fcscene.collect(doc, tolerance, warn)
    sky_text = _sky_text(sky)  # before the file is opened: a bad sky writes nothing
    fcscene.write_rad(collected, os.fspath(path), sky_text, title=doc.Label)
    App.Console.PrintMessage(
        f"Solstice: wrote {path} ({len(collected.meshes)} objects, {collected.triangle_count} triangles)\n")
    return collected


@dataclass
class DaylightResult:
    """A year of daylight on a sensor grid: grid figures in % (``sda``, ``ase`` of sensors;
    ``da_mean``, ``udi`` = (below, within, above) mean % of occupied hours) and per sensor
    ``da`` (%) and ``ase_hours``; ``points`` N × 6 in metres."""

    sda: float
    ase: float
    da_mean: float
    cda_mean: float
    udi: tuple
    occupied_hours: int
    points: list
    da: List[float]
    ase_hours: List[int]
    grid: Any  # solstice.host.SensorGrid: cells for a display mesh
    epw: str
    options: dict
    warnings: List[str] = field(default_factory=list)


def daylight_autonomy(doc, faces, epw, spacing: float = 0.5, height: float = 0.8, samples: Optional[int] = None,
                      seed: int = 1, progress: Optional[Callable[[float], Any]] = None, *,
                      da_threshold: Optional[float] = None, ase_threshold: Optional[float] = None,
                      ase_hours: Optional[int] = None, udi: Optional[tuple] = None,
                      sda_percent: Optional[float] = None, tolerance: float = TESSELLATION_TOLERANCE_MM,
                      warn: Optional[Callable[[str], None]] = None) -> DaylightResult:
    """Daylight autonomy (IES LM-83: sDA, ASE, DA, UDI) on a grid over ``faces`` (see
    :mod:`SolsticeFC.floor`) for the year of weather file ``epw``, in ``doc``'s visible geometry.
    ``spacing`` and ``height`` are metres; options left as None keep the library's defaults.
    ``progress(fraction)`` is called between chunks of work; returning True cancels with
    ``solstice.CancelledError`` and no result. An unreadable EPW raises the package's error
    naming the file before anything is computed."""
    epw = os.fspath(epw)
    with solstice.Weather(epw) as weather:
        fv, ft, _ = floor_triangles(faces, tolerance)
        grid = host.sensor_grid(fv, ft, spacing=spacing, height=height)
        collected = fcscene.collect(doc, tolerance, warn)
        options = dict(samples=samples, seed=seed, da_threshold=da_threshold, ase_threshold=ase_threshold,
                       ase_hours=ase_hours, udi=udi, sda_percent=sda_percent)
        with fcscene.build_scene(collected) as scene:
            year = scene.annual(grid.points, weather, progress=progress, **options)
    return DaylightResult(
        sda=year.sda, ase=year.ase, da_mean=year.da_mean, cda_mean=year.cda_mean, udi=tuple(year.udi),
        occupied_hours=year.occupied_hours, points=[list(p) for p in grid.points],
        da=[float(x) for x in year.da], ase_hours=[int(x) for x in year.ase_hours], grid=grid, epw=epw,
        options={k: v for k, v in options.items() if v is not None}, warnings=list(collected.warnings),
    )


# ------------------------------------------------------------------------------------------------
# Glare


@dataclass
class GlareResult:
    glare: Any  # solstice.Glare: ev, dgp, dgps, ugr with standard errors
    falsecolor: Any  # (h, w, 4) uint8 rows from the top (bytes without NumPy)
    tonemap: Any
    size: tuple
    view: Any  # solstice.View
    frames: int
    warnings: List[str] = field(default_factory=list)


def fisheye_view(position_mm, direction, up=(0.0, 0.0, 1.0), angle: float = 180.0):
    """An angular fisheye (``-vta``) at a FreeCAD position (mm) looking along ``direction``."""
    d = [float(c) for c in direction]
    u = [float(c) for c in up]
    if not all(math.isfinite(c) for c in list(position_mm) + d + u):
        raise ValueError("the camera position or direction is not finite")
    return solstice.View(kind="angular", vp=tuple(float(c) * fcscene.MM_TO_M for c in position_mm),
                         vd=tuple(d), vu=tuple(u), vh=angle, vv=angle)


def glare_view(doc, view, sky: dict, size: int = 256, passes: int = 8, seed: int = 1,
               progress: Optional[Callable[[float], Any]] = None, *,
               falsecolor_min: Optional[float] = None, falsecolor_max: Optional[float] = None,
               tolerance: float = TESSELLATION_TOLERANCE_MM,
               warn: Optional[Callable[[str], None]] = None) -> GlareResult:
    """A short progressive render of ``view`` (a ``solstice.View``, e.g. :func:`fisheye_view`)
    in ``doc`` under ``sky`` (``Scene.set_sky`` keyword arguments): frame 0 plus ``passes``
    full passes (what ``solstice render --passes N --seed S`` computes), then the glare figures
    and the false-colour and tone-mapped images. ``progress(fraction)`` returning True
    cancels with ``solstice.CancelledError``."""
    collected = fcscene.collect(doc, tolerance, warn)
    # The sky goes into the scene as the exported file's text, so that the image is the one
    # `solstice render` gives on export_scene(doc, path, sky)'s file.
    with fcscene.build_scene(collected, _sky_text(sky)) as scene:
        # render_paths: traced as `solstice render` traces, so the image is its image pixel for pixel.
        with solstice.Session(scene, view, width=size, height=size, seed=seed, max_frames=passes + 1,
                              falsecolor_min=falsecolor_min, falsecolor_max=falsecolor_max,
                              render_paths=True) as session:
            while True:
                info = session.step(250.0)
                if progress is not None and progress(info.frames_total / (passes + 1)):
                    raise solstice.CancelledError("glare view cancelled: no result")
                if info.converged or info.frames_total >= passes + 1:
                    break
            return GlareResult(session.glare(), session.read_rgba8("falsecolor"), session.read_rgba8("tonemap"),
                               session.size, view, info.frames_total, list(collected.warnings))
