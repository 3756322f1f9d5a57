#!/usr/bin/env python3
"""A small, dependency-free SVG scatter/line chart writer (Python 3 stdlib only).

    from svgchart import Series, chart
    svg = chart([Series('RADIANCE', [(58.0, 3.9), (20.1, 7.5)], labels=['std', 'fast']),
                 Series('Solstice', [(4.2, 2.1), (9.0, 1.4)])],
                title='Office, clear sky', xlabel='wall time (s)', ylabel='RMS error (%)',
                xlog=True, hlines=[(1.0, 'reference noise')])
    open('chart.svg', 'w').write(svg)

Points of a series are joined in the order given (sort them first for a curve). Log axes get
1-2-5 ticks; linear axes get "nice" ticks. Everything is plain SVG 1.1 text, so it renders in
browsers, GitHub and rsvg-convert alike.
"""
import math
from xml.sax.saxutils import escape

PALETTE = ['#1f77b4', '#d62728', '#2ca02c', '#9467bd', '#ff7f0e', '#8c564b']
MARKERS = ['circle', 'square', 'triangle', 'diamond']


class Series:
    def __init__(self, name, points, labels=None, color=None, marker=None, line=True,
                 highlight=None):
        """points: [(x, y)]; labels: optional text per point; highlight: indices drawn with a ring."""
        self.name = name
        self.points = [(float(x), float(y)) for x, y in points]
        self.labels = labels or [None] * len(self.points)
        self.color = color
        self.marker = marker
        self.line = line
        self.highlight = set(highlight or [])


def _nice_step(span, n=6):
    raw = span / max(n, 1)
    mag = 10 ** math.floor(math.log10(raw)) if raw > 0 else 1.0
    for m in (1, 2, 2.5, 5, 10):
        if raw <= m * mag:
            return m * mag
    return 10 * mag


def _lin_ticks(lo, hi):
    step = _nice_step(hi - lo)
    t0 = math.floor(lo / step) * step
    t1 = math.ceil(hi / step) * step
    ticks, t = [], t0
    while t <= t1 + step * 1e-9:
        ticks.append(round(t, 10))
        t += step
    return ticks[0], ticks[-1], ticks


def _log_ticks(lo, hi):
    lo_e, hi_e = math.floor(math.log10(lo)), math.ceil(math.log10(hi))
    mults = (1, 2, 5) if hi_e - lo_e <= 4 else (1,)
    ticks = [m * 10 ** e for e in range(lo_e, hi_e + 1) for m in mults]
    # tighten the range to the ticks just around the data
    below = [t for t in ticks if t <= lo]
    above = [t for t in ticks if t >= hi]
    a = below[-1] if below else ticks[0]
    b = above[0] if above else ticks[-1]
    return a, b, [t for t in ticks if a <= t <= b]


def _fmt(v):
    if v == 0:
        return '0'
    if abs(v) >= 1000 or abs(v) < 0.01:
        return f'{v:.0e}'.replace('e+0', 'e').replace('e-0', 'e-')
    s = f'{v:.2f}'.rstrip('0').rstrip('.')
    return s


def _marker(kind, x, y, r, color, extra=''):
    if kind == 'square':
        return (f'<rect x="{x - r:.1f}" y="{y - r:.1f}" width="{2 * r:.1f}" height="{2 * r:.1f}" '
                f'fill="{color}"{extra}/>')
    if kind == 'triangle':
        pts = f'{x:.1f},{y - r * 1.2:.1f} {x - r * 1.1:.1f},{y + r * 0.8:.1f} {x + r * 1.1:.1f},{y + r * 0.8:.1f}'
        return f'<polygon points="{pts}" fill="{color}"{extra}/>'
    if kind == 'diamond':
        pts = f'{x:.1f},{y - r * 1.3:.1f} {x + r * 1.3:.1f},{y:.1f} {x:.1f},{y + r * 1.3:.1f} {x - r * 1.3:.1f},{y:.1f}'
        return f'<polygon points="{pts}" fill="{color}"{extra}/>'
    return f'<circle cx="{x:.1f}" cy="{y:.1f}" r="{r:.1f}" fill="{color}"{extra}/>'


