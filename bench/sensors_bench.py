#!/usr/bin/env python3
"""Speed-accuracy benchmark of `solstice sensors` against RADIANCE rtrace on the sample office.

    python3 bench/sensors_bench.py [--quick] [--repeats N] [--skies clear,overcast] [--slow]
    python3 bench/sensors_bench.py --replot    # redraw charts + table from bench/out/sensors_bench.json

For each sky, in one run: oconv (timed apart), rtrace (single process) at several settings,
Solstice at several --target-error values plus its default, each timed as whole-command wall
time (median of the repeats), and each compared with the stored high-quality RADIANCE reference
(tests/data/office/ref_as0_{sky}.txt and ref_as0_{sky}_rev.txt, averaged; their half-difference is
the reference's own noise). Metrics use the sensors whose reference is > 50 lux:

  bias      mean of the per-sensor relative error (the issue's criterion)
  sum-bias  sum(values)/sum(reference) - 1
  RMS       root mean square of the per-sensor relative error
  RMS-nr    sqrt(max(0, RMS^2 - ref_noise^2)): the RMS with the reference's own noise removed

Writes bench/out/sensors_bench.json, bench/out/sensors_{sky}.svg (copied to
bench/charts/sensors_{sky}.svg) and bench/out/values/*.txt, and prints a Markdown table.
Python 3 stdlib only. The machine is assumed shared: the load average is recorded before and after
every timed run, and each run waits (up to --max-wait s) for the 1-minute load to drop below 1.0.
"""
import argparse
import datetime
import json
import math
import os
import platform
import re
import resource
import shutil
import statistics
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, 'bench'))
import svgchart  # noqa: E402

OFFICE = os.path.join(ROOT, 'samples', 'office')
REFDIR = os.path.join(ROOT, 'tests', 'data', 'office')
OUT = os.path.join(ROOT, 'bench', 'out')
CHARTS = os.path.join(ROOT, 'bench', 'charts')
SOLSTICE = os.path.join(ROOT, 'target', 'release', 'solstice')
RCALC = "$1=179*(.265*$1+.670*$2+.065*$3)"
MIN_LUX = 50.0

# The issue's comparison point.
RT_ISSUE = '-ab 5 -ad 2048 -as 512 -aa 0.1 -ar 256 -lw 1e-4'
# (label, options, slow): the speed-accuracy curve of rtrace. 'slow' points are skipped with --quick
# unless --slow is given.
RTRACE_POINTS = [
    ('fast', '-ab 5 -ad 512 -as 128 -aa 0.2 -ar 128 -lw 1e-3', False),
    ('medium', '-ab 5 -ad 1024 -as 256 -aa 0.15', False),
    ('issue', RT_ISSUE, False),
    ('fine', '-ab 6 -ad 4096 -as 1024 -aa 0.05 -ar 512 -lw 1e-5', True),
    ('no-cache', '-ab 8 -aa 0 -as 0 -ad 1024 -lw 1e-6', False),
]
TARGET_ERRORS = [0.12, 0.08, 0.05, 0.03, 0.02, 0.01]


def setup_radiance_env():
    p = os.path.join(ROOT, '.venv', 'lib', 'python3.11', 'site-packages', 'pyradiance')
    if os.path.isdir(os.path.join(p, 'bin')):
        os.environ['PATH'] = os.path.join(p, 'bin') + os.pathsep + os.environ.get('PATH', '')
        os.environ['RAYPATH'] = '.' + os.pathsep + os.path.join(p, 'lib')
    for tool in ('oconv', 'rtrace', 'rcalc'):
        if not shutil.which(tool):
            sys.exit(f'{tool} not found: put RADIANCE on PATH (see the brief / tests/data/office)')


def loadavg():
    with open('/proc/loadavg') as f:
        return [float(x) for x in f.read().split()[:3]]


def wait_for_quiet(max_wait, log):
    """Wait up to max_wait s for the 1-min load to drop below 1.0; return (load, waited_s)."""
    t0 = time.time()
    la = loadavg()
    while la[0] >= 1.0 and time.time() - t0 < max_wait:
        time.sleep(5)
        la = loadavg()
    waited = time.time() - t0
    others = running_others()
    if la[0] > 0.5:
        log(f'    warning: load average {la[0]:.2f} {la[1]:.2f} {la[2]:.2f} before the run'
            f' (waited {waited:.0f} s; {others} other runnable tasks now; the 1-min average also'
            f' still holds the previous run)')
    return la, waited, others


