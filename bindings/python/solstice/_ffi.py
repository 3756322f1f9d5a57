"""Low-level ctypes layer over the Solstice C ABI (``include/solstice.h``).

This module only mirrors the header: structs, constants, function prototypes, library loading
and the translation of a ``SolStatus`` into a Python exception. The classes users work with
live in :mod:`solstice._core`.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os
import sys
import threading
from ctypes import (
    POINTER,
    Structure,
    c_char,
    c_char_p,
    c_double,
    c_float,
    c_int32,
    c_size_t,
    c_uint8,
    c_uint32,
    c_uint64,
    c_void_p,
)
from pathlib import Path
from typing import Optional

#: The ABI major this wrapper is written for (``SOL_ABI_VERSION_MAJOR`` in solstice.h).
ABI_MAJOR = 1

# ------------------------------------------------------------------------------------------------
# Constants (values are ABI and never renumbered).

SOL_OK = 0
SOL_STATUS_NULL_ARGUMENT = 1
SOL_STATUS_INVALID_ARGUMENT = 2
SOL_STATUS_PARSE_ERROR = 3
SOL_STATUS_IO_ERROR = 4
SOL_STATUS_UNSUPPORTED = 5
SOL_STATUS_CANCELLED = 6
SOL_STATUS_BUFFER_TOO_SMALL = 7
SOL_STATUS_PANIC = 8
SOL_STATUS_GPU_ERROR = 9
SOL_STATUS_SCENE_MISMATCH = 10

VIEW_KINDS = {
    "perspective": 0, "v": 0,
    "parallel": 1, "l": 1,
    "angular": 2, "a": 2,
    "hemispherical": 3, "h": 3,
    "planisphere": 4, "s": 4,
    "cylindrical": 5, "c": 5,
}
METRICS = {"none": 0, "dgp": 1, "ev": 2, "ugr": 3}
#: ``SolFrameInfo.cache_state`` (SOL_CACHE_STATE_*), ABI 1.6.
CACHE_STATES = {0: "none", 1: "cached", 2: "refined", 3: "stale"}
#: ``SOL_ENGINE_*`` (``SolSessionOptions.engine``, ABI 1.7; ``SolFrameInfo.engine``).
ENGINES = {"cpu": 0, "gpu": 1, "auto": 2}
DISPLAY_MODES = {"tonemap": 0, "falsecolor": 1}
#: ``SOL_DISPLAY_UNFILTERED``: OR-ed into a display mode, that read skips the display filter (ABI 1.8).
DISPLAY_UNFILTERED = 0x100
REGION_KINDS = {"rect": 0, "cone": 1}
SKY_KINDS = {
    "cie_clear_sun": 0,
    "cie_clear": 1,
    "cie_intermediate_sun": 2,
    "cie_intermediate": 3,
    "cie_overcast": 4,
    "uniform": 5,
    "perez": 6,
}

# ------------------------------------------------------------------------------------------------
# Errors


class SolsticeError(Exception):
    """A Solstice call failed. ``status`` is the ``SolStatus`` value, ``status_name`` its name
    (``"SOL_STATUS_INVALID_ARGUMENT"``, ...) and ``message`` the library's ``sol_last_error()``
    text, which names the function and the argument."""

    status: int = -1
    status_name: str = "unknown status"

    def __init__(self, message: str, status: Optional[int] = None, status_name: Optional[str] = None):
        if status is not None:
            self.status = status
        if status_name is not None:
            self.status_name = status_name
        self.message = message
        super().__init__(f"{message} [{self.status_name}]")


class NullArgumentError(SolsticeError, ValueError):
    status, status_name = SOL_STATUS_NULL_ARGUMENT, "SOL_STATUS_NULL_ARGUMENT"


class InvalidArgumentError(SolsticeError, ValueError):
    status, status_name = SOL_STATUS_INVALID_ARGUMENT, "SOL_STATUS_INVALID_ARGUMENT"


class ParseError(SolsticeError, ValueError):
    status, status_name = SOL_STATUS_PARSE_ERROR, "SOL_STATUS_PARSE_ERROR"


class SolsticeIOError(SolsticeError, OSError):
    status, status_name = SOL_STATUS_IO_ERROR, "SOL_STATUS_IO_ERROR"

    def __str__(self) -> str:  # OSError's own __str__ would drop the status name
        return f"{self.message} [{self.status_name}]"


class UnsupportedError(SolsticeError):
    status, status_name = SOL_STATUS_UNSUPPORTED, "SOL_STATUS_UNSUPPORTED"


class CancelledError(SolsticeError):
    status, status_name = SOL_STATUS_CANCELLED, "SOL_STATUS_CANCELLED"


class BufferTooSmallError(SolsticeError):
    status, status_name = SOL_STATUS_BUFFER_TOO_SMALL, "SOL_STATUS_BUFFER_TOO_SMALL"


class PanicError(SolsticeError):
    """An internal error (a bug in Solstice) caught at the library's panic boundary."""

    status, status_name = SOL_STATUS_PANIC, "SOL_STATUS_PANIC"


