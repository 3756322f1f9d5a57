"""The `solstice` CLI (``$SOLSTICE_CLI``) as the tests' reference: `solstice annual` on an
exported scene and grid, compared with a :class:`SolsticeFC.DaylightResult`."""

from __future__ import annotations

import csv
import json
import os
import subprocess

from solstice import host

from harness import close

CLI = os.environ.get("SOLSTICE_CLI", "solstice")
SAMPLES = 256
SEED = 3


def cli_annual(scene_path, points, epw, out_dir, samples=SAMPLES, seed=SEED):
    """``solstice annual`` on the exported scene and grid: (metrics.json, sensors.csv rows)."""
    os.makedirs(out_dir, exist_ok=True)
    grid_path = os.path.join(out_dir, "grid.pts")
    host.write_points(grid_path, points)
    cmd = [CLI, "annual", scene_path, "--points", grid_path, "--weather", epw, "--out", out_dir,
           "--samples", str(samples), "--seed", str(seed)]
    p = subprocess.run(cmd, capture_output=True, text=True)
    assert p.returncode == 0, f"{cmd} failed: {p.stderr}"
    with open(os.path.join(out_dir, "metrics.json"), encoding="utf-8") as f:
        metrics = json.load(f)
    with open(os.path.join(out_dir, "sensors.csv"), encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    return metrics, rows


def assert_same_as_cli(r, metrics, rows):
    for key in ("sda", "ase", "da_mean", "cda_mean"):
        close(getattr(r, key), metrics[key], rel=1e-9, abs_tol=1e-9, what=key)
    for got, key in zip(r.udi, ("low", "mid", "up")):
        close(got, metrics["udi"][key], rel=1e-9, abs_tol=1e-9, what=f"udi {key}")
    assert metrics["sensors"] == len(r.points) == len(rows)
    for k, row in enumerate(rows):
        close(r.da[k], float(row["da"]), abs_tol=6e-5, what=f"sensor {k} DA")  # csv has 4 decimals
        assert r.ase_hours[k] == int(row["ase_hours"]), f"sensor {k} ASE hours {r.ase_hours[k]} vs {row['ase_hours']}"
        for axis, c in zip("xyz", r.points[k][:3]):
            close(c, float(row[axis]), abs_tol=1e-9, what=f"sensor {k} {axis}")
