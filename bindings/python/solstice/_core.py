"""The user-facing classes: :class:`Scene`, :class:`View`, :class:`Session` and the result
records. Everything here converts Python values to the C ABI's and back; the physics is in the
library.

Arrays: inputs may be NumPy arrays or nested sequences (lists, tuples). Outputs are NumPy arrays
when NumPy is importable, else :class:`array.array` (numbers) or :class:`bytes` (RGBA8).
"""

from __future__ import annotations

import array
import ctypes
import os
import time
from ctypes import POINTER, byref, c_double, c_float, c_uint8, c_uint32, c_uint64, c_void_p
from dataclasses import dataclass, field
from typing import Any, NamedTuple, Optional, Sequence, Union

from . import _ffi
from ._ffi import (
    ClosedError,
    SolCacheInfo,
    SolCacheOptions,
    InvalidArgumentError,
    SolAnnualMetrics,
    SolAnnualOptions,
    SolFrameInfo,
    SolGlare,
    SolProgressFn,
    SolRegion,
    SolRegionResult,
    SolSensorOptions,
    SolSessionOptions,
    SolSky,
    SolView,
    check,
    lib,
)

try:  # NumPy is optional; tests set this to None to exercise the fallback.
    import numpy as np
except ImportError:  # pragma: no cover - depends on the environment
    np = None  # type: ignore[assignment]

_U32_MAX = 0xFFFFFFFF
PathLike = Union[str, "os.PathLike[str]"]

# ------------------------------------------------------------------------------------------------
# Argument conversion (shapes and C integer ranges only; values are checked by the library).


def _u32(value: Any, what: str) -> int:
    v = int(value)
    if not 0 <= v <= _U32_MAX:
        raise InvalidArgumentError(f"{what} is {v}: must be 0 to {_U32_MAX}")
    return v


def _u8(value: Any, what: str) -> int:
    v = int(value)  # True/False -> 1/0
    if not 0 <= v <= 255:
        raise InvalidArgumentError(f"{what} is {v}: must be 0 to 255 (0 or 1 for flags)")
    return v


def _f64(value: Any, what: str) -> float:
    return float(value)


def _set_options(struct: Any, entries) -> None:
    """Set the options given (not None) on a C options struct that holds the library's
    defaults: each entry is (field, value, convert), convert taking (value, field name)."""
    for name, value, convert in entries:
        if value is not None:
            setattr(struct, name, convert(value, name))


def _progress_hook(progress):
    """(cancel flag, errors, C callback) for a long library call: ``progress(fraction)`` returning
    True sets the flag; an exception it raises is kept in ``errors`` (re-raise it after the call)
    and cancels. Keep the callback alive until the call returns."""
    cancel = c_uint8(0)
    errors: list = []

    def on_progress(fraction, _user):
        try:
            if progress is not None and progress(fraction):
                cancel.value = 1
        except BaseException as e:  # noqa: BLE001 - re-raised after the call
            errors.append(e)
            cancel.value = 1

    return cancel, errors, SolProgressFn(on_progress)


def _enum(value: Any, table: dict, what: str) -> int:
    """A C enum value from its name (case-insensitive) or an integer (passed on unchecked, so
    that the library reports unknown values)."""
    if isinstance(value, str):
        try:
            return table[value.lower()]
        except KeyError:
            names = ", ".join(sorted(k for k in table if len(k) > 1))
            raise InvalidArgumentError(f"{what} is '{value}': expected one of {names}") from None
    return _u32(value, what)


def _path(value: PathLike, what: str) -> bytes:
    return os.fspath(value).encode("utf-8")


class _Doubles:
    """A C ``double`` array holding ``rows × cols`` values (kept alive with this object)."""

    def __init__(self, data: Any, cols: int, what: str):
        if np is not None:
            try:
                a = np.ascontiguousarray(np.asarray(data, dtype=np.float64))
            except (TypeError, ValueError) as e:
                raise InvalidArgumentError(f"{what}: not an array of numbers ({e})") from None
            if a.size == 0:
                a = a.reshape(0, cols)
            if a.ndim == 1 and a.size % cols == 0:
                a = a.reshape(-1, cols)
            if a.ndim != 2 or a.shape[1] != cols:
                raise InvalidArgumentError(f"{what} has shape {a.shape}: expected (N, {cols})")
            self.rows = a.shape[0]
            self._keep = a
            self.ptr = a.ctypes.data_as(POINTER(c_double)) if a.size else None
            return
        flat = array.array("d")
        rows = list(data)
        if rows and not hasattr(rows[0], "__len__"):
            if len(rows) % cols:
                raise InvalidArgumentError(f"{what} has {len(rows)} values: expected a multiple of {cols}")
            flat.extend(float(v) for v in rows)
        else:
            for i, r in enumerate(rows):
                if len(r) != cols:
                    raise InvalidArgumentError(f"{what}[{i}] has {len(r)} values: expected {cols}")
                flat.extend(float(v) for v in r)
        self.rows = len(flat) // cols
        self._keep = flat
        self.ptr = (c_double * len(flat)).from_buffer(flat) if flat else None