class GpuError(SolsticeError):
    """The GPU engine failed or found no adapter (ABI 1.4); the message says what is missing."""

    status, status_name = SOL_STATUS_GPU_ERROR, "SOL_STATUS_GPU_ERROR"


class SceneMismatchError(SolsticeError, ValueError):
    """An irradiance cache (file) was built for another scene than the one given."""

    status, status_name = SOL_STATUS_SCENE_MISMATCH, "SOL_STATUS_SCENE_MISMATCH"


class ClosedError(InvalidArgumentError):
    """A method was called on a closed Scene or Session. The wrapper never passes a freed handle
    to the library (its address could belong to a newer object by then)."""


class LibraryError(SolsticeError):
    """The library could not be found or loaded, or its ABI major differs from this wrapper's."""


_BY_STATUS = {
    cls.status: cls
    for cls in (
        NullArgumentError,
        InvalidArgumentError,
        ParseError,
        SolsticeIOError,
        UnsupportedError,
        CancelledError,
        BufferTooSmallError,
        PanicError,
        GpuError,
        SceneMismatchError,
    )
}

# ------------------------------------------------------------------------------------------------
# Structs: field for field as in solstice.h. Each starts with its uint32 `size`.


class SolSensorOptions(Structure):
    _fields_ = [
        ("size", c_uint32),
        ("seed", c_uint32),
        ("target_error", c_double),
        ("absolute_error_lux", c_double),
        ("time_budget_s", c_double),
        ("max_diffuse_bounces", c_uint32),
        ("min_samples", c_uint32),
        ("max_samples", c_uint32),
        ("use_portals", c_uint8),
        ("reserved", c_uint8 * 3),
        ("engine", c_uint32),
        ("cache_validation_sensors", c_uint32),
        ("cache", c_void_p),
    ]


class SolCacheOptions(Structure):
    _fields_ = [
        ("size", c_uint32),
        ("seed", c_uint32),
        ("bounces", c_uint32),
        ("gather_samples", c_uint32),
        ("min_gather_samples", c_uint32),
        ("placement_rays", c_uint32),
        ("view_resolution", c_uint32),
        ("max_diffuse_bounces", c_uint32),
        ("accuracy", c_double),
        ("resolution", c_double),
        ("use_portals", c_uint8),
        ("reserved", c_uint8 * 7),
    ]


class SolCacheInfo(Structure):
    _fields_ = [
        ("size", c_uint32),
        ("bounces", c_uint32),
        ("records", c_uint64),
        ("build_time_s", c_double),
        ("memory_bytes", c_uint64),
        ("scene_version", c_uint64),
    ]


class SolView(Structure):
    _fields_ = [
        ("size", c_uint32),
        ("kind", c_uint32),
        ("vp", c_double * 3),
        ("vd", c_double * 3),
        ("vu", c_double * 3),
        ("vh", c_double),
        ("vv", c_double),
        ("vs", c_double),
        ("vl", c_double),
        ("vo", c_double),
        ("va", c_double),
    ]


