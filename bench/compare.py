#!/usr/bin/env python3
"""Compare a column of lux values with a RADIANCE reference: mean bias and RMS relative error over
sensors above a threshold. Usage: compare.py VALUES REFERENCE [--min-lux 50]"""
import sys

def load(path):
    vals = []
    for line in open(path):
        line = line.split('#')[0].strip()
        if line:
            vals.append(float(line.split()[0]))
    return vals

def compare(values, ref, min_lux=50.0):
    pairs = [(v, r) for v, r in zip(values, ref) if r > min_lux]
    rel = [(v - r) / r for v, r in pairs]
    bias = sum(v for v, _ in pairs) / sum(r for _, r in pairs) - 1.0
    rms = (sum(x * x for x in rel) / len(rel)) ** 0.5
    return bias, rms, len(pairs)

if __name__ == '__main__':
    min_lux = float(sys.argv[sys.argv.index('--min-lux') + 1]) if '--min-lux' in sys.argv else 50.0
    b, r, n = compare(load(sys.argv[1]), load(sys.argv[2]), min_lux)
    print(f"bias {b*100:+.2f}%  rms {r*100:.2f}%  n={n}")