def timed(cmd, stdin_path, cwd, shell=False):
    """Run cmd with stdin from a file; return (wall s, cpu s of the children, stdout, stderr)."""
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    with open(stdin_path, 'rb') as fin:
        p = subprocess.run(cmd, stdin=fin, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                           cwd=cwd, shell=shell, executable='/bin/bash' if shell else None)
    wall = time.perf_counter() - t0
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    if p.returncode != 0:
        raise RuntimeError(f'command failed ({p.returncode}): {cmd}\n{p.stderr.decode()[-2000:]}')
    return wall, cpu, p.stdout.decode(), p.stderr.decode()


def parse_columns(text):
    rows = []
    for line in text.splitlines():
        line = line.split('#')[0].strip()
        if line:
            rows.append([float(v) for v in line.split()])
    return rows


def load_values(path):
    with open(path) as f:
        return [r[0] for r in parse_columns(f.read())]


def load_reference(sky, nsensors):
    """Return dict: values, noise (per sensor, abs), source files, note."""
    a_path = os.path.join(REFDIR, f'ref_as0_{sky}.txt')
    b_path = os.path.join(REFDIR, f'ref_as0_{sky}_rev.txt')
    ok = [p for p in (a_path, b_path) if os.path.exists(p) and len(load_values(p)) == nsensors]
    note = ''
    if len(ok) == 2:
        a, b = load_values(a_path), load_values(b_path)
        files = ok
    else:
        # the -as 512 references: biased low at the back of the room with -aa 0 (see README)
        fa = os.path.join(REFDIR, f'ref_{sky}.txt')
        fb = os.path.join(REFDIR, f'ref_{sky}_rev.txt')
        if len(ok) == 1:
            a = load_values(ok[0])
            files = ok
            note = (f'only {os.path.basename(ok[0])} available: single-run reference; its noise is '
                    f'estimated from ref_{sky}.txt vs ref_{sky}_rev.txt (same -ad, -as 512)')
            fa_v, fb_v = load_values(fa), load_values(fb)
            ref = a
            noise = [abs(x - y) / math.sqrt(2) for x, y in zip(fa_v, fb_v)]  # one run's noise
            return dict(values=ref, noise=noise, files=[os.path.relpath(p, ROOT) for p in files],
                        note=note, runs=1)
        a, b = load_values(fa), load_values(fb)
        files = [fa, fb]
        note = (f'FALLBACK: ref_as0_{sky}*.txt missing; using ref_{sky}.txt + ref_{sky}_rev.txt '
                f'(rtrace default -as 512, reads low with -aa 0)')
    ref = [(x + y) / 2 for x, y in zip(a, b)]
    noise = [abs(x - y) / 2 for x, y in zip(a, b)]  # the noise of the mean of the two runs
    return dict(values=ref, noise=noise, files=[os.path.relpath(p, ROOT) for p in files],
                note=note, runs=2)


def compare(values, ref):
    vals, refv, noise = values, ref['values'], ref['noise']
    idx = [i for i, r in enumerate(refv) if r > MIN_LUX]
    rel = [(vals[i] - refv[i]) / refv[i] for i in idx]
    rel_noise = [noise[i] / refv[i] for i in idx]
    rms = math.sqrt(sum(x * x for x in rel) / len(rel))
    ref_rms = math.sqrt(sum(x * x for x in rel_noise) / len(rel_noise))
    return dict(
        n=len(idx),
        bias=sum(rel) / len(rel),
        sum_bias=sum(vals[i] for i in idx) / sum(refv[i] for i in idx) - 1.0,
        rms=rms,
        rms_nr=math.sqrt(max(0.0, rms * rms - ref_rms * ref_rms)),
        max_abs=max(abs(x) for x in rel),
    )


def ref_noise_rms(ref):
    idx = [i for i, r in enumerate(ref['values']) if r > MIN_LUX]
    return math.sqrt(sum((ref['noise'][i] / ref['values'][i]) ** 2 for i in idx) / len(idx))