class SolSessionOptions(Structure):
    _fields_ = [
        ("size", c_uint32),
        ("width", c_uint32),
        ("height", c_uint32),
        ("seed", c_uint32),
        ("max_diffuse_bounces", c_uint32),
        ("max_frames", c_uint32),
        ("stop_metric", c_uint32),
        ("falsecolor_log", c_uint8),
        ("use_portals", c_uint8),
        ("render_paths", c_uint8),
        ("reserved", c_uint8 * 1),
        ("stop_target", c_double),
        ("falsecolor_min", c_double),
        ("falsecolor_max", c_double),
        ("min_weight", c_double),
        ("cache", c_void_p),  # ABI 1.6
        ("engine", c_uint32),  # ABI 1.7
        ("reserved_tail", c_uint32),
        ("display_filter", c_uint32),  # ABI 1.8
        ("reserved_tail2", c_uint32),
    ]


class SolFrameInfo(Structure):
    _fields_ = [
        ("size", c_uint32),
        ("frames_rendered", c_uint32),
        ("frames_total", c_uint32),
        ("converged", c_uint8),
        ("cache_state", c_uint8),  # ABI 1.6
        ("engine", c_uint8),  # ABI 1.7
        ("reserved", c_uint8 * 1),
        ("elapsed_ms", c_double),
        ("scene_version", c_uint64),
    ]


class SolRegion(Structure):
    _fields_ = [
        ("size", c_uint32),
        ("kind", c_uint32),
        ("name", c_char_p),
        ("x0", c_uint32),
        ("y0", c_uint32),
        ("x1", c_uint32),
        ("y1", c_uint32),
        ("direction", c_double * 3),
        ("half_angle_deg", c_double),
        ("surround_half_angle_deg", c_double),
    ]


class SolRegionResult(Structure):
    _fields_ = [
        ("tal", c_double),
        ("tal_std_error", c_double),
        ("contrast", c_double),
        ("contrast_std_error", c_double),
        ("crv", c_double),
        ("crv_std_error", c_double),
        ("crd", c_double),
        ("crd_std_error", c_double),
    ]


class SolGlare(Structure):
    _fields_ = [
        ("size", c_uint32),
        ("frames", c_uint32),
        ("n_sources", c_uint32),
        ("n_regions", c_uint32),
        ("ev", c_double),
        ("ev_std_error", c_double),
        ("dgp", c_double),
        ("dgp_std_error", c_double),
        ("dgps", c_double),
        ("dgps_std_error", c_double),
        ("ugr", c_double),
        ("ugr_std_error", c_double),
        ("regions", POINTER(SolRegionResult)),
        ("regions_capacity", c_uint32),
        ("reserved", c_uint32),
        ("region_result_size", c_uint32),
        ("reserved2", c_uint32),
        # ABI 1.6: the cache's stated error in cached frames.
        ("cached", c_uint32),
        ("reserved3", c_uint32),
        ("ev_cache_bias", c_double),
        ("ev_cache_bias_std_error", c_double),
        ("dgp_cache_bias", c_double),
        ("dgp_cache_bias_std_error", c_double),
    ]


class SolSky(Structure):
    _fields_ = [
        ("size", c_uint32),
        ("kind", c_uint32),
        ("latitude", c_double),
        ("longitude", c_double),
        ("utc_offset_hours", c_double),
        ("month", c_uint32),
        ("day", c_uint32),
        ("hour", c_double),
        ("direct_normal_irradiance", c_double),
        ("diffuse_horizontal_irradiance", c_double),
        ("zenith_radiance", c_double),
        ("ground_reflectance", c_double),
    ]


class SolAnnualOptions(Structure):
    _fields_ = [
        ("size", c_uint32),
        ("mf", c_uint32),
        ("samples", c_uint32),
        ("sun_rays", c_uint32),
        ("seed", c_uint32),
        ("max_diffuse_bounces", c_uint32),
        ("ase_hours", c_uint32),
        ("reserved", c_uint32),
        ("da_threshold", c_double),
        ("ase_threshold", c_double),
        ("udi_low", c_double),
        ("udi_high", c_double),
        ("sda_percent", c_double),
        ("ground_reflectance", c_double),
        ("engine", c_uint32),  # ABI 1.8
        ("reserved2", c_uint32),
    ]


