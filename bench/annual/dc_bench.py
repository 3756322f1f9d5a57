#!/usr/bin/env python3
"""Daylight coefficients: Solstice against RADIANCE rcontrib at equal error, on the sample office.

    python3 bench/annual/dc_bench.py [--quick] [--ab 8] [--ad 4096] [--samples 1024,4096]
                                     [--runs 2] [--hours 120] [--every 1] [--max-wait 120]

Compared: the sensor x patch daylight coefficients of samples/office (materials.rad + office.rad,
sensors grid.pts, Reinhart MF 1 with the ground first) from

  rcontrib -h -I+ -ab AB -ad AD -lw 1e-6 -n 2 -e MF:1 -f reinhart.cal -b rbin -bn Nrbins -m skyglow
  Solstice annual::coefficients::daylight_coefficients, -ab AB, SAMPLES paths per sensor, 2 threads

(the Solstice side runs the ignored test `dc_bench_driver` of tests/annual_dc.rs straight from its
compiled binary; its time is the whole process). Each setting runs RUNS times, the two programs in
alternation so that both see the same load (the machine is shared: loads are recorded).

Error of a run: its relative RMS error against a reference, the reference's own variance removed.
The reference is the mean of the stored runs of tests/data/annual/make_reference.sh (12 runs of
rcontrib -ab 8 -ad 4096, kept in bench/out/annual/ref_runs) when AB is 8, else the mean of all runs
here (then the error is noise only). Metrics:

  sum          per-sensor sum over all patches: illuminance under a uniform unit sky and ground
  annual       illuminance 179 * bright(DC . S) for HOURS daylight hours of gendaymtx -m 1 on the
               Greensboro TMY3 weather (samples/office/weather), items above 50 lux, weighted by
               value (Σ error² / Σ value²)
  annual_item  the same items, RMS of the per-item relative error (dim sensors count as much)
  window       the coefficients of the patches whose centre a sensor sees through the glazing

Time at equal error: Solstice's error² · samples is constant (Monte Carlo), which gives the paths
it needs for rcontrib's error, times its time per path (pooled over its runs); the speed ratio is
rcontrib's time over that, in wall time and in CPU time (user + system of all processes, which the
other work on a shared machine disturbs less). Σ/Σref (a run's sum over a metric's items over the reference's) checks
for bias.

Writes bench/out/annual/dc_bench.json and dc_bench.md (git-ignored) and prints the table.
Python 3 stdlib only; RADIANCE from the project's .venv (pyradiance) or SOLSTICE_RADIANCE.
"""
import argparse
import datetime
import json
import math
import os
import resource
import shutil
import subprocess
import sys
import time

from radiance_env import EPW, OFFICE, ROOT, SKYDOME, log, setup_radiance

OUT = os.path.join(ROOT, 'bench', 'out', 'annual')
LUM = (0.265, 0.670, 0.065)


def loadavg():
    with open('/proc/loadavg') as f:
        return [float(x) for x in f.read().split()[:3]]


def child_cpu():
    """User + system CPU seconds of all finished child processes (rcontrib's -n workers too)."""
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def wait_for_quiet(max_wait):
    t0 = time.time()
    while loadavg()[0] >= 1.0 and time.time() - t0 < max_wait:
        time.sleep(5)
    return loadavg(), time.time() - t0


