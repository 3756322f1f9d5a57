#!/usr/bin/env python3
"""Combine independent RADIANCE reference runs into mean and standard error.

Usage: combine_runs.py OUT.txt RUN1.txt RUN2.txt [...]

Each input has one value per line (same sensor order).  RADIANCE 6.0a seeds its
sampling from the clock, so repeated runs of the same command are independent
estimates.  OUT has one line per sensor: `mean stderr n`, where stderr is the
standard error of the mean (sample standard deviation / sqrt(n)).
"""
import math
import sys


def main():
    out, runs = sys.argv[1], sys.argv[2:]
    if len(runs) < 2:
        sys.exit("need at least two runs")
    cols = []
    for p in runs:
        with open(p) as f:
            cols.append([float(x) for x in f.read().split()])
    n = len(cols[0])
    if any(len(c) != n for c in cols):
        sys.exit("runs differ in length")
    k = len(cols)
    with open(out, "w", newline="\n") as f:
        for i in range(n):
            v = [c[i] for c in cols]
            m = sum(v) / k
            sd = math.sqrt(sum((x - m) ** 2 for x in v) / (k - 1))
            f.write("%.6g %.4g %d\n" % (m, sd / math.sqrt(k), k))
    print("%s: %d sensors, %d runs" % (out, n, k), file=sys.stderr)


if __name__ == "__main__":
    main()
