"""Sky — Grasshopper (Rhino 8 script component, Python 3).

Inputs:  EPW path of an EPW weather file (optional) and Hour (1–8760): that hour's Perez sky
         else Lat, Lon (degrees east), TZ (hours east of UTC), Month, Day, Time (local
         standard time, hours), DNI, DHI (W/m²): a Perez sky; Kind overrides "perez"
         (cie_clear_sun, cie_overcast, uniform...)
Outputs: Sky  the set_sky fields (a dict) for Sensors and Live Glare
         Text the sky as RADIANCE text (what the library loads)
"""
# r: numpy
import solstice
from solstice_rhino import components, ghglue

try:
    Sky = components.sky_fields(EPW, Hour, kind=Kind or "perez", latitude=Lat, longitude=Lon,
                                utc_offset_hours=TZ, month=Month, day=Day, hour=Time, dni=DNI, dhi=DHI)
    Text = solstice.sky_rad_text(**Sky)
    ghenv.Component.Message = f"{Sky['kind']} {Sky.get('month', '')}/{Sky.get('day', '')}"  # noqa: F821
except solstice.SolsticeError as e:
    Sky, Text = None, None
    ghglue.report(ghenv, [components.Message("Error", e.message)])  # noqa: F821
