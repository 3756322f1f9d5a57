"""Test 4: `bpy.ops.solstice.daylight_autonomy` on the room's floor gives the same sDA/ASE
(and per-sensor DA) as `solstice annual` on the exported scene and the written grid with the
same seed and samples; the grid object carries the `solstice_da` colour attribute."""

import csv
import json
import os
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import _common as c  # noqa: E402

import bpy  # noqa: E402

SAMPLES, SEED = 64, 5


def main():
    c.register()
    objs = c.build_room()
    epw = c.epw_path()
    bpy.context.view_layer.objects.active = objs["floor"]
    tmp = tempfile.mkdtemp(prefix="solstice-da-")
    grid = os.path.join(tmp, "grid.pts")
    r = bpy.ops.solstice.daylight_autonomy(epw_path=epw, spacing=0.5, height=0.8, samples=SAMPLES, seed=SEED,
                                           points_path=grid)
    props = bpy.context.scene.solstice
    c.check(r == {"FINISHED"} and props.da_state == "DONE", f"daylight_autonomy finished ({props.da_message})")
    n = sum(1 for _ in open(grid))
    c.check(n == 80, f"the grid has 8 × 10 sensors at 0.5 m on the 4 × 5 m floor ({n})")
    first = [float(x) for x in open(grid).readline().split()]
    c.check(abs(first[2] - 0.8) < 1e-6 and first[3:] == [0.0, 0.0, 1.0], f"sensors 0.8 m up, looking up ({first})")

    rad = os.path.join(tmp, "room.rad")
    bpy.ops.solstice.export_scene(filepath=rad)
    out = os.path.join(tmp, "annual")
    c.run_cli("annual", rad, "--points", grid, "--weather", epw, "--samples", SAMPLES, "--seed", SEED,
              "--out", out, "--quiet")
    m = json.load(open(os.path.join(out, "metrics.json")))
    print(f"add-on: sDA {props.sda:.4f} ASE {props.ase:.4f} DA {props.da_mean:.4f}; "
          f"cli: sDA {m['sda']:.4f} ASE {m['ase']:.4f} DA {m['da_mean']:.4f}")
    c.check(abs(props.sda - m["sda"]) < 1e-4, "sDA equals solstice annual's")
    c.check(abs(props.ase - m["ase"]) < 1e-4, "ASE equals solstice annual's")
    c.check(abs(props.da_mean - m["da_mean"]) < 1e-3, "mean DA equals solstice annual's")

    grid_obj = bpy.data.objects.get("Solstice DA grid")
    c.check(grid_obj is not None, "a grid object was added")
    attr = grid_obj.data.color_attributes.get("solstice_da")
    c.check(attr is not None and len(grid_obj.data.polygons) == n, "one quad per sensor with colour attribute solstice_da")
    rows = list(csv.DictReader(open(os.path.join(out, "sensors.csv"))))
    da_cli = [float(row["da"]) for row in rows]
    da_addon = list(grid_obj["solstice_da"])
    c.check(len(da_cli) == len(da_addon) and max(abs(a - b) for a, b in zip(da_addon, da_cli)) < 1e-3,
            "per-sensor DA equals solstice annual's sensors.csv")
    c.check(bpy.data.objects.get("Solstice DA legend") is not None, "a legend object was added")
    # The result displays are not part of the scene: exporting again gives the same file.
    rad2 = os.path.join(tmp, "room2.rad")
    bpy.ops.solstice.export_scene(filepath=rad2)
    body = lambda p: open(p).read().split("\n", 1)[1]  # noqa: E731 - skip the header comment
    c.check(body(rad) == body(rad2), "the grid and legend are not exported as scene geometry")


c.run(main)
