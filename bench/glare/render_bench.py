#!/usr/bin/env python3
"""Render speed against glare accuracy: Solstice by passes, RADIANCE rpict by settings, on the
sample office's fisheye views, each image evaluated by evalglare 3.06 (the same program for
both, so only the renders differ).

    python3 bench/glare/render_bench.py [--repeats N] [--one-thread] [--res 512] [--cases clear_fisheye,...]

References: Ev from rtrace -I without the irradiance cache (tests/data/render/ev_reference.txt);
DGP from evalglare on RADIANCE's -aa 0 render (bench/glare/make_radiance_renders.sh, run it
first). Writes bench/out/glare/render_bench.json and bench/charts/render_<case>_{ev,dgp}.svg.
Times are wall-clock medians on this machine; Solstice uses all cores, rpict one (RADIANCE's
parallel renderer is rpiece); --one-thread adds Solstice on one thread.
"""
import argparse, json, os, re, statistics, subprocess, sys, time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, 'bench'))
from svgchart import Series, chart  # noqa: E402

P = os.path.join(ROOT, '.venv/lib/python3.11/site-packages/pyradiance')
ENV = dict(os.environ, PATH=P + '/bin:' + os.environ['PATH'], RAYPATH='.:' + P + '/lib')
OUT = os.path.join(ROOT, 'bench/out/glare')
S = os.path.join(ROOT, 'samples/office')
SOL = os.path.join(ROOT, 'target/release/solstice')
CASES = {'clear_fisheye': ('sky_clear.rad', 'fisheye'), 'overcast_fisheye': ('sky_overcast.rad', 'fisheye'),
         'clear_sunlit': ('sky_clear.rad', 'sunlit')}
PASSES = [1, 2, 4, 8, 16, 32, 64]
RPICT = [('ab1', '-ab 1 -ad 128 -as 64 -aa 0.3 -ar 64'), ('ab2', '-ab 2 -ad 256 -as 128 -aa 0.2 -ar 128'),
         ('ab3', '-ab 3 -ad 512 -as 256 -aa 0.15 -ar 256'), ('std', '-ab 5 -ad 1024 -as 512 -aa 0.15 -ar 256'),
         ('hq', '-ab 6 -ad 2048 -as 1024 -aa 0.1 -ar 512')]


def evalglare(path):
    out = subprocess.run(['evalglare', '-d', path], env=ENV, capture_output=True, text=True, check=True).stdout
    for line in out.splitlines():
        if line.startswith('dgp,av_lum,E_v'):
            vals = line.split(':')[1].split()
            return float(vals[0]), float(vals[2])
    raise RuntimeError('no evalglare -d line for ' + path)


def ev_reference(name):
    for line in open(os.path.join(ROOT, 'tests/data/render/ev_reference.txt')):
        t = line.split()
        if t and t[0] == name:
            return float(t[3])
    raise KeyError(name)


def solstice_series(name, sky, view, res, repeats, threads):
    times = {n: [] for n in PASSES}
    for r in range(repeats):
        out = os.path.join(OUT, f'sol_{name}_t{threads or 0}.hdr')
        cmd = [SOL, 'render', f'{S}/materials.rad', f'{S}/office.rad', f'{S}/{sky}', '-vf', f'{S}/views/{view}.vf',
               '-x', str(res), '-y', str(res), '--passes', str(PASSES[-1]), '--save-passes', ','.join(map(str, PASSES)),
               '--seed', str(r + 1), '--quiet', '-o', out]
        if threads:
            cmd += ['--threads', str(threads)]
        lines = subprocess.run(cmd, capture_output=True, text=True, check=True).stdout.splitlines()
        for line in lines:
            m = re.match(r'checkpoint (\d+) ([\d.]+) (\S+)', line)
            if m:
                times[int(m.group(1))].append((float(m.group(2)), m.group(3)))
    points = []
    for n in PASSES:
        t = statistics.median(x[0] for x in times[n])
        dgp, ev = evalglare(times[n][-1][1])  # the last repeat's image
        points.append({'label': f'{n}p', 'seconds': t, 'dgp': dgp, 'ev': ev})
    return points