def machine_info():
    cpu = ''
    try:
        with open('/proc/cpuinfo') as f:
            for line in f:
                if line.startswith('model name'):
                    cpu = line.split(':', 1)[1].strip()
                    break
    except OSError:
        pass

    def out(cmd):
        try:
            return subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT).stdout.strip()
        except OSError:
            return ''
    rad = subprocess.run(['rtrace', '-version'], capture_output=True, text=True).stdout.strip()
    git = out(['git', 'rev-parse', '--short', 'HEAD'])
    dirty = out(['git', 'status', '--porcelain', '--untracked-files=no'])
    return dict(
        nproc=os.cpu_count(),
        nproc_cmd=out(['nproc']),
        cpu_model=cpu,
        kernel=platform.release(),
        python=platform.python_version(),
        date=datetime.datetime.now(datetime.timezone.utc).strftime('%Y-%m-%dT%H:%M:%SZ'),
        radiance_version=rad,
        solstice_version=out([SOLSTICE, 'version']),
        solstice_default_target_error=solstice_default_target_error(),
        git_commit=git + (' (uncommitted changes)' if dirty else ''),
        loadavg_start=loadavg(),
    )


def solstice_default_target_error():
    try:
        h = subprocess.run([SOLSTICE, '--help'], capture_output=True, text=True)
    except OSError:
        return None
    m = re.search(r'--target-error X.*?\(default ([0-9.eE+-]+)\)', h.stdout + h.stderr)
    return m.group(1) if m else None


def running_others():
    """Instantaneous number of runnable tasks other than this script (from /proc/stat)."""
    try:
        with open('/proc/stat') as f:
            for line in f:
                if line.startswith('procs_running'):
                    return max(0, int(line.split()[1]) - 1)
    except OSError:
        pass
    return None


