#!/usr/bin/env python3
"""`solstice annual` against RADIANCE's matrix pipeline on the sample office (issue 5 acceptance).

    python3 bench/annual/radiance_pipeline.py radiance [--case plain|blinds|all] [--ab 6] [--ad 4096]
                                              [--lw 1e-5] [--tag NAME]
    python3 bench/annual/radiance_pipeline.py solstice [--case ...] [--samples 256,1024,4096]
                                              [--seeds 1,2] [--extra "-ab 6"]
    python3 bench/annual/radiance_pipeline.py compare  [--write-data]

Scene: samples/office/materials.rad + office.rad (case "plain"), + blinds.rad after office.rad
(case "blinds"); sensors samples/office/grid.pts (160, upward, 0.8 m); weather
samples/office/weather/USA_NC_Greensboro.723170_TMY3.epw. RADIANCE 6.0a from the project's .venv
(pyradiance) or SOLSTICE_RADIANCE. Python 3 stdlib only.

RADIANCE side ("radiance", per case, in bench/out/annual/radiance_pipeline/CASE/):
  skydome.rad     void glow skyglow 0 0 4 1 1 1 0 / skyglow source skydome 0 0 4 0 0 1 360
                  (one glow for sky and ground: reinhart.cal's bin 0 is every Dz < 0 direction)
  (a) 2-phase     gendaymtx -m 1 EPW > sky_m1.mtx
                  rcontrib -n 2 -I+ -ab AB -ad AD -lw LW -aa 0 -faf -e MF:1 -f reinhart.cal
                           -b rbin -bn Nrbins -m skyglow total.oct < grid.pts > dc_total.mtx
                  dctimestep dc_total.mtx sky_m1.mtx | rmtxop -fa -c 47.4 119.9 11.6 - > ill_2ph.mtx
  (b) direct sun  suns_m6.rad: one `void light solar 0 0 3 1e6 1e6 1e6` and, per Reinhart MF 6
                  patch p (5185), `solar source sunP 0 0 4 dx dy dz 0.533` toward its centre
                  gendaymtx -5 0.533 -d -m 6 -of EPW > sun_m6.mtx          (S_sun)
                  rcontrib -n 2 -I+ -ab 0 -dc 1 -dt 0 -dj 0 -faf -e MF:6 -f reinhart.cal
                           -b rbin -bn Nrbins -m solar sun.oct < grid.pts > cds.mtx   (C_ds)
                  dctimestep cds.mtx sun_m6.mtx | rmtxop -fa -c ... - > ill_sun.mtx  (ASE input)
      five-phase  black.oct: the scene with every plastic/metal black (glass kept) + skydome
                  gendaymtx -d -m 1 EPW > skyd_m1.mtx                      (S_d)
                  rcontrib -n 2 -I+ -ab 1 -ad AD -lw LW -aa 0 -faf -e MF:1 ... -m skyglow
                           black.oct < grid.pts > dc_direct.mtx            (DC_direct)
                  dctimestep dc_direct.mtx skyd_m1.mtx | rmtxop ... > ill_dd.mtx
                  total_5ph = ill_2ph - ill_dd + ill_sun                   (in Python)
  Each command's wall time goes to timings.json (with the load average).

Solstice side ("solstice"): `solstice annual materials.rad office.rad [blinds.rad] --points grid.pts
  --weather EPW --out DIR --hourly --samples N --seed S [EXTRA]` with the binary of
  $CARGO_TARGET_DIR (default /work/target-annualval)/release/solstice, timed whole.

"compare": metrics from every hourly matrix with the same rules as solstice::annual::metrics
  (occupied = hour index 8..17 of each day, 3,650 h; DA: E >= 300; cDA; UDI 100..3000 inclusive;
  sDA: % sensors with DA >= 50; ASE: % sensors with > 1000 lx direct sun for >= 250 occupied h),
  and the differences of each Solstice run to the RADIANCE references. --write-data stores the
  small reference data in tests/data/annual/radiance_pipeline/.
"""
import argparse
import glob
import json
import math
import os
import re
import shlex
import subprocess
import sys
import time

from radiance_env import EPW, OFFICE, ROOT, SKYDOME, log, setup_radiance

GRID = os.path.join(OFFICE, 'grid.pts')
OUT = os.path.join(ROOT, 'bench', 'out', 'annual', 'radiance_pipeline')
DATA = os.path.join(ROOT, 'tests', 'data', 'annual', 'radiance_pipeline')
CASES = {
    'plain': ['materials.rad', 'office.rad'],
    'blinds': ['materials.rad', 'office.rad', 'blinds.rad'],
}
TNAZ = [30, 30, 24, 24, 18, 12, 6]
LUX = '-c 47.4 119.9 11.6'


def loadavg():
    with open('/proc/loadavg') as f:
        return ' '.join(f.read().split()[:3])


def sh(cmd, cwd, timings, key):
    """Runs a shell command in cwd, records its wall time under key."""
    load0 = loadavg()
    t0 = time.time()
    r = subprocess.run(cmd, shell=True, cwd=cwd, stderr=subprocess.PIPE, text=True)
    dt = time.time() - t0
    if r.returncode != 0:
        sys.stderr.write(r.stderr)
        raise SystemExit(f'failed ({r.returncode}): {cmd}')
    timings[key] = {'s': round(dt, 2), 'load_before': load0, 'load_after': loadavg(), 'cmd': cmd}
    log(f'  {dt:8.1f} s  {key}: {cmd}')
    return dt


# ---------------------------------------------------------------------------------------------
# Scene helpers
# ---------------------------------------------------------------------------------------------

def rad_tokens(text):
    out = []
    for line in text.splitlines():
        line = line.split('#', 1)[0]
        out.extend(line.split())
    return out


def blacken(text):
    """The same primitives with every plastic/metal/trans reflectance set to 0 (glass kept)."""
    t = rad_tokens(text)
    i, prims = 0, []
    while i < len(t):
        mod, typ, name = t[i:i + 3]
        i += 3
        n1 = int(t[i]); s = t[i + 1:i + 1 + n1]; i += 1 + n1
        n2 = int(t[i]); ints = t[i + 1:i + 1 + n2]; i += 1 + n2
        n3 = int(t[i]); reals = t[i + 1:i + 1 + n3]; i += 1 + n3
        if typ in ('plastic', 'metal', 'trans', 'plastic2', 'metal2'):
            reals = ['0'] * n3
        prims.append(f'{mod} {typ} {name}\n{n1} {" ".join(s)}\n{n2} {" ".join(ints)}\n{n3} {" ".join(reals)}\n')
    return '\n'.join(prims)


