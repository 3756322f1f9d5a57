#!/usr/bin/env python3
"""Irradiance cache benchmark (BENCHMARKS.md §9): time against error of path tracing, the dynamic
cache and the fixed-size (k-means) cache on the sample office.

Error: over the 160 sensors of samples/office/grid.pts that have stored RADIANCE references
(tests/data/office/ref_as0_{case}*.txt, mean of two runs, |a - b|/2 their standard error), sensors
above 50 lux: mean relative bias, RMS relative error, and the worst sensor's relative error beyond
2 combined standard errors (the blinds criterion of tests/cache.rs). Time: the same command on a
1,066-sensor grid of the same room (26 × 41 points at 0.8 m, 0.12 m × 0.19 m spacing), whole
command wall and CPU time, median of --repeats runs; a cache's time includes building it
(`--cache auto`) and its validation.

    python3 bench/cache_bench.py [--case clear|overcast|blinds_clear] [--repeats 3]
        [--targets 0.05,0.03,0.02] [--fixed 250,500,1000,2000] [--methods pt,dynamic,fixed]
        [--accuracies 0.15] [--rtrace "SETTINGS;SETTINGS..."] [--json OUT.json]

--methods takes pt, dynamic (split-sphere radii, the default), hessian (the dynamic cache with the
geometric Hessian radii, `--radii hessian`), radiometric (`--radii radiometric`), fixed and rtrace (RADIANCE's rtrace -I with its
own irradiance cache at each --rtrace setting; RADIANCE on PATH and RAYPATH set).
--accuracies: the dynamic caches' -aa values (each run at every target).
--fixed: records per level of the fixed-size cache (`--fixed-records`), run at the last target.
"""
import argparse
import json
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


def scene_files(case):
    if case == "blinds_clear":
        names = ("materials.rad", "office.rad", "blinds.rad", "sky_clear.rad")
    else:
        names = ("materials.rad", "office.rad", f"sky_{case}.rad")
    return [os.path.join(OFFICE, f) for f in names]


def reference(case):
    """(mean, standard error) per sensor: the two stored runs' mean and |a - b| / 2."""
    d = os.path.join(ROOT, "tests", "data", "office")
    a = [float(x) for x in open(os.path.join(d, f"ref_as0_{case}.txt")).read().split()]
    b = [float(x) for x in open(os.path.join(d, f"ref_as0_{case}_rev.txt")).read().split()]
    return [((x + y) / 2, abs(x - y) / 2) for x, y in zip(a, b)]


def run(args, points, case):
    """(wall s, CPU s), [(lux, standard error)], stderr of one `solstice sensors --errors` run."""
    t = time.monotonic()
    c0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    out = subprocess.run([EXE, "sensors", "--errors", *args, "--points", points, *scene_files(case)],
                         capture_output=True, text=True, check=True)
    c1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (c1.ru_utime - c0.ru_utime) + (c1.ru_stime - c0.ru_stime)
    rows = [l.split() for l in out.stdout.split("\n") if l.strip()]
    return (time.monotonic() - t, cpu), [(float(r[0]), float(r[1])) for r in rows], out.stderr


def run_rtrace(settings, points, octree):
    """(wall s, CPU s), [(lux, 0)] of one `rtrace -I` run with its own irradiance cache (RADIANCE
    on PATH and RAYPATH set); no standard error: a cache's error is not a sampling one."""
    cmd = (f"rtrace -h -I -n 2 {settings} {octree} < {points} "
           f"| rcalc -e '$1=179*(.265*$1+.670*$2+.065*$3)'")
    t = time.monotonic()
    c0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    out = subprocess.run(cmd, shell=True, capture_output=True, text=True, check=True)
    c1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (c1.ru_utime - c0.ru_utime) + (c1.ru_stime - c0.ru_stime)
    return (time.monotonic() - t, cpu), [(float(x), 0.0) for x in out.stdout.split()], out.stderr