class _Indices:
    """A C ``uint32_t`` array of ``rows × 3`` vertex indices."""

    def __init__(self, data: Any, what: str):
        if np is not None:
            a = np.asarray(data)
            if a.size == 0:
                a = np.zeros((0, 3), dtype=np.uint32)
            if a.dtype.kind not in "iu":
                raise InvalidArgumentError(f"{what} has dtype {a.dtype}: expected integers")
            if a.ndim == 1 and a.size % 3 == 0:
                a = a.reshape(-1, 3)
            if a.ndim != 2 or a.shape[1] != 3:
                raise InvalidArgumentError(f"{what} has shape {a.shape}: expected (M, 3)")
            if a.size and (a.min() < 0 or a.max() > _U32_MAX):
                bad = a.min() if a.min() < 0 else a.max()
                raise InvalidArgumentError(f"{what} holds {bad}: indices are 0 to {_U32_MAX}")
            a = np.ascontiguousarray(a, dtype=np.uint32)
            self.rows = a.shape[0]
            self._keep = a
            self.ptr = a.ctypes.data_as(POINTER(c_uint32)) if a.size else None
            return
        flat = array.array("I")
        assert flat.itemsize == 4, "array('I') is not 32-bit on this platform"
        rows = list(data)
        if rows and not hasattr(rows[0], "__len__"):
            rows = [rows[i : i + 3] for i in range(0, len(rows), 3)]
        for i, r in enumerate(rows):
            if len(r) != 3:
                raise InvalidArgumentError(f"{what}[{i}] has {len(r)} values: expected 3")
            for v in r:
                if int(v) != v:
                    raise InvalidArgumentError(f"{what}[{i}] holds {v}: expected integers")
                flat.append(_u32(v, f"{what}[{i}]"))
        self.rows = len(flat) // 3
        self._keep = flat
        self.ptr = (c_uint32 * len(flat)).from_buffer(flat) if flat else None


def _double_out(n: int):
    """(C pointer, result) for ``n`` doubles written by the library."""
    if np is not None:
        a = np.empty(n, dtype=np.float64)
        return a.ctypes.data_as(POINTER(c_double)), a
    a = array.array("d", bytes(8 * n))
    return ((c_double * n).from_buffer(a) if n else None), a


# ------------------------------------------------------------------------------------------------
# Records


@dataclass(frozen=True)
class FrameInfo:
    """What :meth:`Session.step` did, or (:attr:`Session.info`) the current image's state."""

    frames_rendered: int
    frames_total: int
    converged: bool
    elapsed_ms: float
    scene_version: int
    #: With a cache: ``"cached"`` (cached frames shown), ``"refined"`` (the session left the
    #: cache for unbiased frames), ``"stale"`` (no cache fits the scene: the given one is another scene's; after an edit
    #: the session derives one for the edited scene and stays ``"cached"``); else ``"none"``.
    cache_state: str = "none"
    #: The engine that rendered the current image's latest frame: ``"cpu"`` or ``"gpu"``
    #: (ABI 1.7).
    engine: str = "cpu"

    @classmethod
    def _from_c(cls, c: SolFrameInfo) -> "FrameInfo":
        return cls(
            c.frames_rendered, c.frames_total, bool(c.converged), c.elapsed_ms, c.scene_version,
            _ffi.CACHE_STATES.get(c.cache_state, "none"),
            "gpu" if c.engine == _ffi.ENGINES["gpu"] else "cpu",
        )


@dataclass(frozen=True)
class RegionResult:
    """One region's task-area luminance (cd/m²) and contrasts, with standard errors:
    ``contrast`` = L_region / L_surround (the first name, kept), ``crv`` = L_high / L_low of the
    region and its surround, ``crd`` = L_surround / L_task."""

    name: str
    tal: float
    tal_std_error: float
    contrast: float
    contrast_std_error: float
    crv: float
    crv_std_error: float
    crd: float
    crd_std_error: float


@dataclass(frozen=True)
class Glare:
    """Glare figures of a session's current image, each with its standard error."""

    frames: int
    n_sources: int
    ev: float
    ev_std_error: float
    dgp: float
    dgp_std_error: float
    dgps: float
    dgps_std_error: float
    ugr: float
    ugr_std_error: float
    regions: list = field(default_factory=list)
    #: Figures of cached frames: the cache's stated error in Ev (lux) and DGP (expected error,
    #: positive = reads high, and its standard uncertainty), which the standard errors leave out.
    cached: bool = False
    ev_cache_bias: float = 0.0
    ev_cache_bias_std_error: float = 0.0
    dgp_cache_bias: float = 0.0
    dgp_cache_bias_std_error: float = 0.0


class Sensors(NamedTuple):
    """Illuminance (lux) per sensor and its standard error (lux)."""

    lux: Any
    std_error: Any


class Luminance(NamedTuple):
    """Luminance (cd/m²) along each ray and its standard error (cd/m²)."""

    cd: Any
    std_error: Any


class CachedSensors(NamedTuple):
    """Illuminance (lux) per sensor through an irradiance cache, its standard error (lux, which
    leaves the cache's own error out), and the cache's stated bias and the standard error of
    that bias (lux), measured against path tracing on a random validation subset."""

    lux: Any
    std_error: Any
    cache_bias: Any
    cache_bias_std_error: Any


class _Handle:
    """An owned library handle: freed by :meth:`close`, the context manager or garbage
    collection; a closed object raises :class:`ClosedError` instead of passing a freed handle on.
    Subclasses name their free function and what they are."""

    _FREE = ""
    _WHAT = ""
    _handle: Optional[int] = None

    def close(self) -> None:
        """Free the handle now (idempotent)."""
        h, self._handle = getattr(self, "_handle", None), None
        if h and _ffi._LIB is not None:
            getattr(_ffi._LIB, self._FREE)(h)

    @property
    def closed(self) -> bool:
        return self._handle is None

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __del__(self):
        try:
            self.close()
        except Exception:  # interpreter shutdown: nothing useful to do
            pass

    def _h(self, method: str) -> int:
        if self._handle is None:
            raise ClosedError(f"{type(self).__name__}.{method}: the {self._WHAT} is closed")
        return self._handle


class Cache(_Handle):
    """An irradiance cache of one scene (:meth:`Scene.build_cache`, :meth:`Cache.load`), passed
    as ``cache=`` to :meth:`Scene.sensors`. A file loads only into the scene it was built for
    (else :class:`SceneMismatchError`)."""

    _FREE = "sol_cache_free"
    _WHAT = "cache"

    @classmethod
    def _wrap(cls, handle: int) -> "Cache":
        c = cls.__new__(cls)
        c._handle = handle
        return c

    @classmethod
    def load(cls, scene: "Scene", path: PathLike) -> "Cache":
        out = c_void_p()
        check(lib().sol_cache_load(scene._h("load cache"), _path(path, "path"), byref(out)))
        return cls._wrap(out.value)

    def save(self, path: PathLike) -> None:
        check(lib().sol_cache_save(self._h("save"), _path(path, "path")))

    def info(self) -> dict:
        """``records``, ``bounces``, ``build_time_s``, ``memory_bytes``, ``scene_version``."""
        i = SolCacheInfo()
        i.size = ctypes.sizeof(SolCacheInfo)
        check(lib().sol_cache_info(self._h("info"), byref(i)))
        return {
            "records": i.records,
            "bounces": i.bounces,
            "build_time_s": i.build_time_s,
            "memory_bytes": i.memory_bytes,
            "scene_version": i.scene_version,
        }