def reinhart_centres(mf):
    """Unit vectors toward the sky-patch centres of reinhart.cal / gendaymtx -m MF (no ground)."""
    alpha = 90.0 / (7 * mf + 0.5)
    dirs = []
    for r in range(7 * mf):
        n = mf * TNAZ[r // mf]
        h = math.radians((r + 0.5) * alpha)
        for i in range(n):
            a = math.radians(360.0 * i / n)
            dirs.append((math.cos(h) * math.sin(a), math.cos(h) * math.cos(a), math.sin(h)))
    dirs.append((0.0, 0.0, 1.0))
    return dirs


def sun_file(mf=6):
    lines = ['# one light source per Reinhart MF %d sky patch centre (radiance_pipeline.py)' % mf,
             'void light solar\n0\n0\n3 1e6 1e6 1e6\n']
    for p, (x, y, z) in enumerate(reinhart_centres(mf)):
        lines.append(f'solar source sun{p + 1}\n0\n0\n4 {x:.7f} {y:.7f} {z:.7f} 0.533\n')
    return '\n'.join(lines)


# ---------------------------------------------------------------------------------------------
# Matrix files (RADIANCE ascii / float / double, with header)
# ---------------------------------------------------------------------------------------------

def read_matrix(path):
    """(nrows, ncols, ncomp, flat values) of a RADIANCE matrix file with header."""
    from array import array
    with open(path, 'rb') as f:
        head = {}
        first = f.readline()
        if not first.startswith(b'#?RADIANCE'):
            raise SystemExit(f'{path}: no RADIANCE header')
        while True:
            line = f.readline()
            if not line.strip():
                break
            m = re.match(rb'\s*(\w+)=\s*(\S+)', line)
            if m:
                head[m.group(1).decode()] = m.group(2).decode()
        body = f.read()
    ncomp = int(head.get('NCOMP', 1))
    ncols = int(head['NCOLS'])
    fmt = head.get('FORMAT', 'ascii')
    if fmt == 'ascii':
        v = array('d', map(float, body.split()))
    elif fmt in ('float', 'double'):
        v = array('f' if fmt == 'float' else 'd')
        v.frombytes(body[:len(body) - len(body) % v.itemsize])
        if (head.get('BigEndian', '0') == '1') != (sys.byteorder == 'big'):
            v.byteswap()
    else:
        raise SystemExit(f'{path}: format {fmt}')
    nrows = int(head['NROWS']) if 'NROWS' in head else len(v) // (ncols * ncomp)
    return nrows, ncols, ncomp, v


def lux_rows(path):
    """Rows (sensors) of lux values of a sensors x hours matrix: NCOMP 1 is lux already, NCOMP 3 is
    W/m2 RGB (179 * (0.265 R + 0.670 G + 0.065 B))."""
    nrows, ncols, ncomp, v = read_matrix(path)
    if ncomp == 1:
        return [list(v[r * ncols:(r + 1) * ncols]) for r in range(nrows)]
    rows = []
    for r in range(nrows):
        o = 3 * r * ncols
        rows.append([47.4 * v[o + 3 * c] + 119.9 * v[o + 3 * c + 1] + 11.6 * v[o + 3 * c + 2] for c in range(ncols)])
    return rows


# ---------------------------------------------------------------------------------------------
# RADIANCE pipeline
# ---------------------------------------------------------------------------------------------

def run_radiance(args):
    setup_radiance()
    tag = args.tag or f'ab{args.ab}_ad{args.ad}'
    for case in case_list(args.case):
        d = os.path.join(getattr(args, 'outdir', '') or OUT, case)
        os.makedirs(d, exist_ok=True)
        tfile = os.path.join(d, f'timings_{tag}.json')
        timings = json.load(open(tfile)) if os.path.exists(tfile) else {}
        log(f'RADIANCE, case {case}, {tag}:')
        files = [os.path.join(OFFICE, f) for f in CASES[case]]
        with open(os.path.join(d, 'skydome.rad'), 'w') as f:
            f.write(SKYDOME)
        with open(os.path.join(d, 'black.rad'), 'w') as f:
            f.write('# the scene of this case with every plastic/metal black, glass kept\n')
            f.write('\n'.join(blacken(open(p).read()) for p in files))
        with open(os.path.join(d, 'suns_m6.rad'), 'w') as f:
            f.write(sun_file(6))
        scene = ' '.join(shlex.quote(p) for p in files)
        sh(f'oconv {scene} skydome.rad > total.oct', d, timings, 'oconv_total')
        sh('oconv black.rad skydome.rad > black.oct', d, timings, 'oconv_black')
        sh('oconv black.rad suns_m6.rad > sun.oct', d, timings, 'oconv_sun')
        # Sky matrices (weather-only; the same for every case, cheap).
        if not os.path.exists(os.path.join(d, 'sky_m1.mtx')):
            sh(f'gendaymtx -m 1 {shlex.quote(EPW)} > sky_m1.mtx 2>/dev/null', d, timings, 'gendaymtx_m1')
            sh(f'gendaymtx -d -m 1 {shlex.quote(EPW)} > skyd_m1.mtx 2>/dev/null', d, timings, 'gendaymtx_d_m1')
            sh(f'gendaymtx -5 0.533 -d -m 6 -of {shlex.quote(EPW)} > sun_m6.mtx 2>/dev/null', d, timings,
               'gendaymtx_5_m6')
        rc = f'rcontrib -n 2 -I+ -aa 0 -faf'
        pts = shlex.quote(GRID)
        # (a) total daylight coefficients and the 2-phase product.
        sh(f'{rc} -ab {args.ab} -ad {args.ad} -lw {args.lw} -e MF:1 -f reinhart.cal -b rbin -bn Nrbins '
           f'-m skyglow total.oct < {pts} > dc_total_{tag}.mtx', d, timings, 'rcontrib_total')
        sh(f'dctimestep dc_total_{tag}.mtx sky_m1.mtx | rmtxop -fa {LUX} - > ill_2ph_{tag}.mtx', d, timings,
           'dctimestep_2ph')
        # (b) the five-phase direct sun (ASE), and the direct sky part to swap out of the total.
        if not os.path.exists(os.path.join(d, 'ill_sun.mtx')):
            sh(f'{rc} -ab 0 -dc 1 -dt 0 -dj 0 -ds 0 -e MF:6 -f reinhart.cal -b rbin -bn Nrbins -m solar '
               f'sun.oct < {pts} > cds.mtx', d, timings, 'rcontrib_cds')
            sh(f'dctimestep cds.mtx sun_m6.mtx | rmtxop -fa {LUX} - > ill_sun.mtx', d, timings, 'dctimestep_sun')
        sh(f'{rc} -ab 1 -ad {args.ad} -lw {args.lw} -e MF:1 -f reinhart.cal -b rbin -bn Nrbins '
           f'-m skyglow black.oct < {pts} > dc_direct_{tag}.mtx', d, timings, 'rcontrib_direct')
        sh(f'dctimestep dc_direct_{tag}.mtx skyd_m1.mtx | rmtxop -fa {LUX} - > ill_dd_{tag}.mtx', d, timings,
           'dctimestep_dd')
        timings['_settings'] = {'ab': args.ab, 'ad': args.ad, 'lw': args.lw, 'load_end': loadavg(),
                                'date': time.strftime('%Y-%m-%dT%H:%M:%SZ', time.gmtime())}
        with open(tfile, 'w') as f:
            json.dump(timings, f, indent=1)


def true_sun(args):
    """(b') RADIANCE's direct sun at each hour's true position, to check (b) and Solstice's direct
    sun apart: gendaymtx -D writes one `light solar<minute of year>` (radiance DNI/(179 Omega)) per
    sun-up hour; rcontrib -V+ -ab 0 (centre of the disc: -dj 0) gives each one's irradiance."""
    setup_radiance()
    for case in case_list(args.case):
        d = os.path.join(getattr(args, 'outdir', '') or OUT, case)
        timings = {}
        rc = 'rcontrib -n 2 -I+ -aa 0 -faa'
        pts = shlex.quote(GRID)
        # gendaymtx -D writes one `light solar<minute of year>` per sun-up hour (DNI-scaled radiance).
        if not os.path.exists(os.path.join(d, 'ill_sun_true.mtx')):
            sh(f'gendaymtx -D suns_true.rad -M suns_true.mod -m 1 {shlex.quote(EPW)} > /dev/null 2>&1', d, timings,
               'gendaymtx_D')
            sh('oconv black.rad suns_true.rad > sun_true.oct', d, timings, 'oconv_sun_true')
            sh(f'{rc} -h -V+ -ab 0 -dc 1 -dt 0 -dj 0 -ds 0 -M suns_true.mod sun_true.oct '
               f'< {pts} > sun_true.txt', d, timings, 'rcontrib_sun_true')
            mods = [int(m.strip()[len('solar'):]) // 60 for m in open(os.path.join(d, 'suns_true.mod')) if m.strip()]
            rows = []
            for line in open(os.path.join(d, 'sun_true.txt')):
                v = [float(x) for x in line.split()]
                if not v:
                    continue
                r = [0.0] * 8760
                for j, h in enumerate(mods):
                    r[h] = 179.0 * (0.265 * v[3 * j] + 0.670 * v[3 * j + 1] + 0.065 * v[3 * j + 2])
                rows.append(r)
            write_lux_matrix(os.path.join(d, 'ill_sun_true.mtx'), rows,
                             'radiance_pipeline.py: rcontrib -V+ -ab 0 on the gendaymtx -D suns (true positions)')
        with open(os.path.join(d, 'timings_truesun.json'), 'w') as f:
            json.dump(timings, f, indent=1)


def direct_hq(args):
    """A less noisy DC_direct for the averaged references: rcontrib -ab 1 -ad 65536 in the blackened
    scene (its noise would otherwise dominate the hourly five-phase subtraction at sunny hours);
    written as ill_dd_TAG.mtx for each TAG in --tags (comma list)."""
    setup_radiance()
    for case in case_list(args.case):
        d = os.path.join(OUT, case)
        timings = {}
        sh(f'rcontrib -n 2 -I+ -aa 0 -faf -ab 1 -ad 65536 -lw 1e-5 -e MF:1 -f reinhart.cal -b rbin -bn Nrbins '
           f'-m skyglow black.oct < {shlex.quote(GRID)} > dc_direct_hq.mtx', d, timings, 'rcontrib_direct')
        sh(f'dctimestep dc_direct_hq.mtx skyd_m1.mtx | rmtxop -fa {LUX} - > ill_dd_hq.mtx', d, timings, 'dctimestep_dd')
        for tag in args.tags.split(','):
            if os.path.exists(os.path.join(d, f'ill_2ph_{tag}.mtx')):
                with open(os.path.join(d, 'ill_dd_hq.mtx'), 'rb') as a, open(os.path.join(d, f'ill_dd_{tag}.mtx'), 'wb') as b:
                    b.write(a.read())
                tf = os.path.join(d, f'timings_{tag}.json')
                t = json.load(open(tf))
                t.update(timings)
                json.dump(t, open(tf, 'w'), indent=1)
                log(f'  {case}: ill_dd_{tag}.mtx = ill_dd_hq.mtx')


def import_dc(args):
    """A higher-quality 2-/5-phase reference for case plain from independent rcontrib runs of the
    total coefficients (tests/data/annual/make_reference.sh: -ab 8 -ad 4096 -lw 1e-6, same sky
    dome, header-less ascii): their mean becomes dc_total_TAG.mtx, then the same dctimestep as (a);
    DC_direct (-ab 1) and the sun are those of the main run (they do not depend on -ab)."""
    setup_radiance()
    files = sorted(f for g in args.runs.split(',') for f in glob.glob(g) if f.endswith('.txt'))
    if not files:
        raise SystemExit(f'no runs match {args.runs}')
    tag = args.tag or f'ab8x{len(files)}'
    d = os.path.join(OUT, 'plain')
    acc = None
    for p in files:
        v = [float(x) for x in open(p).read().split()]
        acc = v if acc is None else [a + b for a, b in zip(acc, v)]
    acc = [a / len(files) for a in acc]
    ncols = 146
    nrows = len(acc) // (3 * ncols)
    with open(os.path.join(d, f'dc_total_{tag}.mtx'), 'w') as f:
        f.write('#?RADIANCE\nradiance_pipeline.py import-dc: mean of %d rcontrib runs\n' % len(files))
        f.write(f'NROWS={nrows}\nNCOLS={ncols}\nNCOMP=3\nFORMAT=ascii\n\n')
        for r in range(nrows):
            f.write('\t'.join('%.7e' % x for x in acc[r * 3 * ncols:(r + 1) * 3 * ncols]) + '\n')
    timings = {}
    secs = []
    log_path = os.path.join(os.path.dirname(files[0]), 'runs.log')
    cmd = ''
    if os.path.exists(log_path):
        for line in open(log_path):
            parts = line.rstrip('\n').split('\t')
            if os.path.join(os.path.dirname(files[0]), parts[0]) in files:
                secs.append(float(parts[1].split()[0]))
                cmd = parts[-1]
    timings['rcontrib_total'] = {'s': round(sum(secs), 1), 'runs': len(files), 'per_run_s': secs,
                                 'cmd': f'{len(files)} x ({cmd})'}
    sh(f'dctimestep dc_total_{tag}.mtx sky_m1.mtx | rmtxop -fa {LUX} - > ill_2ph_{tag}.mtx', d, timings,
       'dctimestep_2ph')
    base = os.path.join(d, 'ill_dd_ab6_ad4096.mtx')
    with open(base, 'rb') as src, open(os.path.join(d, f'ill_dd_{tag}.mtx'), 'wb') as dst:
        dst.write(src.read())
    timings['_settings'] = {'ab': 8, 'ad': 4096, 'lw': '1e-6', 'runs': len(files),
                            'note': 'the runs were made at another time and load: not a speed point'}
    with open(os.path.join(d, f'timings_{tag}.json'), 'w') as f:
        json.dump(timings, f, indent=1)


def write_lux_matrix(path, rows, info):
    with open(path, 'w') as f:
        f.write(f'#?RADIANCE\n{info}\nNROWS={len(rows)}\nNCOLS={len(rows[0])}\nNCOMP=1\nFORMAT=ascii\n\n')
        for r in rows:
            f.write('\t'.join('%.7e' % x for x in r) + '\n')


def average_runs(args):
    """Mean of the hourly results of independent RADIANCE runs (tags TAG_r1, TAG_r2, ...) of a case:
    dctimestep is linear in DC, so this is the product of the mean coefficients."""
    for case in case_list(args.case):
        d = os.path.join(OUT, case)
        tags = sorted(os.path.basename(p)[len('ill_2ph_'):-4] for p in glob.glob(os.path.join(d, f'ill_2ph_{args.tags}_r*.mtx')))
        if not tags:
            continue
        new = args.tag or f'{args.tags}x{len(tags)}'
        timings = {'rcontrib_total': {'s': 0.0, 'per_run_s': [], 'cmd': ''}, 'rcontrib_direct': {'s': 0.0, 'cmd': ''}}
        for kind in ('2ph', 'dd'):
            acc = None
            for t in tags:
                rows = lux_rows(os.path.join(d, f'ill_{kind}_{t}.mtx'))
                acc = rows if acc is None else [[a + b for a, b in zip(x, y)] for x, y in zip(acc, rows)]
            acc = [[a / len(tags) for a in r] for r in acc]
            write_lux_matrix(os.path.join(d, f'ill_{kind}_{new}.mtx'), acc,
                             f'radiance_pipeline.py average: mean of {", ".join(tags)}')
        for t in tags:
            tj = json.load(open(os.path.join(d, f'timings_{t}.json')))
            for k in ('rcontrib_total', 'rcontrib_direct'):
                timings[k]['s'] += tj[k]['s']
                timings[k]['cmd'] = f'{len(tags)} x ({tj[k]["cmd"]})'
            timings['rcontrib_total']['per_run_s'].append(tj['rcontrib_total']['s'])
            for k in tj:
                if k not in timings:
                    timings[k] = tj[k]
        timings['_settings'] = dict(tj['_settings'], runs=len(tags), tags=tags)
        with open(os.path.join(d, f'timings_{new}.json'), 'w') as f:
            json.dump(timings, f, indent=1)
        log(f'{case}: {new} = mean of {tags}')


# ---------------------------------------------------------------------------------------------
# Solstice runs
# ---------------------------------------------------------------------------------------------

def timing(args):
    """Wall-clock rounds on the same machine state: per round, Solstice at each --samples (seed
    100 + round) and the whole RADIANCE pipeline (sky matrices, coefficients, sun, products, and
    the true-position sun) from scratch in bench/out/annual/radiance_pipeline/timing/roundK/. The
    rounds' RADIANCE results also give the noise of one rcontrib run (pairs of rounds)."""
    rounds = [int(x) for x in args.rounds.split(',')] if ',' in args.rounds else range(1, int(args.rounds) + 1)
    for k in rounds:
        base = os.path.join(OUT, 'timing', f'round{k}')
        sargs = argparse.Namespace(**dict(vars(args), outdir=base, seeds=str(100 + k), extra='', force=False))
        run_solstice(sargs)
        rargs = argparse.Namespace(**dict(vars(args), outdir=base, tag=f'ab{args.ab}_ad{args.ad}'))
        run_radiance(rargs)
        true_sun(rargs)


def solstice_bin():
    t = os.environ.get('CARGO_TARGET_DIR', '/work/target-annualval')
    return os.path.join(t, 'release', 'solstice')


def run_solstice(args):
    exe = solstice_bin()
    for case in case_list(args.case):
        for n in [int(x) for x in args.samples.split(',')]:
            for seed in [int(x) for x in args.seeds.split(',')]:
                extra = args.extra.strip()
                name = f's{n}_seed{seed}' + (('_' + re.sub(r'[^A-Za-z0-9]+', '', extra)) if extra else '')
                d = os.path.join(getattr(args, 'outdir', '') or OUT, case, 'solstice', name)
                if os.path.exists(os.path.join(d, 'run.json')) and not args.force:
                    log(f'  have {case}/{name}')
                    continue
                os.makedirs(d, exist_ok=True)
                files = [os.path.join(OFFICE, f) for f in CASES[case]]
                cmd = [exe, 'annual', *shlex.split(extra), *files, '--points', GRID, '--weather', EPW, '--out', d,
                       '--hourly', '--samples', str(n), '--seed', str(seed), '--quiet']
                load0 = loadavg()
                t0 = time.time()
                r = subprocess.run(cmd, capture_output=True, text=True)
                dt = time.time() - t0
                if r.returncode != 0:
                    sys.stderr.write(r.stderr)
                    raise SystemExit(f'solstice failed: {shlex.join(cmd)}')
                info = {'s': round(dt, 2), 'load_before': load0, 'load_after': loadavg(),
                        'cmd': shlex.join(cmd).replace(ROOT + '/', ''), 'samples': n, 'seed': seed,
                        'extra': extra, 'metrics': json.loads(r.stdout)}
                with open(os.path.join(d, 'run.json'), 'w') as f:
                    json.dump(info, f, indent=1)
                log(f'  {dt:8.1f} s  solstice {case} {name} (load {load0})')


def run_components(args):
    """Solstice's direct-sun illuminance (and coefficients) per seed, by the ignored test
    `annual_pipeline::annual_components_driver` of tests/annual_pipeline.rs (build it with
    `cargo test --release --test integration --no-run`)."""
    t = os.environ.get('CARGO_TARGET_DIR', '/work/target-annualval')
    exes = [p for prof in ('release', 'debug') for p in glob.glob(os.path.join(t, prof, 'deps', 'integration-*'))
            if os.access(p, os.X_OK) and not p.endswith('.d')]
    if not exes:
        raise SystemExit('no integration test binary: cargo test --release --test integration --no-run')
    exe = max(exes, key=os.path.getmtime)
    for case in case_list(args.case):
        for seed in [int(x) for x in args.seeds.split(',')]:
            d = os.path.join(OUT, case, 'components', f'seed{seed}')
            if os.path.exists(os.path.join(d, 'direct_sun.mtx')) and not args.force:
                continue
            env = dict(os.environ, ANNUAL_DRIVER_OUT=d, CASE=case, SEED=str(seed), SAMPLES=args.samples.split(',')[-1])
            t0 = time.time()
            subprocess.run([exe, '--ignored', '--exact', 'annual_pipeline::annual_components_driver', '--nocapture'], env=env,
                           check=True, capture_output=True)
            log(f'  {time.time() - t0:6.1f} s  components {case} seed {seed}')


# ---------------------------------------------------------------------------------------------
# Metrics and comparison
# ---------------------------------------------------------------------------------------------

OCC = [h for h in range(8760) if 8 <= h % 24 < 18]


def metrics(total, direct=None):
    """Per-sensor and summary metrics of sensors x 8760 lux rows (solstice's rules)."""
    n = len(OCC)
    da, cda, lo, mid, up = [], [], [], [], []
    for row in total:
        e = [row[h] for h in OCC]
        da.append(100.0 * sum(1 for x in e if x >= 300.0) / n)
        cda.append(100.0 * sum(min(1.0, x / 300.0) for x in e) / n)
        lo.append(100.0 * sum(1 for x in e if x < 100.0) / n)
        up.append(100.0 * sum(1 for x in e if x > 3000.0) / n)
        mid.append(100.0 - lo[-1] - up[-1])
    ns = len(total)
    out = {'da': da, 'cda': cda, 'udi_low': lo, 'udi_mid': mid, 'udi_up': up,
           'sda': 100.0 * sum(1 for x in da if x >= 50.0) / ns, 'da_mean': sum(da) / ns,
           'cda_mean': sum(cda) / ns, 'udi': [sum(lo) / ns, sum(mid) / ns, sum(up) / ns]}
    if direct is not None:
        out['ase_hours'] = [sum(1 for h in OCC if row[h] > 1000.0) for row in direct]
        out['ase'] = 100.0 * sum(1 for x in out['ase_hours'] if x >= 250) / ns
    return out


def hourly_diff(ours, ref, floors=(0.0, 50.0)):
    """Over occupied hours and the cells where either value is above floor: aggregate bias % (sum
    of differences / sum of ref), RMS % (RMS of the differences / mean ref), and the range of the
    per-sensor bias (sum of differences / sum of ref of each sensor)."""
    out = {}
    for floor in floors:
        sd = sd2 = sb = 0.0
        cnt = 0
        per = []
        for a, b in zip(ours, ref):
            psd = psb = 0.0
            for h in OCC:
                y = b[h]
                x = a[h]
                if y > floor or x > floor:
                    d = x - y
                    psd += d
                    psb += y
                    sd2 += d * d
                    cnt += 1
            sd += psd
            sb += psb
            per.append(100.0 * psd / psb if psb > 0 else 0.0)
        r = {'bias_pct': 100.0 * sd / sb, 'rms_pct': 100.0 * math.sqrt(sd2 / cnt) / (sb / cnt),
             'sensor_bias_min_pct': min(per), 'sensor_bias_max_pct': max(per),
             'sensor_bias_rms_pct': math.sqrt(sum(x * x for x in per) / len(per))}
        out[floor] = r
    return out


def case_list(c):
    return list(CASES) if c == 'all' else [c]


def radiance_tags(case, wanted=''):
    d = os.path.join(OUT, case)
    tags = sorted(os.path.basename(p)[len('ill_2ph_'):-4] for p in glob.glob(os.path.join(d, 'ill_2ph_*.mtx')))
    if wanted:
        return [t for t in wanted.split(',') if t in tags]
    return [t for t in tags if not re.search(r'_r\d+$', t)]


def load_radiance(case, wanted=''):
    """RADIANCE hourly lux of a case: {'2ph_TAG', '5ph_TAG', '5pt_TAG': total} and, per key, the
    direct sun that goes with it (5ph: the MF 6 patch-centre sun of gendaymtx -5; 5pt: the sun at
    its true position, gendaymtx -D; 2ph: the 5ph one, for ASE)."""
    d = os.path.join(OUT, case)
    refs, suns = {}, {}
    sun = lux_rows(os.path.join(d, 'ill_sun.mtx'))
    p = os.path.join(d, 'ill_sun_true.mtx')
    sun_true = lux_rows(p) if os.path.exists(p) else None
    for tag in radiance_tags(case, wanted):
        two = lux_rows(os.path.join(d, f'ill_2ph_{tag}.mtx'))
        refs['2ph_' + tag], suns['2ph_' + tag] = two, sun
        dd = os.path.join(d, f'ill_dd_{tag}.mtx')
        if os.path.exists(dd):
            diffuse = minus(two, lux_rows(dd))
            refs['5ph_' + tag] = [[a + b for a, b in zip(x, y)] for x, y in zip(diffuse, sun)]
            suns['5ph_' + tag] = sun
            if sun_true is not None:
                refs['5pt_' + tag] = [[a + b for a, b in zip(x, y)] for x, y in zip(diffuse, sun_true)]
                suns['5pt_' + tag] = sun_true
    return refs, suns


def radiance_seconds(d, key):
    tk = key.split('_', 1)[1]
    t = json.load(open(os.path.join(d, f'timings_{tk}.json')))
    if key.startswith('2ph'):
        names = ('gendaymtx_m1', 'rcontrib_total', 'dctimestep_2ph')
    elif key.startswith('5pt'):
        names = ('gendaymtx_m1', 'gendaymtx_d_m1', 'rcontrib_total', 'dctimestep_2ph', 'rcontrib_direct',
                 'dctimestep_dd')
        p = os.path.join(d, 'timings_truesun.json')
        extra = json.load(open(p)) if os.path.exists(p) else {}
        return sum(t[x]['s'] for x in names if x in t) + sum(v['s'] for v in extra.values()), dict(t, **extra)
    else:
        names = [x for x in t if not x.startswith('_') and not x.startswith('oconv') and 'sun_true' not in x
                 and x != 'gendaymtx_D']
    return sum(t[x]['s'] for x in names if x in t), t


def minus(a, b):
    return [[x - y for x, y in zip(r, q)] for r, q in zip(a, b)]


def ase_hours(direct):
    return [sum(1 for h in OCC if row[h] > 1000.0) for row in direct]


def diff_entry(ours, om, ref, rm, ours_direct=None, ref_direct=None):
    """Differences of one result (hourly lux, metrics) to a reference."""
    hd = hourly_diff(ours, ref)
    e = {'bias_pct': hd[0.0]['bias_pct'], 'rms_pct': hd[0.0]['rms_pct'], 'bias50_pct': hd[50.0]['bias_pct'],
         'rms50_pct': hd[50.0]['rms_pct'], 'sensor_bias_min_pct': hd[0.0]['sensor_bias_min_pct'],
         'sensor_bias_max_pct': hd[0.0]['sensor_bias_max_pct'],
         'd_sda': om['sda'] - rm['sda'],
         'da_max_abs': max(abs(a - b) for a, b in zip(om['da'], rm['da'])),
         'da_rms': math.sqrt(sum((a - b) ** 2 for a, b in zip(om['da'], rm['da'])) / len(rm['da'])),
         'da_mean_diff': sum(a - b for a, b in zip(om['da'], rm['da'])) / len(rm['da']),
         'd_da_mean': om['da_mean'] - rm['da_mean'],
         'd_udi': [a - b for a, b in zip(om['udi'], rm['udi'])]}
    if 'ase_hours' in om:
        e['d_ase'] = om['ase'] - rm['ase']
        e['ase_hours_max_abs'] = max(abs(a - b) for a, b in zip(om['ase_hours'], rm['ase_hours']))
        e['ase_hours_mean_diff'] = sum(a - b for a, b in zip(om['ase_hours'], rm['ase_hours'])) / len(rm['da'])
    if ours_direct is not None and ref_direct is not None:
        # The part without the direct sun: sky, ground and the interreflected sun.
        dd = hourly_diff(minus(ours, ours_direct), minus(ref, ref_direct))
        e['nosun_bias_pct'] = dd[0.0]['bias_pct']
        e['nosun_rms_pct'] = dd[0.0]['rms_pct']
        e['nosun_sensor_bias_min_pct'] = dd[0.0]['sensor_bias_min_pct']
        e['nosun_sensor_bias_max_pct'] = dd[0.0]['sensor_bias_max_pct']
        e['nosun_sensor_bias_rms_pct'] = dd[0.0]['sensor_bias_rms_pct']
        sd = hourly_diff(ours_direct, ref_direct)
        e['sun_bias_pct'] = sd[0.0]['bias_pct']
        e['sun_rms_pct'] = sd[0.0]['rms_pct']
    return e


def compare(args):
    report = {}
    for case in case_list(args.case):
        d = os.path.join(OUT, case)
        if not os.path.exists(os.path.join(d, 'ill_sun.mtx')):
            continue
        refs, suns = load_radiance(case, args.refs)
        rm = {k: metrics(v, suns[k]) for k, v in refs.items()}
        five = [k for k in refs if k.startswith('5ph')]
        primary = args.ref if args.ref in refs else max(five, key=lambda k: radiance_seconds(d, k)[0])
        rep = {'primary': primary, 'radiance': {}, 'solstice': {}, 'direct_sun': {}}
        log(f'\n== case {case}: reference {primary} ==')
        for k, m in rm.items():
            secs, t = radiance_seconds(d, k)
            rep['radiance'][k] = {'sda': m['sda'], 'ase': m['ase'], 'da_mean': m['da_mean'], 'udi': m['udi'],
                                  'cda_mean': m['cda_mean'], 'wall_s': round(secs, 1), 'settings': t.get('_settings')}
            if k != primary:
                rep['radiance'][k]['vs'] = diff_entry(refs[k], m, refs[primary], rm[primary], suns[k], suns[primary])
            log(f'RADIANCE {k:20s} sDA {m["sda"]:5.1f}  ASE {m["ase"]:5.1f}  DA mean {m["da_mean"]:6.2f}  '
                f'cDA {m["cda_mean"]:6.2f}  UDI {m["udi"][0]:.1f}/{m["udi"][1]:.1f}/{m["udi"][2]:.1f}  ({secs:.1f} s)'
                + (f'  vs ref: bias {rep["radiance"][k]["vs"]["bias_pct"]:+.2f} % no-sun bias '
                   f'{rep["radiance"][k]["vs"]["nosun_bias_pct"]:+.2f} % RMS {rep["radiance"][k]["vs"]["nosun_rms_pct"]:.2f} % '
                   f'DA max {rep["radiance"][k]["vs"]["da_max_abs"]:.2f}'
                   if k != primary else ''))
        runs = sorted(glob.glob(os.path.join(d, 'solstice', '*', 'run.json')))
        runs += sorted(glob.glob(os.path.join(OUT, 'timing', 'round*', case, 'solstice', '*', 'run.json')))
        for run in runs:
            name = os.path.basename(os.path.dirname(run))
            if '/timing/' in run:
                name = run.split('/timing/')[1].split('/')[0] + '_' + name
            info = json.load(open(run))
            ours = lux_rows(os.path.join(os.path.dirname(run), 'illuminance.mtx'))
            om = metrics(ours)
            rows = [l.split(',') for l in open(os.path.join(os.path.dirname(run), 'sensors.csv')).read().split('\n')[1:] if l]
            own = info['metrics']
            om['ase_hours'] = [int(r[6]) for r in rows]
            om['ase'] = own['ase']
            comp = os.path.join(d, 'components', f'seed{info["seed"]}', 'direct_sun.mtx')
            ours_direct = lux_rows(comp) if os.path.exists(comp) and not info['extra'] else None
            entry = {'wall_s': info['s'], 'load': info['load_before'], 'cmd': info['cmd'], 'samples': info['samples'],
                     'seed': info['seed'], 'extra': info['extra'], 'sda': own['sda'], 'ase': own['ase'],
                     'da_mean': own['da_mean'], 'sda_recomputed': metrics(ours)['sda'], 'vs': {}}
            for k in refs:
                entry['vs'][k] = diff_entry(ours, om, refs[k], rm[k], ours_direct, suns[k])
            rep['solstice'][name] = entry
            for k in (primary, primary.replace('5ph', '5pt')):
                v = entry['vs'].get(k)
                if v is None:
                    continue
                log(f'{name:20s} {info["s"]:6.1f} s  sDA {own["sda"]:5.1f} ({v["d_sda"]:+.1f})  '
                    f'ASE {own["ase"]:5.1f} ({v["d_ase"]:+.1f})  bias {v["bias_pct"]:+.2f} %  RMS {v["rms_pct"]:.1f} %  '
                    + (f'no-sun bias {v["nosun_bias_pct"]:+.2f} % RMS {v["nosun_rms_pct"]:.2f} % sensor rms '
                       f'{v["nosun_sensor_bias_rms_pct"]:.2f} %  ' if 'nosun_rms_pct' in v else '')
                    + f'DA max|d| {v["da_max_abs"]:.2f} rms {v["da_rms"]:.2f}  ASEh max|d| {v["ase_hours_max_abs"]}  [{k[:3]}]')
        rep['radiance_rounds'] = {}
        for rd in sorted(glob.glob(os.path.join(OUT, 'timing', 'round*', case))):
            for p2 in sorted(glob.glob(os.path.join(rd, 'ill_2ph_*.mtx'))):
                tag = os.path.basename(p2)[len('ill_2ph_'):-4]
                st = lux_rows(os.path.join(rd, 'ill_sun_true.mtx'))
                diffuse = minus(lux_rows(p2), lux_rows(os.path.join(rd, f'ill_dd_{tag}.mtx')))
                tot = [[a + b for a, b in zip(x, y)] for x, y in zip(diffuse, st)]
                key = primary.replace('5ph', '5pt')
                m = metrics(tot, st)
                v = diff_entry(tot, m, refs[key], rm[key], st, suns[key])
                t = json.load(open(os.path.join(rd, f'timings_{tag}.json')))
                v['wall_2ph_s'] = sum(t[x]['s'] for x in ('gendaymtx_m1', 'rcontrib_total', 'dctimestep_2ph'))
                v['wall_5ph_s'] = sum(t[x]['s'] for x in t if not x.startswith('_') and not x.startswith('oconv'))
                tt = json.load(open(os.path.join(rd, 'timings_truesun.json')))
                v['wall_5pt_s'] = v['wall_2ph_s'] + sum(t[x]['s'] for x in ('gendaymtx_d_m1', 'rcontrib_direct', 'dctimestep_dd')) \
                    + sum(x['s'] for x in tt.values())
                v['rcontrib_total_s'] = t['rcontrib_total']['s']
                v['load'] = t['rcontrib_total']['load_before']
                v['sda'], v['ase'] = m['sda'], m['ase']
                name = os.path.basename(os.path.dirname(rd)) + '_' + tag
                rep['radiance_rounds'][name] = v
                log(f'RADIANCE {name:22s} rcontrib {v["rcontrib_total_s"]:5.1f} s 2ph {v["wall_2ph_s"]:5.1f} s 5ph '
                    f'{v["wall_5ph_s"]:5.1f} s  sDA {m["sda"]:5.1f} ({v["d_sda"]:+.1f})  no-sun bias {v["nosun_bias_pct"]:+.2f} % '
                    f'sensor rms {v["nosun_sensor_bias_rms_pct"]:.2f} %  DA max|d| {v["da_max_abs"]:.2f} rms {v["da_rms"]:.2f}  [vs {key}]')
        direct = {'5ph': suns[primary]}
        if primary.replace('5ph', '5pt') in suns:
            direct['true'] = suns[primary.replace('5ph', '5pt')]
        for comp in sorted(glob.glob(os.path.join(d, 'components', 'seed*', 'direct_sun.mtx'))):
            direct['solstice_' + os.path.basename(os.path.dirname(comp))] = lux_rows(comp)
        hours = {k: ase_hours(v) for k, v in direct.items()}
        for a in direct:
            for b in ('5ph', 'true'):
                if a == b or b not in direct or (a == 'true' and b == '5ph'):
                    continue
                sd = hourly_diff(direct[a], direct[b])[0.0]
                v = rep['direct_sun'][f'{a} vs {b}'] = {
                    'bias_pct': sd['bias_pct'], 'rms_pct': sd['rms_pct'],
                    'sensor_bias_min_pct': sd['sensor_bias_min_pct'], 'sensor_bias_max_pct': sd['sensor_bias_max_pct'],
                    'ase': 100.0 * sum(1 for x in hours[a] if x >= 250) / len(hours[a]),
                    'ase_ref': 100.0 * sum(1 for x in hours[b] if x >= 250) / len(hours[b]),
                    'ase_hours_max_abs': max(abs(x - y) for x, y in zip(hours[a], hours[b])),
                    'ase_hours_mean_diff': sum(x - y for x, y in zip(hours[a], hours[b])) / len(hours[a])}
                log(f'direct sun {a} vs {b}: bias {v["bias_pct"]:+.2f} % RMS {v["rms_pct"]:.1f} % (sensor bias '
                    f'{v["sensor_bias_min_pct"]:+.1f} .. {v["sensor_bias_max_pct"]:+.1f} %)  ASE {v["ase"]:.1f} vs '
                    f'{v["ase_ref"]:.1f}  ASE hours max|d| {v["ase_hours_max_abs"]} mean {v["ase_hours_mean_diff"]:+.2f}')
        report[case] = rep
        if args.write_data:
            write_data(case, refs, rm, primary, suns)
    with open(os.path.join(OUT, 'compare.json'), 'w') as f:
        json.dump(report, f, indent=1)


def pair_stats(a, b, sun_a, sun_b):
    """Differences between two independent estimates: DA (max, RMS over sensors), sDA, and the
    per-sensor relative difference of the mean occupied illuminance without the direct sun."""
    ma, mb = metrics(a), metrics(b)
    da = [x - y for x, y in zip(ma['da'], mb['da'])]
    rel = []
    for ra, rb, sa, sb in zip(a, b, sun_a, sun_b):
        xa = sum(ra[h] - sa[h] for h in OCC)
        xb = sum(rb[h] - sb[h] for h in OCC)
        rel.append(100.0 * (xa / xb - 1.0))
    hd = hourly_diff(minus(a, sun_a), minus(b, sun_b))[0.0]
    return {'da_max_abs': max(abs(x) for x in da), 'da_rms': math.sqrt(sum(x * x for x in da) / len(da)),
            'd_sda': ma['sda'] - mb['sda'], 'nosun_mean_rel_rms_pct': math.sqrt(sum(x * x for x in rel) / len(rel)),
            'nosun_mean_rel_mean_pct': sum(rel) / len(rel), 'nosun_hourly_rms_pct': hd['rms_pct']}


def noise(args):
    """Noise of each estimate from independent pairs (RADIANCE: halves of the averaged rcontrib
    runs; Solstice: seeds), to read the Solstice-vs-RADIANCE differences against."""
    out = {}
    for case in case_list(args.case):
        d = os.path.join(OUT, case)
        sun_true = lux_rows(os.path.join(d, 'ill_sun_true.mtx'))
        res = {}

        def five_true(tags):
            acc = None
            for t in tags:
                r = minus(lux_rows(os.path.join(d, f'ill_2ph_{t}.mtx')), lux_rows(os.path.join(d, f'ill_dd_{t}.mtx')))
                acc = r if acc is None else [[x + y for x, y in zip(p, q)] for p, q in zip(acc, r)]
            return [[x / len(tags) + y for x, y in zip(p, q)] for p, q in zip(acc, sun_true)]
        halves = {'plain': (['ab8h1_r1'], ['ab8h2_r2']),
                  'blinds': (['ab8_ad4096_r1', 'ab8_ad4096_r2'], ['ab8_ad4096_r3', 'ab8_ad4096_r4'])}[case]
        if all(os.path.exists(os.path.join(d, f'ill_2ph_{t}.mtx')) for t in halves[0] + halves[1]):
            a, b = five_true(halves[0]), five_true(halves[1])
            res['radiance half vs half'] = pair_stats(a, b, sun_true, sun_true)
        rounds = sorted(glob.glob(os.path.join(OUT, 'timing', 'round*', case)))
        for i in range(0, len(rounds) - 1, 2):
            tots = []
            for rd in rounds[i:i + 2]:
                tag = os.path.basename(glob.glob(os.path.join(rd, 'ill_2ph_*.mtx'))[0])[len('ill_2ph_'):-4]
                diffuse = minus(lux_rows(os.path.join(rd, f'ill_2ph_{tag}.mtx')), lux_rows(os.path.join(rd, f'ill_dd_{tag}.mtx')))
                tots.append([[a + b for a, b in zip(x, y)] for x, y in zip(diffuse, sun_true)])
            names = [os.path.basename(os.path.dirname(r)) for r in rounds[i:i + 2]]
            res[f'radiance {tag} {names[0]} vs {names[1]}'] = pair_stats(tots[0], tots[1], sun_true, sun_true)
        runs = {}
        for run in glob.glob(os.path.join(d, 'solstice', '*', 'run.json')):
            info = json.load(open(run))
            if info['extra']:
                continue
            runs.setdefault(info['samples'], {})[info['seed']] = os.path.dirname(run)
        for n in sorted(runs):
            seeds = sorted(runs[n])
            for i in range(len(seeds) - 1):
                s1, s2 = seeds[i], seeds[i + 1]
                c1 = os.path.join(d, 'components', f'seed{s1}', 'direct_sun.mtx')
                c2 = os.path.join(d, 'components', f'seed{s2}', 'direct_sun.mtx')
                if not (os.path.exists(c1) and os.path.exists(c2)):
                    continue
                a = lux_rows(os.path.join(runs[n][s1], 'illuminance.mtx'))
                b = lux_rows(os.path.join(runs[n][s2], 'illuminance.mtx'))
                res[f'solstice {n} seed {s1} vs {s2}'] = pair_stats(a, b, lux_rows(c1), lux_rows(c2))
        for k, v in res.items():
            log(f'{case:6s} {k:34s} DA max|d| {v["da_max_abs"]:5.2f} rms {v["da_rms"]:4.2f}  dsDA {v["d_sda"]:+5.2f}  '
                f'no-sun mean per sensor: rms {v["nosun_mean_rel_rms_pct"]:.2f} % mean {v["nosun_mean_rel_mean_pct"]:+.2f} %  '
                f'no-sun hourly RMS {v["nosun_hourly_rms_pct"]:.2f} %')
        out[case] = res
    with open(os.path.join(OUT, 'noise.json'), 'w') as f:
        json.dump(out, f, indent=1)


def tables(args):
    """Markdown tables of compare.json and noise.json (BENCHMARKS.md §8 quotes them)."""
    c = json.load(open(os.path.join(OUT, 'compare.json')))
    nz = json.load(open(os.path.join(OUT, 'noise.json'))) if os.path.exists(os.path.join(OUT, 'noise.json')) else {}
    med = lambda v: sorted(v)[len(v) // 2] if len(v) % 2 else 0.5 * (sorted(v)[len(v) // 2 - 1] + sorted(v)[len(v) // 2])

    def cell(vals, fmt):
        if len(vals) == 1:
            return fmt.format(vals[0])
        return (fmt + ' [' + fmt + '…' + fmt + ']').format(med(vals), min(vals), max(vals))
    out = []
    for case, rep in c.items():
        p = rep['primary']
        pt = p.replace('5ph', '5pt')
        out.append(f'\n### Case {case}: reference {p} (sDA {rep["radiance"][p]["sda"]:.2f}, ASE {rep["radiance"][p]["ase"]:.2f})\n')
        out.append('| RADIANCE variant | wall s | sDA | ASE | DA mean | cDA | UDI low/mid/up |')
        out.append('|---|---:|---:|---:|---:|---:|---|')
        for k, v in rep['radiance'].items():
            out.append(f'| {k} | {v["wall_s"]} | {v["sda"]:.2f} | {v["ase"]:.2f} | {v["da_mean"]:.2f} | {v["cda_mean"]:.2f} | '
                       f'{v["udi"][0]:.1f}/{v["udi"][1]:.1f}/{v["udi"][2]:.1f} |')
        groups = {}
        for name, e in rep['solstice'].items():
            key = (e['samples'], e['extra'])
            groups.setdefault(key, []).append(e)
        out.append('')
        out.append('| run | n | wall s | bias % 5ph | bias % 5pt | RMS % 5ph | RMS % 5pt | no-sun bias % | no-sun RMS % | '
                   'sensor RMS % | ΔsDA | ΔASE | DA max\\|Δ\\| | DA RMS | DA mean Δ | ASE-h max\\|Δ\\| 5ph / true |')
        out.append('|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|')
        for (n, extra), es in sorted(groups.items(), key=lambda x: (x[0][1], x[0][0])):
            a = [e['vs'][p] for e in es]
            b = [e['vs'][pt] for e in es]
            g = lambda l, k: [x[k] for x in l if k in x]
            ns = g(b, 'nosun_bias_pct')
            row = [f'solstice {n}' + (f' `{extra}`' if extra else ''), str(len(es)), cell([e['wall_s'] for e in es], '{:.1f}'),
                   cell(g(a, 'bias_pct'), '{:+.2f}'), cell(g(b, 'bias_pct'), '{:+.2f}'), cell(g(a, 'rms_pct'), '{:.1f}'),
                   cell(g(b, 'rms_pct'), '{:.1f}'), cell(ns, '{:+.2f}') if ns else '–',
                   cell(g(b, 'nosun_rms_pct'), '{:.1f}') if ns else '–', cell(g(b, 'nosun_sensor_bias_rms_pct'), '{:.2f}') if ns else '–',
                   cell(g(a, 'd_sda'), '{:+.2f}'), cell(g(a, 'd_ase'), '{:+.2f}'), cell(g(a, 'da_max_abs'), '{:.1f}'),
                   cell(g(a, 'da_rms'), '{:.2f}'), cell(g(a, 'da_mean_diff'), '{:+.2f}'),
                   cell(g(a, 'ase_hours_max_abs'), '{}') + ' / ' + cell(g(b, 'ase_hours_max_abs'), '{}')]
            out.append('| ' + ' | '.join(row) + ' |')
        rr = rep.get('radiance_rounds', {})
        if rr:
            a = list(rr.values())
            g = lambda k: [x[k] for x in a]
            out.append('| RADIANCE ab6 -ad 4096 (timing rounds, vs ' + pt + ') | ' + str(len(a)) + ' | ' + cell(g('wall_2ph_s'), '{:.1f}')
                       + ' (2ph) | – | ' + cell(g('bias_pct'), '{:+.2f}') + ' | – | ' + cell(g('rms_pct'), '{:.1f}') + ' | '
                       + cell(g('nosun_bias_pct'), '{:+.2f}') + ' | ' + cell(g('nosun_rms_pct'), '{:.1f}') + ' | '
                       + cell(g('nosun_sensor_bias_rms_pct'), '{:.2f}') + ' | ' + cell(g('d_sda'), '{:+.2f}') + ' | '
                       + cell(g('d_ase'), '{:+.2f}') + ' | ' + cell(g('da_max_abs'), '{:.1f}') + ' | ' + cell(g('da_rms'), '{:.2f}')
                       + ' | ' + cell(g('da_mean_diff'), '{:+.2f}') + ' | – |')
        for k, v in rep['radiance'].items():
            if 'vs' in v and k.startswith(('5ph', '5pt', '2ph')):
                x = v['vs']
                out.append(f'| RADIANCE {k} (vs {p}) | 1 | {v["wall_s"]} | {x["bias_pct"]:+.2f} | – | {x["rms_pct"]:.1f} | – | '
                           f'{x.get("nosun_bias_pct", 0):+.2f} | {x.get("nosun_rms_pct", 0):.1f} | {x.get("nosun_sensor_bias_rms_pct", 0):.2f} | '
                           f'{x["d_sda"]:+.2f} | {x["d_ase"]:+.2f} | {x["da_max_abs"]:.1f} | {x["da_rms"]:.2f} | {x["da_mean_diff"]:+.2f} | '
                           f'{x["ase_hours_max_abs"]} |')
        out.append('')
        out.append('| direct sun | bias % | RMS % | per-sensor bias % | ASE | ASE ref | ASE-h max\\|Δ\\| | ASE-h mean Δ |')
        out.append('|---|---:|---:|---|---:|---:|---:|---:|')
        ds = rep['direct_sun']
        keys = ['5ph vs true'] + sorted(k for k in ds if k != '5ph vs true')
        grouped = {}
        for k in keys:
            if k not in ds:
                continue
            label = re.sub(r'seed\d+', 'seedN', k)
            grouped.setdefault(label, []).append(ds[k])
        for label, vs in grouped.items():
            g = lambda k: [x[k] for x in vs]
            out.append(f'| {label} ({len(vs)}) | {cell(g("bias_pct"), "{:+.2f}")} | {cell(g("rms_pct"), "{:.1f}")} | '
                       f'{min(g("sensor_bias_min_pct")):+.1f} … {max(g("sensor_bias_max_pct")):+.1f} | {cell(g("ase"), "{:.1f}")} | '
                       f'{cell(g("ase_ref"), "{:.1f}")} | {cell(g("ase_hours_max_abs"), "{}")} | {cell(g("ase_hours_mean_diff"), "{:+.2f}")} |')
        if case in nz:
            out.append('')
            out.append('| noise: independent pair | DA max\\|Δ\\| | DA RMS | ΔsDA | per-sensor no-sun mean RMS % | no-sun hourly RMS % |')
            out.append('|---|---:|---:|---:|---:|---:|')
            for k, v in nz[case].items():
                out.append(f'| {k} | {v["da_max_abs"]:.2f} | {v["da_rms"]:.2f} | {v["d_sda"]:+.2f} | {v["nosun_mean_rel_rms_pct"]:.2f} | '
                           f'{v["nosun_hourly_rms_pct"]:.1f} |')
        rr = rep.get('radiance_rounds', {})
        if rr:
            out.append('')
            out.append('| timing round | load | solstice s (samples) | RADIANCE rcontrib s | 2-phase s | five-phase s | true-sun 5ph s |')
            out.append('|---|---|---|---:|---:|---:|---:|')
            for name, v in sorted(rr.items(), key=lambda x: int(re.search(r'round(\d+)', x[0]).group(1))):
                rnd = name.split('_')[0]
                sol = sorted(((e['samples'], e['wall_s']) for k, e in rep['solstice'].items() if k.startswith(rnd + '_')))
                out.append(f'| {rnd} | {v["load"]} | ' + ', '.join(f'{w:.1f} ({n})' for n, w in sol)
                           + f' | {v["rcontrib_total_s"]:.1f} | {v["wall_2ph_s"]:.1f} | {v["wall_5ph_s"]:.1f} | {v["wall_5pt_s"]:.1f} |')
    text = '\n'.join(out) + '\n'
    with open(os.path.join(OUT, 'tables.md'), 'w') as f:
        f.write(text)
    print(text)


def write_data(case, refs, rm, primary, suns):
    """Small reference data for tests/annual_pipeline.rs: per-sensor DA, ASE hours, and metrics."""
    os.makedirs(DATA, exist_ok=True)
    keys = sorted(refs)
    means = {k: [sum(row[h] for h in OCC) / len(OCC) for row in refs[k]] for k in keys}
    true = primary.replace('5ph', '5pt')
    ase_true = rm[true]['ase_hours'] if true in rm else ['' for _ in rm[primary]['ase_hours']]
    with open(os.path.join(DATA, f'{case}_sensors.csv'), 'w') as f:
        f.write('index,ase_hours,ase_hours_true_sun,' + ','.join(f'da_{k}' for k in keys) + ','
                + ','.join(f'mean_occ_lux_{k}' for k in keys) + '\n')
        for s in range(len(refs[primary])):
            f.write(f'{s},{rm[primary]["ase_hours"][s]},{ase_true[s]},' + ','.join(f'{rm[k]["da"][s]:.4f}' for k in keys)
                    + ',' + ','.join(f'{means[k][s]:.3f}' for k in keys) + '\n')
    d = os.path.join(OUT, case)
    rel = lambda c: c.replace(ROOT + '/', '')
    shared = {}
    for name in ('timings_ab6_ad4096.json', 'timings_truesun.json'):
        p = os.path.join(d, name)
        if os.path.exists(p):
            t = json.load(open(p))
            shared.update({x: rel(t[x]['cmd']) for x in t if x.startswith(('gendaymtx', 'rcontrib_cds', 'dctimestep_sun',
                                                                         'rcontrib_sun_true', 'oconv'))})
    meta = {'case': case, 'scene': CASES[case], 'primary': primary,
            'note': 'sDA/ASE/DA use the rules of bench/annual/radiance_pipeline.py (occupied hours 8..17 of each '
                    'day, DA E >= 300, ASE direct E > 1000 for >= 250 h, sDA DA >= 50). 2ph = (a), 5ph = 2ph - '
                    'DC_direct.S_d + C_ds.S_sun (MF 6 patch-centre sun), 5pt = the same with the true-position sun '
                    '(gendaymtx -D + rcontrib -V+ -ab 0). The sun and sky matrices are shared by every variant.',
            'shared_commands': shared, 'metrics': {}}
    for k in keys:
        secs, t = radiance_seconds(d, k)
        meta['metrics'][k] = {'sda': rm[k]['sda'], 'ase': rm[k]['ase'], 'da_mean': rm[k]['da_mean'],
                              'cda_mean': rm[k]['cda_mean'], 'udi': rm[k]['udi'], 'wall_s': round(secs, 1),
                              'commands': {x: rel(t[x]['cmd']) for x in t if not x.startswith('_')},
                              'settings': t.get('_settings')}
    with open(os.path.join(DATA, f'{case}_metrics.json'), 'w') as f:
        json.dump(meta, f, indent=1)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('step', choices=['radiance', 'tables', 'direct-hq', 'timing', 'noise', 'truesun', 'import-dc', 'average', 'components', 'solstice', 'compare', 'sunfile'])
    ap.add_argument('--case', default='all')
    ap.add_argument('--ab', type=int, default=6)
    ap.add_argument('--ad', type=int, default=4096)
    ap.add_argument('--lw', default='1e-5')
    ap.add_argument('--tag', default='')
    ap.add_argument('--samples', default='256,1024,4096')
    ap.add_argument('--seeds', default='1,2')
    ap.add_argument('--extra', default='')
    ap.add_argument('--force', action='store_true')
    ap.add_argument('--tags', default='ab8_ad4096')
    ap.add_argument('--runs', default=os.path.join(ROOT, 'bench', 'out', 'annual', 'ref_runs', 'rc_ab8_ad4096_r*.txt'))
    ap.add_argument('--ref', default='')
    ap.add_argument('--write-data', action='store_true')
    ap.add_argument('--refs', default='')
    ap.add_argument('--outdir', default='')
    ap.add_argument('--rounds', default='2')
    args = ap.parse_args()
    if args.step == 'radiance':
        run_radiance(args)
    elif args.step == 'tables':
        tables(args)
    elif args.step == 'direct-hq':
        direct_hq(args)
    elif args.step == 'timing':
        timing(args)
    elif args.step == 'noise':
        noise(args)
    elif args.step == 'truesun':
        true_sun(args)
    elif args.step == 'components':
        run_components(args)
    elif args.step == 'average':
        average_runs(args)
    elif args.step == 'import-dc':
        import_dc(args)
    elif args.step == 'solstice':
        run_solstice(args)
    elif args.step == 'sunfile':
        sys.stdout.write(sun_file(6))
    else:
        compare(args)


if __name__ == '__main__':
    main()