class SolAnnualMetrics(Structure):
    _fields_ = [
        ("size", c_uint32),
        ("occupied_hours", c_uint32),
        ("sda", c_double),
        ("ase", c_double),
        ("da_mean", c_double),
        ("cda_mean", c_double),
        ("udi_low", c_double),
        ("udi_mid", c_double),
        ("udi_up", c_double),
    ]


#: ``void (*)(double fraction, void *user)``: progress, called on the calling thread.
SolProgressFn = ctypes.CFUNCTYPE(None, c_double, c_void_p)

# The struct sizes of the header (ABI 1.8: SolRegionResult and SolGlare grew in 1.3 from 32 and
# 96 bytes, SolSensorOptions in 1.4-1.5 from 48 to 64, SolSessionOptions in 1.6 from 64 to 72,
# in 1.7 to 80 and in 1.8 to 88, SolGlare in 1.6 to 144, SolAnnualOptions in 1.8 from 80 to 88);
# a mismatch means this file and solstice.h disagree.
for _s, _n in (
    (SolSensorOptions, 64),
    (SolCacheOptions, 56),
    (SolCacheInfo, 40),
    (SolView, 128),
    (SolSessionOptions, 88),
    (SolFrameInfo, 32),
    (SolRegion, 72),
    (SolRegionResult, 64),
    (SolGlare, 144),
    (SolSky, 80),
    (SolAnnualOptions, 88),
    (SolAnnualMetrics, 64),
):
    assert ctypes.sizeof(_s) == _n, f"{_s.__name__} is {ctypes.sizeof(_s)} bytes, expected {_n}"

# ------------------------------------------------------------------------------------------------
# Prototypes

