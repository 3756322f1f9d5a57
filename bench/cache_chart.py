#!/usr/bin/env python3
"""Time against error of path tracing, the dynamic irradiance cache, the fixed-size (k-means)
cache and rtrace for sensors (BENCHMARKS.md §9): reads cache_bench.py's measured tables
bench/data/cache_clear_1066.json and bench/data/cache_blinds_clear_160.json and writes
bench/charts/cache_sensors_clear.svg (RMS error) and bench/charts/cache_sensors_blinds.svg (the
worst sensor's error beyond 2 combined standard errors, the blinds criterion). CPU seconds on the x
axis: the runs shared the machine.

    python3 bench/cache_chart.py
"""
import json
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import svgchart  # noqa: E402

METHODS = [("path tracing", "Solstice path tracing (--target-error)"),
           ("dynamic cache", "Solstice dynamic cache (--cache auto, build included)"),
           ("fixed cache", "Solstice fixed-size k-means cache (--fixed-records N per level)"),
           ("rtrace", "RADIANCE rtrace with its cache (-ab 5 -ad 2048 -as 512 -aa 0.1)")]


def point_label(name, settings):
    words = settings.split()
    if name == "rtrace":
        return None
    if name == "fixed cache":
        return words[words.index("--fixed-records") + 1] + "/level"
    return words[-1]


def series(rows, metric):
    by = {}
    for r in rows:
        if metric in r:
            by.setdefault(r["method"], []).append(r)
    out = []
    for name, label in METHODS:
        rs = sorted(by.get(name, []), key=lambda r: r["cpu_s"])
        if rs:
            # The fixed cache's points are different record counts, not a time-error curve.
            out.append(svgchart.Series(label, [(r["cpu_s"], r[metric]) for r in rs],
                                       labels=[point_label(name, r["settings"]) for r in rs],
                                       line=name != "fixed cache"))
    return out


def main():
    clear = json.load(open(os.path.join(HERE, "data", "cache_clear_1066.json")))
    svg = svgchart.chart(series(clear["rows"], "rms_pct"),
                         title="Office, clear sky: 1,066 sensors (error over the 160 referenced)",
                         xlabel="CPU time (s, 2-core VM)", ylabel="RMS error (%)", xlog=True)
    out = os.path.join(HERE, "charts", "cache_sensors_clear.svg")
    open(out, "w").write(svg)
    print(out)
    path = os.path.join(HERE, "data", "cache_blinds_clear_160.json")
    if os.path.exists(path):
        blinds = json.load(open(path))
        svg = svgchart.chart(series(blinds["rows"], "worst_pct"),
                             title="Office with exterior blinds, clear sky: 160 referenced sensors",
                             subtitle="worst of the 160 referenced sensors, beyond 2 combined standard errors",
                             xlabel="CPU time (s, 2-core VM)", ylabel="worst sensor error (%)", xlog=True,
                             hlines=[(5.0, "issue: 5 % per sensor")])
        out = os.path.join(HERE, "charts", "cache_sensors_blinds.svg")
        open(out, "w").write(svg)
        print(out)


if __name__ == "__main__":
    main()
