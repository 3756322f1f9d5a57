#!/usr/bin/env python3
"""Record radii of the irradiance cache (BENCHMARKS.md §9, "Record radii"): the split sphere, the
geometric Hessian bound and the radiometric one, over several cache and sensor seeds.

For each sky and setting, `solstice sensors --cache auto --errors --target-error 0.02` on the 160
referenced sensors of samples/office/grid.pts, once per seed (`--cache-seed S --seed S`); errors
against the stored RADIANCE references (tests/data/office/ref_as0_{case}*.txt, sensors above 50 lx,
as bench/cache_bench.py scores them); CPU seconds of the whole command (cache build included).

    python3 bench/cache_radii_bench.py [--cases clear,overcast] [--seeds 11,12,13,14]
"""
import argparse
import os
import statistics
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cache_bench as cb  # noqa: E402

SETTINGS = [
    ("split sphere", "0.15", []),
    ("Hessian", "0.2", ["--radii", "hessian", "-aa", "0.2"]),
    ("Hessian", "0.15", ["--radii", "hessian"]),
    ("radiometric", "0.15", ["--radii", "radiometric"]),
]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cases", default="clear,overcast")
    ap.add_argument("--seeds", default="11,12,13,14")
    o = ap.parse_args()
    grid = os.path.join(cb.OFFICE, "grid.pts")
    seeds = o.seeds.split(",")
    print("| sky | radii | `-aa` | records | bias % per seed | mean |bias| % | RMS % | worst % | CPU s |")
    print("|---|---|---:|---:|---|---:|---:|---:|---:|")
    for case in o.cases.split(","):
        ref = cb.reference(case)
        for name, aa, extra in SETTINGS:
            rows = []
            for seed in seeds:
                args = ["--cache", "auto", *extra, "--cache-seed", seed, "--seed", seed, "--target-error", "0.02"]
                (_, cpu), values, log = cb.run(args, grid, case)
                bias, rms, worst = cb.errors(values, ref)
                records = int(log.split("cache of ")[1].split()[0])
                rows.append((bias, rms, worst, cpu, records))
            biases = " ".join("%+.2f" % r[0] for r in rows)
            mean = statistics.mean
            print(f"| {case} | {name} | {aa} | {mean(r[4] for r in rows):.0f} | {biases} "
                  f"| {mean(abs(r[0]) for r in rows):.2f} | {mean(r[1] for r in rows):.2f} "
                  f"| {mean(r[2] for r in rows):.2f} | {statistics.median(r[3] for r in rows):.1f} |", flush=True)


if __name__ == "__main__":
    main()