_PD = POINTER(c_double)
_PU32 = POINTER(c_uint32)
_PROTOTYPES = {
    # name: (restype, argtypes)
    "sol_abi_version": (c_uint32, []),
    "sol_version": (c_char_p, []),
    "sol_last_error": (c_size_t, [POINTER(c_char), c_size_t]),
    "sol_status_name": (c_char_p, [c_int32]),
    "sol_scene_new": (c_int32, [POINTER(c_void_p)]),
    "sol_scene_free": (None, [c_void_p]),
    "sol_scene_load": (c_int32, [c_void_p, c_char_p]),
    "sol_scene_load_layer": (c_int32, [c_void_p, c_char_p, c_uint32]),
    "sol_material_define": (c_int32, [c_void_p, c_char_p, _PU32]),
    "sol_material_find": (c_int32, [c_void_p, c_char_p, _PU32]),
    "sol_mesh_add": (c_int32, [c_void_p, _PD, c_uint32, _PU32, c_uint32, c_uint32, c_uint32, _PU32]),
    "sol_mesh_replace": (c_int32, [c_void_p, c_uint32, _PD, c_uint32, _PU32, c_uint32]),
    "sol_mesh_set_transform": (c_int32, [c_void_p, c_uint32, _PD]),
    "sol_mesh_set_material": (c_int32, [c_void_p, c_uint32, c_uint32]),
    "sol_mesh_remove": (c_int32, [c_void_p, c_uint32]),
    "sol_layer_set_visible": (c_int32, [c_void_p, c_uint32, c_uint8]),
    "sol_scene_version": (c_int32, [c_void_p, POINTER(c_uint64)]),
    "sol_sensor_options_default": (None, [POINTER(SolSensorOptions)]),
    "sol_sensor_options_init": (c_int32, [POINTER(SolSensorOptions), c_size_t]),
    "sol_sensors_compute": (
        c_int32,
        [c_void_p, _PD, c_size_t, POINTER(SolSensorOptions), _PD, _PD],
    ),
    "sol_rays_luminance": (
        c_int32,
        [c_void_p, _PD, c_size_t, POINTER(SolSensorOptions), _PD, _PD],
    ),
    "sol_sensors_compute_with_bias": (
        c_int32,
        [c_void_p, _PD, c_size_t, POINTER(SolSensorOptions), _PD, _PD, _PD, _PD],
    ),
    "sol_cache_options_default": (None, [POINTER(SolCacheOptions)]),
    "sol_cache_build": (
        c_int32,
        [c_void_p, _PD, c_size_t, POINTER(SolView), c_size_t, POINTER(SolCacheOptions), SolProgressFn,
         c_void_p, POINTER(c_uint8), POINTER(c_void_p)],
    ),
    "sol_cache_save": (c_int32, [c_void_p, c_char_p]),
    "sol_cache_load": (c_int32, [c_void_p, c_char_p, POINTER(c_void_p)]),
    "sol_cache_info": (c_int32, [c_void_p, POINTER(SolCacheInfo)]),
    "sol_cache_free": (None, [c_void_p]),
    "sol_weather_load": (c_int32, [c_char_p, POINTER(c_void_p)]),
    "sol_weather_free": (None, [c_void_p]),
    "sol_annual_options_default": (None, [POINTER(SolAnnualOptions)]),
    "sol_annual_metrics": (
        c_int32,
        [c_void_p, _PD, c_size_t, c_void_p, POINTER(SolAnnualOptions), SolProgressFn, c_void_p,
         POINTER(c_uint8), POINTER(SolAnnualMetrics), _PD, _PU32, POINTER(c_void_p)],
    ),
    "sol_matrix_shape": (c_int32, [c_void_p, POINTER(c_size_t), POINTER(c_size_t), POINTER(c_size_t)]),
    "sol_matrix_read": (c_int32, [c_void_p, POINTER(c_float), c_size_t]),
    "sol_matrix_free": (None, [c_void_p]),
    "sol_view_default": (None, [POINTER(SolView)]),
    "sol_view_parse": (c_int32, [c_char_p, POINTER(SolView)]),
    "sol_session_options_default": (None, [POINTER(SolSessionOptions)]),
    "sol_session_options_init": (c_int32, [POINTER(SolSessionOptions), c_size_t]),
    "sol_session_new": (
        c_int32,
        [c_void_p, POINTER(SolView), POINTER(SolSessionOptions), POINTER(c_void_p)],
    ),
    "sol_session_free": (None, [c_void_p]),
    "sol_session_set_view": (c_int32, [c_void_p, POINTER(SolView)]),
    "sol_session_size": (c_int32, [c_void_p, _PU32, _PU32]),
    "sol_session_step": (c_int32, [c_void_p, c_double, POINTER(SolFrameInfo)]),
    "sol_session_info": (c_int32, [c_void_p, POINTER(SolFrameInfo)]),
    "sol_session_start": (c_int32, [c_void_p]),
    "sol_session_stop": (c_int32, [c_void_p]),
    "sol_session_read_rgba8": (c_int32, [c_void_p, c_uint32, POINTER(c_uint8), c_size_t]),
    "sol_session_read_radiance": (c_int32, [c_void_p, POINTER(c_float), c_size_t]),
    "sol_session_add_region": (c_int32, [c_void_p, POINTER(SolRegion), _PU32]),
    "sol_session_glare": (c_int32, [c_void_p, POINTER(SolGlare)]),
    "sol_session_save_hdr": (c_int32, [c_void_p, c_char_p]),
    "sol_sky_default": (None, [POINTER(SolSky)]),
    "sol_sky_set": (c_int32, [c_void_p, POINTER(SolSky)]),
    "sol_sky_rad": (c_int32, [POINTER(SolSky), c_void_p, c_size_t, POINTER(c_size_t)]),
    "sol_weather_sky": (c_int32, [c_void_p, c_uint32, POINTER(SolSky)]),
    "sol_glass_transmissivity": (c_int32, [c_double, POINTER(c_double)]),
}

# ------------------------------------------------------------------------------------------------
# Loading


def _library_names() -> list[str]:
    if sys.platform == "win32":
        return ["solstice.dll"]
    if sys.platform == "darwin":
        return ["libsolstice.dylib"]
    return ["libsolstice.so"]


def candidate_paths() -> list[Path]:
    """Where the library is looked for, in order: ``$SOLSTICE_LIB`` (alone, if set); a copy
    inside this package; the repository's ``target/release/`` (for a source checkout). The
    system's library path is tried last, when ``$SOLSTICE_LIB`` is not set."""
    env = os.environ.get("SOLSTICE_LIB")
    if env:
        return [Path(env)]
    here = Path(__file__).resolve().parent
    paths = [here / n for n in _library_names()]
    # bindings/python/solstice/_ffi.py -> the repository root is three levels up.
    repo = here.parent.parent.parent
    paths += [repo / "target" / "release" / n for n in _library_names()]
    return paths


