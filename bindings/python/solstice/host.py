"""What every CAD host (Blender, FreeCAD, Rhino) needs around the engine: RADIANCE material texts
from a host's colours, mesh checks that name the object, sensor grids on floor faces, and a writer
for scene files that Solstice and RADIANCE read alike.

No physics lives here: the glass conversion and the sky text come from the library
(:func:`solstice.glass_transmissivity`, :func:`solstice.sky_rad_text`); everything else is
bookkeeping of geometry and text. Inputs are plain sequences (lists, tuples or NumPy arrays);
outputs are lists, so that a host's own Python needs nothing else.
"""

from __future__ import annotations

import math
import os
import re
import tempfile
from dataclasses import dataclass, field
from typing import Any, Iterable, List, Optional, Sequence, Tuple

from ._core import glass_transmissivity
from ._ffi import InvalidArgumentError

Vec3 = Tuple[float, float, float]

#: Grey plastic of reflectance 0.5, for objects that have no material of their own.
DEFAULT_MATERIAL_NAME = "solstice_default"
DEFAULT_MATERIAL = f"void plastic {DEFAULT_MATERIAL_NAME} 0 0 5 0.5 0.5 0.5 0 0"

# ------------------------------------------------------------------------------------------------
# Names and materials

_UNSAFE = re.compile(r"[^A-Za-z0-9_.\-]")


def radiance_name(text: str) -> str:
    """``text`` as a RADIANCE identifier: characters other than ASCII letters, digits, ``_``,
    ``.`` and ``-`` (spaces, umlauts, quotes) become ``_``; an empty name becomes ``unnamed``."""
    name = _UNSAFE.sub("_", text)
    return name or "unnamed"


def _unit(value: Any, what: str) -> float:
    v = float(value)
    if not (math.isfinite(v) and 0.0 <= v <= 1.0):
        raise InvalidArgumentError(f"{what} is {value}: must be finite, 0 to 1")
    return v


def _rgb(rgb: Sequence[Any], what: str) -> Vec3:
    if len(rgb) < 3:
        raise InvalidArgumentError(f"{what} needs 3 components, got {len(rgb)}")
    return tuple(_unit(rgb[k], f"{what}[{k}]") for k in range(3))  # type: ignore[return-value]


def _fmt(v: float) -> str:
    return f"{v:.6g}"


def plastic(name: str, rgb: Sequence[float], specularity: float = 0.0, roughness: float = 0.0) -> str:
    """``void plastic NAME 0 0 5 r g b specularity roughness`` (linear reflectances 0–1)."""
    r, g, b = _rgb(rgb, f"material '{name}' colour")
    s, a = _unit(specularity, f"material '{name}' specularity"), _unit(roughness, f"material '{name}' roughness")
    return f"void plastic {radiance_name(name)} 0 0 5 {_fmt(r)} {_fmt(g)} {_fmt(b)} {_fmt(s)} {_fmt(a)}"


def metal(name: str, rgb: Sequence[float], specularity: float = 0.9, roughness: float = 0.0) -> str:
    """``void metal NAME 0 0 5 r g b specularity roughness`` (linear reflectances 0–1)."""
    r, g, b = _rgb(rgb, f"material '{name}' colour")
    s, a = _unit(specularity, f"material '{name}' specularity"), _unit(roughness, f"material '{name}' roughness")
    return f"void metal {radiance_name(name)} 0 0 5 {_fmt(r)} {_fmt(g)} {_fmt(b)} {_fmt(s)} {_fmt(a)}"


#: The most a clear pane (n = 1.52) transmits at normal incidence: RADIANCE transmissivity 1
#: (0.91832 by the library's conversion, rounded down so that it converts).
GLASS_MAX_TRANSMITTANCE = 0.9183