def interp_time_at(points, target):
    """points: [(rms, time)] of one tool; log-log interpolate the time at rms == target.
    Returns (time, how) where how is 'interpolated', 'extrapolated' or None."""
    pts = sorted((r, t) for r, t in points if r > 0 and t > 0)
    if len(pts) < 2 or target <= 0:
        return None, None
    lt = math.log(target)
    for (r0, t0), (r1, t1) in zip(pts, pts[1:]):
        if r0 <= target <= r1 and r1 > r0:
            f = (lt - math.log(r0)) / (math.log(r1) - math.log(r0))
            return math.exp(math.log(t0) + f * (math.log(t1) - math.log(t0))), 'interpolated'
    # outside the measured range: extrapolate from the two nearest points
    (r0, t0), (r1, t1) = (pts[0], pts[1]) if target < pts[0][0] else (pts[-2], pts[-1])
    if r1 == r0:
        return None, None
    f = (lt - math.log(r0)) / (math.log(r1) - math.log(r0))
    return math.exp(math.log(t0) + f * (math.log(t1) - math.log(t0))), 'extrapolated'


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--quick', action='store_true', help='1 repeat, skip the slow rtrace points')
    ap.add_argument('--repeats', type=int, default=None, help='timed repeats per point (default 3)')
    ap.add_argument('--skies', default='clear,overcast')
    ap.add_argument('--slow', action='store_true', help='include slow rtrace points even with --quick')
    ap.add_argument('--target-errors', default=','.join(str(x) for x in TARGET_ERRORS))
    ap.add_argument('--threads', type=int, default=None, help='solstice --threads (default: all cores)')
    ap.add_argument('--max-wait', type=float, default=60.0, help='max s to wait for a quiet machine')
    ap.add_argument('--replot', action='store_true',
                    help='only redraw the charts and reprint the table from bench/out/sensors_bench.json')
    ap.add_argument('--no-build', action='store_true', help='do not run cargo build first')
    args = ap.parse_args()
    repeats = args.repeats or (1 if args.quick else 3)
    skies = [s for s in args.skies.split(',') if s]
    include_slow = args.slow or not args.quick
    target_errors = [float(x) for x in args.target_errors.split(',') if x]

    def log(msg):
        print(msg, file=sys.stderr, flush=True)

    setup_radiance_env()
    if not args.no_build:
        log('cargo build --release --bin solstice')
        subprocess.run(['cargo', 'build', '--release', '--bin', 'solstice'], cwd=ROOT, check=True)
    os.makedirs(os.path.join(OUT, 'values'), exist_ok=True)
    os.makedirs(CHARTS, exist_ok=True)
    pts_path = os.path.join(OFFICE, 'grid.pts')
    with open(pts_path) as f:
        nsensors = len(parse_columns(f.read()))

    info = machine_info()
    default_te = info['solstice_default_target_error']
    log(f"machine: {info['nproc']} cores, {info['cpu_model']}; {info['radiance_version']}; "
        f"{info['solstice_version']} {info['git_commit']}")
    result = dict(machine=info, settings=dict(repeats=repeats, quick=args.quick, min_lux=MIN_LUX,
                                              solstice_threads=args.threads or 'all cores',
                                              rtrace='single process', sensors=nsensors),
                  skies={})

    for sky in skies:
        log(f'== sky {sky}')
        ref = load_reference(sky, nsensors)
        if ref['note']:
            log('  reference: ' + ref['note'])
        rnoise = ref_noise_rms(ref)
        scene = ['materials.rad', 'office.rad', f'sky_{sky}.rad']
        oct_path = os.path.join(OUT, f'office_{sky}.oct')
        # oconv, timed apart (not part of the comparison)
        t0 = time.perf_counter()
        with open(oct_path, 'wb') as fo:
            subprocess.run(['oconv', '-f'] + scene, cwd=OFFICE, stdout=fo, check=True)
        oconv_s = time.perf_counter() - t0

        runs = []  # point definitions
        for label, opts, slow in RTRACE_POINTS:
            if slow and not include_slow:
                log(f'  skipping slow rtrace point {label} ({opts}); use --slow or no --quick')
                continue
            cmd = f"rtrace -h -I {opts} {oct_path} | rcalc -e '{RCALC}'"
            runs.append(dict(tool='rtrace', label=label, settings=opts, cmd=cmd, shell=True,
                             issue=(opts == RT_ISSUE)))
        thr = ['--threads', str(args.threads)] if args.threads else []
        for te in target_errors:
            runs.append(dict(tool='solstice', label=f'te {te:g}', settings=f'--target-error {te:g}',
                             argv=[SOLSTICE, 'sensors', '--stats', '--target-error', f'{te:g}'] + thr,
                             default=False))
        runs.append(dict(tool='solstice', label='default',
                         settings=f'(default: --target-error {default_te})' if default_te else '(default)',
                         argv=[SOLSTICE, 'sensors', '--stats'] + thr, default=True))
        for r in runs:
            r['reps'] = []

        # repeats outermost, so slow drifts in the machine's load spread over all points
        for k in range(repeats):
            for r in runs:
                la_before, waited, others = wait_for_quiet(args.max_wait, log)
                seed = 1000 + k
                if r['tool'] == 'rtrace':
                    wall, cpu, out, err = timed(r['cmd'], pts_path, OFFICE, shell=True)
                    values = [row[0] for row in parse_columns(out)]
                    extra = {}
                else:
                    argv = r['argv'] + ['--seed', str(seed)] + scene
                    wall, cpu, out, err = timed(argv, pts_path, OFFICE)
                    rows = parse_columns(out)
                    values = [row[0] for row in rows]
                    idx = [i for i, v in enumerate(ref['values']) if v > MIN_LUX]
                    est = [rows[i][1] / rows[i][0] for i in idx if rows[i][0] > 0]
                    extra = dict(seed=seed, stderr_line=err.strip().splitlines()[-1] if err.strip() else '',
                                 claimed_rms=math.sqrt(sum(x * x for x in est) / len(est)) if est else None,
                                 samples=sum(row[2] for row in rows) if rows and len(rows[0]) > 2 else None)
                if len(values) != nsensors:
                    raise RuntimeError(f'{r["tool"]} {r["settings"]}: {len(values)} values, '
                                       f'expected {nsensors}\n{err[-1000:]}')
                la_after = loadavg()
                vpath = os.path.join(OUT, 'values', f"{sky}_{r['tool']}_{r['label'].replace(' ', '')}_r{k}.txt")
                with open(vpath, 'w') as f:
                    f.write(''.join(f'{v:.6g}\n' for v in values))
                m = compare(values, ref)
                rep = dict(wall_s=wall, cpu_s=cpu, load_before=la_before, waited_s=waited,
                           others_running_before=others,
                           load_after=la_after, values_file=os.path.relpath(vpath, ROOT), **m, **extra)
                r['reps'].append(rep)
                log(f"  {r['tool']:8s} {r['settings']:52s} {wall:8.2f} s (cpu {cpu:7.2f})  "
                    f"bias {m['bias'] * 100:+6.2f}%  rms {m['rms'] * 100:6.2f}%  "
                    f"load {la_before[0]:.2f}->{la_after[0]:.2f}")

        points = []
        for r in runs:
            reps = r['reps']
            p = dict(tool=r['tool'], label=r['label'], settings=r['settings'],
                     issue_point=r.get('issue', False), default=r.get('default', False),
                     command=r.get('cmd') or ' '.join(r['argv'] + ['--seed', 'N'] + scene),
                     wall_s=statistics.median(x['wall_s'] for x in reps),
                     cpu_s=statistics.median(x['cpu_s'] for x in reps),
                     repeats=reps)
            for key in ('bias', 'sum_bias', 'rms', 'max_abs'):
                p[key] = statistics.mean(x[key] for x in reps)
            # noise removal on the mean-square error over the repeats
            ms = statistics.mean(x['rms'] ** 2 for x in reps)
            p['rms'] = math.sqrt(ms)
            p['rms_nr'] = math.sqrt(max(0.0, ms - rnoise ** 2))
            if r['tool'] == 'solstice' and reps[0].get('claimed_rms') is not None:
                p['claimed_rms'] = statistics.mean(x['claimed_rms'] for x in reps)
            points.append(p)

        result['skies'][sky] = dict(reference=dict(files=ref['files'], note=ref['note'],
                                                   noise_rms=rnoise, runs=ref['runs']),
                                    oconv_s=oconv_s, points=points)
        analyse(result['skies'][sky])
        write_chart(result, sky)
        # keep what has been measured so far, in case a later sky fails
        with open(os.path.join(OUT, 'sensors_bench.json'), 'w') as f:
            json.dump(result, f, indent=1)

    result['machine']['loadavg_end'] = loadavg()
    with open(os.path.join(OUT, 'sensors_bench.json'), 'w') as f:
        json.dump(result, f, indent=1)
    print_markdown(result)


