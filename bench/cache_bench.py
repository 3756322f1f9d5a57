#!/usr/bin/env python3
"""Irradiance cache benchmark (BENCHMARKS.md §9): time against error of path tracing and of the
cache on the sample office.

Error: over the 160 sensors of samples/office/grid.pts that have stored RADIANCE references
(tests/data/office/ref_as0_{sky}*.txt, mean of two runs), sensors above 50 lux: mean relative
bias and RMS relative error. Time: the same command on a 1,066-sensor grid of the same room
(26 × 41 points at 0.8 m, 0.12 m × 0.19 m spacing), whole command wall time, median of
--repeats runs; the cache's time includes building it (`--cache auto`) and its validation.

    python3 bench/cache_bench.py [--sky clear|overcast] [--repeats 3]
"""
import argparse
import math
import os
import resource
import statistics
import subprocess
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OFFICE = os.path.join(ROOT, "samples", "office")
EXE = os.path.join(ROOT, "target", "release", "solstice")


def grid1066(path):
    with open(path, "w") as f:
        for j in range(41):
            for i in range(26):
                f.write("%.3f %.3f 0.8 0 0 1\n" % (0.3 + 0.12 * i, 0.3 + 0.19 * j))


def reference(sky):
    d = os.path.join(ROOT, "tests", "data", "office")
    a = [float(x) for x in open(os.path.join(d, f"ref_as0_{sky}.txt")).read().split()]
    b = [float(x) for x in open(os.path.join(d, f"ref_as0_{sky}_rev.txt")).read().split()]
    return [(x + y) / 2 for x, y in zip(a, b)]


def run(args, points, sky):
    files = [os.path.join(OFFICE, f) for f in ("materials.rad", "office.rad", f"sky_{sky}.rad")]
    t = time.monotonic()
    c0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    out = subprocess.run([EXE, "sensors", *args, "--points", points, *files], capture_output=True, text=True, check=True)
    c1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (c1.ru_utime - c0.ru_utime) + (c1.ru_stime - c0.ru_stime)
    return (time.monotonic() - t, cpu), [float(l.split()[0]) for l in out.stdout.split("\n") if l.strip()], out.stderr


def errors(values, ref):
    rel = [(v - r) / r for v, r in zip(values, ref) if r > 50]
    n = len(rel)
    return 100 * sum(rel) / n, 100 * math.sqrt(sum(x * x for x in rel) / n)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--sky", default="clear")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--targets", default="0.05,0.03,0.02")
    o = ap.parse_args()
    ref = reference(o.sky)
    tmp = tempfile.mkdtemp()
    big = os.path.join(tmp, "grid1066.pts")
    grid1066(big)
    small = os.path.join(OFFICE, "grid.pts")
    targets = o.targets.split(",")
    settings = [("path tracing", ["--target-error", t]) for t in targets]
    settings += [("cache", ["--cache", "auto", "--target-error", t]) for t in targets]
    print("| method | settings | wall s (1,066 sensors) | CPU s | bias % (160) | RMS % (160) | load |")
    print("|---|---|---:|---:|---:|---:|---:|")
    for name, args in settings:
        _, vals, err = run(args, small, o.sky)
        bias, rms = errors(vals, ref)
        times = [run(args, big, o.sky)[0] for _ in range(o.repeats)]
        wall = statistics.median(t[0] for t in times)
        cpu = statistics.median(t[1] for t in times)
        load = os.getloadavg()[0]
        print(f"| {name} | `{' '.join(args)}` | {wall:.2f} | {cpu:.2f} | {bias:+.2f} | {rms:.2f} | {load:.2f} |", flush=True)
        if err.strip():
            print("    " + err.strip().replace("\n", "\n    "), flush=True)


if __name__ == "__main__":
    main()
