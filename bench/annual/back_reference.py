#!/usr/bin/env python3
"""Sharpened RADIANCE reference for the back half of the sample office, and Solstice against it.

    python3 bench/annual/back_reference.py SOLSTICE_RUN_DIR [SOLSTICE_RUN_DIR ...]

Pools the 12 stored rcontrib runs of tests/data/annual/make_reference.sh (bench/out/annual/
ref_runs/, rows 81-160) with the runs of bench/annual/back_reference.sh (bench/out/annual/ref_back/)
into one mean daylight-coefficient matrix, and builds the five-phase illuminance as
bench/annual/radiance_pipeline.py does (its outputs in bench/out/annual/radiance_pipeline/plain/):

    dctimestep DC sky_m1.mtx | rmtxop -fa -c 47.4 119.9 11.6 -   − ill_dd_hq + ill_sun

Then DA (occupied hours 8-17, E >= 300 lx) per sensor for the pooled reference and for each of its
two independent parts (stored runs, new runs: their difference measures the reference's own
noise), and per Solstice run (`solstice annual --out DIR` on samples/office/grid.pts) the largest,
RMS and mean DA difference on these 80 sensors. Python 3 stdlib only; RADIANCE as radiance_env.py.
"""
import csv
import glob
import json
import math
import os
import subprocess
import sys

from radiance_env import ROOT, setup_radiance

ROWS = range(80, 160)
PIPE = os.path.join(ROOT, 'bench', 'out', 'annual', 'radiance_pipeline', 'plain')
OLD = sorted(glob.glob(os.path.join(ROOT, 'bench', 'out', 'annual', 'ref_runs', 'rc_ab8_ad4096_r*.txt')))
NEW = sorted(glob.glob(os.path.join(ROOT, 'bench', 'out', 'annual', 'ref_back', 'rc_back_r*.txt')))
OUT = os.path.join(ROOT, 'bench', 'out', 'annual', 'ref_back')


def read_rows(path, rows=None):
    lines = [l for l in open(path) if l.strip() and not l.startswith('#')]
    if rows is not None:
        lines = [lines[i] for i in rows]
    return [[float(x) for x in l.split()] for l in lines]


def mean_dc(runs):
    n = len(runs)
    return [[sum(r[i][j] for r in runs) / n for j in range(len(runs[0][0]))] for i in range(len(runs[0]))]


def read_matrix(path):
    body, rows = False, []
    for l in open(path):
        if not body:
            body = l.strip() == ''
            continue
        if l.strip():
            rows.append([float(x) for x in l.split()])
    return rows


def illuminance(dc, name):
    """Five-phase total illuminance (sensors × 8760, lx) of a DC on ROWS."""
    path = os.path.join(OUT, f'{name}.dc')
    with open(path, 'w') as f:
        f.write(f'#?RADIANCE\nNROWS={len(dc)}\nNCOLS={len(dc[0]) // 3}\nNCOMP=3\nFORMAT=ascii\n\n')
        for row in dc:
            f.write(' '.join(f'{v:.7e}' for v in row) + '\n')
    ill = subprocess.run(f'dctimestep {path} {os.path.join(PIPE, "sky_m1.mtx")} | rmtxop -fa -c 47.4 119.9 11.6 -',
                         shell=True, check=True, capture_output=True, text=True).stdout
    tmp = os.path.join(OUT, f'{name}.ill')
    open(tmp, 'w').write(ill)
    two = read_matrix(tmp)
    return [[a - d + s for a, d, s in zip(two[k], DD[k], SUN[k])] for k in range(len(two))]


def da(e):
    occ = [h for h in range(len(e[0])) if 8 <= h % 24 < 18]
    return [100.0 * sum(1 for h in occ if row[h] >= 300.0) / len(occ) for row in e]


def stats(d):
    worst = max(range(len(d)), key=lambda i: abs(d[i]))
    return {'max_abs': round(abs(d[worst]), 2), 'at_sensor': ROWS[worst], 'rms': round(math.sqrt(sum(x * x for x in d) / len(d)), 2),
            'mean': round(sum(d) / len(d), 2), 'over_3': [ROWS[i] for i, x in enumerate(d) if abs(x) > 3]}


if __name__ == '__main__':
    setup_radiance(('dctimestep', 'rmtxop'))
    if len(OLD) != 12 or not NEW:
        sys.exit(f'need the 12 stored runs ({len(OLD)} found) and runs of back_reference.sh ({len(NEW)} found)')
    DD = [read_matrix(os.path.join(PIPE, 'ill_dd_hq.mtx'))[i] for i in ROWS]
    SUN = [read_matrix(os.path.join(PIPE, 'ill_sun.mtx'))[i] for i in ROWS]
    old = [read_rows(p, ROWS) for p in OLD]
    new = [read_rows(p) for p in NEW]
    da_old, da_new = da(illuminance(mean_dc(old), 'old')), da(illuminance(mean_dc(new), 'new'))
    da_all = da(illuminance(mean_dc(old + new), 'pooled'))
    result = {'runs': {'stored': len(OLD), 'new': len(NEW)},
              'reference_noise_stored_vs_new': stats([a - b for a, b in zip(da_old, da_new)]), 'solstice': {}}
    for run in sys.argv[1:]:
        ours = [float(r['da']) for r in csv.DictReader(open(os.path.join(run, 'sensors.csv')))]
        ours = [ours[i] for i in ROWS]
        result['solstice'][run] = {'vs_pooled': stats([a - b for a, b in zip(ours, da_all)]),
                                   'vs_stored_only': stats([a - b for a, b in zip(ours, da_old)])}
    print(json.dumps(result, indent=1))