@dataclass(frozen=True)
class AnnualResult:
    """A year of daylight on a sensor grid (IES LM-83). Grid figures are % of sensors (sDA,
    ASE) or means over sensors (DA, cDA, UDI, %); ``da`` and ``ase_hours`` are per sensor;
    ``hourly`` (sensors × hours, lux) only when asked for."""

    sda: float
    ase: float
    da_mean: float
    cda_mean: float
    udi: tuple  # (below, within, above) the useful band, mean % of occupied hours
    occupied_hours: int
    da: Any
    ase_hours: Any
    hourly: Any = None


class Weather(_Handle):
    """An EPW or RADIANCE ``.wea`` weather file, read once (errors name the file and line)."""

    _FREE = "sol_weather_free"
    _WHAT = "weather"

    def __init__(self, path: PathLike):
        h = c_void_p()
        check(lib().sol_weather_load(_path(path, "path"), byref(h)))
        self._handle = h.value

    def sky(self, hour: int) -> dict:
        """The Perez sky of EPW hour ``hour`` (1–8760 for a typical year) as keyword arguments
        of :meth:`Scene.set_sky` and :func:`sky_rad_text`: the file's site and time zone, the
        record's date, the middle of its hour (as gendaymtx takes it), DNI and DHI."""
        c = SolSky()
        lib().sol_sky_default(byref(c))
        check(lib().sol_weather_sky(self._h("sky"), _u32(hour, "hour"), byref(c)))
        return {
            "kind": "perez",
            "latitude": c.latitude,
            "longitude": c.longitude,
            "utc_offset_hours": c.utc_offset_hours,
            "month": c.month,
            "day": c.day,
            "hour": c.hour,
            "dni": c.direct_normal_irradiance,
            "dhi": c.diffuse_horizontal_irradiance,
            "ground_reflectance": c.ground_reflectance,
        }


_SKY_FIELDS = {
    "latitude": "latitude",
    "longitude": "longitude",
    "utc_offset_hours": "utc_offset_hours",
    "hour": "hour",
    "dni": "direct_normal_irradiance",
    "dhi": "diffuse_horizontal_irradiance",
    "zenith_radiance": "zenith_radiance",
    "ground_reflectance": "ground_reflectance",
}


def _sky_struct(
    kind: Union[str, int],
    *,
    month: Optional[int] = None,
    day: Optional[int] = None,
    **fields: Optional[float],
) -> SolSky:
    """A ``SolSky`` from ``sol_sky_default`` with the given fields set (None keeps the default)."""
    c = SolSky()
    lib().sol_sky_default(byref(c))
    c.kind = _enum(kind, _ffi.SKY_KINDS, "kind")
    for name, value in fields.items():
        if name not in _SKY_FIELDS:
            raise TypeError(f"unknown sky field '{name}' (expected month, day or one of {', '.join(_SKY_FIELDS)})")
        if value is not None:
            setattr(c, _SKY_FIELDS[name], _f64(value, name))
    if month is not None:
        c.month = _u32(month, "month")
    if day is not None:
        c.day = _u32(day, "day")
    return c


def sky_rad_text(kind: Union[str, int], **fields: Any) -> str:
    """The sky as RADIANCE text (the generator's evaluated output plus the sky and ground
    glows): exactly what :meth:`Scene.set_sky` with the same arguments loads, for writing a
    scene file that Solstice and RADIANCE read alike."""
    c = _sky_struct(kind, **fields)
    needed = ctypes.c_size_t()
    status = lib().sol_sky_rad(byref(c), None, 0, byref(needed))
    if status != _ffi.SOL_STATUS_BUFFER_TOO_SMALL:
        check(status)
    buf = ctypes.create_string_buffer(needed.value)
    check(lib().sol_sky_rad(byref(c), buf, needed.value, byref(needed)))
    return buf.value.decode("utf-8")


def glass_transmissivity(transmittance: float) -> float:
    """RADIANCE ``glass`` transmissivity for a pane of the given normal-incidence visible
    transmittance (the figure manufacturers quote; 0.88 gives 0.958), computed in the library."""
    out = ctypes.c_double()
    check(lib().sol_glass_transmissivity(_f64(transmittance, "transmittance"), byref(out)))
    return out.value


def _read_matrix(m: int):
    """Copy a library matrix (then freed) into a rows × cols (× ncomp) array."""
    try:
        rows, cols, comp = ctypes.c_size_t(), ctypes.c_size_t(), ctypes.c_size_t()
        check(lib().sol_matrix_shape(m, byref(rows), byref(cols), byref(comp)))
        n = rows.value * cols.value * comp.value
        if np is not None:
            a = np.empty(n, dtype=np.float32)
            check(lib().sol_matrix_read(m, a.ctypes.data_as(POINTER(c_float)), n))
            shape = (rows.value, cols.value) if comp.value == 1 else (rows.value, cols.value, comp.value)
            return a.reshape(shape)
        a = array.array("f", bytes(4 * n))
        check(lib().sol_matrix_read(m, (c_float * n).from_buffer(a) if n else None, n))
        return a
    finally:
        lib().sol_matrix_free(m)


# ------------------------------------------------------------------------------------------------
# View


_KIND_LETTER = "vlahsc"