def errors(values, ref):
    """Bias %, RMS %, worst sensor % beyond 2 combined SE (sensors above 50 lx)."""
    rel, worst = [], 0.0
    for (v, se), (r, rse) in zip(values, ref):
        if r <= 50:
            continue
        rel.append((v - r) / r)
        worst = max(worst, max(0.0, abs(v - r) - 2 * math.hypot(se, rse)) / r)
    n = len(rel)
    return 100 * sum(rel) / n, 100 * math.sqrt(sum(x * x for x in rel) / n), 100 * worst


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--case", "--sky", default="clear")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--targets", default="0.05,0.03,0.02")
    ap.add_argument("--fixed", default="250,500,1000,2000")
    ap.add_argument("--methods", default="pt,dynamic,fixed")
    ap.add_argument("--accuracies", default="0.15")
    ap.add_argument("--rtrace", default="-ab 5 -ad 2048 -as 512 -aa 0.1 -ar 256 -lw 1e-4",
                    help="rtrace settings, ';'-separated (method rtrace)")
    ap.add_argument("--json")
    ap.add_argument("--timing-grid", default="1066", choices=["1066", "160"],
                    help="160: time the error run on the 160 referenced sensors itself (one run)")
    o = ap.parse_args()
    ref = reference(o.case)
    tmp = tempfile.mkdtemp()
    big = os.path.join(tmp, "grid1066.pts")
    grid1066(big)
    small = os.path.join(OFFICE, "grid.pts")
    targets = o.targets.split(",")
    methods = o.methods.split(",")
    settings = []
    if "pt" in methods:
        settings += [("path tracing", ["--target-error", t]) for t in targets]
    accuracies = o.accuracies.split(",")
    aa = lambda a: [] if a == "0.15" else ["-aa", a]  # noqa: E731 (0.15: the default, left out)
    if "dynamic" in methods:
        settings += [("dynamic cache", ["--cache", "auto", *aa(a), "--target-error", t])
                     for a in accuracies for t in targets]
    for rule in ("hessian", "radiometric"):
        if rule in methods:
            settings += [(f"dynamic cache, {rule} radii", ["--cache", "auto", "--radii", rule, *aa(a),
                                                           "--target-error", t]) for a in accuracies for t in targets]
    if "fixed" in methods:
        settings += [("fixed cache", ["--cache", "auto", "--fixed-records", k, "--target-error", targets[-1]])
                     for k in o.fixed.split(",")]
    if "rtrace" in methods:
        settings += [("rtrace", r.strip()) for r in o.rtrace.split(";")]
        octree = os.path.join(tmp, "scene.oct")
        with open(octree, "wb") as f:
            subprocess.run(["oconv", "-f", *scene_files(o.case)], stdout=f, check=True, cwd=OFFICE)
    rows = []
    print(f"| method | settings | wall s ({o.timing_grid} sensors) | CPU s | bias % (160) | RMS % (160) | worst % | load |")
    print("|---|---|---:|---:|---:|---:|---:|---:|")
    for name, args in settings:
        if name == "rtrace":
            one = lambda pts, a=args: run_rtrace(a, pts, octree)  # noqa: E731
            args = args.split()
        else:
            one = lambda pts, a=args: run(a, pts, o.case)  # noqa: E731
        t_small, vals, err = one(small)
        bias, rms, worst = errors(vals, ref)
        if o.timing_grid == "160":
            times = [t_small] + [one(small)[0] for _ in range(o.repeats - 1)]
        else:
            times = [one(big)[0] for _ in range(o.repeats)]
        wall = statistics.median(t[0] for t in times)
        cpu = statistics.median(t[1] for t in times)
        load = os.getloadavg()[0]
        print(f"| {name} | `{' '.join(args)}` | {wall:.2f} | {cpu:.2f} | {bias:+.2f} | {rms:.2f} | {worst:.2f} "
              f"| {load:.2f} |", flush=True)
        if err.strip():
            print("    " + err.strip().replace("\n", "\n    "), flush=True)
        rows.append({"method": name, "settings": " ".join(args), "wall_s": round(wall, 2), "cpu_s": round(cpu, 2),
                     "bias_pct": round(bias, 2), "rms_pct": round(rms, 2), "worst_pct": round(worst, 2),
                     "load": round(load, 2), "log": err.strip()})
    if o.json:
        json.dump({"command": "python3 bench/cache_bench.py " + " ".join(os.sys.argv[1:]),
                   "time": f"median of {o.repeats} whole commands on the {o.timing_grid}-sensor grid; error over "
                           "the 160 referenced sensors above 50 lx", "rows": rows}, open(o.json, "w"), indent=1)


if __name__ == "__main__":
    main()