def check_abi(version: int, path: object = "libsolstice") -> None:
    """Raise :class:`LibraryError` unless ``version`` (``sol_abi_version()``) has this wrapper's
    major."""
    major, minor = version >> 16, version & 0xFFFF
    if major != ABI_MAJOR:
        raise LibraryError(
            f"{path}: Solstice C ABI {major}.{minor}, but this wrapper is written for ABI "
            f"major {ABI_MAJOR} (use a matching library or wrapper)",
            SOL_STATUS_UNSUPPORTED,
            "SOL_STATUS_UNSUPPORTED",
        )


def load_library(path: Optional[os.PathLike | str] = None) -> ctypes.CDLL:
    """Load libsolstice from ``path`` (else from :func:`candidate_paths`), declare every
    prototype and check the ABI major. Raises :class:`LibraryError`."""
    if path is not None:
        candidates = [Path(path)]
    else:
        candidates = candidate_paths()
    chosen = next((p for p in candidates if p.is_file()), None)
    if chosen is None and path is None and "SOLSTICE_LIB" not in os.environ:
        # Last resort: the system's library path (an installed libsolstice).
        found = ctypes.util.find_library("solstice")
        chosen = Path(found) if found else None
    if chosen is None:
        tried = ", ".join(str(p) for p in candidates)
        raise LibraryError(
            f"libsolstice not found (tried {tried}); build it with `cargo build --release --lib` "
            f"or set SOLSTICE_LIB to its path",
            SOL_STATUS_IO_ERROR,
            "SOL_STATUS_IO_ERROR",
        )
    try:
        lib = ctypes.CDLL(str(chosen))
    except OSError as e:
        raise LibraryError(f"cannot load {chosen}: {e}", SOL_STATUS_IO_ERROR, "SOL_STATUS_IO_ERROR") from e
    # Check the ABI before declaring anything else: another major may lack some functions.
    try:
        abi = lib.sol_abi_version
    except AttributeError as e:
        raise LibraryError(
            f"{chosen} is not a Solstice library (no sol_abi_version)",
            SOL_STATUS_UNSUPPORTED,
            "SOL_STATUS_UNSUPPORTED",
        ) from e
    abi.restype, abi.argtypes = c_uint32, []
    check_abi(abi(), chosen)
    for name, (restype, argtypes) in _PROTOTYPES.items():
        try:
            fn = getattr(lib, name)
        except AttributeError as e:
            raise LibraryError(
                f"{chosen} lacks {name} (too old for this wrapper?)",
                SOL_STATUS_UNSUPPORTED,
                "SOL_STATUS_UNSUPPORTED",
            ) from e
        fn.restype, fn.argtypes = restype, argtypes
    lib._solstice_path = str(chosen)  # type: ignore[attr-defined]
    return lib


_LIB: Optional[ctypes.CDLL] = None
_LIB_LOCK = threading.Lock()


def lib() -> ctypes.CDLL:
    """The process-wide library, loaded on first use."""
    global _LIB
    if _LIB is None:
        with _LIB_LOCK:
            if _LIB is None:
                _LIB = load_library()
    return _LIB


# ------------------------------------------------------------------------------------------------
# Status handling


def last_error() -> str:
    """The calling thread's last error message (``sol_last_error``)."""
    L = lib()
    n = L.sol_last_error(None, 0)
    buf = ctypes.create_string_buffer(n + 1)
    L.sol_last_error(buf, n + 1)
    return buf.value.decode("utf-8", "replace")


def status_name(status: int) -> str:
    return lib().sol_status_name(status).decode("ascii", "replace")


def error_for(status: int) -> SolsticeError:
    """The exception for a failed call's status, carrying the thread's last error."""
    cls = _BY_STATUS.get(status, SolsticeError)
    return cls(last_error(), status, status_name(status))


def check(status: int) -> None:
    """Raise the matching :class:`SolsticeError` unless ``status`` is ``SOL_OK``. Must be called
    on the thread that made the call (the last error is thread-local)."""
    if status != SOL_OK:
        raise error_for(status)
