"""The 2,000,000-triangle scale benchmark of issue 18, through the C ABI (the Python package):
the detailed office at `make_detailed.py --detail 3` (about 2.1 M triangles), with a shade of
its own on layer 1 as a user would add one. Prints one JSON object and writes
bench/out/scale/scale_2m.json:
  load_s       sol_scene_load of the OBJ (+ its .mtl) and the sky
  prepare_s    the first computation's preparation (BVH build), timed as a 1-sensor call
  sensors_s    1,000 desk-height sensors at a 5 % target
  pass_512_s   a 512² session's first full frame (frame 0 + one frame), fisheye view
  toggle_ms    layer 1 hidden → the next full frame of the new scene version
  transform_ms the shade moved (sol_mesh_set_transform) → the next full frame
  peak_rss_mb  the process's peak resident memory (the library's and Python's)
Usage: SOLSTICE_LIB=target/release/libsolstice.so python3 bench/scale/scale_2m.py [OBJ]
(OBJ defaults to bench/out/scale/office_2m.obj, generated when missing; needs numpy)
"""
import json
import os
import resource
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "bindings/python"))
import solstice  # noqa: E402

OUT = ROOT / "bench/out/scale"
OFFICE = ROOT / "samples/office"


def next_frame(session, version):
    """Step until a full frame of scene `version` exists; its wall time in ms."""
    t = time.perf_counter()
    while True:
        info = session.step(50.0)
        if info.scene_version == version and info.frames_total >= 1:
            return 1e3 * (time.perf_counter() - t)


def main():
    OUT.mkdir(parents=True, exist_ok=True)
    obj = Path(sys.argv[1]) if len(sys.argv) > 1 else OUT / "office_2m.obj"
    if not obj.exists():
        subprocess.run([sys.executable, str(OFFICE / "make_detailed.py"), "--detail", "3", str(obj)], check=True)
    if not (obj.parent / "office.mtl").exists():
        shutil.copy(OFFICE / "office.mtl", obj.parent / "office.mtl")
    r = {"triangles_file": str(obj), "threads": os.cpu_count()}
    scene = solstice.Scene()
    t = time.perf_counter()
    scene.load(obj)
    scene.load(OFFICE / "sky_clear.rad")
    r["load_s"] = time.perf_counter() - t
    # The user's shade: a 3.6 × 0.6 m overhang above the window, on layer 1.
    black = scene.define_material("void plastic shade_mat 0 0 5 0.5 0.5 0.5 0 0")
    v = np.array([[0, -0.8, 2.6], [3.6, -0.8, 2.6], [3.6, -0.2, 2.6], [0, -0.2, 2.6]], float)
    shade = scene.add_mesh(v, np.array([[0, 2, 1], [0, 3, 2]]), black, layer=1)
    t = time.perf_counter()
    scene.sensors([[1.8, 4.0, 0.8, 0, 0, 1]], max_samples=2, min_samples=2)
    r["prepare_s"] = time.perf_counter() - t
    xs, ys = np.meshgrid(np.linspace(0.2, 3.4, 25), np.linspace(0.2, 8.0, 40))
    pts = np.column_stack([xs.ravel(), ys.ravel(), np.full(xs.size, 0.8), np.zeros(xs.size), np.zeros(xs.size),
                           np.ones(xs.size)])
    t = time.perf_counter()
    lux, _ = scene.sensors(pts, target_error=0.05, seed=1)
    r["sensors_s"] = time.perf_counter() - t
    r["sensors"] = len(pts)
    r["sensors_mean_lux"] = float(lux.mean())
    view = solstice.View.from_file(OFFICE / "views/fisheye.vf")
    with solstice.Session(scene, view, width=512, height=512, seed=1) as session:
        r["pass_512_s"] = next_frame(session, scene.version) / 1e3
        scene.set_layer_visible(1, False)
        r["toggle_ms"] = next_frame(session, scene.version)
        scene.set_layer_visible(1, True)
        next_frame(session, scene.version)
        m = np.eye(4)
        m[2, 3] = -0.3  # the shade 30 cm lower
        scene.set_transform(shade, m)
        r["transform_ms"] = next_frame(session, scene.version)
    r["peak_rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    scene.close()
    print(json.dumps(r))
    (OUT / "scale_2m.json").write_text(json.dumps(r, indent=1))


if __name__ == "__main__":
    main()
