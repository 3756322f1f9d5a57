#!/usr/bin/env python3
"""Write spa_reference.csv: NREL SPA sun positions from pvlib, for tests/weather.rs.

Usage (from the repository root):
    .venv/bin/pip install pvlib
    .venv/bin/python tests/data/weather/make_spa_reference.py

Every 13th hour of one year per site (so every hour of the day occurs),
UTC, pvlib.solarposition.spa_python (how='numpy') with an explicit delta_t,
pressure and temperature. Columns: site, UTC year, month, day, hour,
apparent (refracted) zenith, azimuth (from north, eastward), degrees.
"""
import os

import pandas as pd
import pvlib

DELTA_T = 69.0
STEP_HOURS = 13
# name, latitude N, longitude E, elevation m, pressure hPa, temperature C, year
SITES = [
    ("greensboro", 36.10, -79.95, 273.0, 1013.25, 12.0, 2021),
    ("sand_point", 55.3167, -160.5167, 7.0, 1013.25, 5.0, 2022),
    ("sydney", -33.8688, 151.2093, 39.0, 1013.25, 18.0, 2023),
    ("quito", -0.1807, -78.4678, 2850.0, 730.0, 14.0, 2024),
    ("tromso", 69.6492, 18.9553, 10.0, 1005.0, 3.0, 2025),
]

here = os.path.dirname(os.path.abspath(__file__))
lines = [
    f"# pvlib {pvlib.__version__} spa_python, delta_t {DELTA_T} s, every {STEP_HOURS}th hour (UTC)",
    "# site,name,latitude,longitude,elevation_m,pressure_hpa,temperature_c",
]
for name, lat, lon, elev, p, t, year in SITES:
    lines.append(f"site,{name},{lat},{lon},{elev},{p},{t}")
lines.append("# name,year,month,day,hour,apparent_zenith,azimuth")
for name, lat, lon, elev, p, t, year in SITES:
    times = pd.date_range(f"{year}-01-01 00:00", f"{year}-12-31 23:00", freq="h", tz="UTC")[::STEP_HOURS]
    sp = pvlib.solarposition.spa_python(
        times, lat, lon, altitude=elev, pressure=p * 100.0, temperature=t, delta_t=DELTA_T, how="numpy"
    )
    for ts, z, a in zip(times, sp["apparent_zenith"], sp["azimuth"]):
        lines.append(f"{name},{ts.year},{ts.month},{ts.day},{ts.hour},{z:.6f},{a:.6f}")
with open(os.path.join(here, "spa_reference.csv"), "w") as f:
    f.write("\n".join(lines) + "\n")
print(f"{len(lines)} lines")
