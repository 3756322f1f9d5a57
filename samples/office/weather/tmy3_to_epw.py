#!/usr/bin/env python3
"""Convert an NREL TMY3 CSV file to EnergyPlus EPW (stdlib only).

Usage:  python3 tmy3_to_epw.py [input.csv] [output.epw]

Defaults: the public-domain NREL TMY3 file shipped in pvlib's wheel,
pvlib/data/723170TYA.CSV (Greensboro Piedmont Triad Intl, NC, WMO 723170),
written to USA_NC_Greensboro.723170_TMY3.epw next to this script.

EPW layout (EnergyPlus "Auxiliary Programs", Weather Converter chapter):
8 header lines (LOCATION, DESIGN CONDITIONS, TYPICAL/EXTREME PERIODS, GROUND
TEMPERATURES, HOLIDAYS/DAYLIGHT SAVINGS, COMMENTS 1, COMMENTS 2, DATA PERIODS)
then 8760 hourly rows of 35 comma-separated fields.  Values the TMY3 file does
not have are written with the EPW missing-value codes.  Irradiances are hourly
sums ending at the time stamp (Wh/m2), as in TMY3.
"""
import csv
import importlib.util
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))

# EPW missing-value codes, fields 1-based
MISSING = {
    7: "99.9", 8: "99.9", 9: "999", 10: "999999", 11: "9999", 12: "9999", 13: "9999",
    14: "9999", 15: "9999", 16: "9999", 17: "999999", 18: "999999", 19: "999999", 20: "9999",
    21: "999", 22: "999", 23: "99", 24: "99", 25: "9999", 26: "99999", 27: "9", 28: "999999999",
    29: "999", 30: ".999", 31: "999", 32: "99", 33: "999", 34: "999", 35: "99",
}

# TMY3 source flags meaning "missing" (NREL TMY3 user's manual): '?' and
# uncertainty codes are informative only; values themselves are always present
# in the TMY3 files except where flagged with source '?' *and* value -9900.
TMY3_MISSING = {"-9900", "-9900.0", "-9900.000", ""}


def default_input():
    spec = importlib.util.find_spec("pvlib")
    if spec is None or not spec.submodule_search_locations:
        sys.exit("pvlib not installed: give the TMY3 CSV path explicitly")
    return os.path.join(list(spec.submodule_search_locations)[0], "data", "723170TYA.CSV")


def num(s):
    s = s.strip()
    if s in TMY3_MISSING:
        return None
    try:
        return float(s)
    except ValueError:
        return None


def f(v, fmt, field):
    return MISSING[field] if v is None else fmt % v


def convert(src, dst):
    with open(src, newline="") as fh:
        rows = list(csv.reader(fh))
    wmo, name, state, tz, lat, lon, elev = rows[0][:7]
    head = rows[1]
    col = {h: i for i, h in enumerate(head)}
    data = rows[2:]
    if len(data) != 8760:
        sys.exit("expected 8760 hourly rows, got %d" % len(data))

    def g(r, key, scale=1.0):
        v = num(r[col[key]])
        return None if v is None else v * scale

    city = " ".join(w.capitalize() for w in name.strip().split())
    header = [
        "LOCATION,%s,%s,USA,TMY3,%s,%.2f,%.2f,%.1f,%.1f" % (city, state, wmo, float(lat), float(lon),
                                                           float(tz), float(elev)),
        "DESIGN CONDITIONS,0",
        "TYPICAL/EXTREME PERIODS,0",
        "GROUND TEMPERATURES,0",
        "HOLIDAYS/DAYLIGHT SAVINGS,No,0,0,0",
        "COMMENTS 1,NREL TMY3 %s (public domain; National Solar Radiation Data Base 1991-2005) "
        "-- converted with samples/office/weather/tmy3_to_epw.py" % os.path.basename(src),
        "COMMENTS 2,Horizontal infrared / present weather / snow not in TMY3 and AOD / albedo zero in it: "
        "EPW missing codes; "
        "irradiance Wh/m2 for the hour ending at the time stamp",
        "DATA PERIODS,1,1,Data,Sunday,1/1,12/31",
    ]
    out = []
    for r in data:
        mm, dd, yy = r[col["Date (MM/DD/YYYY)"]].split("/")
        hh = int(r[col["Time (HH:MM)"]].split(":")[0])
        pwat = g(r, "Pwat (cm)", 10.0)                # cm -> mm
        vis = g(r, "Hvis (m)", 1e-3)                  # m -> km
        pres = g(r, "Pressure (mbar)", 100.0)          # mbar -> Pa
        # pvlib's copy of 723170TYA has AOD and albedo 0.000 in every hour: not
        # a physical value, so a zero is written as missing
        aod = g(r, "AOD (unitless)") or None
        alb = g(r, "Alb (unitless)") or None
        fields = [
            "%d" % int(yy), "%d" % int(mm), "%d" % int(dd), "%d" % hh, "0",
            "?9?9?9?9E0?9?9?9?9?9?9?9?9?9?9?9?9?9?9?9*9*9?9?9?9",
            f(g(r, "Dry-bulb (C)"), "%.1f", 7),
            f(g(r, "Dew-point (C)"), "%.1f", 8),
            f(g(r, "RHum (%)"), "%.0f", 9),
            f(pres, "%.0f", 10),
            f(g(r, "ETR (W/m^2)"), "%.0f", 11),
            f(g(r, "ETRN (W/m^2)"), "%.0f", 12),
            MISSING[13],                                   # horizontal infrared: not in TMY3
            f(g(r, "GHI (W/m^2)"), "%.0f", 14),
            f(g(r, "DNI (W/m^2)"), "%.0f", 15),
            f(g(r, "DHI (W/m^2)"), "%.0f", 16),
            f(g(r, "GH illum (lx)"), "%.0f", 17),
            f(g(r, "DN illum (lx)"), "%.0f", 18),
            f(g(r, "DH illum (lx)"), "%.0f", 19),
            f(g(r, "Zenith lum (cd/m^2)"), "%.0f", 20),
            f(g(r, "Wdir (degrees)"), "%.0f", 21),
            f(g(r, "Wspd (m/s)"), "%.1f", 22),
            f(g(r, "TotCld (tenths)"), "%.0f", 23),
            f(g(r, "OpqCld (tenths)"), "%.0f", 24),
            f(vis, "%.1f", 25),
            f(g(r, "CeilHgt (m)"), "%.0f", 26),
            MISSING[27], MISSING[28],                      # present weather: not converted
            f(pwat, "%.0f", 29),
            f(aod, "%.4f", 30),
            MISSING[31], MISSING[32],                      # snow depth, days since snow
            f(alb, "%.3f", 33),
            f(g(r, "Lprecip depth (mm)"), "%.1f", 34),
            f(g(r, "Lprecip quantity (hr)"), "%.0f", 35),
        ]
        assert len(fields) == 35
        out.append(",".join(fields))
    with open(dst, "w", newline="") as fh:
        fh.write("\n".join(header + out) + "\n")
    return len(out)


def main():
    src = sys.argv[1] if len(sys.argv) > 1 else default_input()
    dst = sys.argv[2] if len(sys.argv) > 2 else os.path.join(HERE, "USA_NC_Greensboro.723170_TMY3.epw")
    n = convert(src, dst)
    print("wrote %s (%d hourly rows)" % (dst, n), file=sys.stderr)


if __name__ == "__main__":
    main()