def solstice_binary():
    """Build tests/annual_dc.rs in release mode and return the test executable."""
    p = subprocess.run(['cargo', 'test', '--release', '--test', 'annual_dc', '--no-run',
                        '--message-format=json'], cwd=ROOT, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit('cargo build failed:\n' + p.stderr[-3000:])
    exe = None
    for line in p.stdout.splitlines():
        try:
            m = json.loads(line)
        except ValueError:
            continue
        if m.get('reason') == 'compiler-artifact' and m.get('target', {}).get('name') == 'annual_dc' \
                and m.get('executable'):
            exe = m['executable']
    if not exe:
        sys.exit('could not find the annual_dc test executable in cargo output')
    return exe


def parse_rows(text):
    """rcontrib / driver text: one line per sensor of RGB triples -> list of brightness rows
    (and, in the driver's output, the window patch lists and the indirect block)."""
    blocks = {'total': []}
    cur = 'total'
    for line in text.splitlines():
        if line.startswith('#'):
            name = line[1:].strip()
            if name in ('indirect', 'window', 'total'):
                cur = name
                blocks[cur] = []
            continue
        if cur == 'window':
            blocks[cur].append([int(x) for x in line.split()])
            continue
        v = line.split()
        if not v:
            continue
        f = [float(x) for x in v]
        blocks[cur].append([LUM[0] * f[3 * i] + LUM[1] * f[3 * i + 1] + LUM[2] * f[3 * i + 2]
                            for i in range(len(f) // 3)])
    return blocks


def run_rcontrib(octree, pts, ab, ad):
    cmd = ['rcontrib', '-h', '-I+', '-ab', str(ab), '-ad', str(ad), '-lw', '1e-6', '-n', '2',
           '-e', 'MF:1', '-f', 'reinhart.cal', '-b', 'rbin', '-bn', 'Nrbins', '-m', 'skyglow', octree]
    la, waited = wait_for_quiet(ARGS.max_wait)
    c0, t0 = child_cpu(), time.perf_counter()
    with open(pts) as fin:
        p = subprocess.run(cmd, stdin=fin, capture_output=True, text=True, cwd=OUT)
    wall, cpu = time.perf_counter() - t0, child_cpu() - c0
    if p.returncode != 0:
        sys.exit('rcontrib failed: ' + p.stderr[-2000:])
    return dict(cmd=' '.join(cmd) + ' < points', wall=wall, cpu=cpu, load_before=la, waited=waited,
                load_after=loadavg(), rows=parse_rows(p.stdout)['total'])


def run_solstice(exe, pts, ab, samples, seed):
    out = os.path.join(OUT, f'solstice_dc_s{samples}_seed{seed}.txt')
    env = dict(os.environ, SOLSTICE_DC_OUT=out, SOLSTICE_DC_SAMPLES=str(samples),
               SOLSTICE_DC_SEED=str(seed), SOLSTICE_DC_AB=str(ab), SOLSTICE_DC_POINTS=pts)
    la, waited = wait_for_quiet(ARGS.max_wait)
    c0, t0 = child_cpu(), time.perf_counter()
    p = subprocess.run([exe, '--ignored', '--exact', 'dc_bench_driver', '--nocapture'], env=env,
                       capture_output=True, text=True, cwd=ROOT)
    wall, cpu = time.perf_counter() - t0, child_cpu() - c0
    if p.returncode != 0:
        sys.exit('solstice driver failed: ' + p.stdout[-2000:] + p.stderr[-2000:])
    with open(out) as f:
        text = f.read()
    header = text.splitlines()[0]
    fields = header.split()
    inner = float(fields[fields.index('dc_s') + 1])
    blocks = parse_rows(text)
    return dict(cmd=f'dc_bench_driver samples={samples} seed={seed} ab={ab}', wall=wall, cpu=cpu, dc_s=inner,
                load_before=la, waited=waited, load_after=loadavg(), rows=blocks['total'],
                indirect=blocks.get('indirect'), window=blocks.get('window'))


def sky_matrix(hours):
    """gendaymtx -m 1 of the Greensboro weather, `hours` daylight columns spread over the year:
    list of columns, each 146 brightness values (visible W/sr/m2)."""
    wea = os.path.join(OUT, 'greensboro.wea')
    mtx = os.path.join(OUT, 'greensboro_mf1.mtx')
    if not os.path.exists(mtx):
        subprocess.run(f'epw2wea "{EPW}" "{wea}"', shell=True, check=True)
        subprocess.run(f'gendaymtx -m 1 -O0 "{wea}" > "{mtx}"', shell=True, check=True)
    with open(mtx) as f:
        text = f.read()
    body = text.split('\n\n', 1)[1]
    vals = [float(x) for x in body.split()]
    ncols = len(vals) // (146 * 3)
    cols = [[0.0] * 146 for _ in range(ncols)]
    k = 0
    for p in range(146):
        for c in range(ncols):
            cols[c][p] = LUM[0] * vals[k] + LUM[1] * vals[k + 1] + LUM[2] * vals[k + 2]
            k += 3
    day = [c for c in range(ncols) if sum(cols[c][1:]) > 0]
    step = max(1, len(day) // hours)
    pick = day[::step][:hours]
    return [cols[c] for c in pick], pick, ncols


def metric_items(rows, sky, window_mask):
    """The items of every metric for one run: dict name -> list of values."""
    sums = [sum(r) for r in rows]
    annual = [179.0 * sum(a * b for a, b in zip(r, col)) for r in rows for col in sky]
    window = [r[p] for r, mask in zip(rows, window_mask) for p in mask]
    return dict(sum=sums, annual=annual, annual_item=annual, window=window)


METRICS = ('sum', 'annual', 'annual_item', 'window')


def rel_error2(x, ref, var, keep, per_item):
    """Squared relative error of one run against the reference, the reference's own variance
    removed: energy-weighted Σ(x - ref)² / Σ ref², or (per_item) the mean of (x - ref)² / ref²."""
    if per_item:
        return sum(((x[i] - ref[i]) ** 2 - var[i]) / ref[i] ** 2 for i in keep) / len(keep)
    return (sum((x[i] - ref[i]) ** 2 - var[i] for i in keep)) / sum(ref[i] ** 2 for i in keep)


def sum_ratio(values, reference, keep):
    """Σ values / Σ reference over the kept items: a bias check that noisy small items cannot
    distort (a mean of per-item ratios would be pulled up by noise in the denominators)."""
    return sum(values[i] for i in keep) / sum(reference[i] for i in keep)


def stored_reference(every):
    """The mean of the rcontrib runs of tests/data/annual/make_reference.sh (-ab 8 -ad 4096, all
    160 sensors, in bench/out/annual/ref_runs), restricted to every N-th sensor; None if absent."""
    import glob
    runs = []
    for f in sorted(glob.glob(os.path.join(OUT, 'ref_runs', 'rc_ab8_ad4096_r*.txt'))):
        with open(f) as fh:
            rows = parse_rows(fh.read())['total']
        if len(rows) == 160:
            runs.append(rows[::every])
    if len(runs) < 4:
        return None, 0
    return [[sum(r[s][p] for r in runs) / len(runs) for p in range(146)] for s in range(len(runs[0]))], len(runs)


def main():
    global ARGS
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--quick', action='store_true', help='every 4th sensor, -ad 1024, Solstice 256,1024')
    ap.add_argument('--ab', type=int, default=8)
    ap.add_argument('--ad', type=int, default=4096)
    ap.add_argument('--samples', default='1024,4096', help='Solstice paths per sensor, comma-separated')
    ap.add_argument('--runs', type=int, default=2, help='independent runs per setting')
    ap.add_argument('--hours', type=int, default=120)
    ap.add_argument('--every', type=int, default=1, help='use every N-th sensor of grid.pts')
    ap.add_argument('--max-wait', type=float, default=120.0,
                    help='wait up to this many s for the 1-min load to fall below 1 before each run')
    ARGS = ap.parse_args()
    if ARGS.quick:
        ARGS.every, ARGS.ad, ARGS.samples = 4, 1024, '256,1024'
    samples = [int(x) for x in ARGS.samples.split(',')]
    setup_radiance(('oconv', 'rcontrib', 'gendaymtx', 'epw2wea'))
    os.makedirs(OUT, exist_ok=True)
    exe = solstice_binary()
    with open(os.path.join(OUT, 'skydome.rad'), 'w') as f:
        f.write(SKYDOME)
    octree = os.path.join(OUT, 'office_dc.oct')
    t0 = time.perf_counter()
    with open(octree, 'wb') as f:
        subprocess.run(['oconv', '-f', os.path.join(OFFICE, 'materials.rad'),
                        os.path.join(OFFICE, 'office.rad'), os.path.join(OUT, 'skydome.rad')],
                       stdout=f, check=True)
    t_oconv = time.perf_counter() - t0
    with open(os.path.join(OFFICE, 'grid.pts')) as f:
        pts_lines = [l for l in f if l.strip()][::ARGS.every]
    pts = os.path.join(OUT, f'points_every{ARGS.every}.pts')
    with open(pts, 'w') as f:
        f.writelines(pts_lines)
    sky, hours, ncols = sky_matrix(ARGS.hours)
    log(f'{len(pts_lines)} sensors, -ab {ARGS.ab}; rcontrib -ad {ARGS.ad}; Solstice {samples} '
        f'paths/sensor; {ARGS.runs} runs each; {len(sky)} of {ncols} hours; oconv {t_oconv:.2f} s')

    # Runs, alternating the two programs so that both see the same load.
    runs = {}
    for k in range(1, ARGS.runs + 1):
        log(f'rcontrib run {k} ...')
        r = runs[('rcontrib', ARGS.ad, k)] = run_rcontrib(octree, pts, ARGS.ab, ARGS.ad)
        log(f'  {r["wall"]:.1f} s, load {r["load_before"][0]:.2f}')
        for n in samples:
            log(f'Solstice {n} paths/sensor, run {k} ...')
            r = runs[('solstice', n, k)] = run_solstice(exe, pts, ARGS.ab, n, k)
            log(f'  {r["wall"]:.2f} s (dc {r["dc_s"]:.2f} s), load {r["load_before"][0]:.2f}')
    window_mask = runs[('solstice', samples[0], 1)]['window']
    items = {key: metric_items(r['rows'], sky, window_mask) for key, r in runs.items()}

    # The reference: the stored rcontrib runs when they match (-ab 8), else the mean of all runs
    # here (then the errors are each run's scatter about that mean, i.e. noise only).
    ref_rows, ref_n = stored_reference(ARGS.every) if ARGS.ab == 8 else (None, 0)
    if ref_rows:
        import glob
        stored = []
        for f in sorted(glob.glob(os.path.join(OUT, 'ref_runs', 'rc_ab8_ad4096_r*.txt'))):
            with open(f) as fh:
                rows = parse_rows(fh.read())['total']
            if len(rows) == 160:
                stored.append(metric_items(rows[::ARGS.every], sky, window_mask))
        ref = {m: [sum(r[m][i] for r in stored) / len(stored) for i in range(len(stored[0][m]))] for m in METRICS}
        var = {m: [sum((r[m][i] - ref[m][i]) ** 2 for r in stored) / (len(stored) - 1) / len(stored)
                   for i in range(len(ref[m]))] for m in METRICS}
        ref_note = (f'the mean of {len(stored)} stored runs of rcontrib -ab 8 -ad 4096 '
                    '(tests/data/annual/make_reference.sh), its own variance removed')
    else:
        everything = list(items.values())
        ref = {m: [sum(r[m][i] for r in everything) / len(everything) for i in range(len(everything[0][m]))]
               for m in METRICS}
        var = {m: [0.0] * len(ref[m]) for m in METRICS}
        ref_note = 'the mean of all runs here (no stored reference for this -ab): noise only'
    keep = {}
    for m in METRICS:
        keep[m] = [i for i, v in enumerate(ref[m]) if v > (50.0 if m.startswith('annual') else 0.0)]

    def error(program, n):
        """Relative error of one run (RMS over the runs at this setting), per metric."""
        out = {}
        for m in METRICS:
            e2 = [rel_error2(items[(program, n, k)][m], ref[m], var[m], keep[m], m == 'annual_item')
                  for k in range(1, ARGS.runs + 1)]
            out[m] = math.sqrt(max(0.0, sum(e2) / len(e2)))
        return out

    def mean_time(program, n, what):
        return sum(runs[(program, n, k)][what] for k in range(1, ARGS.runs + 1)) / ARGS.runs

    def bias(program, n, m):
        return sum(sum_ratio(items[(program, n, k)][m], ref[m], keep[m]) for k in range(1, ARGS.runs + 1)) / ARGS.runs

    e_rc = error('rcontrib', ARGS.ad)
    t_rc, c_rc = mean_time('rcontrib', ARGS.ad, 'wall'), mean_time('rcontrib', ARGS.ad, 'cpu')
    e_so = {n: error('solstice', n) for n in samples}
    t_so = {n: mean_time('solstice', n, 'wall') for n in samples}
    c_so = {n: mean_time('solstice', n, 'cpu') for n in samples}
    # Solstice's time per path, pooled over its runs (the largest runs weigh most, so process
    # start-up hardly counts).
    wall_per_path = sum(t_so[n] for n in samples) / sum(samples)
    cpu_per_path = sum(c_so[n] for n in samples) / sum(samples)
    date = datetime.datetime.now(datetime.timezone.utc).isoformat(timespec='seconds')
    lines = [
        f'Daylight coefficients, sample office: {len(pts_lines)} sensors, MF 1 (146 patches), -ab {ARGS.ab}, '
        f'{len(sky)} hours of gendaymtx -m 1 (Greensboro TMY3); 2 cores; {date}',
        '',
        f'Reference: {ref_note}. Error = relative RMS error of one run against it. Solstice at '
        'equal error: error² · paths is constant, at its pooled time per path (whole process). Times '
        'are wall / CPU (user + system, all processes) seconds per run.',
        '',
        f'| metric | items | rcontrib -ad {ARGS.ad} ({t_rc:.1f} / {c_rc:.1f} s) | '
        + ' | '.join(f'Solstice {n} ({t_so[n]:.2f} / {c_so[n]:.2f} s)' for n in samples)
        + ' | Solstice at equal error: paths, wall / CPU s | speed ratio wall / CPU | Σ/Σref rcontrib '
        '| Σ/Σref Solstice |',
        '|---|---:|---:|' + '---:|' * len(samples) + '---:|---:|---:|---:|',
    ]
    result = dict(date=date, sensors=len(pts_lines), every=ARGS.every, ab=ARGS.ab, ad=ARGS.ad,
                  samples=samples, runs_per_setting=ARGS.runs, hours=len(sky), hour_columns=hours,
                  oconv_s=t_oconv, reference=ref_note,
                  runs={f'{p} {n} #{k}': {kk: vv for kk, vv in r.items() if kk not in ('rows', 'indirect', 'window')}
                        for (p, n, k), r in runs.items()},
                  metrics={})
    for m in METRICS:
        c = sum(e_so[n][m] ** 2 * n for n in samples) / len(samples)  # error² · samples
        n_eq = c / e_rc[m] ** 2
        t_eq, cpu_eq = wall_per_path * n_eq, cpu_per_path * n_eq
        ratio, cpu_ratio = t_rc / t_eq, c_rc / cpu_eq
        b_rc = bias('rcontrib', ARGS.ad, m)
        b_so = [bias('solstice', n, m) for n in samples]
        result['metrics'][m] = dict(items=len(keep[m]), error_rcontrib=e_rc[m],
                                    error_solstice={n: e_so[n][m] for n in samples},
                                    samples_equal=n_eq, solstice_s_equal=t_eq, solstice_cpu_s_equal=cpu_eq,
                                    speed_ratio=ratio, cpu_speed_ratio=cpu_ratio,
                                    sum_ratio_rcontrib=b_rc, sum_ratio_solstice=b_so)
        lines.append(f'| {m} | {len(keep[m])} | {100 * e_rc[m]:.2f} % | '
                     + ' | '.join(f'{100 * e_so[n][m]:.2f} %' for n in samples)
                     + f' | {n_eq:.0f}: {t_eq:.2f} / {cpu_eq:.2f} | {ratio:.1f}× / {cpu_ratio:.1f}× | {b_rc:.4f} | '
                     + ' '.join(f'{x:.4f}' for x in b_so) + ' |')
    lines += ['', 'metrics: sum = per-sensor sum over all patches (uniform unit sky and ground); annual = '
              'illuminance of DC·S over the hours, items > 50 lx, energy-weighted (Σ error² / Σ value²); '
              'annual_item = the same items, RMS of the per-item relative error; window = the coefficients '
              'of the patches each sensor sees through the glazing. Σ/Σref = a run\'s sum over the items '
              'over the reference\'s (bias check).',
              'loads (1 min) before the runs: ' + ', '.join(f'{p[0]}{n}#{k} {r["load_before"][0]:.1f}'
                                                        for (p, n, k), r in runs.items())]
    with open(os.path.join(OUT, 'dc_bench.json'), 'w') as f:
        json.dump(result, f, indent=1)
    with open(os.path.join(OUT, 'dc_bench.md'), 'w') as f:
        f.write('\n'.join(lines) + '\n')
    print('\n'.join(lines))


ARGS = None

if __name__ == '__main__':
    main()
