#!/usr/bin/env python3
"""Per-sensor DA, sDA and ASE of a `solstice annual` run against the stored RADIANCE pipeline
reference (tests/data/annual/radiance_pipeline/, README there).

    python3 bench/annual/da_against_reference.py RUN_DIR [--case plain|blinds] [--variant 5ph_ab8x12]

RUN_DIR is a `solstice annual --out` directory on samples/office/grid.pts. Prints the largest,
RMS and mean DA difference (points), the sensors above 3 points, sDA and ASE differences.
Python 3 stdlib only.
"""
import argparse
import csv
import json
import math
import os

from radiance_env import ROOT

DATA = os.path.join(ROOT, 'tests', 'data', 'annual', 'radiance_pipeline')


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('run')
    ap.add_argument('--case', default='plain')
    ap.add_argument('--variant', default=None, help='reference variant (default: the primary one)')
    a = ap.parse_args()
    meta = json.load(open(os.path.join(DATA, f'{a.case}_metrics.json')))
    variant = a.variant or meta['primary']
    ref = list(csv.DictReader(open(os.path.join(DATA, f'{a.case}_sensors.csv'))))
    ours = list(csv.DictReader(open(os.path.join(a.run, 'sensors.csv'))))
    mine = json.load(open(os.path.join(a.run, 'metrics.json')))
    if len(ours) != len(ref):
        raise SystemExit(f'{len(ours)} sensors in the run, {len(ref)} in the reference')
    d = [float(o['da']) - float(r[f'da_{variant}']) for o, r in zip(ours, ref)]
    worst = max(range(len(d)), key=lambda i: abs(d[i]))
    out = {
        'reference': f'{a.case} {variant}',
        'settings': mine.get('settings'),
        'da_max_abs': abs(d[worst]),
        'da_max_at': worst,
        'da_rms': math.sqrt(sum(x * x for x in d) / len(d)),
        'da_mean': sum(d) / len(d),
        'sensors_over_3_points': [i for i, x in enumerate(d) if abs(x) > 3],
        'sda': mine['sda'], 'sda_ref': meta['metrics'][variant]['sda'],
        'ase': mine['ase'], 'ase_ref': meta['metrics'][variant]['ase'],
    }
    print(json.dumps(out, indent=1))


if __name__ == '__main__':
    main()
