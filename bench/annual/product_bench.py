#!/usr/bin/env python3
"""Daylight-coefficient product: Solstice against RADIANCE's dctimestep, same inputs, same machine.

Inputs: the sky matrix `gendaymtx -m 1 -of tests/data/weather/greensboro.wea` (146 patches × 8760
hours, RGB, float) and random DC matrices (N sensors × 146 × RGB, fixed seeds) as float files;
for the smallest N also as ASCII files, to time the text readers.

Each repeat runs, alternating:
  dctimestep -of DC SKY > file        (with I/O: read, multiply, write float)
  dctimestep -of DC SKY > /dev/null   (read + multiply)
  dctimestep -of DC SKY1 > /dev/null  (read only: a one-hour sky, so compute ≈ the difference)
  product_bench DC SKY file rgb       (Solstice doing exactly that: read, RGB product, write)
  product_bench DC SKY file           (Solstice, all cores; every phase timed inside)
  RAYON_NUM_THREADS=1 product_bench … (Solstice, one thread, like dctimestep)
and reports medians of wall time and of process CPU time (user + system, all threads; on a
shared machine the steadier of the two), the ratios, and the largest difference between the two
RGB results.

Usage: .venv/bin/python bench/annual/product_bench.py [--sizes 1000 10000] [--repeats 3]
Needs: pyradiance in .venv (or SOLSTICE_RADIANCE=<package dir>), numpy, cargo, rustc.
Writes bench/out/annual/product/product_bench.json and product_bench.md (inputs are kept there).
"""

import argparse
import json
import os
import resource
import statistics
import subprocess
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
OUT = ROOT / "bench" / "out" / "annual" / "product"
RAD = Path(os.environ.get("SOLSTICE_RADIANCE", ROOT / ".venv/lib/python3.11/site-packages/pyradiance"))
TARGET = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
WEA = ROOT / "tests" / "data" / "weather" / "greensboro.wea"
PATCHES = 146


def rad_env():
    env = dict(os.environ)
    env["PATH"] = f"{RAD / 'bin'}:{env.get('PATH', '')}"
    env["RAYPATH"] = f".:{RAD / 'lib'}"
    return env


def build():
    """The release rlib, and this benchmark's driver linked against it."""
    subprocess.run(["cargo", "build", "--release", "--lib"], cwd=ROOT, check=True)
    exe = OUT / "product_bench"
    release = TARGET / "release"
    subprocess.run(
        ["rustc", "--edition", "2024", "-C", "opt-level=3", str(ROOT / "bench/annual/product_bench.rs"),
         "-o", str(exe), "--extern", f"solstice={release / 'libsolstice.rlib'}",
         "-L", f"dependency={release / 'deps'}"],
        check=True,
    )
    return exe


def header(rows, cols, fmt, command):
    """A RADIANCE matrix header; binary data aligned to 4 bytes as fputformat does."""
    h = f"#?RADIANCE\n{command}\nNROWS={rows}\nNCOLS={cols}\nNCOMP=3\n"
    if fmt != "ascii":
        h += "BigEndian=0\n"
    h += f"FORMAT={fmt}"
    if fmt != "ascii":
        h += " " * ((4 - (len(h) + 2) % 4) % 4)
    return (h + "\n\n").encode()


def data_offset(path):
    with open(path, "rb") as f:
        head = f.read(1 << 16)
    return head.index(b"\n\n") + 2


def read_float(path):
    """A float matrix file as a (rows, cols, 3) memory map."""
    text = open(path, "rb").read(data_offset(path)).decode()
    dims = {k: int(v) for k, v in (line.split("=", 1) for line in text.splitlines() if line[:5] in ("NROWS", "NCOLS"))}
    return np.memmap(path, dtype="<f4", mode="r", offset=data_offset(path), shape=(dims["NROWS"], dims["NCOLS"], 3))


def write_ascii(path, arr, command):
    """dctimestep's ascii layout: components space-separated, elements tab-separated, %.6e."""
    rows, cols, _ = arr.shape
    with open(path, "wb") as f:
        f.write(header(rows, cols, "ascii", command))
        flat = arr.reshape(rows, cols * 3)
        fmt = "\t".join(["%.6e %.6e %.6e"] * cols)
        np.savetxt(f, flat, fmt=fmt)