@dataclass
class View:
    """A RADIANCE view (``-vt? -vp -vd -vu -vh -vv -vs -vl -vo -va``). ``kind`` is an integer
    ``SOL_VIEW_*`` value (0 perspective … 5 cylindrical); a name or RADIANCE letter is accepted
    when constructing."""

    kind: int = 0
    vp: tuple = (0.0, 0.0, 0.0)
    vd: tuple = (0.0, 1.0, 0.0)
    vu: tuple = (0.0, 0.0, 1.0)
    vh: float = 45.0
    vv: float = 45.0
    vs: float = 0.0
    vl: float = 0.0
    vo: float = 0.0
    va: float = 0.0

    def __post_init__(self):
        self.kind = _enum(self.kind, _ffi.VIEW_KINDS, "View.kind")
        self.vp, self.vd, self.vu = (tuple(float(x) for x in v) for v in (self.vp, self.vd, self.vu))

    @classmethod
    def default(cls) -> "View":
        """RADIANCE's default view (``-vtv -vp 0 0 0 -vd 0 1 0 -vu 0 0 1 -vh 45 -vv 45``)."""
        c = SolView()
        lib().sol_view_default(byref(c))
        return cls._from_c(c)

    @classmethod
    def from_string(cls, options: str) -> "View":
        """Parse RADIANCE view options, a ``.vf`` file's contents or a ``VIEW=`` line."""
        c = SolView()
        check(lib().sol_view_parse(options.encode("utf-8"), byref(c)))
        return cls._from_c(c)

    @classmethod
    def from_file(cls, path: PathLike) -> "View":
        with open(path, encoding="utf-8") as f:
            return cls.from_string(f.read())

    @classmethod
    def _from_c(cls, c: SolView) -> "View":
        return cls(c.kind, tuple(c.vp), tuple(c.vd), tuple(c.vu), c.vh, c.vv, c.vs, c.vl, c.vo, c.va)

    def _to_c(self) -> SolView:
        c = SolView()
        c.size = ctypes.sizeof(SolView)
        c.kind = _enum(self.kind, _ffi.VIEW_KINDS, "View.kind")
        for name in ("vp", "vd", "vu"):
            v = getattr(self, name)
            if len(v) != 3:
                raise InvalidArgumentError(f"View.{name} has {len(v)} values: expected 3")
            setattr(c, name, (c_double * 3)(*map(float, v)))
        for name in ("vh", "vv", "vs", "vl", "vo", "va"):
            setattr(c, name, float(getattr(self, name)))
        return c

    def to_string(self) -> str:
        """The view as RADIANCE options (for display; the library reads them back exactly)."""
        t = _KIND_LETTER[self.kind] if 0 <= self.kind < len(_KIND_LETTER) else "?"
        f = lambda v: " ".join(repr(float(x)) for x in v)  # noqa: E731
        return (
            f"-vt{t} -vp {f(self.vp)} -vd {f(self.vd)} -vu {f(self.vu)} -vh {self.vh!r} "
            f"-vv {self.vv!r} -vs {self.vs!r} -vl {self.vl!r} -vo {self.vo!r} -va {self.va!r}"
        )


def _as_view(view: Union[View, str]) -> View:
    return View.from_string(view) if isinstance(view, str) else view


# ------------------------------------------------------------------------------------------------
# Scene