def glass(name: str, transmittance_rgb: Sequence[float], warnings: Optional[List[str]] = None) -> str:
    """``void glass NAME 0 0 3 tr tg tb``: the colour is read as the normal-incidence visible
    *transmittance* a manufacturer quotes (per channel) and converted to RADIANCE's
    transmissivity by the library (:func:`solstice.glass_transmissivity`; 0.88 → 0.958).
    A channel above :data:`GLASS_MAX_TRANSMITTANCE` (a white "glass" colour) is more than glass
    transmits: with a ``warnings`` list it is lowered to that maximum and a warning naming the
    material is added; without one it raises :class:`solstice.InvalidArgumentError`."""
    t = list(_rgb(transmittance_rgb, f"material '{name}' transmittance"))
    if max(t) > GLASS_MAX_TRANSMITTANCE:
        why = (f"material '{name}': transmittance {max(t):g} is more than a clear pane transmits "
               f"({GLASS_MAX_TRANSMITTANCE})")
        if warnings is None:
            raise InvalidArgumentError(why)
        warnings.append(f"{why}: using {GLASS_MAX_TRANSMITTANCE}")
        t = [min(c, GLASS_MAX_TRANSMITTANCE) for c in t]
    tn = [glass_transmissivity(c) for c in t]
    return f"void glass {radiance_name(name)} 0 0 3 {' '.join(_fmt(c) for c in tn)}"


def srgb_to_linear(c: Any) -> Any:
    """The sRGB transfer curve undone (IEC 61966-2-1), for colours a host stores as display
    values (FreeCAD's ShapeColor); a number or a sequence of numbers."""
    if isinstance(c, (int, float)):
        x = float(c)
        return x / 12.92 if x <= 0.04045 else ((x + 0.055) / 1.055) ** 2.4
    return tuple(srgb_to_linear(float(x)) for x in c)


# ------------------------------------------------------------------------------------------------
# Meshes


def _points(vertices: Any, what: str) -> List[Vec3]:
    out = []
    for i, v in enumerate(vertices):
        if len(v) != 3:
            raise InvalidArgumentError(f"{what}: vertex {i} has {len(v)} coordinates, not 3")
        out.append((float(v[0]), float(v[1]), float(v[2])))
    return out


def _sub(a: Vec3, b: Vec3) -> Vec3:
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def _cross(a: Vec3, b: Vec3) -> Vec3:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _dot(a: Vec3, b: Vec3) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _norm(a: Vec3) -> float:
    return math.sqrt(_dot(a, a))


def check_mesh(name: str, vertices: Any, triangles: Any) -> Tuple[List[Vec3], List[Tuple[int, int, int]], List[str]]:
    """Check a host object's mesh before it goes to the library: returns ``(vertices,
    triangles, warnings)`` with degenerate triangles (repeated corners, no area) left out.
    A NaN or infinite coordinate or an index out of range raises
    :class:`solstice.InvalidArgumentError` naming the object; a mesh with no triangle left
    returns no triangles and a warning — the host then skips the object with that warning."""
    what = f"object '{name}'"
    pts = _points(vertices, what)
    for i, p in enumerate(pts):
        for axis, x in zip("xyz", p):
            if not math.isfinite(x):
                raise InvalidArgumentError(f"{what}: vertex {i} coordinate {axis} is {x} (must be finite)")
    extent = max((abs(x) for p in pts for x in p), default=0.0)
    # An area below this is rounding noise at the mesh's own scale.
    tiny = (1e-12 * max(extent, 1e-3)) ** 2
    kept, dropped, total = [], 0, 0
    for k, t in enumerate(triangles):
        total += 1
        if len(t) != 3:
            raise InvalidArgumentError(f"{what}: triangle {k} has {len(t)} corners, not 3")
        i, j, m = (int(t[0]), int(t[1]), int(t[2]))
        for idx in (i, j, m):
            if not 0 <= idx < len(pts):
                raise InvalidArgumentError(f"{what}: triangle {k} index {idx} is out of range ({len(pts)} vertices)")
        if i == j or j == m or i == m or _norm(_cross(_sub(pts[j], pts[i]), _sub(pts[m], pts[i]))) <= tiny:
            dropped += 1
            continue
        kept.append((i, j, m))
    warnings = []
    if not kept:
        warnings.append(f"{what} has no triangle with an area ({total} degenerate or none): left out")
    elif dropped:
        warnings.append(f"{what}: {dropped} of {total} triangles are degenerate and were left out")
    return pts, kept, warnings