def chart(series, title='', xlabel='', ylabel='', xlog=False, ylog=False, width=760, height=480,
          hlines=(), subtitle='', ymin=None):
    """Return an SVG document (str). hlines: [(y, label)] drawn dashed across the plot."""
    xs = [x for s in series for x, _ in s.points]
    ys = [y for s in series for _, y in s.points] + [y for y, _ in hlines]
    if xlog:
        xs = [x for x in xs if x > 0]
    if ylog:
        ys = [y for y in ys if y > 0]
    if not xs or not ys:
        xs, ys = [1.0, 10.0], [1.0, 10.0]
    x0, x1 = min(xs), max(xs)
    y0, y1 = min(ys), max(ys)
    if x0 == x1:
        x0, x1 = (x0 / 2, x1 * 2) if xlog else (x0 - 1, x1 + 1)
    if y0 == y1:
        y0, y1 = (y0 / 2, y1 * 2) if ylog else (y0 - 1, y1 + 1)
    ml, mr, mt, mb = 78, 24, 62 if subtitle else 46, 62
    pw, ph = width - ml - mr, height - mt - mb
    lh = 10 + 20 * len(series)  # legend height: keep a band that high free at the top of the plot
    free = min(0.6, (lh + 26) / ph)
    if xlog:
        x0, x1, xt = _log_ticks(x0 / 1.15, x1 * 1.15)
    else:
        x0, x1, xt = _lin_ticks(x0, x1)
    if ylog:
        lo = math.log10(y0 / 1.15)
        hi = lo + (math.log10(y1 * 1.1) - lo) / (1 - free)
        y0, y1, yt = _log_ticks(10 ** lo, 10 ** hi)
    else:
        lo = 0.0 if ymin is None else ymin
        y0, y1, yt = _lin_ticks(lo, lo + (y1 * 1.04 - lo) / (1 - free))

    def fx(x):
        if xlog:
            return ml + (math.log10(x) - math.log10(x0)) / (math.log10(x1) - math.log10(x0)) * pw
        return ml + (x - x0) / (x1 - x0) * pw

    def fy(y):
        if ylog:
            return mt + ph - (math.log10(y) - math.log10(y0)) / (math.log10(y1) - math.log10(y0)) * ph
        return mt + ph - (y - y0) / (y1 - y0) * ph

    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" '
           f'viewBox="0 0 {width} {height}" font-family="Helvetica, Arial, sans-serif">',
           f'<rect width="{width}" height="{height}" fill="white"/>']
    if title:
        out.append(f'<text x="{width / 2:.0f}" y="24" text-anchor="middle" font-size="16" '
                   f'font-weight="bold">{escape(title)}</text>')
    if subtitle:
        fs = min(12.0, (width - 20) / (0.56 * len(subtitle)))  # shrink a long subtitle to fit
        out.append(f'<text x="{width / 2:.0f}" y="44" text-anchor="middle" font-size="{fs:.1f}" '
                   f'fill="#444">{escape(subtitle)}</text>')
    # grid and ticks
    for t in xt:
        X = fx(t)
        out.append(f'<line x1="{X:.1f}" y1="{mt}" x2="{X:.1f}" y2="{mt + ph}" stroke="#e3e3e3"/>')
        out.append(f'<text x="{X:.1f}" y="{mt + ph + 18}" text-anchor="middle" font-size="12">{_fmt(t)}</text>')
    for t in yt:
        Y = fy(t)
        out.append(f'<line x1="{ml}" y1="{Y:.1f}" x2="{ml + pw}" y2="{Y:.1f}" stroke="#e3e3e3"/>')
        out.append(f'<text x="{ml - 8}" y="{Y + 4:.1f}" text-anchor="end" font-size="12">{_fmt(t)}</text>')
    out.append(f'<rect x="{ml}" y="{mt}" width="{pw}" height="{ph}" fill="none" stroke="#333"/>')
    if xlabel:
        out.append(f'<text x="{ml + pw / 2:.0f}" y="{height - 16}" text-anchor="middle" '
                   f'font-size="13">{escape(xlabel)}</text>')
    if ylabel:
        out.append(f'<text transform="translate(20,{mt + ph / 2:.0f}) rotate(-90)" '
                   f'text-anchor="middle" font-size="13">{escape(ylabel)}</text>')
    # horizontal reference lines
    for y, label in hlines:
        if (ylog and y <= 0) or not (y0 <= y <= y1):
            continue
        Y = fy(y)
        out.append(f'<line x1="{ml}" y1="{Y:.1f}" x2="{ml + pw}" y2="{Y:.1f}" stroke="#777" '
                   f'stroke-dasharray="6,4"/>')
        out.append(f'<text x="{ml + 6}" y="{Y - 5:.1f}" text-anchor="start" font-size="11" '
                   f'fill="#555">{escape(label)}</text>')
    # data
    out.append(f'<clipPath id="plot"><rect x="{ml}" y="{mt}" width="{pw}" height="{ph}"/></clipPath>')
    for i, s in enumerate(series):
        color = s.color or PALETTE[i % len(PALETTE)]
        marker = s.marker or MARKERS[i % len(MARKERS)]
        pts = [(fx(x), fy(y), lab, j) for j, ((x, y), lab) in enumerate(zip(s.points, s.labels))
               if (not xlog or x > 0) and (not ylog or y > 0)]
        if s.line and len(pts) > 1:
            d = ' '.join(f'{X:.1f},{Y:.1f}' for X, Y, _, _ in pts)
            out.append(f'<polyline points="{d}" fill="none" stroke="{color}" stroke-width="1.8" '
                       f'stroke-opacity="0.7" clip-path="url(#plot)"/>')
        for X, Y, lab, j in pts:
            out.append(_marker(marker, X, Y, 5, color, ' stroke="white" stroke-width="1"'))
            if j in s.highlight:
                out.append(f'<circle cx="{X:.1f}" cy="{Y:.1f}" r="10" fill="none" stroke="{color}" '
                           f'stroke-width="1.8"/>')
            if lab:
                anchor, dx = ('end', -9) if X > ml + pw * 0.8 else ('start', 9)
                out.append(f'<text x="{X + dx:.1f}" y="{Y - 7:.1f}" text-anchor="{anchor}" '
                           f'font-size="10.5" fill="{color}">{escape(lab)}</text>')
    # legend: inside the plot, in the corner that covers the fewest data points and labels
    lw = 14 + max((len(s.name) for s in series), default=0) * 6.6 + 26
    screen = [(fx(x), fy(y)) for s in series for x, y in s.points
              if (not xlog or x > 0) and (not ylog or y > 0)]
    best = None
    for lx, ly in ((ml + pw - lw - 10, mt + 10), (ml + 10, mt + 10),
                   (ml + pw - lw - 10, mt + ph - lh - 10), (ml + 10, mt + ph - lh - 10)):
        # a point counts if its marker or its label (about 60 px right of it) would be covered
        hits = sum(1 for X, Y in screen
                   if lx - 14 <= X + 0 <= lx + lw + 14 and ly - 20 <= Y <= ly + lh + 14
                   or lx - 14 <= X + 60 <= lx + lw + 14 and ly - 20 <= Y - 7 <= ly + lh + 14)
        if best is None or hits < best[0]:
            best = (hits, lx, ly)
    _, lx, ly = best
    out.append(f'<rect x="{lx:.1f}" y="{ly:.1f}" width="{lw:.1f}" height="{lh}" '
               f'fill="white" fill-opacity="0.9" stroke="#999"/>')
    for i, s in enumerate(series):
        color = s.color or PALETTE[i % len(PALETTE)]
        marker = s.marker or MARKERS[i % len(MARKERS)]
        Y = ly + 15 + 20 * i
        out.append(f'<line x1="{lx + 8:.1f}" y1="{Y}" x2="{lx + 30:.1f}" y2="{Y}" stroke="{color}" '
                   f'stroke-width="1.8"/>')
        out.append(_marker(marker, lx + 19, Y, 4.5, color))
        out.append(f'<text x="{lx + 38:.1f}" y="{Y + 4}" font-size="12">{escape(s.name)}</text>')
    out.append('</svg>')
    return '\n'.join(out) + '\n'


if __name__ == '__main__':
    import sys
    demo = chart([Series('RADIANCE rtrace', [(12, 9.5), (30, 6.2), (60, 3.9)], labels=['a', 'b', 'c'],
                         highlight=[2]),
                  Series('Solstice', [(1.5, 6.0), (3, 3.5), (9, 2.0), (30, 1.1)])],
                 title='demo', subtitle='subtitle', xlabel='wall time (s)', ylabel='RMS error (%)',
                 xlog=True, hlines=[(0.9, 'reference noise')])
    (open(sys.argv[1], 'w') if len(sys.argv) > 1 else sys.stdout).write(demo)
