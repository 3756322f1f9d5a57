#!/usr/bin/env python3
"""Time against error of the irradiance cache, path tracing and rtrace for sensors (BENCHMARKS.md
§9): reads bench/data/cache_clear_1066.json (cache_bench.py's measured table) and writes
bench/charts/cache_sensors_clear.svg. CPU seconds on the x axis: the runs shared the machine.

    python3 bench/cache_chart.py
"""
import json
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import svgchart  # noqa: E402


def main():
    data = json.load(open(os.path.join(HERE, "data", "cache_clear_1066.json")))
    by = {}
    for r in data["rows"]:
        by.setdefault(r["method"], []).append(r)
    series = []
    for name, label in [("path tracing", "Solstice path tracing (--target-error)"),
                        ("dynamic cache", "Solstice dynamic cache (--cache auto, build included)"),
                        ("rtrace", "RADIANCE rtrace with its cache (-ab 5 -ad 2048 -as 512 -aa 0.1)")]:
        rows = sorted(by.get(name, []), key=lambda r: r["cpu_s"])
        series.append(svgchart.Series(label, [(r["cpu_s"], r["rms_pct"]) for r in rows],
                                      labels=[r["settings"].split()[-1] if name != "rtrace" else None for r in rows]))
    svg = svgchart.chart(series, title="Office, clear sky: 1,066 sensors (error over the 160 referenced)",
                         xlabel="CPU time (s, 2-core VM)", ylabel="RMS error (%)", xlog=True)
    out = os.path.join(HERE, "charts", "cache_sensors_clear.svg")
    open(out, "w").write(svg)
    print(out)


if __name__ == "__main__":
    main()