def transform_points(matrix: Any, vertices: Iterable[Sequence[float]], scale: float = 1.0) -> List[Vec3]:
    """Vertices (rows) through a 4×4 row-major affine matrix, then scaled (e.g. host units to
    metres)."""
    m = [[float(matrix[r][c]) for c in range(4)] for r in range(4)]
    out = []
    for v in vertices:
        x, y, z = float(v[0]), float(v[1]), float(v[2])
        out.append(tuple(scale * (m[r][0] * x + m[r][1] * y + m[r][2] * z + m[r][3]) for r in range(3)))
    return out  # type: ignore[return-value]


# ------------------------------------------------------------------------------------------------
# Sensor grids


@dataclass
class SensorGrid:
    """Sensors on a floor: ``points`` (N × 6 rows ``x y z dx dy dz``, metres, looking along the
    floor's upward normal), one per grid cell whose centre lies on the floor; ``cell_vertices``
    and ``cell_faces`` (quad ``k`` belongs to sensor ``k``) outline the cells at sensor height
    for a display mesh coloured per sensor."""

    points: List[Tuple[float, float, float, float, float, float]]
    spacing: float
    height: float
    normal: Vec3
    cell_vertices: List[Vec3] = field(default_factory=list)
    cell_faces: List[Tuple[int, int, int, int]] = field(default_factory=list)

    def __len__(self) -> int:
        return len(self.points)


def _plane_axes(n: Vec3) -> Tuple[Vec3, Vec3]:
    """Two in-plane axes for normal ``n``: u along world x where it can be (so that grids on
    horizontal floors line up with the building's axes), v = n × u."""
    ref = (1.0, 0.0, 0.0) if abs(n[0]) < 0.9 else (0.0, 1.0, 0.0)
    u = _sub(ref, tuple(_dot(ref, n) * c for c in n))  # type: ignore[arg-type]
    lu = _norm(u)
    u = (u[0] / lu, u[1] / lu, u[2] / lu)
    return u, _cross(n, u)


