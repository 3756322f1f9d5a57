#!/usr/bin/env python3
"""Reduce the rcontrib runs of make_reference.sh to the references tests/annual_dc.rs reads.

    python3 tests/data/annual/combine_reference.py [RUN_GLOB]
        (default bench/out/annual/ref_runs/rc_ab8_ad4096_r*.txt)

Values are brightness 0.265 R + 0.670 G + 0.065 B of the coefficients (irradiance in W/m2 per unit
patch radiance; the office is grey, so R = G = B except for rounding).

office_groups_ab8.txt  one line per sensor of grid.pts: mean and standard error of the mean over
                       the runs of the sums over three patch groups: ground (patch 0), sky below
                       36 deg (MF 1 rows 0-2, patches 1-84), sky above (patches 85-145).
office_patches_ab8.txt for the sensors in PATCH_SENSORS (front to back of the room): the sensor's
                       index, then mean and standard error of each of the 146 patches.
"""
import glob
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(HERE)))
GROUPS = [(0, 1), (1, 85), (85, 146)]
PATCH_SENSORS = [2, 5, 17, 42, 60, 85, 120, 155]
LUM = (0.265, 0.670, 0.065)


def load(path):
    rows = []
    with open(path) as f:
        for line in f:
            v = [float(x) for x in line.split()]
            if v:
                rows.append([LUM[0] * v[3 * i] + LUM[1] * v[3 * i + 1] + LUM[2] * v[3 * i + 2]
                             for i in range(len(v) // 3)])
    return rows


def mean_se(v):
    n = len(v)
    m = sum(v) / n
    var = sum((x - m) ** 2 for x in v) / (n - 1)
    return m, math.sqrt(var / n)


def main():
    pattern = sys.argv[1] if len(sys.argv) > 1 else os.path.join(
        ROOT, 'bench', 'out', 'annual', 'ref_runs', 'rc_ab8_ad4096_r*.txt')
    files = sorted(glob.glob(pattern))
    runs = [load(f) for f in files]
    runs = [r for r in runs if len(r) == 160 and all(len(x) == 146 for x in r)]
    if len(runs) < 4:
        sys.exit(f'need at least 4 complete runs, found {len(runs)} ({pattern})')
    log = os.path.join(os.path.dirname(files[0]), 'runs.log')
    cmd = ''
    if os.path.exists(log):
        with open(log) as f:
            lines = f.read().splitlines()
        cmd = lines[-1].split('\t')[-1] if lines else ''
    head = [
        f'# RADIANCE 6.0a (pyradiance wheel), {len(runs)} independent runs of',
        f'#   {cmd}',
        '# octree: oconv -f samples/office/materials.rad samples/office/office.rad skydome.rad',
        '#   (skydome.rad: void glow skyglow 0 0 4 1 1 1 0; skyglow source skydome 0 0 4 0 0 1 360)',
        '# written by tests/data/annual/make_reference.sh + combine_reference.py',
    ]
    with open(os.path.join(HERE, 'office_groups_ab8.txt'), 'w') as f:
        f.write('\n'.join(head) + '\n')
        f.write('# per sensor: mean se for ground (patch 0), sky rows 0-2 (1-84), sky rows 3-7 (85-145)\n')
        for s in range(160):
            vals = []
            for g0, g1 in GROUPS:
                m, se = mean_se([sum(r[s][g0:g1]) for r in runs])
                vals += [m, se]
            f.write(' '.join(f'{v:.6e}' for v in vals) + '\n')
    with open(os.path.join(HERE, 'office_patches_ab8.txt'), 'w') as f:
        f.write('\n'.join(head) + '\n')
        f.write('# sensor index, then mean se for each of the 146 patches\n')
        for s in PATCH_SENSORS:
            vals = []
            for p in range(146):
                vals += list(mean_se([r[s][p] for r in runs]))
            f.write(f'{s} ' + ' '.join(f'{v:.4e}' for v in vals) + '\n')
    print(f'{len(runs)} runs combined from {pattern}')


if __name__ == '__main__':
    main()