class Scene(_Handle):
    """A Solstice scene: materials, meshes on layers, and a sky. Close it with :meth:`close` (or
    use it as a context manager); sessions of the scene keep its contents alive."""

    _FREE = "sol_scene_free"
    _WHAT = "scene"

    def __init__(self, path: Optional[PathLike] = None):
        h = c_void_p()
        check(lib().sol_scene_new(byref(h)))
        self._handle: Optional[int] = h.value
        if path is not None:
            self.load(path)

    # -- loads and edits ---------------------------------------------------------------------

    def load(self, path: PathLike, layer: int = 0) -> None:
        """Read a RADIANCE ``.rad``/``.mat``/``.sky`` or an ``.obj`` file onto ``layer``."""
        h = self._h("load")
        layer = _u32(layer, "layer")
        p = _path(path, "path")
        if layer == 0:
            check(lib().sol_scene_load(h, p))
        else:
            check(lib().sol_scene_load_layer(h, p, layer))

    def define_material(self, rad_text: str) -> int:
        """Define one RADIANCE material from its text; returns its id."""
        out = c_uint32()
        check(lib().sol_material_define(self._h("define_material"), rad_text.encode("utf-8"), byref(out)))
        return out.value

    def find_material(self, name: str) -> int:
        """The id of a material defined by a file or :meth:`define_material`."""
        out = c_uint32()
        check(lib().sol_material_find(self._h("find_material"), name.encode("utf-8"), byref(out)))
        return out.value

    def add_mesh(self, vertices: Any, triangles: Any, material: int, layer: int = 0) -> int:
        """Add a triangle mesh: ``vertices`` N×3 (metres), ``triangles`` M×3 vertex indices
        (counter-clockwise seen from the front). Returns the mesh id."""
        h = self._h("add_mesh")
        v = _Doubles(vertices, 3, "vertices")
        t = _Indices(triangles, "triangles")
        out = c_uint32()
        check(
            lib().sol_mesh_add(
                h,
                v.ptr,
                _u32(v.rows, "number of vertices"),
                t.ptr,
                _u32(t.rows, "number of triangles"),
                _u32(material, "material"),
                _u32(layer, "layer"),
                byref(out),
            )
        )
        return out.value

    def replace_mesh(self, mesh: int, vertices: Any, triangles: Any) -> None:
        """Replace a mesh's vertices and triangles (its material, layer and transform stay)."""
        h = self._h("replace_mesh")
        v = _Doubles(vertices, 3, "vertices")
        t = _Indices(triangles, "triangles")
        check(
            lib().sol_mesh_replace(
                h, _u32(mesh, "mesh"), v.ptr, _u32(v.rows, "number of vertices"), t.ptr,
                _u32(t.rows, "number of triangles"),
            )
        )

    def set_transform(self, mesh: int, matrix: Any) -> None:
        """Set a mesh's local-to-world transform: a 4×4 matrix, row-major (translation in the
        last column)."""
        h = self._h("set_transform")
        m = _Doubles(matrix, 4, "matrix")
        if m.rows != 4:
            raise InvalidArgumentError(f"matrix has {m.rows} rows: expected a 4×4 matrix")
        check(lib().sol_mesh_set_transform(h, _u32(mesh, "mesh"), m.ptr))

    def set_material(self, mesh: int, material: int) -> None:
        check(lib().sol_mesh_set_material(self._h("set_material"), _u32(mesh, "mesh"), _u32(material, "material")))

    def remove_mesh(self, mesh: int) -> None:
        """Remove a mesh (its id is not reused)."""
        check(lib().sol_mesh_remove(self._h("remove_mesh"), _u32(mesh, "mesh")))

    def set_layer_visible(self, layer: int, visible: bool) -> None:
        check(
            lib().sol_layer_set_visible(
                self._h("set_layer_visible"), _u32(layer, "layer"), _u8(visible, "visible")
            )
        )

    def set_sky(self, kind: Union[str, int] = "cie_clear_sun", **fields: Any) -> None:
        """Replace the sky (gensky/gendaylit computed in the library). ``kind`` is one of
        ``cie_clear_sun``, ``cie_clear``, ``cie_intermediate_sun``, ``cie_intermediate``,
        ``cie_overcast``, ``uniform``, ``perez`` (or its ``SOL_SKY_*`` integer). Keyword fields:
        ``latitude``, ``longitude`` (degrees **east**), ``utc_offset_hours`` (hours east of UTC),
        ``month``, ``day``, ``hour`` (local standard time), ``dni``/``dhi`` (W/m²),
        ``zenith_radiance``, ``ground_reflectance``. Unset fields keep ``sol_sky_default``'s values
        (Boston, 21 March, noon EST). ``Weather.sky(hour)`` gives the fields of a weather file's hour."""
        h = self._h("set_sky")
        c = _sky_struct(kind, **fields)
        check(lib().sol_sky_set(h, byref(c)))

    @property
    def version(self) -> int:
        """The scene version: bumped by every load and edit."""
        out = c_uint64()
        check(lib().sol_scene_version(self._h("version"), byref(out)))
        return out.value

    # -- computations ------------------------------------------------------------------------

    def sensors(
        self,
        points: Any,
        *,
        seed: Optional[int] = None,
        target_error: Optional[float] = None,
        absolute_error_lux: Optional[float] = None,
        time_budget_s: Optional[float] = None,
        max_diffuse_bounces: Optional[int] = None,
        min_samples: Optional[int] = None,
        max_samples: Optional[int] = None,
        use_portals: Optional[bool] = None,
        engine: Optional[int] = None,
        cache: Optional["Cache"] = None,
        validation_sensors: Optional[int] = None,
    ):
        """Illuminance at sensors: ``points`` N×6 (``x y z dx dy dz``). Returns
        ``Sensors(lux, std_error)``, two length-N arrays. Unset options keep the library's
        defaults (``sol_sensor_options_init``). ``engine``: ``SOL_ENGINE_CPU`` (0),
        ``SOL_ENGINE_GPU`` (1) or ``SOL_ENGINE_AUTO`` (2). With ``cache`` (:meth:`build_cache`,
        :meth:`Cache.load`) the indirect light is read from it and the result is
        ``CachedSensors(lux, std_error, cache_bias, cache_bias_std_error)``, the bias measured
        on ``validation_sensors`` (default 24) sensors traced again without the cache."""
        options = dict(
            seed=seed, target_error=target_error, absolute_error_lux=absolute_error_lux,
            time_budget_s=time_budget_s, max_diffuse_bounces=max_diffuse_bounces,
            min_samples=min_samples, max_samples=max_samples, use_portals=use_portals, engine=engine,
        )
        if cache is None:
            return Sensors(*self._rays("sensors", lib().sol_sensors_compute, points, options))
        h = self._h("sensors")
        rays = _Doubles(points, 6, "points")
        o = self._sensor_options(options)
        o.cache = cache._h("sensors")
        if validation_sensors is not None:
            o.cache_validation_sensors = _u32(validation_sensors, "validation_sensors")
        lux_p, lux = _double_out(rays.rows)
        se_p, se = _double_out(rays.rows)
        b_p, b = _double_out(rays.rows)
        bse_p, bse = _double_out(rays.rows)
        check(lib().sol_sensors_compute_with_bias(h, rays.ptr, rays.rows, byref(o), lux_p, se_p, b_p, bse_p))
        return CachedSensors(lux, se, b, bse)

    def luminance(
        self,
        rays: Any,
        *,
        seed: Optional[int] = None,
        target_error: Optional[float] = None,
        absolute_error: Optional[float] = None,
        time_budget_s: Optional[float] = None,
        max_diffuse_bounces: Optional[int] = None,
        min_samples: Optional[int] = None,
        max_samples: Optional[int] = None,
        use_portals: Optional[bool] = None,
    ) -> Luminance:
        """Luminance (cd/m²) along rays, as ``rtrace -ov`` without ``-I``: ``rays`` N×6
        (``x y z dx dy dz``: a point luminance meter's origin and view direction). Returns
        ``Luminance(cd, std_error)``; ``absolute_error`` is the absolute target in cd/m²."""
        options = dict(
            seed=seed, target_error=target_error, absolute_error_lux=absolute_error,
            time_budget_s=time_budget_s, max_diffuse_bounces=max_diffuse_bounces,
            min_samples=min_samples, max_samples=max_samples, use_portals=use_portals, engine=None,
        )
        return Luminance(*self._rays("luminance", lib().sol_rays_luminance, points=rays, options=options))

    @staticmethod
    def _sensor_options(options: dict) -> SolSensorOptions:
        """The library's default SolSensorOptions with the given (not None) options set."""
        o = SolSensorOptions()
        # _init writes only this wrapper's struct (a newer library's is larger; ABI >= 1.7).
        check(lib().sol_sensor_options_init(byref(o), ctypes.sizeof(o)))
        kinds = dict(
            seed=_u32, target_error=_f64, absolute_error_lux=_f64, time_budget_s=_f64,
            max_diffuse_bounces=_u32, min_samples=_u32, max_samples=_u32, use_portals=_u8, engine=_u32,
        )
        _set_options(o, tuple((name, options[name], kinds[name]) for name in kinds))
        return o

    def _rays(self, what: str, function: Any, points: Any, options: dict) -> tuple:
        """Run a ray function of the sensor family: (values, standard errors)."""
        h = self._h(what)
        rays = _Doubles(points, 6, "rays" if what == "luminance" else "points")
        o = self._sensor_options(options)
        value_p, value = _double_out(rays.rows)
        se_p, se = _double_out(rays.rows)
        check(function(h, rays.ptr, rays.rows, byref(o), value_p, se_p))
        return value, se

    def build_cache(
        self,
        points: Any = None,
        views: Sequence[Union["View", str]] = (),
        *,
        seed: Optional[int] = None,
        bounces: Optional[int] = None,
        accuracy: Optional[float] = None,
        resolution: Optional[float] = None,
        gather_samples: Optional[int] = None,
        min_gather_samples: Optional[int] = None,
        placement_rays: Optional[int] = None,
        view_resolution: Optional[int] = None,
        max_diffuse_bounces: Optional[int] = None,
        use_portals: Optional[bool] = None,
        progress=None,
    ) -> "Cache":
        """An irradiance cache for the sensors ``points`` (N×6) and ``views`` that will read it
        (``sol_cache_build``). ``progress(fraction)`` is called between stages; returning True
        cancels (:class:`CancelledError`)."""
        h = self._h("build_cache")
        rays = _Doubles(points if points is not None else [], 6, "points")
        o = SolCacheOptions()
        lib().sol_cache_options_default(byref(o))
        _set_options(
            o,
            (
                ("seed", seed, _u32),
                ("bounces", bounces, _u32),
                ("accuracy", accuracy, _f64),
                ("resolution", resolution, _f64),
                ("gather_samples", gather_samples, _u32),
                ("min_gather_samples", min_gather_samples, _u32),
                ("placement_rays", placement_rays, _u32),
                ("view_resolution", view_resolution, _u32),
                ("max_diffuse_bounces", max_diffuse_bounces, _u32),
                ("use_portals", use_portals, _u8),
            ),
        )
        vs = [_as_view(v)._to_c() for v in views]
        varr = (SolView * len(vs))(*vs) if vs else None
        cancel, errors, callback = _progress_hook(progress)
        out = c_void_p()
        status = lib().sol_cache_build(
            h, rays.ptr, rays.rows, varr, len(vs), byref(o), callback, None, byref(cancel), byref(out)
        )
        if errors:
            if out.value:
                lib().sol_cache_free(out.value)
            raise errors[0]
        check(status)
        return Cache._wrap(out.value)

    def annual(
        self,
        points: Any,
        weather: "Weather",
        *,
        samples: Optional[int] = None,
        mf: Optional[int] = None,
        sun_rays: Optional[int] = None,
        seed: Optional[int] = None,
        max_diffuse_bounces: Optional[int] = None,
        da_threshold: Optional[float] = None,
        ase_threshold: Optional[float] = None,
        ase_hours: Optional[int] = None,
        udi: Optional[tuple] = None,
        sda_percent: Optional[float] = None,
        ground_reflectance: Optional[float] = None,
        hourly: bool = False,
        progress=None,
        engine: Union[str, int, None] = None,
    ) -> AnnualResult:
        """Climate-based daylight metrics of sensors ``points`` (N×6, ``x y z dx dy dz``) for a
        year of ``weather``: daylight coefficients by path tracing plus the direct sun at each
        hour's true position, streamed into sDA, ASE, DA, cDA and UDI (occupied 8:00–18:00).
        Unset options keep the library's defaults (``sol_annual_options_default``). The scene's
        own sky is not used. ``progress(fraction)`` is called on this thread between chunks of
        work; if it returns True the run stops with :class:`CancelledError`. ``engine`` traces
        the daylight coefficients: ``"cpu"`` (the default), ``"gpu"`` (fails with
        :class:`GpuError` when there is no GPU adapter) or ``"auto"`` (a discrete or integrated
        GPU if there is one, else the CPU), or a ``SOL_ENGINE_*`` number; same seeds on either."""
        h = self._h("annual")
        rays = _Doubles(points, 6, "points")
        o = SolAnnualOptions()
        lib().sol_annual_options_default(byref(o))
        _set_options(
            o,
            (
                ("samples", samples, _u32),
                ("mf", mf, _u32),
                ("sun_rays", sun_rays, _u32),
                ("seed", seed, _u32),
                ("max_diffuse_bounces", max_diffuse_bounces, _u32),
                ("da_threshold", da_threshold, _f64),
                ("ase_threshold", ase_threshold, _f64),
                ("ase_hours", ase_hours, _u32),
                ("sda_percent", sda_percent, _f64),
                ("ground_reflectance", ground_reflectance, _f64),
                ("engine", engine, lambda v, what: _enum(v, _ffi.ENGINES, what)),
            ),
        )
        if udi is not None:
            o.udi_low, o.udi_high = (float(v) for v in udi)
        cancel, errors, callback = _progress_hook(progress)
        m = SolAnnualMetrics()
        m.size = ctypes.sizeof(SolAnnualMetrics)
        da_p, da = _double_out(rays.rows)
        if np is not None:
            ase = np.empty(rays.rows, dtype=np.uint32)
            ase_p = ase.ctypes.data_as(POINTER(c_uint32))
        else:
            ase = array.array("I", bytes(4 * rays.rows))
            ase_p = (c_uint32 * rays.rows).from_buffer(ase) if rays.rows else None
        hourly_h = c_void_p()
        status = lib().sol_annual_metrics(
            h, rays.ptr, rays.rows, weather._h("annual"), byref(o), callback, None, byref(cancel),
            byref(m), da_p, ase_p, byref(hourly_h) if hourly else None,
        )
        if errors:
            if hourly_h.value:
                lib().sol_matrix_free(hourly_h.value)
            raise errors[0]
        check(status)
        return AnnualResult(
            sda=m.sda, ase=m.ase, da_mean=m.da_mean, cda_mean=m.cda_mean,
            udi=(m.udi_low, m.udi_mid, m.udi_up), occupied_hours=m.occupied_hours,
            da=da, ase_hours=ase, hourly=_read_matrix(hourly_h.value) if hourly else None,
        )

    def __repr__(self) -> str:
        state = "closed" if self._handle is None else f"version {self.version}"
        return f"<solstice.Scene {state}>"