def sensor_grid(vertices: Any, triangles: Any, spacing: float = 0.5, height: float = 0.8) -> SensorGrid:
    """A square grid of sensors over floor triangles (world coordinates, metres): cells of
    ``spacing`` aligned with world x on the floor's plane, a sensor at each cell centre that lies
    inside a triangle, ``height`` above it along the floor's upward normal (the area-weighted
    normal, turned to face up; a horizontal floor's sensors look straight up, as Honeybee's and
    ClimateStudio's do). Raises :class:`solstice.InvalidArgumentError` for a bad spacing, height
    or a floor without area."""
    spacing, height = float(spacing), float(height)
    if not (math.isfinite(spacing) and spacing > 0):
        raise InvalidArgumentError(f"grid spacing is {spacing}: must be finite and > 0")
    if not math.isfinite(height):
        raise InvalidArgumentError(f"grid height is {height}: must be finite")
    pts, tris, _ = check_mesh("floor", vertices, triangles)
    if not tris:
        raise InvalidArgumentError("the floor has no triangle with an area")
    acc = [0.0, 0.0, 0.0]
    for i, j, k in tris:
        c = _cross(_sub(pts[j], pts[i]), _sub(pts[k], pts[i]))
        acc = [acc[0] + c[0], acc[1] + c[1], acc[2] + c[2]]
    ln = _norm(tuple(acc))  # type: ignore[arg-type]
    if ln == 0.0:
        raise InvalidArgumentError("the floor's faces cancel out (no net orientation)")
    n = (acc[0] / ln, acc[1] / ln, acc[2] / ln)
    if n[2] < 0 or (n[2] == 0 and (n[0], n[1]) < (0, 0)):
        n = (-n[0], -n[1], -n[2])
    if n[2] > 0.999:
        n = (0.0, 0.0, 1.0)  # a floor drawn flat looks straight up, without rounding noise
    u, v = _plane_axes(n)
    uv = [(_dot(p, u), _dot(p, v)) for p in pts]
    u0 = min(a for a, _ in uv)
    v0 = min(b for _, b in uv)
    found = {}
    for i, j, k in tris:
        a, b, c = uv[i], uv[j], uv[k]
        det = (b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1])
        if abs(det) < 1e-18:
            continue  # seen edge-on from the mean normal: covers no cell
        lo_i = int(math.floor((min(a[0], b[0], c[0]) - u0) / spacing - 0.5))
        hi_i = int(math.ceil((max(a[0], b[0], c[0]) - u0) / spacing - 0.5))
        lo_j = int(math.floor((min(a[1], b[1], c[1]) - v0) / spacing - 0.5))
        hi_j = int(math.ceil((max(a[1], b[1], c[1]) - v0) / spacing - 0.5))
        nt = _cross(_sub(pts[j], pts[i]), _sub(pts[k], pts[i]))
        for ci in range(max(lo_i, 0), hi_i + 1):
            for cj in range(max(lo_j, 0), hi_j + 1):
                if (ci, cj) in found:
                    continue
                pu, pv = u0 + (ci + 0.5) * spacing, v0 + (cj + 0.5) * spacing
                # Barycentric coordinates in the plane; edges count as inside once.
                l1 = ((b[0] - pu) * (c[1] - pv) - (c[0] - pu) * (b[1] - pv)) / det
                l2 = ((c[0] - pu) * (a[1] - pv) - (a[0] - pu) * (c[1] - pv)) / det
                l3 = 1.0 - l1 - l2
                if min(l1, l2, l3) < -1e-12:
                    continue
                # The floor point under the cell centre, on this triangle's own plane.
                base = tuple(pu * u[q] + pv * v[q] for q in range(3))
                dn = _dot(nt, n)
                t = _dot(nt, _sub(pts[i], base)) / dn if dn != 0 else 0.0  # type: ignore[arg-type]
                found[(ci, cj)] = tuple(base[q] + t * n[q] for q in range(3))
    grid = SensorGrid(points=[], spacing=spacing, height=height, normal=n)
    half = 0.5 * spacing
    for (ci, cj) in sorted(found, key=lambda ij: (ij[1], ij[0])):
        p = found[(ci, cj)]
        s = tuple(p[q] + height * n[q] for q in range(3))
        grid.points.append((s[0], s[1], s[2], n[0], n[1], n[2]))
        base = len(grid.cell_vertices)
        for du, dv in ((-half, -half), (half, -half), (half, half), (-half, half)):
            grid.cell_vertices.append(tuple(s[q] + du * u[q] + dv * v[q] for q in range(3)))  # type: ignore[arg-type]
        grid.cell_faces.append((base, base + 1, base + 2, base + 3))
    if not grid.points:
        raise InvalidArgumentError(f"no grid cell centre of spacing {spacing} m falls on the floor (floor too small?)")
    return grid


# ------------------------------------------------------------------------------------------------
# Files


class _AtomicText:
    """A text file written beside its destination and moved into place on success, so that a
    failed export never leaves a half-written file or clobbers the previous one."""

    def __init__(self, path: Any):
        self.path = os.fspath(path)
        folder = os.path.dirname(os.path.abspath(self.path))
        fd, self._tmp = tempfile.mkstemp(prefix=".solstice-", suffix=".part", dir=folder)
        self._f = os.fdopen(fd, "w", encoding="utf-8", newline="\n")

    def write(self, text: str) -> None:
        self._f.write(text)

    def commit(self) -> None:
        self._f.close()
        os.replace(self._tmp, self.path)

    def abandon(self) -> None:
        self._f.close()
        try:
            os.unlink(self._tmp)
        except OSError:
            pass


def write_points(path: Any, points: Iterable[Sequence[float]]) -> None:
    """Sensor points as RADIANCE reads them (``rtrace -I``, ``solstice annual --points``): one
    ``x y z dx dy dz`` line per sensor, in full precision."""
    out = _AtomicText(path)
    try:
        for k, p in enumerate(points):
            if len(p) != 6:
                raise InvalidArgumentError(f"sensor {k} has {len(p)} values, not 6")
            out.write(" ".join(repr(float(x)) for x in p) + "\n")
    except BaseException:
        out.abandon()
        raise
    out.commit()