def analyse(s):
    """Add the speed ratios of one sky's points to s['ratios']."""
    points = s['points']
    issue = next((p for p in points if p['issue_point']), None)
    sol = [p for p in points if p['tool'] == 'solstice' and not p['default']]
    ratios = {}
    if issue:
        for key in ('rms', 'rms_nr'):
            t_eq, how = interp_time_at([(p[key], p['wall_s']) for p in sol], issue[key])
            ratios[f'equal_{key}'] = dict(
                rtrace_rms=issue[key], rtrace_time_s=issue['wall_s'], solstice_time_s=t_eq, how=how,
                ratio=(issue['wall_s'] / t_eq) if t_eq else None)
        d = next((p for p in points if p['default']), None)
        if d:
            ratios['default'] = dict(rtrace_time_s=issue['wall_s'], solstice_time_s=d['wall_s'],
                                     ratio=issue['wall_s'] / d['wall_s'], rtrace_rms=issue['rms'],
                                     solstice_rms=d['rms'], rtrace_rms_nr=issue['rms_nr'],
                                     solstice_rms_nr=d['rms_nr'], rtrace_bias=issue['bias'],
                                     solstice_bias=d['bias'])
    s['ratios'] = ratios


def write_chart(result, sky):
    info, st, s = result['machine'], result['settings'], result['skies'][sky]
    points = s['points']
    rnoise = s['reference']['noise_rms']
    default_te = info.get('solstice_default_target_error')
    threads = st['solstice_threads'] if isinstance(st['solstice_threads'], int) else info['nproc']
    short = info['cpu_model'].replace('(R)', '').replace('(TM)', '').replace(' CPU', '')
    machine = f"{info['nproc']} cores, {short}"
    rt = sorted((p for p in points if p['tool'] == 'rtrace'), key=lambda p: p['wall_s'])
    so = sorted((p for p in points if p['tool'] == 'solstice' and not p['default']),
                key=lambda p: p['wall_s'])
    dflt = [p for p in points if p['default']]
    series = [
        svgchart.Series("RADIANCE rtrace, 1 process (ringed: the issue's)", [(p['wall_s'], p['rms'] * 100) for p in rt],
                        labels=[p['label'] for p in rt],
                        highlight=[i for i, p in enumerate(rt) if p['issue_point']], line=False),
        svgchart.Series(f"Solstice --target-error ({threads} threads)",
                        [(p['wall_s'], p['rms'] * 100) for p in so],
                        labels=[p['label'].replace('te ', '') for p in so]),
    ]
    if dflt:
        series.append(svgchart.Series(
            f"Solstice default (= {default_te})" if default_te else 'Solstice default',
            [(p['wall_s'], p['rms'] * 100) for p in dflt], marker='diamond', color='#2ca02c', line=False))
    svg = svgchart.chart(
        series, title=f"Sample office, {sky} sky: speed vs accuracy ({st['sensors']} sensors)",
        subtitle=f"{machine}; {info['date'][:10]}; {info['radiance_version']} vs "
                 f"{info['solstice_version']}",
        xlabel='wall time per run, s (log scale; median of %d)' % st['repeats'],
        ylabel='RMS relative error vs reference, % (sensors > 50 lx)',
        xlog=True, hlines=[(rnoise * 100, f'reference noise {rnoise * 100:.2f} %')])
    svg_path = os.path.join(OUT, f'sensors_{sky}.svg')
    with open(svg_path, 'w') as f:
        f.write(svg)
    shutil.copy(svg_path, os.path.join(CHARTS, f'sensors_{sky}.svg'))