def rpict_series(name, sky, view, res, repeats):
    oct_ = os.path.join(OUT, f'{name}.oct')
    with open(oct_, 'wb') as f:
        subprocess.run(['oconv', f'{S}/materials.rad', f'{S}/office.rad', f'{S}/{sky}'], env=ENV, stdout=f, check=True)
    points = []
    for label, opts in RPICT:
        out = os.path.join(OUT, f'rpict_{name}_{label}.hdr')
        ts = []
        for _ in range(repeats):
            t0 = time.time()
            with open(out, 'wb') as f:
                subprocess.run(['rpict', '-vf', f'{S}/views/{view}.vf', '-x', str(res), '-y', str(res)] + opts.split()
                               + [oct_], env=ENV, stdout=f, check=True)
            ts.append(time.time() - t0)
        dgp, ev = evalglare(out)
        points.append({'label': label, 'seconds': statistics.median(ts), 'dgp': dgp, 'ev': ev, 'options': opts})
    return points


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--repeats', type=int, default=1)
    ap.add_argument('--one-thread', action='store_true', help='also time Solstice on one thread')
    ap.add_argument('--res', type=int, default=512)
    ap.add_argument('--cases', default='clear_fisheye,clear_sunlit,overcast_fisheye')
    a = ap.parse_args()
    os.makedirs(OUT, exist_ok=True)
    results = {'machine': os.uname().nodename + f', {os.cpu_count()} cores', 'res': a.res, 'cases': {}}
    for name in a.cases.split(','):
        sky, view = CASES[name]
        ref_img = os.path.join(OUT, f'{name}.hdr')
        ref_dgp, ref_ev_img = evalglare(ref_img)
        ref_ev = ev_reference(name)
        case = {'ref_ev_rtrace': ref_ev, 'ref_dgp': ref_dgp, 'ref_ev_image': ref_ev_img,
                'solstice': solstice_series(name, sky, view, a.res, a.repeats, None),
                'solstice_1thread': solstice_series(name, sky, view, a.res, 1, 1) if a.one_thread else [],
                'rpict': rpict_series(name, sky, view, a.res, a.repeats)}
        for k in ('solstice', 'solstice_1thread', 'rpict'):
            for p in case[k]:
                p['ev_err_pct'] = 100 * (p['ev'] / ref_ev - 1)
                p['dgp_err'] = p['dgp'] - ref_dgp
        results['cases'][name] = case
        for metric, key, unit in (('ev', 'ev_err_pct', '|Ev error| (%)'), ('dgp', 'dgp_err', '|DGP error|')):
            series = [Series(lbl, sorted((p['seconds'], max(abs(p[key]), 1e-4)) for p in case[k]),
                             labels=[p['label'] for p in sorted(case[k], key=lambda p: p['seconds'])])
                      for k, lbl in (('solstice', 'Solstice (2 threads)'), ('solstice_1thread', 'Solstice (1 thread)'),
                                     ('rpict', 'rpict (1 core)')) if case[k]]
            svg = chart(series, title=f'{name}: {a.res}² fisheye, render time vs {metric.upper()} error',
                        xlabel='render wall time (s)', ylabel=unit, xlog=True, ylog=True)
            open(os.path.join(ROOT, f'bench/charts/render_{name}_{metric}.svg'), 'w').write(svg)
        print(json.dumps({name: {k: [(p['label'], round(p['seconds'], 2), round(p['ev_err_pct'], 2),
                                      round(p['dgp_err'], 4)) for p in case[k]]
                                 for k in ('solstice', 'solstice_1thread', 'rpict')}}, indent=1))
    json.dump(results, open(os.path.join(OUT, 'render_bench.json'), 'w'), indent=1)


if __name__ == '__main__':
    main()