# ------------------------------------------------------------------------------------------------
# Session


class Session(_Handle):
    """A progressive render of ``view`` in ``scene``, stepped with :meth:`step` or run in the
    background with :meth:`start`/:meth:`stop`. It keeps a reference to its :class:`Scene`.

    Options left as None keep the library's defaults (``sol_session_options_init``): 512×512,
    seed 1, unlimited bounces, no frame limit, no stop rule, false colour 10–10,000 cd/m² log.
    ``stop_metric`` is ``"none"``, ``"dgp"``, ``"ev"`` or ``"ugr"`` (or its integer).
    ``render_paths=True`` traces paths as ``solstice render`` does, so that the image after
    ``N + 1`` frames equals ``solstice render --passes N`` with the same seed (for a host's final
    render); the default session settings are 25–30 % faster per frame for the same converged
    image, but not the same samples. ``engine`` is ``"cpu"`` (the default), ``"gpu"`` (fails
    with :class:`GpuError` when there is no GPU adapter) or ``"auto"`` (a discrete or integrated
    GPU if there is one, else the CPU), or its ``SOL_ENGINE_*`` integer; a GPU error at a frame
    moves the session to the CPU (:attr:`FrameInfo.engine` says which engine rendered).
    ``display_filter`` (default True, ABI 1.8): :meth:`read_rgba8` shows the mean radiance
    through the library's display filter (the specks of the first frames smoothed, what is
    certain left as it is); False shows the unfiltered mean. The radiance, pictures and glare
    figures are never filtered.
    """

    _FREE = "sol_session_free"  # also stops background rendering
    _WHAT = "session"

    def __init__(
        self,
        scene: Scene,
        view: Union[View, str],
        *,
        width: Optional[int] = None,
        height: Optional[int] = None,
        seed: Optional[int] = None,
        max_diffuse_bounces: Optional[int] = None,
        max_frames: Optional[int] = None,
        stop_metric: Union[str, int, None] = None,
        stop_target: Optional[float] = None,
        falsecolor_min: Optional[float] = None,
        falsecolor_max: Optional[float] = None,
        falsecolor_log: Optional[bool] = None,
        use_portals: Optional[bool] = None,
        min_weight: Optional[float] = None,
        render_paths: Optional[bool] = None,
        cache: Optional["Cache"] = None,
        engine: Union[str, int, None] = None,
        display_filter: Optional[bool] = None,
    ):
        self._handle: Optional[int] = None
        self.scene = scene
        self._region_names: list[str] = []
        v = _as_view(view)._to_c()
        o = SolSessionOptions()
        check(lib().sol_session_options_init(byref(o), ctypes.sizeof(o)))
        _set_options(
            o,
            (
                ("width", width, _u32),
                ("height", height, _u32),
                ("seed", seed, _u32),
                ("max_diffuse_bounces", max_diffuse_bounces, _u32),
                ("max_frames", max_frames, _u32),
                ("stop_metric", stop_metric, lambda v, what: _enum(v, _ffi.METRICS, what)),
                ("stop_target", stop_target, _f64),
                ("falsecolor_min", falsecolor_min, _f64),
                ("falsecolor_max", falsecolor_max, _f64),
                ("falsecolor_log", falsecolor_log, _u8),
                ("use_portals", use_portals, _u8),
                ("min_weight", min_weight, _f64),
                ("render_paths", render_paths, _u8),
                ("engine", engine, lambda v, what: _enum(v, _ffi.ENGINES, what)),
                ("display_filter", display_filter, _u32),
            ),
        )
        if cache is not None:
            o.cache = cache._h("Session")
        h = c_void_p()
        check(lib().sol_session_new(scene._h("Session"), byref(v), byref(o), byref(h)))
        self._handle = h.value

    # -- control -----------------------------------------------------------------------------

    def set_view(self, view: Union[View, str]) -> None:
        """Change the view; accumulation restarts."""
        v = _as_view(view)._to_c()
        check(lib().sol_session_set_view(self._h("set_view"), byref(v)))

    @property
    def size(self) -> tuple:
        """``(width, height)`` of the picture after the square-pixel fit."""
        w, h = c_uint32(), c_uint32()
        check(lib().sol_session_size(self._h("size"), byref(w), byref(h)))
        return w.value, h.value

    def step(self, budget_ms: float = 100.0) -> FrameInfo:
        """Render whole frames on this thread within ``budget_ms`` (at least one unless
        refinement has stopped). The GIL is released meanwhile."""
        c = SolFrameInfo()
        c.size = ctypes.sizeof(SolFrameInfo)
        check(lib().sol_session_step(self._h("step"), float(budget_ms), byref(c)))
        return FrameInfo._from_c(c)

    def run(self, seconds: float, budget_ms: float = 100.0) -> FrameInfo:
        """Call :meth:`step` until ``seconds`` have passed or refinement stops; returns the
        current image's :attr:`info`."""
        end = time.monotonic() + seconds
        while True:
            left_ms = (end - time.monotonic()) * 1e3
            if left_ms <= 0:
                break
            r = self.step(min(budget_ms, left_ms))
            if r.converged:
                break
        return self.info

    @property
    def info(self) -> FrameInfo:
        """The current image's state (frames, scene version) without rendering."""
        c = SolFrameInfo()
        c.size = ctypes.sizeof(SolFrameInfo)
        check(lib().sol_session_info(self._h("info"), byref(c)))
        return FrameInfo._from_c(c)

    def start(self) -> None:
        """Render in the background on a library thread until :meth:`stop` or :meth:`close`."""
        check(lib().sol_session_start(self._h("start")))

    def stop(self) -> None:
        """Stop background rendering (waits for the frame in progress)."""
        check(lib().sol_session_stop(self._h("stop")))

    # -- results -----------------------------------------------------------------------------

    def read_rgba8(self, mode: Union[str, int] = "tonemap", unfiltered: bool = False):
        """The current image as RGBA8, rows from the top: a (height, width, 4) uint8 array
        (``bytes`` without NumPy). ``mode`` is ``"tonemap"`` or ``"falsecolor"``.
        ``unfiltered=True`` skips the display filter for this read (``SOL_DISPLAY_UNFILTERED``,
        ABI 1.8), whatever the session's ``display_filter``."""
        h = self._h("read_rgba8")
        m = _enum(mode, _ffi.DISPLAY_MODES, "mode")
        if unfiltered:
            m |= _ffi.DISPLAY_UNFILTERED
        w, hgt = self.size
        n = w * hgt * 4
        if np is not None:
            out = np.empty((hgt, w, 4), dtype=np.uint8)
            check(lib().sol_session_read_rgba8(h, m, out.ctypes.data_as(POINTER(c_uint8)), n))
            return out
        buf = bytearray(n)
        check(lib().sol_session_read_rgba8(h, m, (c_uint8 * n).from_buffer(buf), n))
        return bytes(buf)

    def read_radiance(self):
        """The current image's radiance (W/sr/m² RGB), rows from the top: a (height, width, 3)
        float32 array (``array('f')`` without NumPy)."""
        h = self._h("read_radiance")
        w, hgt = self.size
        n = w * hgt * 3
        if np is not None:
            out = np.empty((hgt, w, 3), dtype=np.float32)
            check(lib().sol_session_read_radiance(h, out.ctypes.data_as(POINTER(c_float)), n))
            return out
        out = array.array("f", bytes(4 * n))
        check(lib().sol_session_read_radiance(h, (c_float * n).from_buffer(out), n))
        return out

    def add_region(
        self,
        kind: Union[str, int] = "rect",
        *,
        x0: int = 0,
        y0: int = 0,
        x1: int = 0,
        y1: int = 0,
        direction: Sequence[float] = (0.0, 0.0, 0.0),
        half_angle_deg: float = 0.0,
        surround_half_angle_deg: float = 0.0,
        name: Optional[str] = None,
    ) -> int:
        """Register a region for task-area luminance and contrast; returns its index.
        ``kind="rect"``: pixel columns ``x0 ≤ x < x1`` and rows ``y0 ≤ y < y1`` from the top.
        ``kind="cone"``: the pixels within ``half_angle_deg`` of the world ``direction``;
        contrast against the annulus out to ``surround_half_angle_deg`` (0 = rest of view)."""
        h = self._h("add_region")
        c = SolRegion()
        c.size = ctypes.sizeof(SolRegion)
        c.kind = _enum(kind, _ffi.REGION_KINDS, "kind")
        encoded = name.encode("utf-8") if name is not None else None
        c.name = encoded
        c.x0, c.y0, c.x1, c.y1 = (_u32(v, n) for v, n in ((x0, "x0"), (y0, "y0"), (x1, "x1"), (y1, "y1")))
        d = [float(x) for x in direction]
        if len(d) != 3:
            raise InvalidArgumentError(f"direction has {len(d)} values: expected 3")
        c.direction = (c_double * 3)(*d)
        c.half_angle_deg = float(half_angle_deg)
        c.surround_half_angle_deg = float(surround_half_angle_deg)
        index = c_uint32()
        check(lib().sol_session_add_region(h, byref(c), byref(index)))
        while len(self._region_names) <= index.value:
            self._region_names.append("")
        self._region_names[index.value] = name or f"region {index.value}"
        return index.value

    def glare(self) -> Glare:
        """Glare figures of the current image (Ev, DGP, DGPs, UGR and the regions' TAL and
        contrast), each with its standard error."""
        h = self._h("glare")
        capacity = len(self._region_names)
        while True:
            results = (SolRegionResult * max(capacity, 1))()
            c = SolGlare()
            c.size = ctypes.sizeof(SolGlare)
            c.regions = ctypes.cast(results, POINTER(SolRegionResult)) if capacity else None
            c.regions_capacity = capacity
            check(lib().sol_session_glare(h, byref(c)))
            if c.n_regions <= capacity:
                break
            capacity = c.n_regions  # regions added by another thread meanwhile
        regions = []
        for k in range(c.n_regions):
            r = results[k]
            label = self._region_names[k] if k < len(self._region_names) else f"region {k}"
            regions.append(RegionResult(
                label, r.tal, r.tal_std_error, r.contrast, r.contrast_std_error, r.crv, r.crv_std_error,
                r.crd, r.crd_std_error,
            ))
        return Glare(
            c.frames, c.n_sources, c.ev, c.ev_std_error, c.dgp, c.dgp_std_error, c.dgps,
            c.dgps_std_error, c.ugr, c.ugr_std_error, regions, bool(c.cached), c.ev_cache_bias,
            c.ev_cache_bias_std_error, c.dgp_cache_bias, c.dgp_cache_bias_std_error,
        )

    def save_hdr(self, path: PathLike) -> None:
        """Write the current image as a RADIANCE picture (``.hdr``/``.pic``) or OpenEXR (``.exr``)."""
        check(lib().sol_session_save_hdr(self._h("save_hdr"), _path(path, "path")))

    def __repr__(self) -> str:
        if self._handle is None:
            return "<solstice.Session closed>"
        i = self.info
        return f"<solstice.Session {self.size[0]}x{self.size[1]}, {i.frames_total} frames>"
