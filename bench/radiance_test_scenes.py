#!/usr/bin/env python3
"""Loads each scene file of RADIANCE's test/renders through Solstice's reader (BENCHMARKS.md §11).

Usage: bench/radiance_test_scenes.py RADIANCE_GIT_DIR [SOLSTICE_BINARY]
RADIANCE_GIT_DIR is a clone (or bare mirror) of LBNL-ETA/Radiance; its test/renders folder of the
master branch is exported to a temporary folder (nothing of it is committed here). Each *.rad is
loaded after the materials files of the .rif that use it (basic.mat where none does), the way
rad would, with `solstice sensors --points /dev/null`: it prints LOADS or the reader's first error.
"""
import os, re, subprocess, sys, tempfile

git_dir = sys.argv[1]
solstice = sys.argv[2] if len(sys.argv) > 2 else os.path.join(os.path.dirname(__file__), "..", "target", "release", "solstice")
tmp = tempfile.mkdtemp(prefix="radiance_renders_")
here = os.path.join(tmp, "test", "renders")
os.makedirs(here)
names = subprocess.run(["git", "--git-dir", git_dir, "ls-tree", "--name-only", "master", "test/renders/"],
                       check=True, capture_output=True, text=True).stdout.split()
for name in names:
    # A mirror may lack its largest blobs (pictures, octrees): skip those files.
    blob = subprocess.run(["git", "--git-dir", git_dir, "show", f"master:{name}"], capture_output=True)
    if blob.returncode == 0:
        open(os.path.join(tmp, name), "wb").write(blob.stdout)
here = os.path.join(tmp, "test", "renders")

materials_of = {}  # scene file -> the materials lists of the .rif files that use it
for rif in sorted(f for f in os.listdir(here) if f.endswith(".rif")):
    text = open(os.path.join(here, rif)).read()
    mats = [w for m in re.findall(r"^materials\s*=\s*(.*)$", text, re.M) for w in m.split()]
    for line in re.findall(r"^scene\s*=\s*(.*)$", text, re.M):
        for f in line.split():
            if mats not in materials_of.setdefault(f, []):
                materials_of[f].append(mats)

loads = 0
rads = sorted(f for f in os.listdir(here) if f.endswith(".rad"))
for rad in rads:
    # basic.mat alone, then the materials of each .rif that uses the file (as rad reads them).
    candidates = [["basic.mat"]] + [[m for m in mats] for mats in materials_of.get(rad, [])]
    result = None
    for mats in candidates:
        r = subprocess.run([solstice, "sensors", "--points", "/dev/null", *mats, rad], cwd=here, capture_output=True, text=True)
        msg = (r.stderr.strip().splitlines() or ["?"])[0].replace(here + "/", "").replace("solstice: ", "")
        if r.returncode == 0:
            result = ("LOADS", " ".join(mats))
            break
        if result is None or "unknown modifier" in result[1]:
            result = ("FAILS", msg)
    loads += result[0] == "LOADS"
    print(f"{rad}\t{result[0]}\t{result[1]}")
print(f"# {loads} of {len(rads)} load")