def inputs(sizes):
    sky = OUT / "sky.mtx"
    if not sky.exists():
        with open(sky, "wb") as f:
            subprocess.run([RAD / "bin/gendaymtx", "-m", "1", "-of", str(WEA)], stdout=f,
                           stderr=subprocess.DEVNULL, env=rad_env(), check=True)
    s = read_float(sky)
    sky1 = OUT / "sky1.mtx"
    with open(sky1, "wb") as f:
        f.write(header(PATCHES, 1, "float", "first column of sky.mtx"))
        f.write(np.ascontiguousarray(s[:, :1, :]).tobytes())
    dcs = {}
    for n in sizes:
        dc = OUT / f"dc_{n}.mtx"
        if not dc.exists():
            rng = np.random.default_rng(n)
            arr = (rng.random((n, PATCHES, 3), dtype=np.float32) * 0.02).astype("<f4")
            with open(dc, "wb") as f:
                f.write(header(n, PATCHES, "float", f"random DC, numpy default_rng({n}) * 0.02"))
                f.write(arr.tobytes())
        dcs[n] = dc
    n0 = min(sizes)
    ascii_files = (OUT / f"dc_{n0}.txt", OUT / "sky.txt")
    if not ascii_files[0].exists():
        write_ascii(ascii_files[0], read_float(dcs[n0]), f"dc_{n0}.mtx as ascii")
    if not ascii_files[1].exists():
        with open(ascii_files[1], "wb") as f:
            subprocess.run([RAD / "bin/gendaymtx", "-m", "1", str(WEA)], stdout=f,
                           stderr=subprocess.DEVNULL, env=rad_env(), check=True)
    return sky, sky1, dcs, ascii_files


def cpu_children():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def timed(cmd, stdout, env):
    """(wall, cpu) seconds of one process."""
    with open(stdout, "wb") as f:
        c, t = cpu_children(), time.perf_counter()
        subprocess.run([str(c) for c in cmd], stdout=f, env=env, check=True)
        return time.perf_counter() - t, cpu_children() - c


def ours(exe, dc, sky, out, threads=None, mode="all"):
    env = dict(os.environ)
    if threads:
        env["RAYON_NUM_THREADS"] = str(threads)
    c, t = cpu_children(), time.perf_counter()
    r = subprocess.run([str(exe), str(dc), str(sky), str(out), mode], env=env, check=True, capture_output=True, text=True)
    wall, cpu = time.perf_counter() - t, cpu_children() - c
    j = json.loads(r.stdout)
    j["with_io"] = j["read_dc"] + j["read_sky"] + j["multiply_rgb"] + j["write_rgb"]
    j["process_wall"], j["process_cpu"] = wall, cpu
    return j


def difference(ours_path, theirs_path):
    """Largest |ours − dctimestep| relative to dctimestep, over values > 1e-6 of the maximum,
    and whether the zero pattern (night hours) is identical."""
    a, b = read_float(ours_path), read_float(theirs_path)
    assert a.shape == b.shape, (a.shape, b.shape)
    worst, zeros_differ = 0.0, 0
    for i in range(0, a.shape[0], 256):
        x = np.asarray(a[i:i + 256], dtype=np.float64)
        y = np.asarray(b[i:i + 256], dtype=np.float64)
        zeros_differ += int(np.count_nonzero((x == 0) != (y == 0)))
        mask = np.abs(y) > 1e-6 * float(np.abs(y).max() or 1.0)
        if mask.any():
            worst = max(worst, float((np.abs(x - y)[mask] / np.abs(y)[mask]).max()))
    return {"max_rel_diff": worst, "zero_pattern_mismatches": zeros_differ}