def print_markdown(result):
    m, st = result['machine'], result['settings']
    threads = st['solstice_threads'] if isinstance(st['solstice_threads'], int) else f"all {m['nproc']}"
    print(f"Machine: {m['nproc']} cores, {m['cpu_model']}; {m['date']}; {m['radiance_version']}; "
          f"{m['solstice_version']} ({m['git_commit']}). rtrace runs as one process; Solstice uses "
          f"{threads} threads (CPU s = user+sys of the command). Time: whole-command wall time "
          f"(Solstice: including scene load), median of {st['repeats']}. Errors over sensors > "
          f"{st['min_lux']:g} lx against the mean of two `-aa 0 -as 0 -ad 16384 -ab 8 -lw 1e-6` runs; "
          f"bias = mean per-sensor relative error, sum-bias = Σvalues/Σref − 1; load = 1-min load "
          f"average before the run (max over repeats).\n")
    for sky, s in result['skies'].items():
        ref = s['reference']
        print(f"### {sky} sky\n")
        print(f"Reference: {', '.join('`' + os.path.basename(f) + '`' for f in ref['files'])}; "
              f"its own noise {ref['noise_rms'] * 100:.2f} % RMS. oconv {s['oconv_s']:.2f} s (not counted)."
              + (f" **{ref['note']}**" if ref['note'] else '') + '\n')
        print('| tool | settings | time s | CPU s | bias % | sum-bias % | RMS % | RMS−noise % | load |')
        print('|---|---|---:|---:|---:|---:|---:|---:|---:|')
        for p in s['points']:
            sett = f"`{p['settings']}`" + (' (issue)' if p['issue_point'] else '')
            load = max(x['load_before'][0] for x in p['repeats'])
            print(f"| {p['tool']} | {sett} | {p['wall_s']:.2f} | {p['cpu_s']:.2f} | {p['bias'] * 100:+.2f} | "
                  f"{p['sum_bias'] * 100:+.2f} | {p['rms'] * 100:.2f} | {p['rms_nr'] * 100:.2f} | {load:.2f} |")
        print()
        rr = s['ratios']
        for key, name in (('equal_rms', 'RMS'), ('equal_rms_nr', 'RMS−noise')):
            e = rr.get(key)
            if e and e['ratio']:
                print(f"- Speed at equal {name} ({e['rtrace_rms'] * 100:.2f} %, the issue's rtrace point): "
                      f"rtrace {e['rtrace_time_s']:.2f} s, Solstice {e['solstice_time_s']:.2f} s "
                      f"({e['how']} log-log over the --target-error points) → **{e['ratio']:.1f}×**")
        d = rr.get('default')
        if d:
            print(f"- Solstice default vs the issue's rtrace point: rtrace {d['rtrace_time_s']:.2f} s at "
                  f"{d['rtrace_rms'] * 100:.2f} % RMS ({d['rtrace_rms_nr'] * 100:.2f} % noise removed, "
                  f"bias {d['rtrace_bias'] * 100:+.2f} %), Solstice {d['solstice_time_s']:.2f} s at "
                  f"{d['solstice_rms'] * 100:.2f} % RMS ({d['solstice_rms_nr'] * 100:.2f} %, bias "
                  f"{d['solstice_bias'] * 100:+.2f} %) → **{d['ratio']:.1f}×**")
        print()
    print('Files: bench/out/sensors_bench.json, '
          + ', '.join(f'bench/out/sensors_{s}.svg (copied to bench/charts/sensors_{s}.svg)'
                      for s in result['skies']))


def replot():
    """Redraw the charts and reprint the table from bench/out/sensors_bench.json (no runs)."""
    with open(os.path.join(OUT, 'sensors_bench.json')) as f:
        result = json.load(f)
    os.makedirs(CHARTS, exist_ok=True)
    for sky, s in result['skies'].items():
        analyse(s)
        write_chart(result, sky)
    with open(os.path.join(OUT, 'sensors_bench.json'), 'w') as f:
        json.dump(result, f, indent=1)
    print_markdown(result)


if __name__ == '__main__':
    if '--replot' in sys.argv[1:]:
        replot()
    else:
        main()
