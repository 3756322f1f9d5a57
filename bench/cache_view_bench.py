#!/usr/bin/env python3
"""A 512² view: time against Ev and DGP error for path tracing, the dynamic irradiance cache, the
fixed-size (k-means) cache and RADIANCE's rpict with its own cache (issue 16's view chart).

    python3 bench/cache_view_bench.py [--case clear_sunlit] [--res 512] [--passes 1,2,4,8,16,32]
        [--fixed 250,1700] [--rpict ab1,ab2,ab3,std] [--seed 1]

Solstice: `solstice render` with `--save-passes`; a point's time is the whole command's wall time
up to that pass (scene, BVH and, for the caches, the cache build and the view's validation
included): wall time − the last checkpoint's time + this checkpoint's time. rpict: one core, a ladder of
settings (RADIANCE's parallel renderer is rpiece). Every picture goes through evalglare 3.06
(the same program for all, so only the renders differ). Reference: RADIANCE's converged render of
the view without its cache, tests/data/render/hq_reference.txt (its evalglare Ev and DGP: the
"converged unbiased image"). Writes bench/data/cache_view_<case>.json and
bench/charts/cache_view_<case>_{ev,dgp}.svg.
"""
import argparse, json, os, re, subprocess, sys, time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, 'bench'))
from svgchart import Series, chart  # noqa: E402

sys.path.insert(0, os.path.join(ROOT, 'bench/glare'))
from render_bench import ENV, RPICT as LADDER, S, SOL, evalglare  # noqa: E402

OUT = os.path.join(ROOT, 'bench/out/cache_view')
CASES = {'clear_sunlit': ('sky_clear.rad', 'sunlit'), 'overcast_fisheye': ('sky_overcast.rad', 'fisheye')}
# render_bench's rpict ladder without its hours-long top setting.
RPICT = {label: opts for label, opts in LADDER if label != 'hq'}


def reference(name):
    for line in open(os.path.join(ROOT, 'tests/data/render/hq_reference.txt')):
        t = line.split()
        if t and t[0] == name:
            return float(t[1]), float(t[2])
    raise KeyError(name)


def solstice(name, sky, view, res, passes, seed, extra, tag):
    out = os.path.join(OUT, f'{name}_{tag}.hdr')
    cmd = [SOL, 'render', f'{S}/materials.rad', f'{S}/office.rad', f'{S}/{sky}', '-vf', f'{S}/views/{view}.vf',
           '-x', str(res), '-y', str(res), '--passes', str(passes[-1]), '--save-passes', ','.join(map(str, passes)),
           '--seed', str(seed), '-o', out] + extra
    t0 = time.time()
    r = subprocess.run(cmd, capture_output=True, text=True, check=True)
    wall = time.time() - t0
    stated = re.search(r"error in this view's Ev: ([-+\d.]+) ± ([\d.]+) lux", r.stderr)
    records = re.search(r'(\d+) records', r.stderr)
    checkpoints = [re.match(r'checkpoint (\d+) ([\d.]+) (\S+)', line) for line in r.stdout.splitlines()]
    checkpoints = [c for c in checkpoints if c]
    # Checkpoint times count from the first pass; what came before it (scene, BVH, cache build,
    # the view's validation) is the command's wall time less the last pass's time.
    before = wall - float(checkpoints[-1].group(2))
    points = []
    for c in checkpoints:
        dgp, ev = evalglare(c.group(3))
        points.append({'label': f'{c.group(1)}p', 'seconds': before + float(c.group(2)), 'dgp': dgp, 'ev': ev})
    extra_info = {'command': ' '.join(cmd[1:]).replace(ROOT + '/', ''), 'wall_s': wall}
    if stated:
        extra_info['stated_ev_bias'] = [float(stated.group(1)), float(stated.group(2))]
    if records:
        extra_info['records'] = int(records.group(1))
    return points, extra_info