class RadWriter:
    """A RADIANCE scene file (materials, meshes as polygons, sky) in metres that Solstice and
    RADIANCE read alike; written to a temporary file and moved into place by :meth:`close`.

        with host.RadWriter("room.rad") as rad:
            rad.comment("exported from Blender")
            rad.material(host.plastic("wall", (0.5, 0.5, 0.5)))
            rad.mesh("Wall", "wall", vertices, triangles)
            rad.sky(solstice.sky_rad_text("perez", ...))
    """

    def __init__(self, path: Any):
        self._out: Optional[_AtomicText] = _AtomicText(path)
        self._names: dict = {}
        self.path = self._out.path
        self.triangles = 0

    def _w(self, text: str) -> None:
        if self._out is None:
            raise ValueError("RadWriter is closed")
        self._out.write(text)

    def comment(self, text: str) -> None:
        for line in str(text).splitlines() or [""]:
            self._w(f"# {line}\n")

    def material(self, rad_text: str) -> None:
        """A material (or any modifier) as RADIANCE text, written as given."""
        self._w(rad_text.rstrip() + "\n\n")

    def _unique(self, name: str) -> str:
        base = radiance_name(name)
        n = self._names.get(base, 0)
        self._names[base] = n + 1
        return base if n == 0 else f"{base}.{n}"

    def mesh(self, name: str, material_name: str, vertices: Any, triangles: Any) -> None:
        """A mesh in world coordinates (metres), one RADIANCE polygon per triangle, with
        coordinates in full precision (so that the file gives the library's own numbers)."""
        pts = _points(vertices, f"object '{name}'")
        mod = radiance_name(material_name)
        obj = self._unique(name)
        lines = []
        for k, t in enumerate(triangles):
            corners = " ".join(repr(c) for i in t for c in pts[int(i)])
            lines.append(f"{mod} polygon {obj}.{k} 0 0 9 {corners}\n")
            self.triangles += 1
        self._w("".join(lines) + "\n")

    def sky(self, rad_text: str) -> None:
        """The sky text of :func:`solstice.sky_rad_text`."""
        self._w(rad_text.rstrip() + "\n")

    def close(self) -> None:
        if self._out is not None:
            self._out.commit()
            self._out = None

    def abandon(self) -> None:
        """Drop what was written; the destination is left as it was."""
        if self._out is not None:
            self._out.abandon()
            self._out = None

    def __enter__(self) -> "RadWriter":
        return self

    def __exit__(self, exc_type, *exc) -> None:
        if exc_type is None:
            self.close()
        else:
            self.abandon()


# ------------------------------------------------------------------------------------------------
# Colours for results shown on grids


def colour_scale(value: float, lo: float, hi: float) -> Vec3:
    """The colour of ``value`` on a linear scale from ``lo`` (blue) to ``hi`` (red), in RADIANCE
    falsecolor's "spec" palette as the library draws its false-colour images; display values
    0–1 (gamma 2.2; use :func:`srgb_to_linear` for a host's linear colour attributes). Values
    outside the range take the end colours; a NaN raises."""
    value, lo, hi = float(value), float(lo), float(hi)
    if math.isnan(value):
        raise InvalidArgumentError("colour_scale: value is NaN")
    if not (math.isfinite(lo) and math.isfinite(hi) and hi > lo):
        raise InvalidArgumentError(f"colour_scale: range {lo} to {hi} must be finite with high > low")
    x = min(max((value - lo) / (hi - lo), 0.0), 1.0)
    r = 1.6 * x - 0.6
    g = 1.6 - 1.6 * x if x > 0.375 else 8.0 / 3.0 * x
    b = 1.0 - 8.0 / 3.0 * x
    return tuple(min(max(c, 0.0), 1.0) ** (1.0 / 2.2) for c in (r, g, b))  # type: ignore[return-value]


def legend_entries(lo: float, hi: float, steps: int = 6) -> List[Tuple[float, Vec3]]:
    """``steps`` evenly spaced values from ``lo`` to ``hi`` with their colours, for a legend."""
    if steps < 2:
        raise InvalidArgumentError(f"legend_entries: steps is {steps}: must be at least 2")
    return [(lo + (hi - lo) * k / (steps - 1), colour_scale(lo + (hi - lo) * k / (steps - 1), lo, hi)) for k in range(steps)]
