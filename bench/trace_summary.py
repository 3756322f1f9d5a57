#!/usr/bin/env python3
"""Summarise bench/trace_bench.sh output (JSON lines on stdin): medians and Solstice/Embree ratios."""
import json
import statistics as st
import sys

rows = [json.loads(line) for line in sys.stdin if line.strip()]
for scene in dict.fromkeys(r["scene"] for r in rows):
    rs = [r for r in rows if r["scene"] == scene]
    so, em = rs[0]["solstice"], rs[0]["embree"]
    print(f"{scene}: {em['triangles']} triangles, {em['rays']} rays, {len(rs)} alternating runs; "
          f"hits {so['hits']} (Solstice) / {em['hits']} (Embree), hit distance sums {so['hit_t_sum']:.1f} / {em['hit_t_sum']:.1f}")
    for key, label in [("mrays_per_s_1thread_median", "1 thread"), ("mrays_per_s_all_median", "2 threads")]:
        s = st.median(r["solstice"][key] for r in rs)
        e = st.median(r["embree"][key] for r in rs)
        print(f"  {label:9}: Solstice {s:6.2f} Mrays/s, Embree {e:6.2f} Mrays/s, ratio {s / e:6.1%}")
    print(f"  build: Solstice {st.median(r['solstice']['build_ms'] for r in rs):.0f} ms, Embree {st.median(r['embree']['build_ms'] for r in rs):.0f} ms")
