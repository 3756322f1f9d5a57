"""The library's own default settings, for the task panels' initial values (so that a panel
left alone computes what ``solstice annual`` computes). Read through the package's C structs;
``None`` where that is not possible, and the panels then fall back to the documented LM-83
values below."""

from __future__ import annotations

from ctypes import byref

# IES LM-83 values, used only if the library's defaults cannot be read.
_ANNUAL_FALLBACK = {"da_threshold": 300.0, "ase_threshold": 1000.0, "ase_hours": 250,
                    "sda_percent": 50.0, "udi_low": 100.0, "udi_high": 3000.0, "samples": 1024}


def annual_options() -> dict:
    try:
        from solstice import _ffi

        o = _ffi.SolAnnualOptions()
        _ffi.lib().sol_annual_options_default(byref(o))
        return {k: getattr(o, k) for k in _ANNUAL_FALLBACK}
    except Exception:  # a package without these internals: use LM-83's values
        return dict(_ANNUAL_FALLBACK)


def sky() -> dict:
    """The library's default sky site and date (``sol_sky_default``)."""
    try:
        from solstice import _ffi

        c = _ffi.SolSky()
        _ffi.lib().sol_sky_default(byref(c))
        return {"latitude": c.latitude, "longitude": c.longitude, "utc_offset_hours": c.utc_offset_hours,
                "month": c.month, "day": c.day, "hour": c.hour}
    except Exception:
        return {"latitude": 42.36, "longitude": -71.06, "utc_offset_hours": -5.0, "month": 3, "day": 21, "hour": 12.0}


def session_options() -> dict:
    try:
        from solstice import _ffi

        o = _ffi.SolSessionOptions()
        _ffi.lib().sol_session_options_default(byref(o))
        return {"falsecolor_min": o.falsecolor_min, "falsecolor_max": o.falsecolor_max}
    except Exception:
        return {"falsecolor_min": 10.0, "falsecolor_max": 10000.0}