def med(runs, key):
    return statistics.median(r[key] for r in runs)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[1000, 10000])
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    OUT.mkdir(parents=True, exist_ok=True)
    exe = build()
    sky, sky1, dcs, (dc_txt, sky_txt) = inputs(args.sizes)
    env = rad_env()
    dct = RAD / "bin" / "dctimestep"
    results = {"machine": os.uname().nodename, "cpus": os.cpu_count(), "repeats": args.repeats, "sizes": []}
    for n in args.sizes:
        runs = []
        theirs_out, ours_out = OUT / f"dct_{n}.mtx", OUT / f"ours_{n}.mtx"
        for _ in range(args.repeats):
            r = {"load": os.getloadavg()[0]}
            r["dct_io"], r["dct_io_cpu"] = timed([dct, "-of", dcs[n], sky], theirs_out, env)
            r["dct_null"], r["dct_null_cpu"] = timed([dct, "-of", dcs[n], sky], os.devnull, env)
            r["dct_read"], r["dct_read_cpu"] = timed([dct, "-of", dcs[n], sky1], os.devnull, env)
            r["ours_rgb"] = ours(exe, dcs[n], sky, ours_out, mode="rgb")
            r["ours"] = ours(exe, dcs[n], sky, ours_out)
            r["ours_1t"] = ours(exe, dcs[n], sky, ours_out, threads=1)
            runs.append(r)
            print(f"N={n}: {json.dumps(r)}", flush=True)
        entry = {"sensors": n, "load_median": med(runs, "load"), "runs": runs}
        for key in ("dct_io", "dct_io_cpu", "dct_null", "dct_null_cpu", "dct_read", "dct_read_cpu"):
            entry[key] = med(runs, key)
        entry["dct_compute"] = entry["dct_null"] - entry["dct_read"]
        entry["dct_compute_cpu"] = entry["dct_null_cpu"] - entry["dct_read_cpu"]
        for key in ("process_wall", "process_cpu", "with_io", "multiply_rgb", "multiply_rgb_cpu"):
            entry[f"ours_rgb_{key}"] = statistics.median(r["ours_rgb"][key] for r in runs)
        phases = ("read_dc", "read_sky", "multiply_rgb", "write_rgb", "illuminance", "stream_metrics")
        for tag in ("ours", "ours_1t"):
            for key in phases + tuple(p + "_cpu" for p in phases) + ("with_io",):
                entry[f"{tag}_{key}"] = statistics.median(r[tag][key] for r in runs)
        entry["error"] = difference(ours_out, theirs_out)
        theirs_out.unlink()
        ours_out.unlink()
        results["sizes"].append(entry)
    # Text readers: the same small DC and the sky as ASCII.
    n0 = min(args.sizes)
    runs = []
    for _ in range(args.repeats):
        t, _ = timed([dct, "-of", dc_txt, sky_txt], os.devnull, env)
        j = ours(exe, dc_txt, sky_txt, OUT / "ours_ascii.mtx", mode="rgb")
        runs.append({"dct_no_write": t, "ours_read": j["read_dc"] + j["read_sky"], "ours_no_write": j["read_dc"] + j["read_sky"] + j["multiply_rgb"]})
    (OUT / "ours_ascii.mtx").unlink()
    results["ascii"] = {"sensors": n0, **{k: med(runs, k) for k in runs[0]}}
    (OUT / "product_bench.json").write_text(json.dumps(results, indent=1))
    table(results)


def table(results):
    lines = [
        f"DC·sky product, {PATCHES} patches × 8760 hours RGB (gendaymtx -m 1, Greensboro), float files; "
        f"medians of {results['repeats']}; {results['cpus']} CPUs, shared (load average in the table); seconds.",
        "",
        "With I/O: `dctimestep -of DC SKY > file` against Solstice reading both files, the same RGB product, "
        "writing the same float file, as whole processes.",
        "",
        "| sensors | load | dctimestep wall | Solstice wall | ratio | dctimestep CPU | Solstice CPU | ratio | max rel. diff |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for e in results["sizes"]:
        lines.append(
            f"| {e['sensors']} | {e['load_median']:.1f} | {e['dct_io']:.2f} | {e['ours_rgb_process_wall']:.3f} | "
            f"{e['dct_io'] / e['ours_rgb_process_wall']:.1f}× | {e['dct_io_cpu']:.2f} | {e['ours_rgb_process_cpu']:.3f} | "
            f"{e['dct_io_cpu'] / e['ours_rgb_process_cpu']:.1f}× | {e['error']['max_rel_diff']:.1e} |"
        )
    lines += [
        "",
        "Compute only: dctimestep's is (DC SKY > /dev/null) − (DC SKY1 > /dev/null); Solstice's RGB product, "
        "lux matrix and lux streamed into the metrics reducer are timed in-process. Wall / CPU seconds "
        "(CPU of all threads, 10 ms resolution).",
        "",
        "| sensors | dctimestep | Solstice RGB | ratio wall / CPU | Solstice RGB, 1 thread | ratio wall / CPU "
        "| Solstice lux matrix | Solstice streamed to metrics |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for e in results["sizes"]:
        wc = lambda tag, k: f"{e[f'{tag}_{k}']:.3f} / {e[f'{tag}_{k}_cpu']:.2f}"
        lines.append(
            f"| {e['sensors']} | {e['dct_compute']:.2f} / {e['dct_compute_cpu']:.2f} | {wc('ours', 'multiply_rgb')} | "
            f"{e['dct_compute'] / e['ours_multiply_rgb']:.0f}× / {e['dct_compute_cpu'] / max(e['ours_multiply_rgb_cpu'], 0.01):.0f}× | "
            f"{wc('ours_1t', 'multiply_rgb')} | {e['dct_compute'] / e['ours_1t_multiply_rgb']:.0f}× / "
            f"{e['dct_compute_cpu'] / max(e['ours_1t_multiply_rgb_cpu'], 0.01):.0f}× | "
            f"{wc('ours', 'illuminance')} | {wc('ours', 'stream_metrics')} |"
        )
    a = results["ascii"]
    lines += [
        "",
        f"ASCII inputs ({a['sensors']} sensors, the sky as gendaymtx writes it), read + RGB product without writing: "
        f"dctimestep {a['dct_no_write']:.2f} s, Solstice {a['ours_no_write']:.3f} s (of which reading {a['ours_read']:.3f} s).",
    ]
    text = "\n".join(lines) + "\n"
    (OUT / "product_bench.md").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