def rpict(name, sky, view, res, labels):
    oct_ = os.path.join(OUT, f'{name}.oct')
    with open(oct_, 'wb') as f:
        subprocess.run(['oconv', f'{S}/materials.rad', f'{S}/office.rad', f'{S}/{sky}'], env=ENV, stdout=f, check=True)
    points = []
    for label in labels:
        out = os.path.join(OUT, f'rpict_{name}_{label}.hdr')
        t0 = time.time()
        with open(out, 'wb') as f:
            subprocess.run(['rpict', '-vf', f'{S}/views/{view}.vf', '-x', str(res), '-y', str(res)]
                           + RPICT[label].split() + [oct_], env=ENV, stdout=f, check=True)
        dgp, ev = evalglare(out)
        points.append({'label': label, 'seconds': time.time() - t0, 'dgp': dgp, 'ev': ev, 'options': RPICT[label]})
    return points


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--case', default='clear_sunlit', choices=sorted(CASES))
    ap.add_argument('--res', type=int, default=512)
    ap.add_argument('--passes', default='1,2,4,8,16,32')
    ap.add_argument('--fixed', default='250,1700', help='records per level of the fixed-size cache runs')
    ap.add_argument('--rpict', default='ab1,ab2,ab3,std')
    ap.add_argument('--seed', type=int, default=1)
    a = ap.parse_args()
    os.makedirs(OUT, exist_ok=True)
    sky, view = CASES[a.case]
    passes = [int(p) for p in a.passes.split(',')]
    ref_dgp, ref_ev = reference(a.case)
    load = os.getloadavg()[0]
    methods = {}
    methods['path tracing'] = solstice(a.case, sky, view, a.res, passes, a.seed, [], 'pt')
    methods['dynamic cache'] = solstice(a.case, sky, view, a.res, passes, a.seed, ['--cache', 'auto'], 'cache')
    for k in filter(None, a.fixed.split(',')):
        methods[f'fixed cache {k}/level'] = solstice(a.case, sky, view, a.res, passes, a.seed,
                                                     ['--cache', 'auto', '--fixed-records', k], f'fixed{k}')
    methods['rpict (1 core)'] = (rpict(a.case, sky, view, a.res, filter(None, a.rpict.split(','))), {})
    for points, _ in methods.values():
        for p in points:
            p['ev_err_pct'] = 100 * (p['ev'] / ref_ev - 1)
            p['dgp_err'] = p['dgp'] - ref_dgp
    result = {'case': a.case, 'res': a.res, 'reference': {'dgp': ref_dgp, 'ev_image': ref_ev},
              'machine': f'{os.uname().nodename}, {os.cpu_count()} cores', 'load_at_start': load,
              'date': time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime()),
              'methods': {k: {'points': v[0], **v[1]} for k, v in methods.items()}}
    json.dump(result, open(os.path.join(ROOT, f'bench/data/cache_view_{a.case}.json'), 'w'), indent=1)
    for metric, key, unit in (('ev', 'ev_err_pct', '|Ev error| (%)'), ('dgp', 'dgp_err', '|DGP error|')):
        series = [Series(k, [(p['seconds'], max(abs(p[key]), 1e-4)) for p in v[0]], labels=[p['label'] for p in v[0]])
                  for k, v in methods.items()]
        svg = chart(series, title=f'{a.case}: {a.res}² view, time vs {metric.upper()} error',
                    subtitle='against RADIANCE\'s converged render (hq_reference.txt); times include scene and cache builds',
                    xlabel='wall time (s)', ylabel=unit, xlog=True, ylog=True)
        open(os.path.join(ROOT, f'bench/charts/cache_view_{a.case}_{metric}.svg'), 'w').write(svg)
    for k, v in methods.items():
        print(k, json.dumps(v[1].get('stated_ev_bias')), [(p['label'], round(p['seconds'], 2), round(p['ev_err_pct'], 2),
                                                           round(p['dgp_err'], 4)) for p in v[0]])


if __name__ == '__main__':
    main()
