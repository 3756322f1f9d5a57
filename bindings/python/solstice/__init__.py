"""Solstice: daylight and glare simulation, from Python.

A thin ctypes wrapper over the Solstice C ABI (``include/solstice.h``); all physics runs in the
native library. The library is found through ``$SOLSTICE_LIB`` (a path to libsolstice.so, .dylib
or solstice.dll), else a copy inside this package, else the source checkout's
``target/release/``. It must have C ABI major 1.

    import solstice
    with solstice.Scene() as scene:
        scene.load("samples/office/materials.rad")
        scene.load("samples/office/office.rad")
        scene.load("samples/office/sky_clear.rad")
        view = solstice.View.from_file("samples/office/views/fisheye.vf")
        with solstice.Session(scene, view, width=256, height=256) as session:
            session.run(1.0)
            print(session.glare().dgp)
"""

from . import host
from ._core import (
    AnnualResult,
    Cache,
    CachedSensors,
    FrameInfo,
    Glare,
    Luminance,
    RegionResult,
    Scene,
    Sensors,
    Session,
    View,
    Weather,
    glass_transmissivity,
    sky_rad_text,
)
from ._ffi import (
    ABI_MAJOR,
    BufferTooSmallError,
    CancelledError,
    ClosedError,
    InvalidArgumentError,
    LibraryError,
    NullArgumentError,
    GpuError,
    PanicError,
    ParseError,
    SceneMismatchError,
    SolsticeError,
    SolsticeIOError,
    UnsupportedError,
)
from ._ffi import lib as _lib

__all__ = [
    "ABI_MAJOR",
    "AnnualResult",
    "Cache",
    "CachedSensors",
    "BufferTooSmallError",
    "CancelledError",
    "ClosedError",
    "FrameInfo",
    "Glare",
    "GpuError",
    "InvalidArgumentError",
    "LibraryError",
    "Luminance",
    "NullArgumentError",
    "PanicError",
    "SceneMismatchError",
    "ParseError",
    "RegionResult",
    "Scene",
    "Sensors",
    "Session",
    "SolsticeError",
    "SolsticeIOError",
    "UnsupportedError",
    "View",
    "Weather",
    "abi_version",
    "glass_transmissivity",
    "host",
    "library_path",
    "sky_rad_text",
    "version",
]

__version__ = "0.1.0"


def version() -> str:
    """The native library's version string, ``"solstice X.Y.Z"``."""
    return _lib().sol_version().decode("utf-8")


def abi_version() -> tuple:
    """The native library's C ABI version as ``(major, minor)``."""
    v = _lib().sol_abi_version()
    return v >> 16, v & 0xFFFF


def library_path() -> str:
    """The path of the loaded native library."""
    return _lib()._solstice_path


# Load (and ABI-check) the library at import, so that a wrong library fails early and clearly.
_lib()
